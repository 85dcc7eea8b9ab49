// Curve: an animation channel keyed like an animator's graph editor.
//
// Keys are (time, value) pairs with an optional explicit slope (value per unit time); keys without
// one get "auto" slopes that never overshoot: zero at a local extremum or a flat run, otherwise the
// Fritsch-Butland harmonic mean of the neighbouring secants (the PCHIP rule), so held poses stay
// held. End keys of an open curve ease (slope 0) unless given a slope. Between keys the curve is a
// cubic Hermite, so values and slopes are continuous (C1). A periodic curve wraps with `period`
// (keys in [0, period)); open curves hold their end values outside the keyed range.
#pragma once

#include <initializer_list>
#include <limits>
#include <vector>

namespace anima::content {

inline constexpr float kAutoSlope = std::numeric_limits<float>::infinity();

struct Key {
  float t = 0.0f;
  float v = 0.0f;
  float slope = kAutoSlope;
};

class Curve {
 public:
  Curve() = default;
  // Keys sorted by time, at least one; period > 0 makes the curve periodic.
  explicit Curve(std::vector<Key> keys, float period = 0.0f);
  Curve(std::initializer_list<Key> keys, float period = 0.0f)
      : Curve(std::vector<Key>(keys), period) {}

  float operator()(float t) const;
  // d/dt, analytic.
  float slope(float t) const;
  // Every key value multiplied (slopes too), e.g. degrees to radians.
  Curve scaled(float factor) const;
  bool empty() const { return keys_.empty(); }

 private:
  void locate(float t, int& i, float& s, float& h) const;
  std::vector<Key> keys_;  // for periodic curves one wrapped copy of the first key is appended
  std::vector<float> slopes_;
  float period_ = 0.0f;
};

}  // namespace anima::content
