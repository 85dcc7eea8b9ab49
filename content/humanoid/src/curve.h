// Curve: an animation channel keyed like an animator's graph editor.
//
// Keys are (time, value) pairs with an optional explicit slope (value per unit time); keys without
// one get "auto" slopes that never overshoot: zero at a local extremum or a flat run, otherwise the
// Fritsch-Butland harmonic mean of the neighbouring secants (the PCHIP rule), so held poses stay
// held. End keys of an open curve ease (slope 0) unless given a slope. Between keys the curve is a
// quintic Hermite through each key's value, slope and second derivative, so values, slopes and
// accelerations are continuous (C2): a C1 cubic's acceleration jumps at every key, which shows as
// a jerk spike at 30 Hz. Auto accelerations are the mean of the two neighbouring cubic Hermites'
// accelerations at the key; zero next to a flat run (so holds stay exactly held) and at the ends
// of an open curve that ease; an end key given a slope takes its segment's cubic acceleration. A
// periodic curve wraps with `period` (keys in [0, period)); open curves hold their end values
// outside the keyed range.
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
  float accel = kAutoSlope;  // second derivative (value per unit time squared); auto if infinite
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
  std::vector<float> accels_;
  float period_ = 0.0f;
};

}  // namespace anima::content
