// Float-float ("double-float") arithmetic: a real x held as an unevaluated sum hi + lo of two
// floats, stored as vec2(hi, lo) and kept normalized (|lo| <= ulp(hi)/2, so hi is x rounded to
// float and the sign of x is the sign of hi). It carries 2 x 24 = 48 significant bits: the
// hologram kernels use it in place of double on devices without shaderFloat64
// (docs/precision.md, "Without FP64: float-float").
//
// Everything rests on two error-free transformations, both exact for any inputs without
// overflow or underflow (Knuth's TwoSum; Dekker's product with Veltkamp's split):
//   TwoSum(a, b)  = (s, e) with s = fl(a + b) and s + e = a + b exactly;
//   TwoProd(a, b) = (p, e) with p = fl(a * b) and p + e = a * b exactly.
// They need float addition and multiplication correctly rounded — which Vulkan guarantees for
// OpFAdd, OpFSub and OpFMul — and no reassociation or contraction, hence `precise` on every
// step (a compiler may otherwise simplify (a + b) - a to b, or fuse a product into an FMA).
// The product is Dekker's, not fma(a, b, -p): Vulkan lets Fma be evaluated as a multiply then
// an add (its precision is "inherited from OpFMul followed by OpFAdd"), and drivers do lower it
// so (Mesa's llvmpipe among them), which would make the error term 0 and the product a float's.
//
// Division and square root start from the driver's float result, which Vulkan lets be a few
// ulps off (2.5 ulp for OpFDiv), and correct it with residuals formed in float-float, so their
// accuracy does not depend on the driver's.
// Each operation below returns within a few units of 2^-48 relative of the exact result of its
// float-float operands (addition: the accurate two-TwoSum form, whose bound holds under
// cancellation too).
#ifndef HOLOCAST_FLOAT_FLOAT_GLSL
#define HOLOCAST_FLOAT_FLOAT_GLSL

vec2 ffTwoSum(float a, float b) {
  precise float s = a + b;
  precise float bb = s - a;
  precise float e = (a - (s - bb)) + (b - bb);
  return vec2(s, e);
}

// TwoSum for |a| >= |b| (or a = 0): three operations.
vec2 ffFastTwoSum(float a, float b) {
  precise float s = a + b;
  precise float e = b - (s - a);
  return vec2(s, e);
}

// Veltkamp's split: a = hi + lo exactly, each with at most 12 significant bits, so that every
// product of halves below is exact in float.
vec2 ffSplit(float a) {
  precise float t = 4097.0 * a;  // 2^12 + 1
  precise float hi = t - (t - a);
  precise float lo = a - hi;
  return vec2(hi, lo);
}

vec2 ffTwoProd(float a, float b) {
  precise float p = a * b;
  vec2 x = ffSplit(a), y = ffSplit(b);
  precise float e = ((x.x * y.x - p) + x.x * y.y + x.y * y.x) + x.y * y.y;
  return vec2(p, e);
}

vec2 ffFromFloat(float a) { return vec2(a, 0.0); }

// An int exactly (a float holds only 24 bits): its upper 16 bits times 2^16, plus the rest.
vec2 ffFromInt(int i) {
  return ffTwoSum(float(i >> 16) * 65536.0, float(i & 0xFFFF));
}

vec2 ffNeg(vec2 a) { return vec2(-a.x, -a.y); }
vec2 ffAbs(vec2 a) { return a.x < 0.0 ? ffNeg(a) : a; }

vec2 ffAdd(vec2 a, vec2 b) {
  vec2 s = ffTwoSum(a.x, b.x);
  vec2 t = ffTwoSum(a.y, b.y);
  precise float lo = s.y + t.x;
  s = ffFastTwoSum(s.x, lo);
  precise float lo2 = s.y + t.y;
  return ffFastTwoSum(s.x, lo2);
}

vec2 ffSub(vec2 a, vec2 b) { return ffAdd(a, ffNeg(b)); }

vec2 ffAddFloat(vec2 a, float b) {
  vec2 s = ffTwoSum(a.x, b);
  precise float lo = s.y + a.y;
  return ffFastTwoSum(s.x, lo);
}

vec2 ffMul(vec2 a, vec2 b) {
  vec2 p = ffTwoProd(a.x, b.x);
  precise float lo = p.y + (a.x * b.y + a.y * b.x);
  return ffFastTwoSum(p.x, lo);
}

vec2 ffMulFloat(vec2 a, float b) {
  vec2 p = ffTwoProd(a.x, b);
  precise float lo = p.y + a.y * b;
  return ffFastTwoSum(p.x, lo);
}

// a / b: the float quotient, then two corrections from the float-float residual a − q·b.
vec2 ffDiv(vec2 a, vec2 b) {
  float q1 = a.x / b.x;
  vec2 r = ffSub(a, ffMulFloat(b, q1));
  float q2 = r.x / b.x;
  r = ffSub(r, ffMulFloat(b, q2));
  float q3 = r.x / b.x;
  return ffAddFloat(ffFastTwoSum(q1, q2), q3);
}

// √a (0 for a <= 0): the float root, then two Newton steps on the float-float residual.
vec2 ffSqrt(vec2 a) {
  if (!(a.x > 0.0)) return vec2(0.0);
  float s = sqrt(a.x);
  vec2 x = ffAddFloat(ffFromFloat(s), ffSub(a, ffTwoProd(s, s)).x / (2.0 * s));
  return ffAddFloat(x, ffSub(a, ffMul(x, x)).x / (2.0 * x.x));
}

// floor(a) of a normalized pair: when hi is an integer the fraction lies in lo; otherwise hi's
// own floor is the answer (|lo| <= ulp(hi)/2 cannot carry hi across an integer).
vec2 ffFloor(vec2 a) {
  float h = floor(a.x);
  if (h != a.x) return vec2(h, 0.0);
  return ffFastTwoSum(h, floor(a.y));
}

// Comparisons of normalized pairs: lexicographic on (hi, lo). Any NaN compares false.
bool ffLess(vec2 a, vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }
bool ffEqual(vec2 a, vec2 b) { return a.x == b.x && a.y == b.y; }
bool ffLessEqual(vec2 a, vec2 b) { return a.x < b.x || (a.x == b.x && a.y <= b.y); }
vec2 ffMin(vec2 a, vec2 b) { return ffLess(b, a) ? b : a; }
vec2 ffMax(vec2 a, vec2 b) { return ffLess(a, b) ? b : a; }
// A float against a pair.
bool floatLessEqualFF(float a, vec2 b) { return a < b.x || (a == b.x && b.y >= 0.0); }
bool floatGreaterEqualFF(float a, vec2 b) { return a > b.x || (a == b.x && b.y <= 0.0); }

// Three-vectors: mat3x2, column k = component k as (hi, lo), so that v[k] indexes dynamically.
mat3x2 ff3Sub(mat3x2 a, mat3x2 b) { return mat3x2(ffSub(a[0], b[0]), ffSub(a[1], b[1]), ffSub(a[2], b[2])); }
mat3x2 ff3Add(mat3x2 a, mat3x2 b) { return mat3x2(ffAdd(a[0], b[0]), ffAdd(a[1], b[1]), ffAdd(a[2], b[2])); }
mat3x2 ff3Scale(vec2 s, mat3x2 a) { return mat3x2(ffMul(s, a[0]), ffMul(s, a[1]), ffMul(s, a[2])); }
mat3x2 ff3FromFloats(vec3 v) { return mat3x2(ffFromFloat(v.x), ffFromFloat(v.y), ffFromFloat(v.z)); }
vec3 ff3Hi(mat3x2 a) { return vec3(a[0].x, a[1].x, a[2].x); }
vec2 ff3Dot(mat3x2 a, mat3x2 b) { return ffAdd(ffAdd(ffMul(a[0], b[0]), ffMul(a[1], b[1])), ffMul(a[2], b[2])); }

#endif
