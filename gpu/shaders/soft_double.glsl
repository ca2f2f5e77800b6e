// IEEE 754 binary64 arithmetic in 32-bit integers, round to nearest even: what the float-float
// kernels use, on the rare rays where they must reproduce a decision of the double reference
// bit for bit (docs/precision.md, "Without FP64: float-float"). A double is its bit pattern,
// uvec2(low word, high word), as the host's memcpy of a double gives it.
//
// Each operation forms the exact result's leading 63 bits plus a "sticky" bit jammed into bit 0
// (any nonzero bit below), then rounds once to 53 bits: the correctly rounded result, as the
// CPU's and a GPU's fp64 give it. Only zeros and normal numbers are handled: a subnormal,
// infinite or NaN operand or result clears sdOk (the caller then keeps its own answer).
// Slow (the division is 63 shift-subtract steps), and meant to be: it runs for a handful of rays.
// The digit loops are unrolled ([[unroll]]), so that they count nothing against a driver's loop
// limit (lavapipe's); a caller should inline each operation once (see exactRest's interpreter).
#ifndef HOLOCAST_SOFT_DOUBLE_GLSL
#define HOLOCAST_SOFT_DOUBLE_GLSL
#extension GL_EXT_control_flow_attributes : require

bool sdOk = true;

// ---- 64-bit unsigned integers as uvec2(low, high) ------------------------------------------
uvec2 u64Add(uvec2 a, uvec2 b) {
  uint carry;
  uint lo = uaddCarry(a.x, b.x, carry);
  return uvec2(lo, a.y + b.y + carry);
}
uvec2 u64Sub(uvec2 a, uvec2 b) {
  uint borrow;
  uint lo = usubBorrow(a.x, b.x, borrow);
  return uvec2(lo, a.y - b.y - borrow);
}
bool u64Less(uvec2 a, uvec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }
bool u64IsZero(uvec2 a) { return (a.x | a.y) == 0u; }
uvec2 u64Shl(uvec2 a, int n) {  // 0 <= n < 64
  if (n == 0) return a;
  if (n >= 32) return uvec2(0u, a.x << uint(n - 32));
  return uvec2(a.x << uint(n), (a.y << uint(n)) | (a.x >> uint(32 - n)));
}
uvec2 u64Shr(uvec2 a, int n) {  // 0 <= n < 64
  if (n == 0) return a;
  if (n >= 32) return uvec2(a.y >> uint(n - 32), 0u);
  return uvec2((a.x >> uint(n)) | (a.y << uint(32 - n)), a.y >> uint(n));
}
// Right shift by n >= 0 with every bit shifted out OR-ed into bit 0.
uvec2 u64ShrJam(uvec2 a, int n) {
  if (n == 0) return a;
  if (n >= 64) return uvec2(u64IsZero(a) ? 0u : 1u, 0u);
  uvec2 r = u64Shr(a, n);
  if (!u64IsZero(u64Sub(a, u64Shl(r, n)))) r.x |= 1u;
  return r;
}
int u64LeadingZeros(uvec2 a) {
  return a.y != 0u ? 31 - findMSB(a.y) : (a.x != 0u ? 63 - findMSB(a.x) : 64);
}

// ---- unpacked doubles: value = m · 2^(e − 52), m with its leading bit at 52 -----------------
const int kSdZero = 0, kSdNormal = 1, kSdOther = 2;
struct SoftDouble {
  uint sign;
  int e;
  uvec2 m;
  int kind;
};

SoftDouble sdUnpack(uvec2 bits) {
  SoftDouble x;
  x.sign = bits.y >> 31;
  int biased = int((bits.y >> 20) & 0x7FFu);
  x.m = uvec2(bits.x, bits.y & 0xFFFFFu);
  x.e = biased - 1023;
  if (biased == 0) x.kind = u64IsZero(x.m) ? kSdZero : kSdOther;
  else if (biased == 2047) x.kind = kSdOther;
  else {
    x.kind = kSdNormal;
    x.m.y |= 0x100000u;
  }
  return x;
}

// Rounds m (leading bit at 62, sticky in bit 0; value m · 2^(e − 62)) to 53 bits and packs it.
uvec2 sdRoundPack(uint sign, int e, uvec2 m) {
  uint rest = m.x & 0x3FFu;
  uvec2 keep = u64Shr(m, 10);
  if (rest > 0x200u || (rest == 0x200u && (keep.x & 1u) != 0u)) keep = u64Add(keep, uvec2(1u, 0u));
  if ((keep.y & 0x200000u) != 0u) {  // rounded up to 2^53: exactly, so nothing is lost
    keep = u64Shr(keep, 1);
    ++e;
  }
  int biased = e + 1023;
  if (biased <= 0 || biased >= 2047) {
    sdOk = false;
    return uvec2(0u);
  }
  return uvec2(keep.x, (sign << 31) | (uint(biased) << 20) | (keep.y & 0xFFFFFu));
}

// The double nearest to m · 2^s (m may carry a sticky bit 0 only when its leading bit is at
// 62 or 63, so that a left shift never moves it above the rounding bits).
uvec2 sdPackScaled(uint sign, uvec2 m, int s) {
  if (u64IsZero(m)) return uvec2(0u, sign << 31);
  int lead = 63 - u64LeadingZeros(m);
  uvec2 n = lead > 62 ? u64ShrJam(m, lead - 62) : u64Shl(m, 62 - lead);
  return sdRoundPack(sign, lead + s, n);
}

uvec2 sdNeg(uvec2 a) { return uvec2(a.x, a.y ^ 0x80000000u); }
bool sdNegative(uvec2 a) { return (a.y >> 31) != 0u && !u64IsZero(uvec2(a.x, a.y & 0x7FFFFFFFu)); }
// |a| < |b| for finite doubles: their magnitudes order as their bit patterns.
bool sdAbsLess(uvec2 a, uvec2 b) {
  return u64Less(uvec2(a.x, a.y & 0x7FFFFFFFu), uvec2(b.x, b.y & 0x7FFFFFFFu));
}

uvec2 sdAdd(uvec2 a, uvec2 b) {
  SoftDouble x = sdUnpack(a), y = sdUnpack(b);
  if (x.kind == kSdOther || y.kind == kSdOther) {
    sdOk = false;
    return uvec2(0u);
  }
  if (y.kind == kSdZero) return x.kind == kSdZero ? uvec2(0u, (x.sign & y.sign) << 31) : a;
  if (x.kind == kSdZero) return b;
  if (x.e < y.e || (x.e == y.e && u64Less(x.m, y.m))) {
    SoftDouble t = x;
    x = y;
    y = t;
  }
  // Ten guard bits below the 53; an operand shifted by 2 or more bits carries a sticky bit,
  // and a difference then needs at most one bit of renormalization.
  uvec2 mx = u64Shl(x.m, 10);
  uvec2 my = u64ShrJam(u64Shl(y.m, 10), x.e - y.e);
  if (x.sign == y.sign) return sdPackScaled(x.sign, u64Add(mx, my), x.e - 62);
  uvec2 d = u64Sub(mx, my);
  if (u64IsZero(d)) return uvec2(0u);  // x − x = +0
  return sdPackScaled(x.sign, d, x.e - 62);
}

uvec2 sdSub(uvec2 a, uvec2 b) { return sdAdd(a, sdNeg(b)); }

uvec2 sdMul(uvec2 a, uvec2 b) {
  SoftDouble x = sdUnpack(a), y = sdUnpack(b);
  uint sign = x.sign ^ y.sign;
  if (x.kind == kSdOther || y.kind == kSdOther) {
    sdOk = false;
    return uvec2(0u);
  }
  if (x.kind == kSdZero || y.kind == kSdZero) return uvec2(0u, sign << 31);
  // The 106-bit product in four words.
  uint h00, l00, h01, l01, h10, l10, h11, l11;
  umulExtended(x.m.x, y.m.x, h00, l00);
  umulExtended(x.m.x, y.m.y, h01, l01);
  umulExtended(x.m.y, y.m.x, h10, l10);
  umulExtended(x.m.y, y.m.y, h11, l11);
  uint c1, c2, c3, c4, c5;
  uint w0 = l00;
  uint w1 = uaddCarry(h00, l01, c1);
  w1 = uaddCarry(w1, l10, c2);
  uint w2 = uaddCarry(h01, h10, c3);
  w2 = uaddCarry(w2, l11, c4);
  w2 = uaddCarry(w2, c1 + c2, c5);
  uint w3 = h11 + c3 + c4 + c5;
  // Bits 105..42 (the leading bit is 104 or 105), the rest as sticky.
  uvec2 r = uvec2((w1 >> 10) | (w2 << 22), (w2 >> 10) | (w3 << 22));
  if (w0 != 0u || (w1 & 0x3FFu) != 0u) r.x |= 1u;
  return sdPackScaled(sign, r, x.e + y.e - 62);
}

uvec2 sdDiv(uvec2 a, uvec2 b) {
  SoftDouble x = sdUnpack(a), y = sdUnpack(b);
  uint sign = x.sign ^ y.sign;
  if (x.kind == kSdOther || y.kind != kSdNormal) {
    sdOk = false;
    return uvec2(0u);
  }
  if (x.kind == kSdZero) return uvec2(0u, sign << 31);
  uvec2 r = x.m;
  int s = x.e - y.e;
  if (u64Less(r, y.m)) {  // r / m_y in [1, 2) from here
    r = u64Shl(r, 1);
    --s;
  }
  uvec2 q = uvec2(0u);
  [[unroll]] for (int i = 0; i < 63; ++i) {
    q = u64Shl(q, 1);
    if (!u64Less(r, y.m)) {
      r = u64Sub(r, y.m);
      q.x |= 1u;
    }
    r = u64Shl(r, 1);
  }
  if (!u64IsZero(r)) q.x |= 1u;
  return sdPackScaled(sign, q, s - 62);
}

uvec2 sdSqrt(uvec2 a) {
  SoftDouble x = sdUnpack(a);
  if (x.kind == kSdZero) return a;
  if (x.kind != kSdNormal || x.sign != 0u) {
    sdOk = false;
    return uvec2(0u);
  }
  // value = m · 2^s with s even; √ of R = m · 2^56 digit by digit: a 55-bit root.
  uvec2 m = x.m;
  int s = x.e - 52;
  if ((s & 1) != 0) {
    m = u64Shl(m, 1);
    --s;
  }
  uvec2 root = uvec2(0u), rem = uvec2(0u);
  [[unroll]] for (int i = 0; i < 55; ++i) {
    int shift = 52 - 2 * i;
    uint digits = shift >= 0 ? (u64Shr(m, shift).x & 3u) : 0u;
    rem = u64Shl(rem, 2);
    rem.x |= digits;
    uvec2 trial = u64Shl(root, 2);
    trial.x |= 1u;
    root = u64Shl(root, 1);
    if (!u64Less(rem, trial)) {
      rem = u64Sub(rem, trial);
      root.x |= 1u;
    }
  }
  if (!u64IsZero(rem)) root.x |= 1u;
  return sdPackScaled(0u, root, s / 2 - 28);
}

// A float as a double, exactly (a subnormal float clears sdOk).
uvec2 sdFromFloat(float f) {
  uint bits = floatBitsToUint(f);
  uint sign = bits >> 31;
  int biased = int((bits >> 23) & 0xFFu);
  uint mantissa = bits & 0x7FFFFFu;
  if (biased == 0 && mantissa == 0u) return uvec2(0u, sign << 31);
  if (biased == 0 || biased == 255) {
    sdOk = false;
    return uvec2(0u);
  }
  return uvec2(mantissa << 29, (sign << 31) | (uint(biased - 127 + 1023) << 20) | (mantissa >> 3));
}

// uint(int(clamp(floor(x), −2^31, 2^31 − 1))): the reference's phaseCellIndex of a double.
uint sdFloorIndex(uvec2 a) {
  SoftDouble x = sdUnpack(a);
  if (x.kind == kSdZero) return 0u;
  if (x.kind != kSdNormal) {
    sdOk = false;
    return 0u;
  }
  if (x.e >= 31) return x.sign != 0u ? 0x80000000u : 0x7FFFFFFFu;
  if (x.e < 0) return x.sign != 0u ? 0xFFFFFFFFu : 0u;  // (−1, 0) → −1, (0, 1) → 0
  int shift = 52 - x.e;
  uvec2 whole = u64Shr(x.m, shift);
  bool fraction = !u64IsZero(u64Sub(x.m, u64Shl(whole, shift)));
  if (x.sign == 0u) return whole.x;
  return uint(-int(whole.x) - (fraction ? 1 : 0));
}

// One operation by its code, so that a program of them runs with one inlined copy of each.
const uint kSdAdd = 0u, kSdSub = 1u, kSdMul = 2u, kSdDiv = 3u, kSdNegSqrt = 4u;
uvec2 sdApply(uint op, uvec2 a, uvec2 b) {
  if (op <= kSdSub) return sdAdd(a, op == kSdSub ? sdNeg(b) : b);
  if (op == kSdMul) return sdMul(a, b);
  if (op == kSdDiv) return sdDiv(a, b);
  return sdNeg(sdSqrt(a));
}

#endif
