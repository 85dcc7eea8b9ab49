// Training data for the latent model: clips to pose vectors Y, velocity vectors Ẏ and clip
// boundaries (Levine et al. 2012 §4.1; layout in anima/latent/pose_vector.h).
//
// Each clip is resampled to `sample_rate`, gets its root motion extracted (horizontal position
// and yaw into the root track), and optionally a mirrored copy (clip_mirror through the
// skeleton's left/right map). Quaternions are put on the hemisphere of the skeleton's rest
// rotation at each clip's first frame and kept sign-continuous inside the clip. One velocity row
// per consecutive frame pair inside a clip: no pair crosses a clip boundary. Rejected: no clips,
// a clip for another joint count, more than max_frames frames in all (the training cost is
// O(N³) per iteration and its memory O(N²)).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake::latent {

struct DatasetOptions {
  bool mirror = false;
  float sample_rate = 30.0f;
  int max_frames = 4000;
};

struct DatasetClip {
  std::string name;  // the source clip's name; mirrored copies add "~mirror"
  int start = 0;
  int count = 0;
  bool mirrored = false;
};

struct Dataset {
  int joint_count = 0;
  float sample_rate = 30.0f;
  int frame_count = 0;
  int pose_dim = 0;
  int velocity_dim = 0;
  std::vector<double> pose;      // frame_count x pose_dim, row-major, not centred
  std::vector<double> velocity;  // (frame_count - clips) x velocity_dim, clip order
  std::vector<DatasetClip> clips;
};

Result<Dataset> build_dataset(const Skeleton& skeleton, std::span<const Clip> clips,
                              const DatasetOptions& options = {});

}  // namespace anima::bake::latent
