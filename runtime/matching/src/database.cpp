// MTCH section: decoding, validation, normalisation and search (database.h).
#include "anima/matching/database.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "anima/core/payload.h"
#include "anima/core/sections.h"

namespace anima::matching {
namespace {

bool all_finite(std::span<const float> v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Boxes over consecutive entries of `size`: per box the per-feature min and max.
void build_boxes(const std::vector<float>& features, int entries, int size, std::vector<float>& lo,
                 std::vector<float>& hi) {
  const int boxes = (entries + size - 1) / size;
  lo.assign(static_cast<size_t>(boxes) * kFeatureCount, std::numeric_limits<float>::max());
  hi.assign(static_cast<size_t>(boxes) * kFeatureCount, std::numeric_limits<float>::lowest());
  for (int e = 0; e < entries; ++e) {
    const float* f = features.data() + static_cast<size_t>(e) * kFeatureCount;
    float* l = lo.data() + static_cast<size_t>(e / size) * kFeatureCount;
    float* h = hi.data() + static_cast<size_t>(e / size) * kFeatureCount;
    for (int k = 0; k < kFeatureCount; ++k) {
      l[k] = std::min(l[k], f[k]);
      h[k] = std::max(h[k], f[k]);
    }
  }
}

// Squared distance from q to the box, stopping once it reaches `best`.
inline float box_cost(const float* q, const float* lo, const float* hi, float best) {
  float c = 0.0f;
  for (int k = 0; k < kFeatureCount; ++k) {
    const float d = q[k] - std::clamp(q[k], lo[k], hi[k]);
    c += d * d;
    if (c >= best) break;
  }
  return c;
}

}  // namespace

Result<MatchDatabase> MatchDatabase::create(MatchDatabaseDesc d) {
  auto bad = [](const std::string& what) { return make_error("match database: " + what); };
  if (!(d.sample_rate > 0.0f && d.sample_rate <= 1000.0f))
    return bad("sample rate must be in (0, 1000]");
  for (float h : d.horizons) {
    if (!(h > 0.0f && h <= 10.0f)) return bad("trajectory horizons must be in (0, 10] s");
  }
  if (!(d.horizons[0] < d.horizons[1] && d.horizons[1] < d.horizons[2])) {
    return bad("trajectory horizons must increase");
  }
  for (float w : d.weights) {
    if (!(w >= 0.0f && w <= 1e6f)) return bad("block weights must be finite and >= 0");
  }
  if (d.left_foot.empty() || d.right_foot.empty() || d.hip.empty())
    return bad("joint names must not be empty");
  const int n = d.entry_count();
  if (n < 1 || n > kMaxEntries)
    return bad("entry count " + std::to_string(n) + " outside [1, 4194304]");
  if (d.features.size() != static_cast<size_t>(n) * kFeatureCount)
    return bad("feature array size does not match the entry count");
  if (d.mean.size() != kFeatureCount || d.scale.size() != kFeatureCount)
    return bad("mean and scale must hold 27 values each");
  if (!all_finite(d.features) || !all_finite(d.mean))
    return bad("features and mean must be finite");
  for (float s : d.scale) {
    if (!(s > 0.0f && std::isfinite(s))) return bad("feature scales must be finite and > 0");
  }
  if (d.ranges.empty()) return bad("no ranges");
  int64_t total = 0;
  for (const MatchRange& r : d.ranges) {
    if (r.clip.empty()) return bad("a range has no clip name");
    if (r.count < 1 || r.first_frame < 0)
      return bad("range of clip '" + r.clip + "' is empty or starts before frame 0");
    total += r.count;
  }
  if (total != n)
    return bad("ranges cover " + std::to_string(total) + " entries, the database holds " +
               std::to_string(n));
  for (uint8_t c : d.contacts) {
    if (c > 3) return bad("contact flags must be in [0, 3]");
  }
  MatchDatabase db;
  db.desc_ = std::move(d);
  int start = 0;
  for (const MatchRange& r : db.desc_.ranges) {
    db.range_start_.push_back(start);
    start += r.count;
  }
  build_boxes(db.desc_.features, n, kSmallBox, db.small_min_, db.small_max_);
  build_boxes(db.desc_.features, n, kLargeBox, db.large_min_, db.large_max_);
  return db;
}

int MatchDatabase::range_of(int entry) const {
  auto it = std::upper_bound(range_start_.begin(), range_start_.end(), entry);
  return static_cast<int>(it - range_start_.begin()) - 1;
}

size_t MatchDatabase::memory_bytes() const {
  size_t b = sizeof(*this);
  b += desc_.features.capacity() * sizeof(float) + desc_.contacts.capacity();
  b += (desc_.mean.capacity() + desc_.scale.capacity()) * sizeof(float);
  b += (small_min_.capacity() + small_max_.capacity() + large_min_.capacity() +
        large_max_.capacity()) *
       sizeof(float);
  b += range_start_.capacity() * sizeof(int);
  for (const MatchRange& r : desc_.ranges) b += sizeof(MatchRange) + r.clip.capacity();
  return b;
}

void MatchDatabase::normalize(std::span<float> f, int first, int last) const {
  for (const BlockLayout& block : kBlocks) {
    const float w = desc_.weights[static_cast<size_t>(&block - kBlocks.data())];
    for (int k = std::max(first, block.first); k < std::min(last, block.first + block.size); ++k) {
      if (static_cast<size_t>(k) >= f.size()) return;
      f[static_cast<size_t>(k)] = (f[static_cast<size_t>(k)] - desc_.mean[static_cast<size_t>(k)]) /
                                  desc_.scale[static_cast<size_t>(k)] * w;
    }
  }
}

SearchResult MatchDatabase::search(std::span<const float, kFeatureCount> query,
                                   SearchMode mode) const {
  const int n = entry_count();
  SearchResult best{-1, std::numeric_limits<float>::max()};
  const float* q = query.data();
  const float* features = desc_.features.data();
  auto scan = [&](int begin, int end) {
    for (int e = begin; e < end; ++e) {
      const float* f = features + static_cast<size_t>(e) * kFeatureCount;
      float c = 0.0f;
      int k = 0;
      for (; k < kFeatureCount; ++k) {
        const float d = q[k] - f[k];
        c += d * d;
        if (c >= best.cost) break;
      }
      if (k == kFeatureCount && c < best.cost) best = {e, c};
    }
  };
  if (mode == SearchMode::kBruteForce) {
    for (int e = 0; e < n; ++e) {
      const float* f = features + static_cast<size_t>(e) * kFeatureCount;
      float c = 0.0f;
      for (int k = 0; k < kFeatureCount; ++k) {
        const float d = q[k] - f[k];
        c += d * d;
      }
      if (c < best.cost) best = {e, c};
    }
    return best;
  }
  const int large = (n + kLargeBox - 1) / kLargeBox;
  for (int L = 0; L < large; ++L) {
    const size_t lo = static_cast<size_t>(L) * kFeatureCount;
    if (box_cost(q, &large_min_[lo], &large_max_[lo], best.cost) >= best.cost) continue;
    const int s_end = std::min((L + 1) * kLargeBox, n);
    for (int s = L * kLargeBox; s < s_end; s += kSmallBox) {
      const size_t so = static_cast<size_t>(s / kSmallBox) * kFeatureCount;
      if (box_cost(q, &small_min_[so], &small_max_[so], best.cost) >= best.cost) continue;
      scan(s, std::min(s + kSmallBox, n));
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------- section

Result<MatchDatabase> read_match_database(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionMatchDatabase, kMatchDatabaseSectionVersion);
      !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  MatchDatabaseDesc d;
  uint32_t features = 0, ranges = 0, entries = 0;
  if (!r.string(d.skeleton, "skeleton name") || !r.string(d.clip_set, "clip set name") ||
      !r.string(d.left_foot, "left foot joint") || !r.string(d.right_foot, "right foot joint") ||
      !r.string(d.hip, "hip joint") || !r.f32(d.sample_rate, "sample rate")) {
    return r.error();
  }
  for (float& h : d.horizons) {
    if (!r.f32(h, "trajectory horizon")) return r.error();
  }
  for (float& w : d.weights) {
    if (!r.f32(w, "block weight")) return r.error();
  }
  if (!r.u32_in(features, kFeatureCount, kFeatureCount, "feature count") ||
      !r.u32_in(ranges, 1, 65535, "range count") ||
      !r.u32_in(entries, 1, kMaxEntries, "entry count")) {
    return r.error();
  }
  // A range record is at least 16 bytes (empty name, three u32).
  if (!r.fits(ranges, 16, "range")) return r.error();
  d.ranges.resize(ranges);
  for (MatchRange& m : d.ranges) {
    uint32_t first = 0, count = 0, looping = 0;
    if (!r.string(m.clip, "range clip name") ||
        !r.u32_in(first, 0, Clip::kMaxFrames, "range first frame") ||
        !r.u32_in(count, 1, kMaxEntries, "range entry count") ||
        !r.u32_in(looping, 0, 1, "range looping flag")) {
      return r.error();
    }
    m.first_frame = static_cast<int32_t>(first);
    m.count = static_cast<int32_t>(count);
    m.looping = looping != 0;
  }
  std::vector<uint8_t> contacts;
  if (!r.align() || !r.f32s(d.mean, kFeatureCount, "feature mean") ||
      !r.f32s(d.scale, kFeatureCount, "feature scale") ||
      !r.f32s(d.features, uint64_t(entries) * kFeatureCount, "features") ||
      !r.need(entries, "contact flags")) {
    return r.error();
  }
  d.contacts.resize(entries);
  for (uint8_t& c : d.contacts) {
    if (!r.u8(c, "contact flags")) return r.error();
  }
  if (!r.align() || !r.end()) return r.error();
  auto db = MatchDatabase::create(std::move(d));
  if (!db) return make_error(section_label(section) + db.error().message);
  return db;
}

Result<MatchDatabase> read_match_database(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionMatchDatabase, name);
  if (!s) {
    return make_error("pack: no MTCH section" +
                      (name.empty() ? std::string() : " named '" + std::string(name) + "'"));
  }
  return read_match_database(*s);
}

namespace {

constexpr const char* kTitle = "motion-matching database";

Result<void> validate_match_database(const Pack& pack, const PackSection& s) {
  auto db = read_match_database(s);
  if (!db) return db.error();
  const PackSection* clips = pack.find(kSectionClipSet, db->desc().clip_set);
  if (!clips) {
    return make_error(section_label(s) + "clip set '" + db->desc().clip_set +
                      "' is not in the pack");
  }
  auto names = read_clip_names(*clips);
  if (!names) return names.error();
  for (const MatchRange& r : db->desc().ranges) {
    if (std::find(names->begin(), names->end(), r.clip) == names->end()) {
      return make_error(section_label(s) + "clip '" + r.clip + "' is not in clip set '" +
                        db->desc().clip_set + "'");
    }
  }
  return {};
}

void describe_match_database(const Pack&, const PackSection& s, const DescribeOptions& o,
                             std::string& out) {
  auto db = read_match_database(s);
  if (!db) {
    append_printf(out, "%s\n  error: %s\n", kTitle, db.error().message.c_str());
    return;
  }
  const MatchDatabaseDesc& d = db->desc();
  append_printf(out,
                "%s for skeleton '%s', clip set '%s': %d entries (%.2f s at %.3f Hz), %d "
                "features, %zu ranges\n",
                kTitle, d.skeleton.c_str(), d.clip_set.c_str(), db->entry_count(),
                double(db->entry_count()) / double(d.sample_rate), double(d.sample_rate),
                kFeatureCount, d.ranges.size());
  append_printf(out, "  feet '%s', '%s', hip '%s'; trajectory horizons %.3f %.3f %.3f s\n",
                d.left_foot.c_str(), d.right_foot.c_str(), d.hip.c_str(), double(d.horizons[0]),
                double(d.horizons[1]), double(d.horizons[2]));
  for (size_t b = 0; b < kBlocks.size(); ++b) {
    append_printf(out, "  block %-22s features %2d-%2d  weight %.3f  scale %.5g\n", kBlocks[b].name,
                  kBlocks[b].first, kBlocks[b].first + kBlocks[b].size - 1, double(d.weights[b]),
                  double(d.scale[static_cast<size_t>(kBlocks[b].first)]));
  }
  for (int r = 0; r < db->range_count(); ++r) {
    const MatchRange& m = db->range(r);
    append_printf(out, "  range %-24s frames %5d-%5d  %s\n", m.clip.c_str(), m.first_frame,
                  m.first_frame + m.count - 1, m.looping ? "looping" : "once");
  }
  if (!o.full) return;
  for (int e = 0; e < db->entry_count(); ++e) {
    append_printf(out, "  %6d contacts %u:", e, unsigned(db->contacts(e)));
    for (float f : db->features(e)) append_printf(out, " %.6g", double(f));
    out += '\n';
  }
}

constexpr SectionKind kKinds[] = {
    {kSectionMatchDatabase, kMatchDatabaseSectionVersion, kTitle, validate_match_database,
     describe_match_database},
};

}  // namespace

std::span<const SectionKind> section_kinds() { return kKinds; }

}  // namespace anima::matching
