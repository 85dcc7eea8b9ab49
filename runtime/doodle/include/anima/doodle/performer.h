// Motion doodles, synthesis (Thorne et al. 2004, §4.3): a MotionMethod that performs the gestures
// a Recognizer finds in the character's SketchTask, as parameterized keyframe motion.
//
// Each motion is a fixed list of stages (stage_table()); a stage lasts a fixed fraction of a
// sketched time (the whole gesture, its ascent or its descent) and ends on a keyframe of joint
// angles; Catmull-Rom (finite-difference tangents over the stage times) runs between keyframes.
// Global position is set apart from the keyframes:
//   stepping   the root halfway between the stance and the swing foot, the swing foot on a path
//              from its last footfall to the sketched end, as high as the sketched arc says;
//   flight     the centre of mass (bone-length-weighted bone midpoints) on two parabolas, one
//              up to the sketched apex (raised for clearance) and one down, zero vertical speed at
//              the apex; takeoff and landing blend into and out of them with cubic Hermite curves
//              that keep the COM velocity continuous;
//   contact    two-bone leg IK (anima::constraints) on every frame a foot is on the ground, the
//              foot flat (or on its toes) at its footfall;
//   flips      the body rotates about the COM by the sketched number of turns, tucked;
//   handspring while the body is upside down the hands are planted on the ground at the
//              flight's apex (two-bone arm IK; the body lowered until they reach).
// Gestures wait in a queue. Live, a gesture starts when it has been recognized and the previous
// one has ended; when the queue runs dry the character holds its pose (a live pause). In replay
// mode every gesture starts at its sketched start time, so the timing is exactly the sketch's.
//
// The character: any skeleton with two mapped leg chains (hip, knee, ankle, optional toe), found
// by name (DoodleRig::find: "foot"/"ankle" joints per side, their parents; the pelvis is the
// legs' common ancestor; spine, arms and head optional), facing +Z with its left along +X.
// Per advance: one recognizer update, 3 FK passes and 2 IK solves (up to 10 and 6 while the COM
// is placed over planted feet); about 17 us on the humanoid (docs/doodles.md). Nothing allocates.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "anima/character/method.h"
#include "anima/core/pose.h"
#include "anima/core/skeleton.h"
#include "anima/doodle/recognizer.h"

namespace anima::doodle {

struct DoodleRig {
  int pelvis = -1;
  int waist = -1, upper_back = -1, neck = -1, head = -1;  // -1 when absent
  struct Leg {
    int hip = -1, knee = -1, ankle = -1, toe = -1;
  } legs[2];  // 0 left (+X), 1 right
  struct Arm {
    int upper = -1, lower = -1, hand = -1;
  } arms[2];
  // Finds the joints by name; false (and a message) when the legs cannot be mapped.
  static bool find(const Skeleton& skeleton, DoodleRig& rig, std::string& error);
};

// Keyframe channels (radians unless noted). Positive: flexion (hips, knees forward / bent),
// forward lean, plantar flexion (toes down), arms forward.
enum Key : int {
  kCrouch,      // pelvis lowered, fraction of leg length (contact stages)
  kLean,        // spine pitch
  kTuck,        // waist + upper back flexion (somersault tuck)
  kHipL, kKneeL, kAnkleL,
  kHipR, kKneeR, kAnkleR,
  kArmL, kElbowL, kArmR, kElbowR,
  kArmRaise,    // arms away from the body (0 hanging, pi/2 sideways, pi overhead)
  kKeyCount
};
using Pose = std::array<float, kKeyCount>;

// What a stage's duration is a fraction of.
enum class Base : uint8_t { kTotal, kAscent, kDescent };
// How the root and the feet move during a stage.
enum class Phase : uint8_t {
  kStance,   // both feet planted; root over their midpoint, height from kCrouch
  kStep,     // one foot swings to the sketched end; root halfway between the feet
  kSlide,    // feet slide along the ground (shuffles, skate, moonwalk)
  kTakeoff,  // feet planted at the start, COM blends into the ascent parabola
  kFlight,   // COM on the parabolas, legs keyframed
  kLanding,  // feet planted at the end, COM blends out of the descent parabola
};
struct Stage {
  Base base;
  float fraction;
  Phase phase;
  Pose key;
};
std::span<const Stage> stage_table(Motion motion);

struct DoodleParams {
  RecognizerParams recognizer;  // leg_length <= 0: taken from the rig (hip height)
  bool replay = false;          // start every gesture at its sketched time
  float swing_height = 0.6f;    // swing foot height / sketched arc height
  float max_swing_height = 0.45f;  // m
  float foot_spacing = 0.0f;    // m between the feet along the travel direction when together
};

class DoodlePerformer final : public MotionMethod {
 public:
  // The rig must be valid for `skeleton` (DoodleRig::find); the skeleton must outlive this.
  DoodlePerformer(const Skeleton& skeleton, const DoodleRig& rig, const DoodleParams& params = {});

  const char* name() const override { return "motion doodle"; }
  void reset() override;
  // Reads the SketchTask (recognized incrementally); without one the character holds its pose.
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;

  // Switches between live and replay timing and starts over (reset()); allocates nothing.
  void set_replay(bool replay) {
    p_.replay = replay;
    reset();
  }
  const Recognizer& recognizer() const { return recognizer_; }
  const DoodleParams& params() const { return p_; }
  // The gesture being performed (index into recognizer().gestures()), -1 in a pause or standing.
  int current() const { return current_; }
  // Performance clock (s since reset) and where each started gesture began on it.
  float clock() const { return clock_; }
  float started_at(int gesture) const;
  // Seconds the character spent in live pauses (queue empty after at least one gesture).
  float paused_time() const { return paused_; }
  // Ground positions of the feet along the travel direction (sketch x, m) and contact flags.
  float foot_x(int side) const { return foot_[side]; }
  bool foot_contact(int side) const { return contact_[side]; }
  // Where the root stands along the sketch (sketch x, m): the unrolled path position in 3D.
  float sketch_x() const { return origin_x_ + pelvis_x_; }
  // The centre of mass of the last pose, in sketch coordinates (x along travel, y up).
  glm::vec2 com() const { return com_; }

 private:
  struct Body;
  void begin(int gesture);
  void evaluate(Body& b);
  void build_pose(const Body& b, std::span<Transform> local);
  void plant_hands(const Body& b, float anchor, std::span<Transform> local);
  glm::vec3 com_of(std::span<const Transform> model) const;

  const Skeleton* skel_;
  DoodleRig rig_;
  DoodleParams p_;
  Recognizer recognizer_;
  std::vector<Transform> model_, rest_model_;
  std::vector<glm::quat> rest_model_rot_;
  std::vector<uint8_t> body_;  // 1: the bone from the joint's parent is part of the body (COM)
  std::vector<float> start_times_;
  glm::vec3 lateral_{1, 0, 0}, up_{0, 1, 0}, forward_{0, 0, 1};
  float leg_length_ = 0.9f, hip_height_ = 0.95f, ankle_height_ = 0.08f, com_height_ = 1.0f;
  glm::vec3 root_offset_{0.0f};
  glm::vec3 hip_offset_[2]{};  // hip joint from the pelvis, rest model space
  float toe_forward_ = 0.1f;

  // Performance state.
  float clock_ = 0.0f, paused_ = 0.0f;
  size_t next_ = 0;     // next gesture to start
  int current_ = -1;
  float seg_start_ = 0.0f, seg_len_ = 0.0f;
  int stage_count_ = 0;
  std::array<float, 12> stage_end_{};
  std::array<Pose, 13> keys_{};
  std::array<Phase, 12> phases_{};
  Pose pose_{};         // last evaluated keys
  float foot_[2] = {0.0f, 0.0f}, foot_start_[2] = {0.0f, 0.0f}, foot_end_[2] = {0.0f, 0.0f};
  bool contact_[2] = {true, true};
  int swing_ = 1;
  float pelvis_x_ = 0.0f, pelvis_y_ = 0.95f, prev_anchor_ = 0.0f;
  float origin_x_ = 0.0f;
  bool have_origin_ = false;
  glm::vec2 com_{0.0f};
  glm::vec2 takeoff_pos_{0.0f}, takeoff_vel_{0.0f}, touch_pos_{0.0f}, touch_vel_{0.0f};
  glm::vec2 seg_com0_{0.0f};
  float t_takeoff_ = 0.0f, t_apex_ = 0.0f, t_touch_ = 0.0f;
  glm::vec2 apex_{0.0f};
  float flip_turns_ = 0.0f;
  float hand_height_ = 0.03f;  // the hand joint above the ground when a hand is planted
};

// The performer for a skeleton found by DoodleRig::find, or null with `error` set.
std::unique_ptr<DoodlePerformer> make_doodle_performer(const Skeleton& skeleton,
                                                       const DoodleParams& params,
                                                       std::string& error);

}  // namespace anima::doodle
