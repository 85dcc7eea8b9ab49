// Character: one animated instance of a CharacterModel, stepped once per frame from a Steering.
//
// update(dt, steering) asks the locomotion method for the next local pose and root displacement,
// integrates the displacement into the world position and yaw, and runs forward kinematics into
// model-space matrices (the heading frame: joint matrices relative to the character's ground
// position and yaw). After construction nothing allocates: update(), pose access and
// skinning_matrices() only write into buffers sized once. Same model, method, start state and
// steering sequence give bit-identical poses. dt is clamped to [0, 0.25] s (a hitch must not
// teleport the character); non-finite steering values count as zero.
//
// Instances share their model read-only, so distinct characters may update on different threads.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/character/locomotion.h"
#include "anima/character/steering.h"
#include "anima/core/transform.h"

namespace anima {

class Character {
 public:
  // Uses the clip-selection method with default parameters.
  explicit Character(const CharacterModel& model);
  Character(const CharacterModel& model, std::unique_ptr<Locomotion> locomotion);

  // Swaps the method between frames; the new method is reset(). A null pointer is ignored.
  void set_locomotion(std::unique_ptr<Locomotion> locomotion);
  Locomotion& locomotion() { return *locomotion_; }
  const Locomotion& locomotion() const { return *locomotion_; }

  void update(float dt, const Steering& steering);
  // Places the character without animating (spawning, collision push-out).
  void set_root(glm::vec2 position, float yaw);

  const CharacterModel& model() const { return *model_; }
  glm::vec2 position() const { return root_.position; }  // world x, z
  float yaw() const { return root_.yaw; }
  const RootState& root() const { return root_; }
  // World matrix of the heading frame (translation on the ground, rotation about +Y).
  glm::mat4 world_matrix() const;
  // Speed of the last update, m/s (0 before the first).
  float speed() const { return speed_; }

  std::span<const Transform> local_pose() const { return local_; }
  std::span<const glm::mat4> model_matrices() const { return model_space_; }
  // out[i] = model_matrices()[i] * inverse_bind[i]; both spans sized joint count (else no-op).
  void skinning_matrices(std::span<const glm::mat4> inverse_bind, std::span<glm::mat4> out) const;

 private:
  void evaluate_rest();

  const CharacterModel* model_;
  std::unique_ptr<Locomotion> locomotion_;
  RootState root_;
  float speed_ = 0.0f;
  std::vector<Transform> local_;
  std::vector<glm::mat4> model_space_;
};

// Wraps an angle to (-pi, pi].
float wrap_angle(float radians);

}  // namespace anima
