// Motion-matching feature database: the MTCH section as the runtime reads it, and its search.
//
// One entry per searchable clip frame. Each entry is a fixed vector of kFeatureCount floats in
// the character's heading frame at that frame (x left, y up, z forward; metres, m/s):
//   block 0  foot positions        left foot xyz, right foot xyz (model space)            6
//   block 1  foot velocities       left, right (world velocity rotated into the frame)    6
//   block 2  hip velocity          the root joint's velocity                               3
//   block 3  trajectory positions  root ground position (x, z) at the three horizons       6
//   block 4  trajectory directions facing direction (x, z) at the three horizons           6
// Stored normalised and weighted: stored = (raw - mean) / scale * weight, with one scale per block
// (the mean over the block's dimensions of their standard deviations, Holden's choice) so that no
// block dominates by its units, then the block's weight. A query is normalised the same way
// (normalize_features) and the best entry minimises the squared Euclidean distance.
//
// Search (MatchDatabase::search): brute force over all entries, or an acceleration structure of
// axis-aligned bounding boxes over consecutive entries at two levels (kLargeBox and kSmallBox
// entries), skipped when the box's distance to the query already exceeds the best cost so far,
// and a per-entry early out. Both modes visit entries in the same order and keep the first strict
// minimum, so they return the same entry and cost bit for bit (tested).
//
// Layout of MTCH v1 (little-endian, PayloadReader encoding; docs/matching.md):
//   string skeleton, string clip_set, string left_foot, string right_foot, string hip
//   f32 sample_rate, f32 horizons[3] (s), f32 block_weights[5]
//   u32 feature_count (= kFeatureCount), u32 range_count, u32 entry_count
//   ranges: string clip, u32 first_frame, u32 count, u32 looping (0 or 1)
//   align; f32 mean[feature_count], f32 scale[feature_count]
//   f32 features[entry_count * feature_count]; u8 contacts[entry_count] (bit 0 left, bit 1 right)
//   align
// read_match_database checks every count against the section size before it allocates.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"
#include "anima/core/section_registry.h"

namespace anima::matching {

inline constexpr uint32_t kSectionMatchDatabase = fourcc("MTCH");
// Section versions are never reused. 1: first release.
inline constexpr uint16_t kMatchDatabaseSectionVersion = 1;

inline constexpr int kTrajectorySamples = 3;
inline constexpr int kBlockCount = 5;
inline constexpr int kFeatureCount = 27;
inline constexpr int kMaxEntries = 1 << 22;
inline constexpr int kSmallBox = 16;  // entries per small bounding box
inline constexpr int kLargeBox = 64;  // entries per large bounding box

enum class Block : int {
  kFootPositions,
  kFootVelocities,
  kHipVelocity,
  kTrajectoryPositions,
  kTrajectoryDirections
};
struct BlockLayout {
  const char* name;
  int first;
  int size;
};
inline constexpr std::array<BlockLayout, kBlockCount> kBlocks = {{
    {"foot positions", 0, 6},
    {"foot velocities", 6, 6},
    {"hip velocity", 12, 3},
    {"trajectory positions", 15, 6},
    {"trajectory directions", 21, 6},
}};
inline constexpr int kTrajectoryFirst = 15;  // trajectory features: [15, 27)

using Features = std::array<float, kFeatureCount>;

enum : uint8_t { kContactLeft = 1, kContactRight = 2 };

struct MatchRange {
  std::string clip;         // clip name in the clip set
  int32_t first_frame = 0;  // first clip frame of the range
  int32_t count = 0;        // entries (consecutive clip frames)
  bool looping = false;     // the clip loops: the range's successor of its last frame is its first
};

struct MatchDatabaseDesc {
  std::string skeleton;                    // SKEL section the features were computed on
  std::string clip_set;                    // CLIP section the ranges refer to
  std::string left_foot, right_foot, hip;  // joint names
  float sample_rate = 30.0f;
  std::array<float, kTrajectorySamples> horizons{{1.0f / 3.0f, 2.0f / 3.0f, 1.0f}};  // s
  std::array<float, kBlockCount> weights{{0.75f, 1.0f, 1.0f, 2.0f, 1.5f}};
  std::vector<MatchRange> ranges;  // entries in range order
  std::vector<float> mean, scale;  // kFeatureCount each
  std::vector<float> features;     // entry_count x kFeatureCount, normalised and weighted
  std::vector<uint8_t> contacts;   // entry_count
  int entry_count() const { return static_cast<int>(contacts.size()); }
};

enum class SearchMode : uint8_t { kAccelerated, kBruteForce };

struct SearchResult {
  int entry = -1;
  float cost = 0.0f;
};

class MatchDatabase {
 public:
  MatchDatabase() = default;
  // Checks every rule (sizes, finite values, positive scales and rate, non-negative weights,
  // ranges of at least one entry) and builds the bounding boxes.
  static Result<MatchDatabase> create(MatchDatabaseDesc desc);

  const MatchDatabaseDesc& desc() const { return desc_; }
  int entry_count() const { return desc_.entry_count(); }
  int range_count() const { return static_cast<int>(desc_.ranges.size()); }
  const MatchRange& range(int r) const { return desc_.ranges[static_cast<size_t>(r)]; }
  int range_start(int r) const { return range_start_[static_cast<size_t>(r)]; }  // first entry
  int range_of(int entry) const;                                                 // O(log ranges)
  std::span<const float> features(int entry) const {
    return {desc_.features.data() + static_cast<size_t>(entry) * kFeatureCount, kFeatureCount};
  }
  uint8_t contacts(int entry) const { return desc_.contacts[static_cast<size_t>(entry)]; }
  // Bytes held: features, contacts, boxes, names (what one database costs in memory).
  size_t memory_bytes() const;

  // Normalises raw features [first, last) in place: (raw - mean) / scale * weight.
  void normalize(std::span<float> features, int first = 0, int last = kFeatureCount) const;
  // Best entry for a normalised query (entry -1 for an empty database). Allocation-free.
  SearchResult search(std::span<const float, kFeatureCount> query,
                      SearchMode mode = SearchMode::kAccelerated) const;

 private:
  MatchDatabaseDesc desc_;
  std::vector<int> range_start_;
  std::vector<float> small_min_, small_max_, large_min_, large_max_;  // boxes x kFeatureCount
};

Result<MatchDatabase> read_match_database(const PackSection& section);
// The first MTCH section (or the one named `name`); an error when absent.
Result<MatchDatabase> read_match_database(const Pack& pack, std::string_view name = {});

// MTCH, for default_section_registry().
std::span<const SectionKind> section_kinds();

}  // namespace anima::matching
