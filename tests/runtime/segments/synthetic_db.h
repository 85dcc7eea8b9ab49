// A hand-made segment database for the runtime tests: segments whose control is two ground
// points travelling along an arc (straight, left, right, ...) and whose target is four points
// rigidly attached to the moving control frame, so that chained copies are exactly continuous.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "anima/segments/database.h"
#include "anima/segments/interpret.h"

namespace anima::test {

// Pose of the control frame at parameter u in [0, 1] along an arc of `length` metres turning by
// `turn` radians: position (x, z) and heading.
inline void arc(float length, float turn, float u, float& x, float& z, float& yaw) {
  yaw = turn * u;
  if (std::abs(turn) < 1e-6f) {
    x = 0.0f, z = length * u;
    return;
  }
  const float r = length / turn;
  x = r * (1.0f - std::cos(yaw)), z = r * std::sin(yaw);
}

// Frame of an arc placed at (x0, z0, yaw0): the two hips and the four effectors.
inline void arc_points(float length, float turn, float u, float x0, float z0, float yaw0, float* hips,
                       float* target) {
  float x, z, yaw;
  arc(length, turn, u, x, z, yaw);
  const float c0 = std::cos(yaw0), s0 = std::sin(yaw0);
  const float wx = c0 * x + s0 * z + x0, wz = -s0 * x + c0 * z + z0, wy = yaw0 + yaw;
  const float c = std::cos(wy), s = std::sin(wy);
  // Local (x left, y up, z forward) -> world.
  auto put = [&](float lx, float ly, float lz, float* o) {
    o[0] = c * lx + s * lz + wx, o[1] = ly, o[2] = -s * lx + c * lz + wz;
  };
  put(0.1f, 0.0f, 0.0f, hips);
  put(-0.1f, 0.0f, 0.0f, hips + 3);
  // Effectors swing with u so head and tail differ, but return to the same pose at u = 0 and 1.
  const float sw = 0.2f * std::sin(float(M_PI) * u);
  put(0.25f, 1.0f, sw, target);
  put(-0.25f, 1.0f, -sw, target + 3);
  put(0.1f, 0.05f, -sw, target + 6);
  put(-0.1f, 0.05f, sw, target + 9);
}

struct ArcSpec {
  float length, turn;
  int frames;
};

inline segments::SegmentDatabase arc_database(const std::vector<ArcSpec>& specs, float rate = 30.0f) {
  segments::SegmentDatabase db;
  db.clip_set = "arcs";
  db.sample_rate = rate;
  db.control_points = 2;
  db.target_points = 4;
  db.hip_separation = 0.2f;
  db.raw_instances = uint32_t(specs.size());
  uint32_t start = 0;
  for (const ArcSpec& a : specs) {
    segments::Segment s;
    s.clip = 0;
    s.start = start;
    s.frames = uint32_t(a.frames);
    start += uint32_t(a.frames);
    s.label = uint32_t(db.segments.size());
    s.control.resize(size_t(a.frames) * 6);
    s.target.resize(size_t(a.frames) * 12);
    for (int f = 0; f < a.frames; ++f) {
      arc_points(a.length, a.turn, float(f) / float(a.frames - 1), 0.0f, 0.0f, 0.0f, &s.control[size_t(f) * 6],
                 &s.target[size_t(f) * 12]);
      s.annotations.push_back(uint8_t(f < a.frames / 2 ? segments::kLeftFootContact : segments::kRightFootContact));
    }
    db.segments.push_back(std::move(s));
  }
  return db;
}

// Control of the segments `seq` chained end to end (each stretched to durations[i] intervals at
// `rate`), starting at (x0, z0, yaw0); shared boundary frames once.
inline std::vector<float> chained_control(const std::vector<ArcSpec>& specs, const std::vector<int>& seq,
                                          const std::vector<int>& durations, float x0 = 0.5f,
                                          float z0 = -1.0f, float yaw0 = 0.3f) {
  std::vector<float> out;
  float x = x0, z = z0, yaw = yaw0;
  for (size_t i = 0; i < seq.size(); ++i) {
    const ArcSpec& a = specs[size_t(seq[i])];
    const int d = durations[i];
    for (int f = i == 0 ? 0 : 1; f <= d; ++f) {
      float h[6], t[12];
      arc_points(a.length, a.turn, float(f) / float(d), x, z, yaw, h, t);
      out.insert(out.end(), h, h + 6);
    }
    float ex, ez, ey;
    arc(a.length, a.turn, 1.0f, ex, ez, ey);
    const float c = std::cos(yaw), s = std::sin(yaw);
    x += c * ex + s * ez, z += -s * ex + c * ez, yaw += ey;
  }
  return out;
}

}  // namespace anima::test
