// The exact kinoform level (spec §7), shared by kinoform.comp and slm_encode.comp:
// g = round(256 · wrap(arg H) / 2π) mod 256 decided without atan. In the first quadrant (a = |re|,
// b = |im|) the level is the number of boundaries (j + ½)·π/128, j = 0..63, that the angle
// atan(b/a) exceeds; angle > boundary_j  <=>  b > a·tan(boundary_j) for j < 32, and
// a < b·tan(boundary_{63-j}) for j >= 32. Each tan is a double-double (hi with 29 significant
// bits, so that a float times hi is exact in double; lo the rest), so a comparison is wrong only
// for a ratio within ~2^-80 of a boundary, which no pair of floats comes near. Boundaries are
// irrational: there are no ties. The quadrant then gives L, 128 - L, 128 + L or 256 - L (mod 256),
// as atan2's (-π, π] wrapped into [0, 2π). The floats are turned into doubles from their bits
// (subnormals included: no flush to zero). Needs GL_EXT_shader_explicit_arithmetic_types_float64
// or core double support (the includer's #version and extensions).
// tan((2j + 1)·π/256), j = 0..31, as (hi, lo) doubles given by their bits (low word, high word).
const uvec2 kTan[64] = uvec2[64](
    uvec2(0x04000000u, 0x3f89224eu), uvec2(0x72e12b20u, 0x3daf8da3u),  // tan(1 pi/256)
    uvec2(0xea000000u, 0x3fa2dbaau), uvec2(0x13753f25u, 0xbdc7e894u),  // tan(3 pi/256)
    uvec2(0xea000000u, 0x3faf7495u), uvec2(0x5f02ae5du, 0x3dbf9bc1u),  // tan(5 pi/256)
    uvec2(0x76000000u, 0x3fb60b9fu), uvec2(0xf8b751c5u, 0xbdda0084u),  // tan(7 pi/256)
    uvec2(0x37000000u, 0x3fbc63ceu), uvec2(0x6bc05525u, 0x3ddff200u),  // tan(9 pi/256)
    uvec2(0x86000000u, 0x3fc1626du), uvec2(0x0803dfe4u, 0xbde5b864u),  // tan(11 pi/256)
    uvec2(0x75000000u, 0x3fc4986au), uvec2(0x4ca9a462u, 0xbdd858d4u),  // tan(13 pi/256)
    uvec2(0x55000000u, 0x3fc7d4ecu), uvec2(0x811b6dc3u, 0xbda29a5fu),  // tan(15 pi/256)
    uvec2(0xf0000000u, 0x3fcb1909u), uvec2(0xe7bb7202u, 0xbdd3a44eu),  // tan(17 pi/256)
    uvec2(0xf2000000u, 0x3fce65e3u), uvec2(0x9f63604au, 0x3def27cau),  // tan(19 pi/256)
    uvec2(0x47000000u, 0x3fd0de53u), uvec2(0x0bd9ae61u, 0x3df7cecfu),  // tan(21 pi/256)
    uvec2(0x9f000000u, 0x3fd28f45u), uvec2(0x7df993f9u, 0xbdea9459u),  // tan(23 pi/256)
    uvec2(0x54000000u, 0x3fd4466du), uvec2(0xdf603084u, 0x3de5d648u),  // tan(25 pi/256)
    uvec2(0x60000000u, 0x3fd60477u), uvec2(0x329c4286u, 0xbdf13608u),  // tan(27 pi/256)
    uvec2(0x83000000u, 0x3fd7ca1au), uvec2(0xc2363a9cu, 0x3de687c1u),  // tan(29 pi/256)
    uvec2(0x8f000000u, 0x3fd99818u), uvec2(0xec23e7e1u, 0xbdffa503u),  // tan(31 pi/256)
    uvec2(0xc9000000u, 0x3fdb6f3fu), uvec2(0x9a1a6ac6u, 0xbdecf0d2u),  // tan(33 pi/256)
    uvec2(0x83000000u, 0x3fdd506cu), uvec2(0xf0f33fbau, 0xbdf74dffu),  // tan(35 pi/256)
    uvec2(0xda000000u, 0x3fdf3c8au), uvec2(0x7d52cee5u, 0xbdfe8984u),  // tan(37 pi/256)
    uvec2(0x5a000000u, 0x3fe09a4cu), uvec2(0xc150ca52u, 0xbe00bcacu),  // tan(39 pi/256)
    uvec2(0xff000000u, 0x3fe19cd3u), uvec2(0xd4e47e0au, 0xbe0c6fe8u),  // tan(41 pi/256)
    uvec2(0x9a000000u, 0x3fe2a670u), uvec2(0x4b736a53u, 0x3e0d3ca2u),  // tan(43 pi/256)
    uvec2(0x29000000u, 0x3fe3b7c3u), uvec2(0x5c4afc9cu, 0xbe084a43u),  // tan(45 pi/256)
    uvec2(0x08000000u, 0x3fe4d17bu), uvec2(0x33bd242cu, 0x3e0ec997u),  // tan(47 pi/256)
    uvec2(0xe5000000u, 0x3fe5f457u), uvec2(0x04701253u, 0xbdd6fda3u),  // tan(49 pi/256)
    uvec2(0xe6000000u, 0x3fe7212bu), uvec2(0xb5aa54c3u, 0x3df0df36u),  // tan(51 pi/256)
    uvec2(0x3b000000u, 0x3fe858deu), uvec2(0x5c682667u, 0x3e0c595cu),  // tan(53 pi/256)
    uvec2(0x0f000000u, 0x3fe99c6eu), uvec2(0x11a76b91u, 0x3e08d0e5u),  // tan(55 pi/256)
    uvec2(0xfa000000u, 0x3feaecf5u), uvec2(0x7ea4a067u, 0xbe017296u),  // tan(57 pi/256)
    uvec2(0x0a000000u, 0x3fec4bb0u), uvec2(0x09799991u, 0xbde8867du),  // tan(59 pi/256)
    uvec2(0x8a000000u, 0x3fedb9fau), uvec2(0x3f90b17eu, 0xbe0ab00cu),  // tan(61 pi/256)
    uvec2(0x9f000000u, 0x3fef395du), uvec2(0xeb82eaf5u, 0x3ddc7923u)   // tan(63 pi/256)
);

// |x| of a finite float given by its bits, exactly, as a double.
double magnitude(uint bits) {
  uint e = (bits >> 23) & 0xffu;
  uint m = bits & 0x7fffffu;
  int exponent = e == 0u ? -149 : int(e) - 150;
  if (e != 0u) m |= 0x800000u;
  double scale = packDouble2x32(uvec2(0u, uint(exponent + 1023) << 20));
  precise double value = double(m) * scale;
  return value;
}

// b > a·T, T = hi + lo, exactly (see the header).
bool above(double b, double a, uint j) {
  double hi = packDouble2x32(kTan[2u * j]);
  double lo = packDouble2x32(kTan[2u * j + 1u]);
  precise double product = a * hi;  // exact: 24 + 29 significant bits
  precise double difference = b - product;  // exact wherever the sign is in doubt (Sterbenz)
  precise double rest = a * lo;
  return difference > rest;
}

// Whether the first-quadrant angle atan(b/a) exceeds boundary j = (j + ½)·π/128, exactly.
bool beyondBoundary(double a, double b, uint j) {
  return j < 32u ? above(b, a, j) : !above(a, b, 63u - j);
}

// The quadrant maps the first-quadrant count to the level, as atan2's (-π, π] wrapped into
// [0, 2π). atan2 looks at the sign of a zero too: atan2(±0, x < 0) = ±π -> level 128 either way;
// atan2(-0, x > 0) = -0 -> 0; atan2(y, ±0) = ±π/2: the count (0 or 64) maps the same.
uint quadrantLevel(uint reBits, uint imBits, uint count) {
  bool reNegative = (reBits & 0x80000000u) != 0u && (reBits & 0x7fffffffu) != 0u;
  bool imNegative = (imBits & 0x80000000u) != 0u && (imBits & 0x7fffffffu) != 0u;
  uint l;
  if (!reNegative && !imNegative) l = count;
  else if (reNegative && !imNegative) l = 128u - count;
  else if (reNegative && imNegative) l = 128u + count;
  else l = 256u - count;
  return l & 0xffu;
}

// The level decided exactly (the comparisons above).
uint exactLevel(uint reBits, uint imBits) {
  bool reFinite = (reBits & 0x7f800000u) != 0x7f800000u;
  bool imFinite = (imBits & 0x7f800000u) != 0x7f800000u;
  bool zero = (reBits & 0x7fffffffu) == 0u && (imBits & 0x7fffffffu) == 0u;
  if (!reFinite || !imFinite || zero) return 0u;
  double a = magnitude(reBits), b = magnitude(imBits);
  // "angle > boundary_j" holds for j < count and fails after (the boundaries increase and every
  // comparison is exact), so count is found by bisection: 7 comparisons instead of 64; a float
  // atan's guess, confirmed by the two comparisons around it, usually saves the bisection.
  // For j >= 32: angle > boundary_j  <=>  a < b·tan(boundary_{63-j}), i.e. !above(a, b, 63 - j)
  // (no ties; when b = 0, the angle 0, a > 0 = b·T always holds, so nothing is counted).
  float angle = atan(abs(uintBitsToFloat(imBits)), abs(uintBitsToFloat(reBits)));
  uint guess = uint(clamp(floor(angle * (128.0 / 3.14159265358979) + 0.5), 0.0, 64.0));
  bool below = guess == 0u || beyondBoundary(a, b, guess - 1u);
  bool above = guess == 64u || !beyondBoundary(a, b, guess);
  uint count = guess;
  if (!(below && above)) {
    uint lo = 0u, hi = 64u;
    while (lo < hi) {
      uint mid = (lo + hi) >> 1;
      if (beyondBoundary(a, b, mid)) lo = mid + 1u;
      else hi = mid;
    }
    count = lo;
  }
  return quadrantLevel(reBits, imBits, count);
}
