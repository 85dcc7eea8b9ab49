// SEGD v1 decoder and section kind (layout: docs/segments.md, "Section layout").
#include "anima/segments/database.h"

#include <cmath>

#include "anima/core/payload.h"
#include "anima/core/sections.h"

namespace anima::segments {

Result<void> check_segment_database(const SegmentDatabase& db) {
  const auto bad = [](std::string m) { return make_error("segment database: " + m); };
  if (db.kind != ControlKind::kWalkHips && db.kind != ControlKind::kLeaderEffectors) {
    return bad("unknown control kind " + std::to_string(uint32_t(db.kind)));
  }
  if (db.clip_set.empty()) return bad("no clip set named");
  if (!(db.sample_rate > 0.0f && db.sample_rate <= 1000.0f)) return bad("sample rate out of (0, 1000]");
  if (db.control_points < 1 || db.control_points > kMaxPoints || db.target_points < 1 ||
      db.target_points > kMaxPoints) {
    return bad("point counts must lie in [1, " + std::to_string(kMaxPoints) + "]");
  }
  if (!std::isfinite(db.hip_separation) || db.hip_separation < 0.0f ||
      !std::isfinite(db.cluster_threshold) || db.cluster_threshold < 0.0f) {
    return bad("hip separation and cluster threshold must be finite and >= 0");
  }
  if (db.segments.empty() || db.segments.size() > kMaxSegments) return bad("1 to 65536 segments");
  for (size_t i = 0; i < db.segments.size(); ++i) {
    const Segment& s = db.segments[i];
    const std::string at = "segment " + std::to_string(i) + ": ";
    if (s.frames < 2 || s.frames > kMaxSegmentFrames) return bad(at + "frame count out of [2, 4096]");
    if (s.members < 1) return bad(at + "no members");
    if (s.control.size() != size_t(s.frames) * size_t(db.control_points) * 3 ||
        s.target.size() != size_t(s.frames) * size_t(db.target_points) * 3 ||
        s.annotations.size() != s.frames) {
      return bad(at + "cloud or annotation sizes do not match its frame count");
    }
    for (float v : s.control) if (!std::isfinite(v)) return bad(at + "non-finite control value");
    for (float v : s.target) if (!std::isfinite(v)) return bad(at + "non-finite target value");
  }
  return {};
}

Result<SegmentDatabase> decode_segment_database(const PackSection& section) {
  if (auto k = check_section_kind(section, kSectionSegments, kSegmentsSectionVersion); !k) {
    return k.error();
  }
  PayloadReader r(section);
  SegmentDatabase db;
  uint32_t kind = 0, cp = 0, tp = 0, count = 0, raw = 0;
  if (!r.u32_in(kind, 0, 1, "control kind") || !r.u32_in(cp, 1, kMaxPoints, "control points") ||
      !r.u32_in(tp, 1, kMaxPoints, "target points") ||
      !r.u32_in(count, 1, kMaxSegments, "segment count") || !r.f32(db.sample_rate, "sample rate") ||
      !r.f32(db.hip_separation, "hip separation") ||
      !r.f32(db.cluster_threshold, "cluster threshold") || !r.u32(raw, "raw instances") ||
      !r.string(db.clip_set, "clip set name") || !r.align()) {
    return r.error();
  }
  db.kind = ControlKind(kind);
  db.control_points = int(cp);
  db.target_points = int(tp);
  db.raw_instances = raw;
  // Each segment needs at least its 20-byte record and 2 frames of clouds.
  if (!r.fits(count, 20 + 2 * 12 * uint64_t(cp + tp), "segment")) return r.error();
  db.segments.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    Segment& s = db.segments[i];
    const std::string at = "segment " + std::to_string(i);
    if (!r.u32(s.clip, at + " clip") || !r.u32(s.start, at + " start") ||
        !r.u32_in(s.frames, 2, kMaxSegmentFrames, at + " frames") ||
        !r.u32_in(s.members, 1, 0xffffffffu, at + " members") || !r.u32(s.label, at + " label") ||
        !r.f32s(s.control, uint64_t(s.frames) * cp * 3, at + " control cloud") ||
        !r.f32s(s.target, uint64_t(s.frames) * tp * 3, at + " target cloud") ||
        !r.need(s.frames, at + " annotations")) {
      return r.error();
    }
    s.annotations.resize(s.frames);
    for (uint32_t f = 0; f < s.frames; ++f) r.u8(s.annotations[f], "annotation");
    if (!r.align()) return r.error();
  }
  if (!r.end()) return r.error();
  if (auto ok = check_segment_database(db); !ok) return r.fail(ok.error().message);
  return db;
}

namespace {

// The CLIP section the database names must exist and hold every referenced frame.
Result<void> check_against_clips(const Pack& pack, const PackSection& s, const SegmentDatabase& db) {
  const PackSection* clips = pack.find(kSectionClipSet, db.clip_set);
  if (!clips) {
    return make_error(section_label(s) + "names clip set '" + db.clip_set +
                      "', which this pack does not hold");
  }
  auto set = decode_clip_set(*clips);
  if (!set) return set.error();
  for (size_t i = 0; i < db.segments.size(); ++i) {
    const Segment& g = db.segments[i];
    if (g.clip >= set->clips.size() ||
        uint64_t(g.start) + g.frames > uint64_t(set->clips[g.clip].frame_count())) {
      return make_error(section_label(s) + "segment " + std::to_string(i) +
                        " refers to frames outside clip set '" + db.clip_set + "'");
    }
  }
  return {};
}

}  // namespace

Result<SegmentDatabase> read_segment_database(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionSegments, name);
  if (!s) {
    return make_error("pack: no SEGD section" +
                      (name.empty() ? std::string() : " named '" + std::string(name) + "'"));
  }
  auto db = decode_segment_database(*s);
  if (!db) return db.error();
  if (auto ok = check_against_clips(pack, *s, *db); !ok) return ok.error();
  return db;
}

namespace {

constexpr const char* kTitle = "segment database";

Result<void> validate(const Pack& pack, const PackSection& s) {
  auto db = decode_segment_database(s);
  if (!db) return db.error();
  return check_against_clips(pack, s, *db);
}

void describe(const Pack&, const PackSection& s, const DescribeOptions& o, std::string& out) {
  auto db = decode_segment_database(s);
  if (!db) {
    append_printf(out, "%s\n  error: %s\n", kTitle, db.error().message.c_str());
    return;
  }
  double total = 0.0;
  for (const Segment& g : db->segments) total += (g.frames - 1) / double(db->sample_rate);
  append_printf(out, "%s, %s control, %zu segments (clusters of %u instances, threshold %.4g), "
                "%.1f s at %.3g Hz\n",
                kTitle, db->kind == ControlKind::kWalkHips ? "walk hips" : "leader effectors",
                db->segments.size(), db->raw_instances, double(db->cluster_threshold), total,
                double(db->sample_rate));
  append_printf(out, "  clip set '%s', %d control points, %d target points, hip separation %.3f m\n",
                db->clip_set.c_str(), db->control_points, db->target_points,
                double(db->hip_separation));
  append_printf(out, "  %5s  %4s  %6s  %6s  %7s  %5s  %s\n", "seg", "clip", "start", "frames",
                "members", "label", "contacts L/R, handhold (frames)");
  const size_t shown = o.full ? db->segments.size() : std::min<size_t>(db->segments.size(), 24);
  for (size_t i = 0; i < shown; ++i) {
    const Segment& g = db->segments[i];
    int l = 0, rr = 0, h = 0;
    for (uint8_t a : g.annotations) {
      l += (a & kLeftFootContact) != 0;
      rr += (a & kRightFootContact) != 0;
      h += (a & kHandhold) != 0;
    }
    append_printf(out, "  %5zu  %4u  %6u  %6u  %7u  %5u  %d/%d, %d\n", i, g.clip, g.start,
                  g.frames, g.members, g.label, l, rr, h);
  }
  if (shown < db->segments.size()) {
    append_printf(out, "  ... %zu more (--full lists all)\n", db->segments.size() - shown);
  }
}

constexpr SectionKind kKinds[] = {
    {kSectionSegments, kSegmentsSectionVersion, kTitle, validate, describe},
};

}  // namespace

std::span<const SectionKind> section_kinds() { return kKinds; }

}  // namespace anima::segments
