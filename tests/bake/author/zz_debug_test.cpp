#include <cstdio>
#include "author_test_util.h"
namespace anima {
TEST_CASE("zz debug") {
  const Clip& clip = test::humanoid_clip("walk");
  const test::WorldClip w = test::world_clip(clip);
  for (int f = 10; f < 24; ++f) {
    const glm::quat q = clip.frame(f)[content::kRightLowerLeg].rotation;
    const glm::vec3 heel = transform_point(w.at(f, content::kRightFoot), content::humanoid_heel_point());
    const glm::vec3 ankle = w.pos(f, content::kRightFoot), hip = w.pos(f, content::kRightUpperLeg);
    std::printf("f%2d knee %.2f dist %.4f heel %.3f %.3f %.3f ankle %.3f %.3f hips %.3f\n", f, 2*std::atan2(q.x,q.w)*57.3f, glm::length(ankle-hip), heel.x, heel.y, heel.z, ankle.y, ankle.z, w.pos(f, content::kHips).y);
  }
}
}
