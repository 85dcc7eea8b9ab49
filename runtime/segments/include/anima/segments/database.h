// Segment database (SEGD): paired control / target segments for example-based control
// (Hsu, Gentry, Popovic 2004; docs/segments.md).
//
// Each segment is one semantic instance of the mapping (a step of a walk, two beats of a dance):
// its control point cloud (what the input is compared with), its target point cloud (what the
// output continuity is measured on), per-frame annotations, and a reference to the frames of a
// source skeletal clip in the CLIP section `clip_set` of the same pack, which assembly stretches,
// places and concatenates. All clouds are frame-major, points x 3 floats, in the source clip's
// world space, at the database rate `sample_rate`.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/section_registry.h"

namespace anima::segments {

inline constexpr uint32_t kSectionSegments = fourcc("SEGD");
inline constexpr uint16_t kSegmentsSectionVersion = 1;
inline constexpr int kMaxPoints = 8;          // per cloud (4 end effectors in both applications)
inline constexpr uint32_t kMaxSegments = 1 << 16;
inline constexpr uint32_t kMaxSegmentFrames = 1 << 12;

// What the control cloud is.
enum class ControlKind : uint32_t {
  kWalkHips = 0,         // left and right hip projected on the floor, separation normalised
  kLeaderEffectors = 1,  // a dance leader's hands and feet (3D)
};

// Per-frame annotation bits.
enum Annotation : uint8_t {
  kLeftFootContact = 1,
  kRightFootContact = 2,
  kHandhold = 4,
};

struct Segment {
  uint32_t clip = 0;     // index into the clip set
  uint32_t start = 0;    // first source frame
  uint32_t frames = 0;   // frame count n >= 2 (duration (n - 1) / sample_rate)
  uint32_t members = 1;  // raw instances this cluster representative stands for
  uint32_t label = 0;    // a step kind (docs/segments.md); not used by the solver
  std::vector<float> control;        // frames * control_points * 3
  std::vector<float> target;         // frames * target_points * 3
  std::vector<uint8_t> annotations;  // frames
};

struct SegmentDatabase {
  ControlKind kind = ControlKind::kWalkHips;
  std::string clip_set;  // CLIP section holding the source clips
  float sample_rate = 30.0f;
  int control_points = 2;
  int target_points = 4;
  float hip_separation = 0.0f;     // kWalkHips: the normalised hip distance, metres
  float cluster_threshold = 0.0f;  // the complete-linkage threshold used (mean squared metres)
  uint32_t raw_instances = 0;      // instances before clustering
  std::vector<Segment> segments;
};

// Checks counts, sizes and finiteness (what the decoder and the bake encoder both enforce).
Result<void> check_segment_database(const SegmentDatabase& db);

Result<SegmentDatabase> decode_segment_database(const PackSection& section);
// The first SEGD section, or the one named `name`; checks that the pack's CLIP section it names
// exists and that every segment's frames lie inside its clip.
Result<SegmentDatabase> read_segment_database(const Pack& pack, std::string_view name = {});

// SEGD v1.
std::span<const SectionKind> section_kinds();

}  // namespace anima::segments
