#include "curve.h"

#include <cassert>
#include <cmath>

#include "authoring_math.h"

namespace anima::content {
namespace {

// Fritsch-Butland slope at a key from the secants on either side (h: interval lengths).
float auto_slope(float d0, float d1, float h0, float h1) {
  if (d0 * d1 <= 0.0f) return 0.0f;
  return 3.0f * (h0 + h1) / ((2.0f * h1 + h0) / d0 + (h1 + 2.0f * h0) / d1);
}

// Second derivative (per unit s squared) at s = 0 and s = 1 of the cubic Hermite p0, m0, p1, m1.
float cubic_accel_start(float p0, float m0, float p1, float m1) {
  return -6.0f * p0 - 4.0f * m0 + 6.0f * p1 - 2.0f * m1;
}
float cubic_accel_end(float p0, float m0, float p1, float m1) {
  return 6.0f * p0 + 2.0f * m0 - 6.0f * p1 + 4.0f * m1;
}

}  // namespace

Curve::Curve(std::vector<Key> keys, float period) : keys_(std::move(keys)), period_(period) {
  assert(!keys_.empty());
  const size_t n = keys_.size();
  if (period_ > 0.0f) {
    Key wrap = keys_.front();
    wrap.t += period_;
    keys_.push_back(wrap);
  }
  const size_t m = keys_.size();
  slopes_.assign(m, 0.0f);
  auto secant = [&](size_t a, size_t b) {
    return (keys_[b].v - keys_[a].v) / std::max(keys_[b].t - keys_[a].t, 1e-9f);
  };
  for (size_t i = 0; i < m; ++i) {
    if (keys_[i].slope != kAutoSlope) {
      slopes_[i] = keys_[i].slope;
      continue;
    }
    if (period_ > 0.0f && n > 1) {
      // Neighbours wrap around the period; the appended copy shares key 0's slope.
      const size_t k = i % n;
      const size_t prev = (k + n - 1) % n, next = k + 1;
      const float tp = keys_[prev].t - (k == 0 ? period_ : 0.0f);
      const float h0 = std::max(keys_[k].t - tp, 1e-9f);
      const float h1 = std::max(keys_[next].t - keys_[k].t, 1e-9f);
      slopes_[i] = auto_slope((keys_[k].v - keys_[prev].v) / h0,
                              (keys_[next].v - keys_[k].v) / h1, h0, h1);
    } else if (i > 0 && i + 1 < m) {
      slopes_[i] = auto_slope(secant(i - 1, i), secant(i, i + 1), keys_[i].t - keys_[i - 1].t,
                              keys_[i + 1].t - keys_[i].t);
    }
  }
  if (period_ > 0.0f) slopes_[m - 1] = slopes_[0];

  // Accelerations: from the cubic Hermites of the segments on either side of each key.
  accels_.assign(m, 0.0f);
  auto flat = [&](size_t a) {  // segment a .. a+1 holds its value
    return keys_[a].v == keys_[a + 1].v && slopes_[a] == 0.0f && slopes_[a + 1] == 0.0f;
  };
  auto accel_at_end = [&](size_t a) {  // of segment a .. a+1, at key a+1, per unit time squared
    const float h = std::max(keys_[a + 1].t - keys_[a].t, 1e-9f);
    return cubic_accel_end(keys_[a].v, slopes_[a] * h, keys_[a + 1].v, slopes_[a + 1] * h) / (h * h);
  };
  auto accel_at_start = [&](size_t a) {
    const float h = std::max(keys_[a + 1].t - keys_[a].t, 1e-9f);
    return cubic_accel_start(keys_[a].v, slopes_[a] * h, keys_[a + 1].v, slopes_[a + 1] * h) / (h * h);
  };
  for (size_t i = 0; i < m; ++i) {
    if (keys_[i].accel != kAutoSlope) {
      accels_[i] = keys_[i].accel;
      continue;
    }
    if (m < 2) continue;
    size_t left, right;
    if (period_ > 0.0f) {
      if (i == m - 1) continue;  // the wrapped copy takes key 0's value below
      left = i == 0 ? m - 2 : i - 1;
      right = i;
    } else {
      // Open ends ease to their hold (zero) unless given a slope; then the end segment's cubic
      // acceleration, so the curve leaves or arrives the way its slope implies.
      if (i == 0 || i + 1 == m) {
        if (keys_[i].slope == kAutoSlope) continue;
        accels_[i] = i == 0 ? accel_at_start(0) : accel_at_end(m - 2);
        continue;
      }
      left = i - 1;
      right = i;
    }
    if (flat(left) || flat(right)) continue;
    accels_[i] = 0.5f * (accel_at_end(left) + accel_at_start(right));
  }
  if (period_ > 0.0f) accels_[m - 1] = accels_[0];
}

void Curve::locate(float t, int& i, float& s, float& h) const {
  if (period_ > 0.0f) {
    t = t - std::floor((t - keys_.front().t) / period_) * period_;
  }
  const int m = static_cast<int>(keys_.size());
  if (m == 1) {
    i = 0;
    s = 0.0f;
    h = 0.0f;
    return;
  }
  if (t <= keys_.front().t) {
    i = 0;
    s = 0.0f;
    h = keys_[1].t - keys_[0].t;
    return;
  }
  if (t >= keys_.back().t) {
    i = m - 2;
    s = 1.0f;
    h = keys_[m - 1].t - keys_[m - 2].t;
    return;
  }
  i = 0;
  while (i + 2 < m && t >= keys_[i + 1].t) ++i;
  h = keys_[i + 1].t - keys_[i].t;
  s = h > 0.0f ? (t - keys_[i].t) / h : 0.0f;
}

float Curve::operator()(float t) const {
  int i;
  float s, h;
  locate(t, i, s, h);
  if (h <= 0.0f) return keys_[i].v;
  return quintic_hermite(keys_[i].v, slopes_[i] * h, accels_[i] * h * h, keys_[i + 1].v,
                         slopes_[i + 1] * h, accels_[i + 1] * h * h, s);
}

float Curve::slope(float t) const {
  if (period_ <= 0.0f && (t < keys_.front().t || t > keys_.back().t)) return 0.0f;  // held
  int i;
  float s, h;
  locate(t, i, s, h);
  if (h <= 0.0f) return 0.0f;
  return quintic_hermite_slope(keys_[i].v, slopes_[i] * h, accels_[i] * h * h, keys_[i + 1].v,
                               slopes_[i + 1] * h, accels_[i + 1] * h * h, s) /
         h;
}

Curve Curve::scaled(float factor) const {
  Curve c = *this;
  for (Key& k : c.keys_) {
    k.v *= factor;
    if (k.slope != kAutoSlope) k.slope *= factor;
    if (k.accel != kAutoSlope) k.accel *= factor;
  }
  for (float& s : c.slopes_) s *= factor;
  for (float& a : c.accels_) a *= factor;
  return c;
}

}  // namespace anima::content
