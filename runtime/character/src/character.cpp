#include "anima/character/character.h"

#include <algorithm>
#include <cmath>

#include "anima/core/pose.h"

namespace anima {

Character::Character(const CharacterModel& model) : Character(model, make_clip_selection(model)) {}

Character::Character(const CharacterModel& model, std::unique_ptr<MotionMethod> method)
    : model_(&model), method_(std::move(method)) {
  if (!method_) method_ = make_clip_selection(model);
  const size_t n = static_cast<size_t>(model.skeleton().joint_count());
  const auto rest = model.skeleton().rest_pose();
  local_.assign(rest.begin(), rest.end());
  scratch_.resize(n);
  model_space_.resize(n);
  fk_matrices(model.skeleton(), local_, model_space_);
}

void Character::set_method(std::unique_ptr<MotionMethod> method) {
  if (!method) return;
  method_ = std::move(method);
  method_->reset();
}

void Character::set_root(glm::vec2 position, float yaw) {
  if (std::isfinite(position.x) && std::isfinite(position.y)) root_.position = position;
  if (std::isfinite(yaw)) root_.yaw = wrap_angle(yaw);
}

FrameStatus Character::update(float dt, const Task& task) {
  // The stages write into scratch_ and a copy of the root; the character's visible state changes
  // only when every stage succeeded.
  RootDelta delta;
  if (FrameStatus s = stage_advance(*method_, dt, task, root_, scratch_, delta); !s) return s;
  RootState root = root_;
  float speed = 0.0f;
  if (FrameStatus s = stage_integrate_root(delta, std::clamp(dt, 0.0f, kMaxFrameStep), root, speed); !s) {
    return s;
  }
  // Constraints see the root the pose will be shown at (world-space locks and obstacles).
  if (FrameStatus s = stage_constraints(constraint_, dt, task, root, scratch_); !s) return s;
  // Forward kinematics: the stage's checks hold by construction here (buffers sized at
  // construction, the pose checked finite by the two stages above), so it is called unchecked.
  fk_matrices(model_->skeleton(), scratch_, model_space_);
  local_.swap(scratch_);
  root_ = root;
  speed_ = speed;
  return {};
}

FrameStatus Character::update(float dt, const Steering& steering) {
  const HeadingTask heading = steering.heading_task();
  const StrikeTask strike = steering.strike_task();
  return update(dt, Task(heading, strike));
}

glm::mat4 Character::world_matrix() const {
  glm::mat4 m = glm::mat4_cast(quat_from_yaw(root_.yaw));
  m[3] = glm::vec4(root_.position.x, 0.0f, root_.position.y, 1.0f);
  return m;
}

FrameStatus Character::skinning_matrices(std::span<const glm::mat4> inverse_bind,
                                         std::span<glm::mat4> out) const {
  return stage_skinning(model_space_, inverse_bind, out);
}

namespace {
FrameStatus map_size_error(const char* stage) {
  return {FrameError::kSpanSize, stage, "the joint map is for another skeleton or out has the wrong size"};
}
}  // namespace

FrameStatus Character::local_pose_to(const JointMap& map, std::span<Transform> out) const {
  return map.apply(std::span<const Transform>(local_), out) ? FrameStatus{}
                                                            : map_size_error("output (local)");
}

FrameStatus Character::model_matrices_to(const JointMap& map, std::span<glm::mat4> out) const {
  return map.apply(std::span<const glm::mat4>(model_space_), out) ? FrameStatus{}
                                                                  : map_size_error("output (model)");
}

FrameStatus Character::skinning_matrices_to(const JointMap& map,
                                            std::span<const glm::mat4> engine_inverse_bind,
                                            std::span<glm::mat4> out) const {
  if (map.skeleton_joint_count() != static_cast<int>(model_space_.size()) ||
      engine_inverse_bind.size() != out.size() ||
      out.size() != static_cast<size_t>(map.engine_joint_count())) {
    return map_size_error("output (skinning)");
  }
  const auto src = map.source();
  for (size_t e = 0; e < out.size(); ++e) {
    if (src[e] >= 0) out[e] = model_space_[static_cast<size_t>(src[e])] * engine_inverse_bind[e];
  }
  return {};
}

}  // namespace anima
