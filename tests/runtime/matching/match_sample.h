// A hand-made MTCH description over the sample content of tests/bake/pack/sample_content.h
// (skeleton 'mannequin', clip set 'moves', clip 'walk' of 5 frames): every value exactly
// representable, so its bytes are stable (the golden file pack_v1_mtch_v1.anpk.hex).
#pragma once

#include "anima/matching/database.h"

namespace anima::test {

inline matching::MatchDatabaseDesc sample_match_desc() {
  matching::MatchDatabaseDesc d;
  d.skeleton = "mannequin";
  d.clip_set = "moves";
  d.left_foot = "LeftLeg";
  d.right_foot = "RightLeg";
  d.hip = "hips";
  d.sample_rate = 30.0f;
  d.horizons = {0.25f, 0.5f, 1.0f};
  d.weights = {0.75f, 1.0f, 1.0f, 1.0f, 1.5f};
  d.ranges = {{"walk", 0, 3, false}};
  d.mean.assign(matching::kFeatureCount, 0.0f);
  d.scale.assign(matching::kFeatureCount, 1.0f);
  for (int k = 0; k < matching::kFeatureCount; ++k) {
    d.mean[static_cast<size_t>(k)] = 0.125f * static_cast<float>(k % 5);
    d.scale[static_cast<size_t>(k)] = 0.5f + 0.25f * static_cast<float>(k % 3);
  }
  for (int e = 0; e < 3; ++e) {
    for (int k = 0; k < matching::kFeatureCount; ++k) {
      d.features.push_back(0.25f * static_cast<float>((e * 7 + k) % 9) - 1.0f);
    }
  }
  d.contacts = {3, 1, 2};
  return d;
}

}  // namespace anima::test
