// The humanoid skeleton: 23 joints, a ground-level Root, then the body depth-first. Proportions of
// a 1.75 m adult (authoring_math.h, dims::). Rest pose: T-pose, identity local rotations.
#include <glm/gtc/matrix_transform.hpp>
#include <utility>

#include "anima/content/humanoid.h"
#include "authoring_math.h"

namespace anima::content {

glm::quat rotation_from_axes(const glm::vec3& local_axis, const glm::vec3& local_side,
                             const glm::vec3& world_axis, const glm::vec3& world_side) {
  auto frame = [](const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 x = glm::normalize(a);
    glm::vec3 y = b - x * glm::dot(b, x);
    if (glm::dot(y, y) < 1e-12f) {
      // Side parallel to the axis: any perpendicular keeps the result defined.
      y = std::fabs(x.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
      y -= x * glm::dot(y, x);
    }
    y = glm::normalize(y);
    return glm::mat3(x, y, glm::cross(x, y));
  };
  const glm::mat3 l = frame(local_axis, local_side);
  const glm::mat3 w = frame(world_axis, world_side);
  return glm::normalize(glm::quat_cast(w * glm::transpose(l)));
}

glm::vec3 humanoid_heel_point() { return {0.0f, -dims::kAnkleHeight, -dims::kHeelBack}; }

Skeleton humanoid_skeleton() {
  using namespace dims;
  struct JointDef {
    const char* name;
    int parent;
    glm::vec3 offset;
  };
  // Left limbs sit at +X; the right side is generated as their mirror image.
  const JointDef body[] = {
      {"Root", -1, {0, 0, 0}},
      {"Hips", kRoot, {0, kHipsHeight, 0}},
      {"Spine", kHips, {0, kSpineLen, 0}},
      {"Chest", kSpine, {0, kChestLen, 0}},
      {"UpperChest", kChest, {0, kUpperChestLen, 0}},
      {"Neck", kUpperChest, {0, kNeckLen, 0}},
      {"Head", kNeck, {0, kHeadLen, 0}},
  };
  std::vector<std::string> names;
  std::vector<int16_t> parents;
  std::vector<Transform> rest;
  auto add = [&](std::string name, int parent, glm::vec3 offset) {
    names.push_back(std::move(name));
    parents.push_back(static_cast<int16_t>(parent));
    Transform t;
    t.translation = offset;
    rest.push_back(t);
  };
  for (const JointDef& j : body) add(j.name, j.parent, j.offset);
  for (int side = 0; side < 2; ++side) {
    const float s = side_sign(side);
    const std::string p = side == kLeft ? "Left" : "Right";
    const int shoulder = static_cast<int>(names.size());
    add(p + "Shoulder", kUpperChest, {s * kClavicleOut, kClavicleUp, 0});
    add(p + "UpperArm", shoulder, {s * kClavicleLen, 0, 0});
    add(p + "LowerArm", shoulder + 1, {s * kUpperArmLen, 0, 0});
    add(p + "Hand", shoulder + 2, {s * kForearmLen, 0, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const float s = side_sign(side);
    const std::string p = side == kLeft ? "Left" : "Right";
    const int hip = static_cast<int>(names.size());
    add(p + "UpperLeg", kHips, {s * kHipWidth, -kHipDrop, 0});
    add(p + "LowerLeg", hip, {0, -kThigh, 0});
    add(p + "Foot", hip + 1, {0, -kShin, 0});
    add(p + "Toe", hip + 2, {0, kBallHeight - kAnkleHeight, kBallForward});
  }
  // The tables above are fixed and valid; create() only re-checks them.
  return std::move(Skeleton::create(std::move(names), std::move(parents), std::move(rest)))
      .value();
}

}  // namespace anima::content
