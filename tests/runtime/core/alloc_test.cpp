// The core per-frame functions allocate nothing: clip sampling (looping and not, with a root
// track), root sampling and deltas, FK to transforms and matrices, model-to-local, skinning
// matrices and pose blending, called into buffers sized beforehand, as a game frame calls them.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#define ANIMA_ALLOC_COUNTER_DEFINE
#include "../../alloc_counter.h"
#include "anima/core/clip.h"
#include "anima/core/pose.h"
#include "core_test_util.h"

using namespace anima;
using anima::test::allocation_count;

TEST_CASE("per-frame core calls allocate nothing: clip_sample, FK, skinning, blending") {
  REQUIRE(anima::test::allocation_counter_works());
  const Skeleton s = test::symmetric_skeleton();
  const int j = s.joint_count();
  test::Rng rng(7);
  std::vector<Transform> frames;
  std::vector<RootSample> root;
  for (int f = 0; f < 40; ++f) {
    for (int k = 0; k < j; ++k) {
      Transform t = s.rest_pose()[size_t(k)];
      t.rotation = rng.small_quat(0.6f) * t.rotation;
      frames.push_back(t);
    }
    root.push_back({glm::vec2(0.0f, 0.05f * f), 0.01f * f});
  }
  const Clip once = test::make_clip("once", 30.0f, j, frames, root, false);
  const Clip loop = test::make_clip("loop", 30.0f, j, frames, root, true);
  const size_t n = static_cast<size_t>(j);
  std::vector<Transform> a(n), b(n), blend(n), model(n), local(n);
  std::vector<glm::mat4> mats(n), inverse_bind(n, glm::mat4(1.0f)), skin(n);
  for (size_t k = 0; k < n; ++k) inverse_bind[k][3] = glm::vec4(0.1f * float(k), -1.0f, 0.0f, 1.0f);
  float checksum = 0.0f;
  RootSample rs;
  RootDelta rd;
  const long before = allocation_count();
  for (int i = 0; i < 200; ++i) {
    const float t = 0.013f * i;  // past the end of the 1.3 s clips too
    clip_sample(once, t, a);
    clip_sample(loop, 1.7f * t, b);
    rs = clip_sample_root(loop, 1.7f * t);
    rd = clip_root_delta(loop, t, t + 1.0f / 60.0f);
    pose_blend(a, b, 0.3f, blend);
    fk_transforms(s, blend, model);
    fk_matrices(s, blend, mats);
    model_to_local(s, model, local);
    skinning_matrices(mats, inverse_bind, skin);
    checksum += model[size_t(j - 1)].translation.y + skin[0][3][1] + rd.translation.y + rs.yaw;
  }
  const long after = allocation_count();
  CHECK(after == before);
  // The calls did their work: finite results, model_to_local inverts FK, skinning multiplies.
  CHECK(std::isfinite(checksum));
  for (int k = 0; k < j; ++k) {
    CHECK(test::angle(local[size_t(k)].rotation, blend[size_t(k)].rotation) < 1e-4f);
    CHECK(test::distance(glm::vec3(skin[size_t(k)][3]), glm::vec3((mats[size_t(k)] * inverse_bind[size_t(k)])[3])) < 1e-6f);
  }
  CHECK(rd.translation.y > 0.0f);  // the root moves forward along its track
}
