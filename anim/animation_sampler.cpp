// glTF 2.0 §3.11 "Animations" and Appendix C "Animation Sampler Interpolation Modes".
#include "holocast/anim/animation_sampler.h"

#include <algorithm>
#include <cmath>

namespace holocast::anim {

namespace {

glm::dvec4 normalizedOrIdentity(const glm::dvec4& q) {
  const double length = std::sqrt(glm::dot(q, q));
  if (!(length > 0) || !std::isfinite(length)) return {0.0, 0.0, 0.0, 1.0};
  return q / length;
}

glm::dvec4 quaternionAt(const float* values) {
  return normalizedOrIdentity({values[0], values[1], values[2], values[3]});
}

}  // namespace

double animationTime(double t, double duration, bool loop) {
  if (!loop || !(duration > 0) || !std::isfinite(t)) return t;
  double wrapped = std::fmod(t, duration);
  if (wrapped < 0) wrapped += duration;
  // fmod of a negative t may round up to exactly duration.
  return wrapped < duration ? wrapped : 0.0;
}

glm::dvec4 slerpShortest(glm::dvec4 a, glm::dvec4 b, double s) {
  double cosine = glm::dot(a, b);
  if (cosine < 0) {  // q and -q are the same rotation: take the nearer one
    b = -b;
    cosine = -cosine;
  }
  // Nearly equal: sin(theta) -> 0, so the linear blend (normalized) is the accurate form.
  if (cosine > 1.0 - 1e-12) return normalizedOrIdentity(a + s * (b - a));
  const double theta = std::acos(std::min(cosine, 1.0));
  const double sine = std::sin(theta);
  const double wa = std::sin((1.0 - s) * theta) / sine;
  const double wb = std::sin(s * theta) / sine;
  return normalizedOrIdentity(wa * a + wb * b);
}

void sampleAnimation(const cgh::AnimationSampler& sampler, bool rotation, double t,
                     std::span<double> out) {
  const size_t keys = sampler.times.size();
  if (keys == 0) return;
  const size_t n = size_t(sampler.components);
  const bool cubic = sampler.interpolation == cgh::Interpolation::CubicSpline;
  const size_t stride = cubic ? 3 * n : n;   // floats per key
  const size_t valueOffset = cubic ? n : 0;  // the value after the in-tangent
  auto value = [&](size_t k) { return sampler.values.data() + k * stride + valueOffset; };
  auto copyKey = [&](size_t k) {
    if (rotation) {
      glm::dvec4 q = quaternionAt(value(k));
      for (size_t c = 0; c < 4; ++c) out[c] = q[int(c)];
    } else {
      for (size_t c = 0; c < n; ++c) out[c] = value(k)[c];
    }
  };
  // Clamping; NaN t takes the first key.
  if (!(t > double(sampler.times.front()))) return copyKey(0);
  if (t >= double(sampler.times.back())) return copyKey(keys - 1);
  // The last key with t_k <= t: then t_{k+1} > t >= t_k, a non-empty interval.
  const auto upper = std::upper_bound(sampler.times.begin(), sampler.times.end(), t,
                                      [](double time, float key) { return time < double(key); });
  const size_t k = size_t(upper - sampler.times.begin()) - 1;
  if (sampler.interpolation == cgh::Interpolation::Step) return copyKey(k);
  const double t0 = sampler.times[k], t1 = sampler.times[k + 1];
  const double interval = t1 - t0;
  const double s = (t - t0) / interval;
  if (!cubic) {
    if (rotation) {
      glm::dvec4 q = slerpShortest(quaternionAt(value(k)), quaternionAt(value(k + 1)), s);
      for (size_t c = 0; c < 4; ++c) out[c] = q[int(c)];
    } else {
      for (size_t c = 0; c < n; ++c)
        out[c] = (1.0 - s) * double(value(k)[c]) + s * double(value(k + 1)[c]);
    }
    return;
  }
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const float* v0 = value(k);
  const float* outTangent0 = v0 + n;  // b_k
  const float* v1 = value(k + 1);
  const float* inTangent1 = v1 - n;  // a_{k+1}
  for (size_t c = 0; c < n; ++c)
    out[c] = h00 * v0[c] + interval * h10 * outTangent0[c] + h01 * v1[c] +
             interval * h11 * inTangent1[c];
  if (rotation) {
    glm::dvec4 q = normalizedOrIdentity({out[0], out[1], out[2], out[3]});
    for (size_t c = 0; c < 4; ++c) out[c] = q[int(c)];
  }
}

}  // namespace holocast::anim
