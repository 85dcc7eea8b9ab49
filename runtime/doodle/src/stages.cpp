// The stage tables: per motion, the stages (fraction of a sketched time, phase, keyframe). Keys
// use the lead leg as "L" (the swinging or leading leg); the performer mirrors them when the right
// leg leads. docs/doodles.md lists the stages.
#include <array>
#include <vector>

#include "anima/doodle/performer.h"

namespace anima::doodle {
namespace {

using B = Base;
using P = Phase;

//                 crouch lean  tuck  hipL kneeL ankL  hipR kneeR ankR  armL elbL  armR elbR  raise
constexpr Pose kNeutral{0.00f, 0.05f, 0.0f, 0.0f, 0.05f, 0.0f, 0.0f, 0.05f, 0.0f, 0.0f, 0.15f, 0.0f, 0.15f, 0.20f};

Pose with(Pose p, std::initializer_list<std::pair<Key, float>> changes) {
  for (const auto& [k, v] : changes) p[size_t(k)] = v;
  return p;
}

std::vector<Stage> walk(float lean, float arm, float crouch, float ankle_stance, float ankle_swing,
                        float knee) {
  const Pose lift = with(kNeutral, {{kCrouch, crouch}, {kLean, lean}, {kHipL, 0.3f}, {kKneeL, knee},
                                    {kAnkleL, ankle_swing}, {kAnkleR, ankle_stance},
                                    {kArmL, -arm}, {kArmR, arm}, {kElbowL, 0.3f}, {kElbowR, 0.3f}});
  const Pose swing = with(lift, {{kHipL, 0.5f}, {kKneeL, knee * 0.8f}, {kCrouch, crouch + 0.01f}});
  const Pose reach = with(lift, {{kHipL, 0.35f}, {kKneeL, 0.1f}, {kArmL, -0.6f * arm}, {kArmR, 0.6f * arm}});
  const Pose plant = with(kNeutral, {{kCrouch, crouch}, {kLean, lean}, {kAnkleL, ankle_stance},
                                     {kAnkleR, ankle_stance}, {kArmL, -0.2f * arm}, {kArmR, 0.2f * arm}});
  return {{B::kTotal, 0.2f, P::kStep, lift},
          {B::kTotal, 0.35f, P::kStep, swing},
          {B::kTotal, 0.3f, P::kStep, reach},
          {B::kTotal, 0.15f, P::kStance, plant}};
}

std::vector<Stage> slide(float lean, float arm, float crouch, float ankle_lead, float ankle_trail) {
  const Pose push = with(kNeutral, {{kCrouch, crouch}, {kLean, lean}, {kAnkleL, ankle_lead},
                                    {kAnkleR, ankle_trail}, {kArmL, -arm}, {kArmR, arm}});
  const Pose glide = with(push, {{kCrouch, crouch * 0.6f}, {kArmL, arm}, {kArmR, -arm}});
  const Pose settle = with(kNeutral, {{kCrouch, crouch * 0.5f}, {kLean, lean * 0.5f}});
  return {{B::kTotal, 0.3f, P::kSlide, push},
          {B::kTotal, 0.5f, P::kSlide, glide},
          {B::kTotal, 0.2f, P::kStance, settle}};
}

// Six stages: crouch, push, rise (fractions of the ascent) | fall, land, recover (of the descent).
std::vector<Stage> airborne(const Pose& rise, const Pose& fall, float crouch, float arms_back,
                            float arms_up) {
  const Pose down = with(kNeutral, {{kCrouch, crouch}, {kLean, 0.45f}, {kHipL, 0.9f}, {kKneeL, 1.2f},
                                    {kAnkleL, -0.3f}, {kHipR, 0.9f}, {kKneeR, 1.2f}, {kAnkleR, -0.3f},
                                    {kArmL, -arms_back}, {kArmR, -arms_back}, {kArmRaise, 0.3f}});
  const Pose push = with(kNeutral, {{kLean, 0.1f}, {kAnkleL, 0.5f}, {kAnkleR, 0.5f},
                                    {kArmL, arms_up}, {kArmR, arms_up}, {kArmRaise, 0.4f}});
  const Pose land = with(down, {{kCrouch, crouch * 0.8f}, {kArmL, 0.8f}, {kArmR, 0.8f}});
  return {{B::kAscent, 0.35f, P::kTakeoff, down},
          {B::kAscent, 0.25f, P::kTakeoff, push},
          {B::kAscent, 0.40f, P::kFlight, rise},
          {B::kDescent, 0.65f, P::kFlight, fall},
          {B::kDescent, 0.20f, P::kLanding, land},
          {B::kDescent, 0.15f, P::kLanding, kNeutral}};
}

std::vector<std::vector<Stage>> build() {
  std::vector<std::vector<Stage>> t(size_t(Motion::kUnknown) + 1);
  t[size_t(Motion::kWalk)] = walk(0.06f, 0.35f, 0.02f, 0.0f, -0.1f, 0.7f);
  t[size_t(Motion::kTipToe)] = walk(0.02f, 0.2f, -0.04f, 0.75f, 0.6f, 0.6f);
  t[size_t(Motion::kStompWalk)] = walk(0.25f, 0.6f, 0.06f, 0.0f, -0.2f, 1.4f);
  t[size_t(Motion::kStiffLeg)] = walk(0.0f, 0.15f, 0.0f, 0.0f, -0.2f, 0.02f);
  {
    // In-place stomp: the lead knee high, then down hard, the body leaning into it.
    const Pose up = with(kNeutral, {{kCrouch, 0.03f}, {kLean, 0.15f}, {kHipL, 1.2f}, {kKneeL, 1.6f},
                                    {kArmL, 0.5f}, {kArmR, -0.3f}});
    const Pose down = with(kNeutral, {{kCrouch, 0.1f}, {kLean, 0.3f}, {kArmL, -0.3f}, {kArmR, 0.3f}});
    t[size_t(Motion::kInPlaceStomp)] = {{B::kAscent, 1.0f, P::kStep, up},
                                        {B::kDescent, 0.6f, P::kStep, down},
                                        {B::kDescent, 0.4f, P::kStance, kNeutral}};
  }
  const Pose legs_up = with(kNeutral, {{kHipL, 1.0f}, {kKneeL, 1.3f}, {kHipR, 1.0f}, {kKneeR, 1.3f},
                                       {kArmL, 2.6f}, {kArmR, 2.6f}, {kArmRaise, 0.5f}});
  const Pose legs_reach = with(kNeutral, {{kHipL, 0.5f}, {kKneeL, 0.5f}, {kHipR, 0.5f}, {kKneeR, 0.5f},
                                          {kArmL, 1.6f}, {kArmR, 1.6f}, {kArmRaise, 0.6f}});
  t[size_t(Motion::kJump)] = airborne(legs_up, legs_reach, 0.22f, 0.6f, 2.4f);
  const Pose split = with(kNeutral, {{kLean, 0.2f}, {kHipL, 1.1f}, {kKneeL, 0.2f}, {kHipR, -0.5f},
                                     {kKneeR, 0.6f}, {kArmL, -0.8f}, {kArmR, 1.2f}, {kArmRaise, 0.5f}});
  const Pose split_land = with(split, {{kHipL, 0.6f}, {kKneeL, 0.3f}, {kHipR, -0.2f}});
  t[size_t(Motion::kLeap)] = airborne(split, split_land, 0.2f, 0.4f, 1.0f);
  const Pose tuck = with(kNeutral, {{kTuck, 0.7f}, {kLean, 0.3f}, {kHipL, 2.1f}, {kKneeL, 2.3f},
                                    {kHipR, 2.1f}, {kKneeR, 2.3f}, {kArmL, 1.2f}, {kElbowL, 1.4f},
                                    {kArmR, 1.2f}, {kElbowR, 1.4f}});
  const Pose open = with(kNeutral, {{kHipL, 0.6f}, {kKneeL, 0.4f}, {kHipR, 0.6f}, {kKneeR, 0.4f},
                                    {kArmL, 1.8f}, {kArmR, 1.8f}, {kArmRaise, 0.7f}});
  t[size_t(Motion::kFrontFlip)] = airborne(tuck, open, 0.22f, 0.8f, 2.8f);
  t[size_t(Motion::kBackFlip)] = airborne(tuck, open, 0.22f, 0.8f, 2.8f);
  const Pose layout = with(kNeutral, {{kLean, -0.2f}, {kHipL, -0.1f}, {kKneeL, 0.0f}, {kHipR, -0.1f},
                                      {kKneeR, 0.0f}, {kArmRaise, 1.5f}});
  t[size_t(Motion::kFrontLayout)] = airborne(layout, open, 0.22f, 0.8f, 2.8f);
  const Pose pencil = with(kNeutral, {{kHipL, 0.0f}, {kKneeL, 0.0f}, {kHipR, 0.0f}, {kKneeR, 0.0f},
                                      {kArmL, 0.3f}, {kElbowL, 2.0f}, {kArmR, 0.3f}, {kElbowR, 2.0f}});
  t[size_t(Motion::kFlipTwist)] = airborne(pencil, open, 0.22f, 0.8f, 2.8f);
  const Pose wings = with(kNeutral, {{kLean, 0.3f}, {kHipL, 0.8f}, {kKneeL, 0.3f}, {kHipR, -0.6f},
                                     {kKneeR, 0.2f}, {kArmRaise, 1.4f}});
  t[size_t(Motion::kButterfly)] = airborne(wings, open, 0.3f, 0.5f, 1.5f);
  const Pose arch = with(kNeutral, {{kLean, -0.4f}, {kHipL, -0.2f}, {kKneeL, 0.1f}, {kHipR, -0.2f},
                                    {kKneeR, 0.1f}, {kArmL, 3.0f}, {kArmR, 3.0f}, {kArmRaise, 0.2f}});
  t[size_t(Motion::kHandspring)] = airborne(arch, open, 0.2f, 0.2f, 3.0f);
  {
    // Hop on one leg: crouch on the lead leg, fly with the other knee tucked up, land on it.
    const Pose bent = with(kNeutral, {{kCrouch, 0.15f}, {kLean, 0.2f}, {kHipR, 1.0f}, {kKneeR, 1.6f},
                                      {kArmL, 0.5f}, {kArmR, 0.5f}, {kArmRaise, 0.4f}});
    const Pose air = with(bent, {{kCrouch, 0.0f}, {kHipL, 0.2f}, {kKneeL, 0.4f}, {kArmL, 1.2f}, {kArmR, 1.2f}});
    t[size_t(Motion::kHop)] = {{B::kAscent, 0.45f, P::kTakeoff, bent},
                               {B::kAscent, 0.15f, P::kTakeoff, with(bent, {{kCrouch, 0.0f}})},
                               {B::kAscent, 0.40f, P::kFlight, air},
                               {B::kDescent, 0.55f, P::kFlight, air},
                               {B::kDescent, 0.25f, P::kLanding, bent},
                               {B::kDescent, 0.20f, P::kLanding, kNeutral}};
  }
  t[size_t(Motion::kShuffleOneFoot)] = walk(0.1f, 0.15f, 0.05f, 0.0f, 0.1f, 0.4f);
  t[size_t(Motion::kShuffleTwoFeet)] = slide(0.1f, 0.2f, 0.06f, 0.0f, 0.0f);
  t[size_t(Motion::kSkate)] = slide(0.35f, 0.7f, 0.12f, 0.0f, 0.0f);
  t[size_t(Motion::kMoonwalk)] = slide(-0.05f, 0.3f, 0.05f, 0.0f, 0.9f);
  t[size_t(Motion::kStand)] = {{B::kTotal, 1.0f, P::kStance, kNeutral}};
  t[size_t(Motion::kUnknown)] = {{B::kTotal, 1.0f, P::kStance, kNeutral}};
  return t;
}

}  // namespace

std::span<const Stage> stage_table(Motion motion) {
  static const std::vector<std::vector<Stage>> tables = build();
  return tables[size_t(motion)];
}

}  // namespace anima::doodle
