#include "anima/character/character.h"

#include <algorithm>
#include <cmath>

#include "anima/core/pose.h"

namespace anima {

float wrap_angle(float radians) {
  constexpr float kPi = 3.14159265358979f;
  constexpr float kTwoPi = 2.0f * kPi;
  if (!std::isfinite(radians)) return 0.0f;
  float r = std::fmod(radians + kPi, kTwoPi);
  if (r < 0.0f) r += kTwoPi;
  return r - kPi == -kPi ? kPi : r - kPi;
}

Character::Character(const CharacterModel& model) : Character(model, make_clip_selection(model)) {}

Character::Character(const CharacterModel& model, std::unique_ptr<Locomotion> locomotion)
    : model_(&model), locomotion_(std::move(locomotion)) {
  if (!locomotion_) locomotion_ = make_clip_selection(model);
  const size_t n = static_cast<size_t>(model.skeleton().joint_count());
  local_.resize(n);
  model_space_.resize(n);
  evaluate_rest();
}

void Character::evaluate_rest() {
  const auto rest = model_->skeleton().rest_pose();
  std::copy(rest.begin(), rest.end(), local_.begin());
  fk_matrices(model_->skeleton(), local_, model_space_);
}

void Character::set_locomotion(std::unique_ptr<Locomotion> locomotion) {
  if (!locomotion) return;
  locomotion_ = std::move(locomotion);
  locomotion_->reset();
}

void Character::set_root(glm::vec2 position, float yaw) {
  if (std::isfinite(position.x) && std::isfinite(position.y)) root_.position = position;
  if (std::isfinite(yaw)) root_.yaw = wrap_angle(yaw);
}

void Character::update(float dt, const Steering& steering) {
  dt = std::isfinite(dt) ? std::clamp(dt, 0.0f, 0.25f) : 0.0f;
  RootDelta delta;
  locomotion_->advance(dt, steering, root_, local_, delta);
  // The delta lives in the heading frame at the step's start: rotate it into world axes.
  const float c = std::cos(root_.yaw), s = std::sin(root_.yaw);
  const glm::vec2 world(c * delta.translation.x + s * delta.translation.y,
                        -s * delta.translation.x + c * delta.translation.y);
  root_.position += world;
  root_.yaw = wrap_angle(root_.yaw + delta.yaw);
  speed_ = dt > 0.0f ? glm::length(world) / dt : 0.0f;
  fk_matrices(model_->skeleton(), local_, model_space_);
}

glm::mat4 Character::world_matrix() const {
  glm::mat4 m = glm::mat4_cast(quat_from_yaw(root_.yaw));
  m[3] = glm::vec4(root_.position.x, 0.0f, root_.position.y, 1.0f);
  return m;
}

void Character::skinning_matrices(std::span<const glm::mat4> inverse_bind,
                                  std::span<glm::mat4> out) const {
  if (inverse_bind.size() != model_space_.size() || out.size() != model_space_.size()) return;
  anima::skinning_matrices(model_space_, inverse_bind, out);
}

}  // namespace anima
