// Authored locomotion (walks, runs, turns): planted feet, alternation, counter-swing, speed and
// turn rate, heel-to-toe roll, flight phases, seamless loops and mirrored turns.
#include <algorithm>
#include <cmath>

#include "author_test_util.h"

namespace anima {
namespace {

using test::humanoid;

constexpr int kFoot[2] = {content::kLeftFoot, content::kRightFoot};
constexpr int kToe[2] = {content::kLeftToe, content::kRightToe};
constexpr int kWrist[2] = {content::kLeftHand, content::kRightHand};

std::vector<std::string> locomotion_clips() {
  std::vector<std::string> out;
  for (const content::ClipSpec& s : humanoid().specs) {
    if (s.kind == content::ClipKind::kLocomotion) out.push_back(s.name);
  }
  return out;
}

// Per foot and frame: heel or ball in contact.
struct FootContacts {
  std::vector<test::Contact> heel[2], ball[2];
  std::vector<bool> on[2];
};

FootContacts foot_contacts(const test::WorldClip& w) {
  FootContacts c;
  for (int s = 0; s < 2; ++s) {
    c.heel[s] = test::contacts(test::heel_path(w, kFoot[s]), 0.0f);
    c.ball[s] = test::contacts(test::joint_path(w, kToe[s]), content::kBallHeight);
    c.on[s].assign(w.frames, false);
    for (const auto* list : {&c.heel[s], &c.ball[s]}) {
      for (const test::Contact& k : *list) {
        for (int f = k.first; f <= k.last; ++f) c.on[s][f] = true;
      }
    }
  }
  return c;
}

TEST_CASE("locomotion: planted heels and balls drift less than 1 cm during stance") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const test::WorldClip w = test::world_clip(test::humanoid_clip(name));
    const FootContacts c = foot_contacts(w);
    float worst = 0.0f;
    for (int s = 0; s < 2; ++s) {
      // At least one stance per cycle for every foot, each seen by both contact points.
      CHECK(c.heel[s].size() >= static_cast<size_t>(test::humanoid_spec(name).cycles));
      CHECK(c.ball[s].size() >= static_cast<size_t>(test::humanoid_spec(name).cycles));
      for (const auto* list : {&c.heel[s], &c.ball[s]}) {
        for (const test::Contact& k : *list) {
          const std::string where = std::string(s == 0 ? "left " : "right ") +
                                    (list == &c.heel[s] ? "heel" : "ball");
          INFO(where << " frames " << k.first << ".." << k.last);
          CHECK(k.drift < 0.01f);
          worst = std::max(worst, k.drift);
        }
      }
    }
    MESSAGE(name << ": worst contact drift " << worst * 1000.0f << " mm");
  }
}

TEST_CASE("locomotion: left and right foot strikes alternate") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const test::WorldClip w = test::world_clip(test::humanoid_clip(name));
    const FootContacts c = foot_contacts(w);
    std::vector<std::pair<int, int>> strikes;  // (frame, side)
    for (int s = 0; s < 2; ++s) {
      for (int f = 1; f < w.frames; ++f) {
        if (c.on[s][f] && !c.on[s][f - 1]) strikes.push_back({f, s});
      }
    }
    std::sort(strikes.begin(), strikes.end());
    REQUIRE(strikes.size() >= 3);
    for (size_t i = 1; i < strikes.size(); ++i) CHECK(strikes[i].second != strikes[i - 1].second);
  }
}

TEST_CASE("locomotion: arms swing against the legs") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const Clip& clip = test::humanoid_clip(name);
    const test::WorldClip w = test::world_clip(clip);
    std::vector<float> wrist[2], ankle[2];
    for (int f = 0; f < w.frames; ++f) {
      for (int s = 0; s < 2; ++s) {
        wrist[s].push_back(test::heading_local(clip, f, w.pos(f, kWrist[s])).z);
        ankle[s].push_back(test::heading_local(clip, f, w.pos(f, kFoot[s])).z);
      }
    }
    // Left wrist forward while the right foot is forward, and the other way round.
    const float opposite_l = test::correlation(wrist[0], ankle[1]);
    const float opposite_r = test::correlation(wrist[1], ankle[0]);
    const float same_l = test::correlation(wrist[0], ankle[0]);
    MESSAGE(name << ": corr(left wrist, right foot) " << opposite_l << ", corr(left wrist, left foot) " << same_l);
    // Walking arms follow the legs closely (about 0.9); running feet move in a sawtooth (slowly
    // back in stance, fast forward in swing) against sinusoidal arms, so about 0.5 there.
    CHECK(opposite_l > 0.4f);
    CHECK(opposite_r > 0.4f);
    CHECK(same_l < -0.4f);
  }
}

TEST_CASE("locomotion: speed and turn rate within 10 % of the targets") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const Clip& clip = test::humanoid_clip(name);
    const content::ClipSpec& spec = test::humanoid_spec(name);
    const test::WorldClip w = test::world_clip(clip);
    // Measured on the body: the hips' travel over whole cycles along the root path, and the
    // track's heading change.
    const auto track = clip.root_track();
    float path = 0.0f;
    for (size_t f = 1; f < track.size(); ++f) path += glm::length(track[f].position - track[f - 1].position);
    const float speed = path / clip.duration();
    const float rate = (track.back().yaw - track.front().yaw) / clip.duration();
    MESSAGE(name << ": speed " << speed << " m/s (target " << spec.speed << "), turn "
                 << rate * 57.2958f << " deg/s (target " << spec.turn_rate * 57.2958f << ")");
    CHECK(speed == doctest::Approx(spec.speed).epsilon(0.1));
    if (spec.turn_rate == 0.0f) {
      CHECK(std::fabs(rate) < 0.01f);
    } else {
      CHECK(rate == doctest::Approx(spec.turn_rate).epsilon(0.1));
    }
    // The body travels with the root: in the heading frame the hips stay within 25 cm of it (a
    // turn leans the body inward) and average out over the clip to a steady offset.
    glm::vec2 mean(0.0f);
    for (int f = 0; f < w.frames; ++f) {
      const glm::vec3 h = test::heading_local(clip, f, w.pos(f, content::kHips));
      REQUIRE(std::hypot(h.x, h.z) < 0.25f);
      mean += glm::vec2(h.x, h.z) / static_cast<float>(w.frames);
    }
    CHECK(std::fabs(mean.y) < 0.05f);  // not running ahead of or behind its root
    if (spec.turn_rate == 0.0f) CHECK(std::fabs(mean.x) < 0.01f);
  }
}

TEST_CASE("walks roll heel to toe; runs have a flight phase, walks double support") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const test::WorldClip w = test::world_clip(test::humanoid_clip(name));
    const FootContacts c = foot_contacts(w);
    int flight = 0, double_support = 0;
    for (int f = 0; f < w.frames; ++f) {
      flight += !c.on[0][f] && !c.on[1][f];
      double_support += c.on[0][f] && c.on[1][f];
    }
    const bool run = name.rfind("run", 0) == 0;
    MESSAGE(name << ": " << flight << " flight frames, " << double_support << " double-support frames");
    if (run) {
      CHECK(flight >= 4);
      CHECK(double_support == 0);
      continue;
    }
    CHECK(flight == 0);
    CHECK(double_support >= 4);
    // Every complete walking stance starts on the heel and ends on the ball.
    for (int s = 0; s < 2; ++s) {
      for (const test::Contact& heel : c.heel[s]) {
        if (heel.first == 0 || heel.last == w.frames - 1) continue;  // cut by the clip's ends
        const auto ball = std::find_if(c.ball[s].begin(), c.ball[s].end(), [&](const test::Contact& b) {
          return b.last >= heel.first && b.first <= heel.last + 1;
        });
        REQUIRE(ball != c.ball[s].end());
        CHECK(ball->first > heel.first);  // heel strike first, the foot then rolls flat
        if (ball->last < w.frames - 1) CHECK(ball->last > heel.last);  // heel off before toe off
      }
    }
  }
}

// Smoothness as a real capture shows it: the third difference of the knees' world positions at
// 30 Hz (m/s^3). Measured with the same definition on CMU captures (docs/content.md): the walk
// 02_01 peaks at 733 / 854 (left / right knee), walks with turns and stops (09_12, 07_04,
// 06_10) at 1,100-3,700, runs at 3.5 m/s (09_01, 09_05) at 2,500-3,500. Before the C2 curves
// and the reworked push-off the authored walk peaked at 2,200-2,700 and the run at 3,300-4,600.
float knee_jerk_peak(const test::WorldClip& w, int knee) {
  float peak = 0.0f;
  const float rate = 30.0f;
  for (int f = 0; f + 3 < w.frames; ++f) {
    const glm::vec3 d = w.pos(f + 3, knee) - 3.0f * w.pos(f + 2, knee) + 3.0f * w.pos(f + 1, knee) -
                        w.pos(f, knee);
    peak = std::max(peak, glm::length(d) * rate * rate * rate);
  }
  return peak;
}

TEST_CASE("locomotion: knee jerk at real-capture levels") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    REQUIRE(test::humanoid_clip(name).sample_rate() == doctest::Approx(30.0f));
    const test::WorldClip w = test::world_clip(test::humanoid_clip(name));
    const float left = knee_jerk_peak(w, content::kLeftLowerLeg);
    const float right = knee_jerk_peak(w, content::kRightLowerLeg);
    MESSAGE(name << ": knee jerk peak " << left << " / " << right << " m/s^3");
    const bool run = name.rfind("run", 0) == 0;
    const bool turn = name.find("turn") != std::string::npos;
    // Straight walk at the real walk's level, turning walks and runs within the real range.
    const float limit = run ? 3200.0f : turn ? 1000.0f : 850.0f;
    CHECK(left < limit);
    CHECK(right < limit);
  }
}

TEST_CASE("locomotion: ground contact fraction as motion_stats.py measures real captures") {
  // motion_stats.py's contact: the toe joint (here the ball) within h_c = 0.02 x standing height
  // (3.5 cm) of its standing height and moving under 0.25 m/s horizontally (central differences).
  // Real captures: walk 02_01 0.44 / 0.57, runs at 3.5 m/s (09_01, 09_05) 0.14-0.19; the authored
  // run was 0.28-0.30 before its stance was shortened.
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const test::WorldClip w = test::world_clip(test::humanoid_clip(name));
    const float h_c = 0.02f * 1.75f, v_c = 0.25f, rate = 30.0f;
    for (int s = 0; s < 2; ++s) {
      const std::vector<glm::vec3> ball = test::joint_path(w, kToe[s]);
      int on = 0;
      for (int f = 0; f < w.frames; ++f) {
        const glm::vec3 a = ball[std::max(f - 1, 0)], b = ball[std::min(f + 1, w.frames - 1)];
        const float dt = (std::min(f + 1, w.frames - 1) - std::max(f - 1, 0)) / rate;
        const float speed = std::hypot(b.x - a.x, b.z - a.z) / dt;
        on += ball[f].y - content::kBallHeight < h_c && speed < v_c;
      }
      const float fraction = static_cast<float>(on) / static_cast<float>(w.frames);
      MESSAGE(name << (s == 0 ? std::string(": left") : std::string(": right")) << " contact fraction " << fraction);
      if (name.rfind("run", 0) == 0) {
        CHECK(fraction >= 0.13f);
        CHECK(fraction <= 0.20f);
      } else {
        CHECK(fraction >= 0.45f);
        CHECK(fraction <= 0.65f);
      }
    }
  }
}

TEST_CASE("locomotion loops: last frame repeats the first pose, the root track continues") {
  for (const std::string& name : locomotion_clips()) {
    CAPTURE(name);
    const Clip& clip = test::humanoid_clip(name);
    REQUIRE(clip.looping());
    const auto first = clip.frame(0), last = clip.frame(clip.frame_count() - 1);
    float worst = 0.0f;
    for (int j = 0; j < clip.joint_count(); ++j) {
      worst = std::max(worst, quat_angle_between(first[j].rotation, last[j].rotation));
      CHECK(glm::length(first[j].translation - last[j].translation) < 1e-4f);
    }
    MESSAGE(name << ": loop seam " << worst << " rad");
    CHECK(worst < 1e-3f);
    // Played in a loop the motion keeps its pace across the seam (C1): the change of angular
    // velocity from the last step into the first is no larger than anywhere inside the clip.
    const int n = clip.frame_count();
    for (int j = 1; j < clip.joint_count(); ++j) {
      CAPTURE(humanoid().skeleton.names()[j]);
      auto velocity = [&](int a, int b) {  // rotation vector from frame a to frame b, radians
        glm::quat d = glm::conjugate(clip.frame(a)[j].rotation) * clip.frame(b)[j].rotation;
        if (d.w < 0.0f) d = -d;
        const glm::vec3 v(d.x, d.y, d.z);
        const float len = glm::length(v);
        return len < 1e-9f ? glm::vec3(0.0f) : v * (2.0f * std::atan2(len, d.w) / len);
      };
      float inside = 0.0f;
      for (int f = 1; f + 1 < n; ++f) inside = std::max(inside, glm::length(velocity(f, f + 1) - velocity(f - 1, f)));
      const float seam = glm::length(velocity(0, 1) - velocity(n - 2, n - 1));
      CHECK(seam <= inside + 1e-3f);
    }
    const auto track = clip.root_track();
    CHECK(glm::length(track.back().position - track.front().position) > 1.0f);
  }
}

// Reflection through the character's YZ plane.
glm::vec3 reflect(const glm::vec3& p) { return {-p.x, p.y, p.z}; }

TEST_CASE("mirrored turns: the right turns are the left turns reflected, joint for joint") {
  const Skeleton& s = humanoid().skeleton;
  for (const content::ClipSpec& spec : humanoid().specs) {
    if (spec.mirror_of.empty()) continue;
    CAPTURE(spec.name);
    const test::WorldClip a = test::world_clip(test::humanoid_clip(spec.mirror_of));
    const test::WorldClip b = test::world_clip(test::humanoid_clip(spec.name));
    REQUIRE(a.frames == b.frames);
    float worst = 0.0f;
    for (int f = 0; f < a.frames; ++f) {
      for (int j = 0; j < s.joint_count(); ++j) {
        worst = std::max(worst, glm::length(b.pos(f, j) - reflect(a.pos(f, s.mirror()[j]))));
      }
    }
    CHECK(worst < 1e-4f);
    CHECK(spec.turn_rate == doctest::Approx(-test::humanoid_spec(spec.mirror_of).turn_rate));
  }
}

TEST_CASE("stance detector: a sliding foot is reported as drift") {
  // Guards the drift test above: a foot that slides 3 cm while on the ground must fail it.
  std::vector<glm::vec3> path;
  for (int f = 0; f < 20; ++f) path.push_back({0.0f, f < 10 ? 0.0f : 0.2f, 0.003f * std::min(f, 10)});
  const auto c = test::contacts(path, 0.0f);
  REQUIRE(c.size() == 1);
  CHECK(c[0].first == 0);
  CHECK(c[0].last == 9);
  CHECK(c[0].drift == doctest::Approx(0.027f).epsilon(1e-3));
}

}  // namespace
}  // namespace anima
