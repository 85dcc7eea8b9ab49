// Heading scripts and rollouts (anima/bake/matching/rollout.h).
#include "anima/bake/matching/rollout.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "anima/character/frame.h"

namespace anima::bake::matching {

Result<std::vector<HeadingChange>> parse_heading_script(const std::string& text,
                                                        const std::string& source) {
  std::vector<HeadingChange> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1 || line.find_first_not_of(" \t") == std::string::npos) continue;  // header
    const size_t comma = line.find(',');
    char* end = nullptr;
    HeadingChange c;
    const std::string a = line.substr(0, comma),
                      b = comma == std::string::npos ? "" : line.substr(comma + 1);
    c.t = std::strtof(a.c_str(), &end);
    const bool ta = end != a.c_str() && *end == '\0';
    c.heading = std::strtof(b.c_str(), &end);
    const bool hb = end != b.c_str() && (*end == '\0' || *end == ',');
    if (comma == std::string::npos || !ta || !hb || !std::isfinite(c.t) ||
        !std::isfinite(c.heading)) {
      return make_error(source + ":" + std::to_string(number) +
                        ": expected 't,heading' (seconds, radians)");
    }
    if (c.t < 0.0f || (!out.empty() && c.t <= out.back().t)) {
      return make_error(source + ":" + std::to_string(number) +
                        ": times must start at >= 0 and increase");
    }
    out.push_back(c);
  }
  if (out.empty())
    return make_error(source + ": no heading changes (a header line, then t,heading lines)");
  return out;
}

Result<std::vector<HeadingChange>> read_heading_script(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return make_error(path + ": cannot open for reading");
  std::stringstream s;
  s << f.rdbuf();
  return parse_heading_script(s.str(), path);
}

std::vector<HeadingChange> random_heading_script(uint32_t seed, float duration, float min_gap,
                                                 float max_gap) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> heading(-3.14159265f, 3.14159265f), gap(min_gap, max_gap);
  std::vector<HeadingChange> out;
  for (float t = 0.0f; t < duration; t += gap(rng)) out.push_back({t, heading(rng)});
  return out;
}

std::string heading_script_csv(const std::vector<HeadingChange>& script) {
  std::string s = "t,heading\n";
  char buf[64];
  for (const HeadingChange& c : script) {
    std::snprintf(buf, sizeof buf, "%.6f,%.6f\n", double(c.t), double(c.heading));
    s += buf;
  }
  return s;
}

Result<RolloutResult> rollout(MotionMethod& method, const Skeleton& skeleton,
                              const std::vector<HeadingChange>& script, const RolloutOptions& o,
                              const std::string& name) {
  if (script.empty()) return make_error("rollout: empty heading script");
  if (o.steps < 2 || !(o.dt > 0.0f && o.dt <= kMaxFrameStep)) {
    return make_error("rollout: needs at least 2 steps and dt in (0, 0.25] s");
  }
  const int joints = skeleton.joint_count();
  RolloutResult r;
  std::vector<Transform> frames(static_cast<size_t>(o.steps) * static_cast<size_t>(joints));
  std::vector<RootSample> track(static_cast<size_t>(o.steps));
  method.reset();
  RootState root;
  root.yaw = script[0].heading;
  size_t next = 0;
  HeadingTask heading{script[0].heading, o.speed};
  const Task task(heading);
  float yaw_unwrapped = root.yaw;
  std::vector<float> facing(static_cast<size_t>(o.steps));
  for (int f = 0; f < o.steps; ++f) {
    const float t = static_cast<float>(f) * o.dt;
    while (next < script.size() && script[next].t <= t) heading.heading = script[next++].heading;
    r.wanted.push_back(heading.heading);
    std::span<Transform> pose(frames.data() + static_cast<size_t>(f) * joints,
                              static_cast<size_t>(joints));
    RootDelta delta;
    const RootState start = root;
    const auto t0 = std::chrono::steady_clock::now();
    const FrameStatus st = stage_advance(method, f == 0 ? 0.0f : o.dt, task, start, pose, delta);
    const auto t1 = std::chrono::steady_clock::now();
    if (st.error != FrameError::kNone) {
      return make_error(std::string("rollout: frame ") + std::to_string(f) + ": " + st.what);
    }
    r.advance_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    float speed = 0.0f;
    (void)stage_integrate_root(delta, f == 0 ? 0.0f : o.dt, root, speed);
    if (f > 0) {
      const glm::vec2 move = root.position - start.position;
      const float err = glm::dot(move, move) > 1e-12f
                            ? std::abs(wrap_angle(std::atan2(move.x, move.y) - heading.heading))
                            : 3.14159265f;
      r.reward += std::exp(-o.kappa * err);
    }
    yaw_unwrapped += wrap_angle(root.yaw - wrap_angle(yaw_unwrapped));
    track[static_cast<size_t>(f)] = {root.position, yaw_unwrapped};
    facing[static_cast<size_t>(f)] = root.yaw;
  }
  // Facing error and time to within 10 degrees.
  double sum = 0.0;
  int count = 0;
  for (size_t c = 0; c < script.size(); ++c) {
    const float begin = script[c].t, end = c + 1 < script.size() ? script[c + 1].t : 1e30f;
    float reach = -1.0f;
    for (int f = 0; f < o.steps; ++f) {
      const float t = static_cast<float>(f) * o.dt;
      if (t < begin || t >= end) continue;
      const float err =
          std::abs(wrap_angle(facing[static_cast<size_t>(f)] - script[c].heading)) * 57.2957795f;
      if (reach < 0.0f && err <= 10.0f) reach = t - begin;
      if (t - begin >= 1.5f) {
        sum += err;
        ++count;
      }
    }
    if (c > 0 && begin < static_cast<float>(o.steps) * o.dt) r.time_to_10deg.push_back(reach);
  }
  r.mean_error_deg = count ? static_cast<float>(sum / count) : 0.0f;
  auto clip = Clip::create(name, 1.0f / o.dt, joints, std::move(frames), std::move(track));
  if (!clip) return clip.error();
  r.clip = std::move(*clip);
  return r;
}

}  // namespace anima::bake::matching
