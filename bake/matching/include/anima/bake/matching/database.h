// Building the motion-matching feature database (the MTCH section, anima/matching/database.h)
// from the clips of a pack, and its encoder.
//
// Per searchable frame of each chosen clip, in the clip's heading frame at that frame: foot
// positions (FK), foot and hip velocities (world-space central differences over one frame, rotated
// into the frame), and the root's future ground position and facing direction at the three
// horizons (clip_sample_root, so a looping clip's future continues into its next cycle and a
// non-looping one stops at its end). Each block is normalised by its mean and one scale (the mean
// standard deviation of its dimensions) and weighted. A looping clip contributes every frame but
// the last (which repeats the first); a non-looping clip all but its last `end_margin` frames, so
// playback from any entry has somewhere to go. Contacts: a foot below `contact_height` above the
// data's ground (its 5th percentile of foot heights) moving slower than `contact_speed`.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "anima/bake/pack_writer.h"
#include "anima/character/character_model.h"
#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"
#include "anima/matching/database.h"

namespace anima::bake::matching {

struct MatchBuildOptions {
  std::string left_foot = "LeftFoot", right_foot = "RightFoot", hip = "Hips";
  std::array<float, anima::matching::kTrajectorySamples> horizons{{1.0f / 3.0f, 2.0f / 3.0f, 1.0f}};
  // foot positions, foot velocities, hip velocity, trajectory positions, trajectory directions
  std::array<float, anima::matching::kBlockCount> weights{{0.75f, 1.0f, 1.0f, 2.0f, 1.5f}};
  int end_margin = 10;           // frames dropped from the end of a non-looping clip
  float contact_height = 0.05f;  // m above the ground
  float contact_speed = 0.4f;    // m/s
};

// `clips` are the clips to index (all of one clip set `clip_set` animating `skeleton`, sampled at
// one rate). Refuses: no clips, different rates or joint counts, a foot or hip joint the skeleton
// lacks, a clip too short to leave one entry, non-finite features.
Result<anima::matching::MatchDatabaseDesc> build_match_database(
    const Skeleton& skeleton, const std::string& skeleton_name, const std::string& clip_set,
    std::span<const Clip> clips, const MatchBuildOptions& options = {});

// The clips `anima-bake match-db` indexes by default (and the game builds a database from when no
// MTCH section is loaded): those bound to the idle, walk* and run* roles, as model clip indices in
// role order; empty when the model binds none of them.
std::vector<int> default_match_clips(const CharacterModel& model);

std::vector<std::byte> encode_match_database(const anima::matching::MatchDatabaseDesc& desc);
// Adds MTCH section `name`; refuses what MatchDatabase::create refuses and strings the payload
// reader would refuse.
Result<void> add_match_database(PackWriter& writer, std::string name,
                                const anima::matching::MatchDatabaseDesc& desc);

}  // namespace anima::bake::matching
