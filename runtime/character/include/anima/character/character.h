// Character: one animated instance of a CharacterModel, stepped once per frame from a Task.
//
// update(dt, task) is a thin wrapper over the stages of frame.h: the method advances the local
// pose, the optional constraint edits it, the root displacement is integrated into the world
// position and yaw, and forward kinematics writes model-space matrices (the heading frame: joint
// matrices relative to the character's ground position and yaw). It returns the first stage's
// error, if any; a failed update leaves the previous pose, matrices and root in place. After
// construction nothing allocates: update(), pose access and the output functions only write into
// buffers sized once. Same model, method, start state and task sequence give bit-identical poses.
//
// Instances share their model read-only, so distinct characters may update on different threads
// (batch.h). Outputs in the engine's joint order go through a JointMap (joint_map.h).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/character/frame.h"
#include "anima/character/joint_map.h"
#include "anima/character/method.h"
#include "anima/character/steering.h"
#include "anima/character/task.h"
#include "anima/core/transform.h"

namespace anima {

class Character {
 public:
  // Uses the clip-selection method with default parameters.
  explicit Character(const CharacterModel& model);
  // A null method means clip selection.
  Character(const CharacterModel& model, std::unique_ptr<MotionMethod> method);

  // Swaps the method between frames; the new method is reset(). A null pointer is ignored.
  void set_method(std::unique_ptr<MotionMethod> method);
  MotionMethod& method() { return *method_; }
  const MotionMethod& method() const { return *method_; }
  // The constraints stage (not owned; must outlive its use; null: none).
  void set_constraint(PoseConstraint* constraint) { constraint_ = constraint; }

  FrameStatus update(float dt, const Task& task);
  // The usual input: a Task of the steering's HeadingTask and StrikeTask.
  FrameStatus update(float dt, const Steering& steering);
  // Places the character without animating (spawning, collision push-out). Non-finite values
  // are ignored.
  void set_root(glm::vec2 position, float yaw);

  const CharacterModel& model() const { return *model_; }
  glm::vec2 position() const { return root_.position; }  // world x, z
  float yaw() const { return root_.yaw; }
  const RootState& root() const { return root_; }
  // World matrix of the heading frame (translation on the ground, rotation about +Y).
  glm::mat4 world_matrix() const;
  // Speed of the last successful update, m/s (0 before the first).
  float speed() const { return speed_; }

  std::span<const Transform> local_pose() const { return local_; }
  std::span<const glm::mat4> model_matrices() const { return model_space_; }
  // out[i] = model_matrices()[i] * inverse_bind[i]; both spans sized joint count.
  FrameStatus skinning_matrices(std::span<const glm::mat4> inverse_bind,
                                std::span<glm::mat4> out) const;

  // The same outputs in an engine's joint order (map made for this model's skeleton; out sized
  // map.engine_joint_count(); engine joints the skeleton lacks are left untouched). The engine's
  // inverse binds are in its own order.
  FrameStatus local_pose_to(const JointMap& map, std::span<Transform> out) const;
  FrameStatus model_matrices_to(const JointMap& map, std::span<glm::mat4> out) const;
  FrameStatus skinning_matrices_to(const JointMap& map, std::span<const glm::mat4> engine_inverse_bind,
                                   std::span<glm::mat4> out) const;

 private:
  const CharacterModel* model_;
  std::unique_ptr<MotionMethod> method_;
  PoseConstraint* constraint_ = nullptr;
  RootState root_;
  float speed_ = 0.0f;
  std::vector<Transform> local_, scratch_;
  std::vector<glm::mat4> model_space_;
};

}  // namespace anima
