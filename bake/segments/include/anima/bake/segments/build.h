// Segment database builds (Hsu, Gentry, Popovic 2004, Section 3; docs/segments.md): paired
// control / target segments from synchronized clips, cut at footplants (walks), at an explicit
// cut list, or every two beats (dances); complete-linkage clustering with a distance threshold;
// per-frame annotations; the SEGD encoder and the database pack (SKEL + CLIP + SEGD).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/result.h"
#include "anima/core/sections.h"
#include "anima/core/skeleton.h"
#include "anima/segments/database.h"

namespace anima::bake::segments {

namespace as = anima::segments;

// The joints the clouds are made of, found by name (CMU "LeftUpLeg"/"LeftHand"/"LeftFoot",
// Daz "lThigh"/"lHand"/"lFoot", the default humanoid's names, ...).
struct EffectorJoints {
  int left_hip = -1, right_hip = -1;
  int left_hand = -1, right_hand = -1;
  int left_foot = -1, right_foot = -1;
  // The target / leader cloud order: left hand, right hand, left foot, right foot.
  std::vector<int> effectors() const { return {left_hand, right_hand, left_foot, right_foot}; }
};
Result<EffectorJoints> find_effector_joints(const Skeleton& skeleton);

// World positions of `joints` in every frame of `clip` (root joint in world space): frames *
// joints.size() * 3 floats. A clip with a root track is placed by it.
std::vector<float> joint_track(const Skeleton& skeleton, const Clip& clip, std::span<const int> joints);
// Walk control from a (left hip, right hip) track: both points on the floor, pulled or pushed
// about their midpoint to `separation` metres apart.
std::vector<float> hips_control(std::span<const float> hips, float separation);

struct ContactOptions {
  float height = 0.06f;  // metres above the foot's lowest point in the clip
  float speed = 0.35f;   // metres per second, horizontal
  int min_frames = 3;    // shorter contact runs are dropped
};
// Per-frame kLeftFootContact / kRightFootContact bits from the (left foot, right foot) track.
std::vector<uint8_t> foot_contacts(std::span<const float> feet, float rate, const ContactOptions& o = {});
// The frames where a foot's contact begins (a footplant), in order.
std::vector<int> footplant_cuts(std::span<const uint8_t> contacts);

// Two-beat cuts from a tempo: offset + k * 2 * 60 / bpm seconds, as frames at `rate`.
std::vector<int> beat_cuts(float bpm, float offset_seconds, int frames, float rate);
struct Tempo {
  float bpm = 0.0f;
  float offset = 0.0f;  // seconds of the first beat
};
// Tempo from the motion: the dancers' summed foot speed repeats every four beats (both feet step
// once per two beats in salsa / swing basics); its autocorrelation peak between 1 and 3 s gives
// the four-beat period, and the phase of least foot speed the beat offset. `feet` holds any number
// of foot tracks (frames * points * 3).
Tempo detect_tempo(std::span<const float> feet, int points, float rate);

// Complete-linkage agglomerative clustering: repeatedly merges the two clusters whose farthest
// members are closest, while that distance stays <= threshold; with target_count > 0 it instead
// merges until exactly target_count clusters remain (whatever the distance). `distance` is a
// symmetric n x n matrix. Returns each item's cluster, clusters numbered by first member.
std::vector<int> complete_linkage(std::span<const float> distance, int n, float threshold,
                                  int target_count = 0);

struct BuildOptions {
  float rate = 30.0f;             // database rate (clips are resampled to it)
  float hip_separation = 0.2f;    // walk control: normalised hip distance, metres
  float cluster_threshold = 0.0f; // mean squared metres per frame; 0 keeps every instance
  int max_segments = 0;           // > 0: cluster to exactly this many segments instead
  float min_seconds = 0.2f, max_seconds = 1.6f;  // instances outside are dropped
  float handhold_distance = 0.15f;  // metres between a leader and a follower hand
  bool mirror = false;            // add every example mirrored left / right
  ContactOptions contacts;
};

struct WalkExample {
  Clip clip;               // skeletal clip, root in world space
  std::vector<int> cuts;   // explicit cut frames at options.rate; empty: footplants
};
struct DanceExample {
  Clip leader, follower;   // synchronized, same frame count
  Tempo tempo;             // bpm 0: detected
};

struct BuiltDatabase {
  as::SegmentDatabase db;
  ClipSet clips;
  std::vector<int> cluster_of;      // per raw instance
  std::vector<std::string> notes;   // one line per example (cuts, detected tempo)
};

Result<BuiltDatabase> build_walk_database(const Skeleton& skeleton, std::vector<WalkExample> examples,
                                          const std::string& name, const BuildOptions& options);
Result<BuiltDatabase> build_dance_database(const Skeleton& leader, const Skeleton& follower,
                                           std::vector<DanceExample> examples,
                                           const std::string& name, const BuildOptions& options);

// The dance step kind stored as each segment's label: 0 step, 1 turn left, 2 turn right (the
// follower's heading changes by more than 90 degrees over the segment), plus 3 when the partners'
// hips are more than `open_distance` apart on average (open stance).
uint32_t dance_step_kind(std::span<const float> follower_hips, std::span<const float> leader_hips,
                         std::span<const float> follower_heading, float open_distance = 0.75f);
// Heading (yaw) of the root joint per frame.
std::vector<float> root_headings(const Clip& clip);

// The walk control or the dance control of a whole clip, as the database builds it.
std::vector<float> walk_control(const Skeleton& skeleton, const Clip& clip, float separation);
std::vector<float> leader_control(const Skeleton& skeleton, const Clip& clip);

// A clip resampled to `rate`, without its first `trim` source frames (CMU's T-pose frame).
Clip prepare_clip(const Clip& clip, float rate, int trim = 0);

std::vector<std::byte> encode_segment_database(const as::SegmentDatabase& db);
// SKEL `name` (the skeleton), CLIP `name` (the source clips) and SEGD `name`; with `demo`, also
// CLIP `name_demo` (control clips to try the database on, e.g. a held-out dance leader for the
// game's dance mode; they must animate a skeleton with the same joint count).
Result<std::vector<std::byte>> database_pack(const Skeleton& skeleton, const BuiltDatabase& built,
                                             const std::vector<Clip>* demo = nullptr);

}  // namespace anima::bake::segments

namespace anima::bake::segments {

// A clip with a root track turned into one whose root joint moves in world space, sampled at the
// clip's rate for `seconds` (a looping clip keeps cycling, its travel composed).
Clip bake_root_motion(const Clip& clip, float seconds);

// The walk database built from the default humanoid's authored walks (walk and the gentle and
// sharp turns both ways, each unrolled to `seconds`), cut at footplants: what `anima-bake
// interpret --path` uses without --db. `skeleton` receives the humanoid skeleton.
Result<BuiltDatabase> default_walk_database(const Skeleton& humanoid,
                                            std::span<const Clip> humanoid_clips,
                                            const BuildOptions& options, float seconds = 6.0f);

}  // namespace anima::bake::segments
