// The SLM encoding on the device: cgh/slm_encoding.h's rule, sample for sample:
//   u = wrap(arg H / 2π + carrier + correction), index = floor(N·u + ½) mod N, level = LUT[index]
//   or index, then the packing (gray8, rgb10, rg16, bitplane:B, plm) into the frame's bytes.
//
// Two ways to the index (specialization constant kExact):
//  - exact (no carrier, no correction, N = 256): spec §7's kinoform level decided without atan,
//    by exact double-double comparisons against the 64 first-quadrant boundaries, bit for bit
//    cgh::encodeKinoform. The method and table are gpu/shaders/kinoform_level.glsl,
//    which kinoform.comp includes too (it documents why the level is exact).
//  - general: arg H by a double-precision atan2 of our own (GLSL has no double atan): the octant
//    reduction to num/den in [0, 1], the nearest c = k/64, the residual u = (num − c·den) /
//    (den + c·num) (|u| < 1/128; c·den and c·num are exact: 7 + 24 significant bits) and
//    atan(num/den) = atan(c) + u − u³/3 + ... − u¹¹/11 (truncation below 1e-28), with atan(k/64)
//    from the host's libm in binding 4. Its error is a few 1e-16 rad against the CPU's atan2, so
//    the index differs from the CPU reference only where N·u lies within ~1e-13 of a rounding
//    boundary. The carrier is the CPU's double arithmetic, operation for operation (`precise`:
//    no fused multiply-add), reduced modulo 1 before the phase is added.
//
// Bindings: 0 the field (complex64: re, im float bits; row-major), 1 the frame (uints; byte k of
// the frame is bits 8·(k mod 4).. of word k/4), 2 the LUT (one uint per entry), 3 the correction
// (float cycles per pixel), 4 atan(k/64), k = 0..64, as doubles. Each invocation owns 4 pixels:
// one word of a gray8 frame, three words of an RGB frame; for bitplane packings it rewrites only
// its slot's bits of those words (read-modify-write; no other invocation touches them).
// plm: the invocation owns 4 pixels of the memory-cell image (cols·W × rows·H) instead; each maps
// back (data flip undone) to its hologram pixel and cell, and the LUT (binding 2) holds the
// state's memory value (the host composes the phase LUT with the PLM's memory LUT), so the pixel's
// bit for slot s is bit electrodeBit[cell] of lut[index] in bitplane s.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x = 64) in;

layout(constant_id = 0) const bool kExact = false;
layout(constant_id = 1) const bool kHasLut = false;
layout(constant_id = 2) const bool kHasCorrection = false;
layout(constant_id = 3) const bool kHasCarrier = false;
layout(constant_id = 4) const uint kPacking = 0u;  // 0 gray8, 1 rgb10, 2 rg16, 3 bitplane, 4 plm
layout(constant_id = 5) const uint kBitplaneBits = 1u;

layout(std430, binding = 0) readonly buffer Field { uint fieldBits[]; };
layout(std430, binding = 1) buffer Frame { uint frame[]; };
layout(std430, binding = 2) readonly buffer Lut { uint lut[]; };
layout(std430, binding = 3) readonly buffer Correction { float correction[]; };
layout(std430, binding = 4) readonly buffer AtanTable { double atanK[]; };

layout(push_constant) uniform Push {
  double blazeX, blazeY;  // cycles per pixel
  double lensA;           // p²/(2λF): lens cycles = −lensA·(x² + y²)
  double centreX, centreY;  // (W−1)/2, (H−1)/2
  uint width, samples, groupsX, indexCount, slot;
  uint plmShape;  // plm: rows | cols << 4 | flipRows << 8 | flipCols << 9
  uint plmBits;   // plm: cell k's bit number in bits 4k .. 4k+3
  uint pad;
} pc;

#include "gpu/shaders/kinoform_level.glsl"

// --- the general path ----------------------------------------------------------------------------
const double kPi = 3.141592653589793115997963468544185161590576171875LF;       // double(π)
const double kHalfPi = 1.5707963267948965579989817342720925807952880859375LF;  // double(π/2)
const double kInvTwoPi = 0.159154943091895335768883763372514362034459645740456448747667LF;  // 1/2π, as the CPU's

// atan2(im, re) / 2π in cycles, (−½, ½], for finite floats given by their bits, not both zero.
// Signs as atan2's: atan2(±0, x < 0) = ±π, atan2(−0, x > 0) = −0.
double argCycles(uint reBits, uint imBits) {
  double x = double(uintBitsToFloat(reBits)), y = double(uintBitsToFloat(imBits));
  // The floats' magnitudes from their bits (subnormals included, whatever the float mode).
  double ax = magnitude(reBits), ay = magnitude(imBits);
  bool swapped = ay > ax;
  double num = swapped ? ax : ay;
  double den = swapped ? ay : ax;
  double t = num / den;
  int k = clamp(int(floor(t * 64.0LF + 0.5LF)), 0, 64);
  double c = double(k) * (1.0LF / 64.0LF);
  precise double cden = c * den;
  precise double cnum = c * num;
  precise double numerator = num - cden;
  precise double denominator = den + cnum;
  precise double u = numerator / denominator;
  precise double u2 = u * u;
  precise double series = 1.0LF / 11.0LF;
  series = 1.0LF / 9.0LF - u2 * series;
  series = 1.0LF / 7.0LF - u2 * series;
  series = 1.0LF / 5.0LF - u2 * series;
  series = 1.0LF / 3.0LF - u2 * series;
  series = 1.0LF - u2 * series;
  precise double a = atanK[k] + u * series;
  if (swapped) a = kHalfPi - a;
  if ((reBits & 0x80000000u) != 0u) a = kPi - a;
  if ((imBits & 0x80000000u) != 0u) a = -a;
  precise double cycles = a * kInvTwoPi;
  return cycles;
}

uint generalIndex(uint reBits, uint imBits, uint pixel) {
  bool finite = (reBits & 0x7f800000u) != 0x7f800000u && (imBits & 0x7f800000u) != 0x7f800000u;
  bool zero = (reBits & 0x7fffffffu) == 0u && (imBits & 0x7fffffffu) == 0u;
  precise double u = 0.0LF;
  if (finite && !zero) u = argCycles(reBits, imBits);
  if (kHasCarrier) {
    uint i = pixel % pc.width, j = pixel / pc.width;
    precise double x = double(i) - pc.centreX;
    precise double y = pc.centreY - double(j);
    precise double c = pc.blazeX * x + pc.blazeY * y;
    precise double r2 = x * x + y * y;
    c = c - pc.lensA * r2;
    c = c - floor(c);
    u = u + c;
  }
  if (kHasCorrection) u = u + double(correction[pixel]);
  u = u - floor(u);
  precise double scaled = double(pc.indexCount) * u + 0.5LF;
  return uint(floor(scaled)) % pc.indexCount;
}

uint deviceLevel(uint pixel) {
  uint reBits = fieldBits[2u * pixel], imBits = fieldBits[2u * pixel + 1u];
  uint index = kExact ? exactLevel(reBits, imBits) : generalIndex(reBits, imBits, pixel);
  return kHasLut ? lut[index] : index;
}

// The pixel's bytes as R | G << 8 | B << 16 (gray8: the byte alone), and for bitplanes the mask of
// the bits this slot owns in the same layout.
const uint kAllSlots = 0xffffffffu;  // the hologram into every slot (cgh::kAllSlots)

uint pixelBytes(uint level) {
  if (kPacking == 0u) return level & 0xffu;
  if (kPacking == 1u) return ((level >> 2) & 0xffu) | ((level & 3u) << 16);
  if (kPacking == 2u) return ((level >> 8) & 0xffu) | ((level & 0xffu) << 8);
  uint bits = kPacking == 4u ? 1u : kBitplaneBits;
  uint planes = 0u;  // plane p: G0..7, R0..7, B0..7
  if (pc.slot == kAllSlots) {
    for (uint s = 0u; s < 24u / bits; ++s) planes |= level << (s * bits);
  } else {
    planes = level << (pc.slot * bits);
  }
  return ((planes >> 8) & 0xffu) | ((planes & 0xffu) << 8) | (planes & 0xff0000u);
}

// plm: frame pixel q of the memory-cell image -> its hologram pixel's memory bit. Neighbouring
// cells share a hologram pixel: `lastPixel` / `lastMemory` keep the one computed before.
uint plmBit(uint q, inout uint lastPixel, inout uint lastMemory) {
  uint rows = pc.plmShape & 15u, cols = (pc.plmShape >> 4) & 15u;
  uint frameWidth = pc.width * cols, frameHeight = (pc.samples / pc.width) * rows;
  uint x = q % frameWidth, y = q / frameWidth;
  if ((pc.plmShape & 0x200u) != 0u) x = frameWidth - 1u - x;
  if ((pc.plmShape & 0x100u) != 0u) y = frameHeight - 1u - y;
  uint pixel = (y / rows) * pc.width + x / cols;
  uint cell = (y % rows) * cols + x % cols;
  uint bit = (pc.plmBits >> (4u * cell)) & 15u;
  if (pixel != lastPixel) {
    lastPixel = pixel;
    lastMemory = deviceLevel(pixel);
  }
  return (lastMemory >> bit) & 1u;
}

uint slotMask() {
  uint bits = kPacking == 4u ? 1u : kBitplaneBits;
  uint planes = pc.slot == kAllSlots ? (1u << (24u / bits * bits)) - 1u
                                     : ((1u << bits) - 1u) << (pc.slot * bits);
  return ((planes >> 8) & 0xffu) | ((planes & 0xffu) << 8) | (planes & 0xff0000u);
}

void main() {
  uint group = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * pc.groupsX * 64u;
  uint first = group * 4u;
  // The frame's pixels: the hologram's, or the PLM's memory cells.
  uint pixels = kPacking == 4u ? pc.samples * (pc.plmShape & 15u) * ((pc.plmShape >> 4) & 15u)
                               : pc.samples;
  if (first >= pixels) return;
  uint bytes[4];
  uint lastPixel = 0xffffffffu, lastMemory = 0u;
  for (uint n = 0u; n < 4u; ++n) {
    uint pixel = first + n;
    uint level = 0u;
    if (pixel < pixels)
      level = kPacking == 4u ? plmBit(pixel, lastPixel, lastMemory) : deviceLevel(pixel);
    bytes[n] = pixel < pixels ? pixelBytes(level) : 0u;
  }
  if (kPacking == 0u) {
    frame[group] = bytes[0] | (bytes[1] << 8) | (bytes[2] << 16) | (bytes[3] << 24);
    return;
  }
  // 12 bytes R0 G0 B0 R1 G1 B1 ... into three words.
  uint words[3] = uint[3](0u, 0u, 0u);
  uint masks[3] = uint[3](0u, 0u, 0u);
  bool planar = kPacking == 3u || kPacking == 4u;
  uint mask = planar ? slotMask() : 0xffffffu;
  for (uint n = 0u; n < 4u; ++n) {
    for (uint c = 0u; c < 3u; ++c) {
      uint b = 3u * n + c;
      bool inside = first + n < pixels;
      words[b >> 2] |= ((bytes[n] >> (8u * c)) & 0xffu) << (8u * (b & 3u));
      if (inside) masks[b >> 2] |= ((mask >> (8u * c)) & 0xffu) << (8u * (b & 3u));
    }
  }
  for (uint w = 0u; w < 3u; ++w) {
    uint index = 3u * group + w;
    if (planar) frame[index] = (frame[index] & ~masks[w]) | (words[w] & masks[w]);
    else frame[index] = words[w];
  }
}
