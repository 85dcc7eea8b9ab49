// SEGD v1 encoder: the exact inverse of anima::segments::decode_segment_database.
#include <cstdio>

#include "anima/bake/pack_writer.h"
#include "anima/bake/payload_writer.h"
#include "anima/bake/segments/build.h"

namespace anima::bake::segments {

std::vector<std::byte> encode_segment_database(const as::SegmentDatabase& db) {
  PayloadWriter w;
  w.u32(uint32_t(db.kind));
  w.u32(uint32_t(db.control_points));
  w.u32(uint32_t(db.target_points));
  w.u32(uint32_t(db.segments.size()));
  w.f32(db.sample_rate);
  w.f32(db.hip_separation);
  w.f32(db.cluster_threshold);
  w.u32(db.raw_instances);
  w.string(db.clip_set);
  w.align();
  for (const as::Segment& s : db.segments) {
    for (uint32_t v : {s.clip, s.start, s.frames, s.members, s.label}) w.u32(v);
    for (float v : s.control) w.f32(v);
    for (float v : s.target) w.f32(v);
    for (uint8_t a : s.annotations) w.u8(a);
    w.align();
  }
  return w.take();
}

Result<std::vector<std::byte>> database_pack(const Skeleton& skeleton, const BuiltDatabase& b,
                                             const std::vector<Clip>* demo) {
  if (auto ok = as::check_segment_database(b.db); !ok) return ok.error();
  PackWriter pw;
  const std::string& name = b.db.clip_set;
  if (auto ok = pw.add_skeleton(name, skeleton); !ok) return ok.error();
  if (auto ok = pw.add_clip_set(b.clips); !ok) return ok.error();
  if (demo && !demo->empty()) {
    ClipSet d{name + "_demo", name, *demo};
    for (const Clip& c : d.clips) {
      if (c.joint_count() != skeleton.joint_count()) {
        return make_error("segments: demo clip '" + c.name() + "' animates another skeleton");
      }
    }
    if (auto ok = pw.add_clip_set(d); !ok) return ok.error();
  }
  if (auto ok = pw.add_section(as::kSectionSegments, as::kSegmentsSectionVersion, name,
                               encode_segment_database(b.db));
      !ok) {
    return ok.error();
  }
  return pw.bytes();
}

}  // namespace anima::bake::segments
