// Section decoders for SKEL, CLIP, MESH and ROLE v1 (docs/pack-format.md). Every read goes
// through the shared PayloadReader (anima/core/payload.h), which checks the bytes exist before it
// reads them and before anything is allocated for them, so a hostile count can never make a
// decoder allocate more than a small multiple of the payload size.
#include "anima/core/sections.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "anima/core/payload.h"

namespace anima {
namespace {

bool all_finite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

std::vector<Transform> to_transforms(const std::vector<float>& f) {
  std::vector<Transform> out(f.size() / 10);
  for (size_t i = 0; i < out.size(); ++i) {
    const float* v = &f[i * 10];
    out[i].translation = glm::vec3(v[0], v[1], v[2]);
    out[i].rotation = glm::quat(v[6], v[3], v[4], v[5]);
    out[i].scale = glm::vec3(v[7], v[8], v[9]);
  }
  return out;
}

// First u32 of a v1 skeleton payload (its joint count), or -1 when it cannot be read.
int peek_skeleton_joints(const Pack& pack, const std::string& name) {
  if (name.empty()) return -1;
  const PackSection* s = pack.find(kSectionSkeleton, name);
  if (!s || s->version != kSkeletonSectionVersion || s->data.size() < 4) return -1;
  const auto b = [&](int i) { return uint32_t(s->data[size_t(i)]) << (8 * i); };
  const uint32_t n = b(0) | b(1) | b(2) | b(3);
  return n <= uint32_t(Skeleton::kMaxJoints) ? static_cast<int>(n) : -1;
}

std::string missing(uint32_t tag, std::string_view name) {
  return "pack: no " + fourcc_string(tag) + " section" +
         (name.empty() ? std::string() : " named '" + std::string(name) + "'");
}


// The CLIP payload's header: clip count, three reserved words, the set's and the skeleton's names.
bool read_clip_set_header(PayloadReader& r, uint32_t& count, std::string& name, std::string& skeleton) {
  if (!r.u32(count, "clip count")) return false;
  for (int k = 0; k < 3; ++k) {
    if (!r.zero_u32("reserved field")) return false;
  }
  return r.string(name, "clip set name") && r.string(skeleton, "skeleton name") && r.align();
}

// The smallest clip record (header, empty name, one frame of one joint) is 80 bytes.
constexpr uint64_t kMinClipBytes = 80;

// One clip record's fixed fields and name, up to its frames.
struct ClipRecordHeader {
  size_t at = 0;  // payload offset of the record
  float rate = 0.0f;
  uint32_t frames = 0, joints = 0, flags = 0;
  std::string name;
};
bool read_clip_record_header(PayloadReader& r, const std::string& who, ClipRecordHeader& h) {
  h.at = r.offset();
  return r.f32(h.rate, who + " sample rate") && r.u32(h.frames, who + " frame count") &&
         r.u32(h.joints, who + " joint count") && r.u32(h.flags, who + " flags") &&
         r.string(h.name, who + " name") && r.align();
}

}  // namespace

Result<Skeleton> decode_skeleton(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionSkeleton, kSkeletonSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t n = 0;
  if (!r.u32(n, "joint count")) return r.error();
  if (n == 0 || n > uint32_t(Skeleton::kMaxJoints)) {
    return r.fail("joint count " + std::to_string(n) + " at payload byte 0 is outside [1, " +
                  std::to_string(Skeleton::kMaxJoints) + "]");
  }
  for (int k = 0; k < 3; ++k) {
    if (!r.zero_u32("reserved field")) return r.error();
  }
  std::vector<int16_t> parents, mirror;
  std::vector<float> rest;
  if (!r.i16s(parents, n, "parent indices") || !r.align()) return r.error();
  if (!r.i16s(mirror, n, "mirror map") || !r.align()) return r.error();
  if (!r.f32s(rest, uint64_t(n) * 10, "rest pose")) return r.error();
  std::vector<std::string> names(n);
  for (uint32_t i = 0; i < n; ++i) {
    if (!r.string(names[i], "joint " + std::to_string(i) + " name")) return r.error();
  }
  if (!r.align() || !r.end()) return r.error();
  // Skeleton::create checks ranges and structure, but parent values outside [-1, n) would make
  // its depth-first walk index out of range, so those are rejected here first.
  for (uint32_t i = 0; i < n; ++i) {
    if (parents[i] < -1 || parents[i] >= int(n)) {
      return r.fail("joint " + std::to_string(i) + " parent " + std::to_string(parents[i]) +
                    " is out of range for " + std::to_string(n) + " joints");
    }
  }
  auto skeleton = Skeleton::create(std::move(names), std::move(parents), to_transforms(rest),
                                   std::move(mirror));
  if (!skeleton) return r.fail(skeleton.error().message);
  return std::move(skeleton).value();
}

Result<ClipSet> decode_clip_set(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionClipSet, kClipSetSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t count = 0;
  ClipSet set;
  if (!read_clip_set_header(r, count, set.name, set.skeleton)) return r.error();
  if (set.name != section.name) {
    return r.fail("clip set name '" + set.name + "' differs from the section name");
  }
  if (!r.fits(count, kMinClipBytes, "clip")) return r.error();
  set.clips.reserve(count);
  for (uint32_t c = 0; c < count; ++c) {
    const std::string who = "clip " + std::to_string(c);
    ClipRecordHeader h;
    if (!read_clip_record_header(r, who, h)) return r.error();
    const size_t at = h.at;
    const uint32_t frames = h.frames, joints = h.joints, flags = h.flags;
    const std::string named = who + " '" + h.name + "'";
    if (flags & ~3u) {
      return r.fail(named + ": unknown flags " + std::to_string(flags) + " at payload byte " +
                    std::to_string(at + 12));
    }
    if (frames == 0 || frames > uint32_t(Clip::kMaxFrames)) {
      return r.fail(named + ": frame count " + std::to_string(frames) + " at payload byte " +
                    std::to_string(at + 4) + " is outside [1, " + std::to_string(Clip::kMaxFrames) +
                    "]");
    }
    if (joints == 0 || joints > uint32_t(Skeleton::kMaxJoints)) {
      return r.fail(named + ": joint count " + std::to_string(joints) + " at payload byte " +
                    std::to_string(at + 8) + " is outside [1, " +
                    std::to_string(Skeleton::kMaxJoints) + "]");
    }
    if (!set.clips.empty() && int(joints) != set.clips.front().joint_count()) {
      return r.fail(named + " has " + std::to_string(joints) + " joints but clip 0 has " +
                    std::to_string(set.clips.front().joint_count()));
    }
    std::vector<float> values, root_values;
    if (!r.f32s(values, uint64_t(frames) * joints * 10, named + " frames") || !r.align()) {
      return r.error();
    }
    std::vector<RootSample> root;
    if (flags & 2u) {
      if (!r.f32s(root_values, uint64_t(frames) * 3, named + " root track") || !r.align()) {
        return r.error();
      }
      root.resize(frames);
      for (size_t f = 0; f < frames; ++f) {
        root[f].position = glm::vec2(root_values[f * 3], root_values[f * 3 + 1]);
        root[f].yaw = root_values[f * 3 + 2];
      }
    }
    auto clip = Clip::create(std::move(h.name), h.rate, int(joints), to_transforms(values),
                             std::move(root), (flags & 1u) != 0);
    if (!clip) return r.fail(clip.error().message);
    set.clips.push_back(std::move(clip).value());
  }
  if (!r.end()) return r.error();
  return set;
}

Result<MeshSection> decode_mesh(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionMesh, kMeshSectionVersion); !ok)
    return ok.error();
  PayloadReader r(section);
  uint32_t v = 0, ni = 0, nj = 0, flags = 0;
  if (!r.u32(v, "vertex count") || !r.u32(ni, "index count") || !r.u32(nj, "joint count") ||
      !r.u32(flags, "flags")) {
    return r.error();
  }
  if (flags & ~1u) return r.fail("unknown flags " + std::to_string(flags) + " at payload byte 12");
  if (nj == 0 || nj > uint32_t(Skeleton::kMaxJoints)) {
    return r.fail("joint count " + std::to_string(nj) + " at payload byte 8 is outside [1, " +
                  std::to_string(Skeleton::kMaxJoints) + "]");
  }
  const bool has_colors = (flags & 1u) != 0;
  MeshSection out;
  if (!r.string(out.skeleton, "skeleton name") || !r.string(out.mesh.name, "mesh name") ||
      !r.align()) {
    return r.error();
  }
  // Everything that follows, checked at once so that the message names the counts.
  const uint64_t per_vertex = 12 + 12 + (has_colors ? 12 : 0) + 8 + 16;
  const uint64_t body = uint64_t(v) * per_vertex + uint64_t(ni) * 4 + uint64_t(nj) * 64;
  if (!r.need(body, std::to_string(v) + " vertices, " + std::to_string(ni) + " indices and " +
                        std::to_string(nj) + " inverse binds")) {
    return r.error();
  }
  std::vector<float> f;
  const auto vec3s = [&](std::vector<glm::vec3>& dst, const char* what) {
    if (!r.f32s(f, uint64_t(v) * 3, what) || !r.align()) return false;
    dst.resize(v);
    for (size_t i = 0; i < v; ++i) dst[i] = glm::vec3(f[i * 3], f[i * 3 + 1], f[i * 3 + 2]);
    return true;
  };
  SkinnedMesh& m = out.mesh;
  if (!vec3s(m.positions, "positions") || !vec3s(m.normals, "normals")) return r.error();
  if (has_colors) {
    if (!vec3s(m.colors, "colors")) return r.error();
    if (!all_finite(f)) return r.fail("mesh '" + m.name + "': a vertex colour is not finite");
  }
  std::vector<uint16_t> joints;
  if (!r.u16s(joints, uint64_t(v) * 4, "joint indices") || !r.align()) {
    return r.error();
  }
  m.joints.resize(v);
  for (size_t i = 0; i < v; ++i) {
    m.joints[i] =
        glm::u16vec4(joints[i * 4], joints[i * 4 + 1], joints[i * 4 + 2], joints[i * 4 + 3]);
  }
  if (!r.f32s(f, uint64_t(v) * 4, "weights") || !r.align()) return r.error();
  m.weights.resize(v);
  for (size_t i = 0; i < v; ++i) {
    m.weights[i] = glm::vec4(f[i * 4], f[i * 4 + 1], f[i * 4 + 2], f[i * 4 + 3]);
  }
  if (!r.u32s(m.indices, ni, "indices") || !r.align()) {
    return r.error();
  }
  if (!r.f32s(f, uint64_t(nj) * 16, "inverse bind matrices") || !r.end()) return r.error();
  m.inverse_bind.resize(nj);
  for (size_t j = 0; j < nj; ++j) {
    std::memcpy(&m.inverse_bind[j][0][0], &f[j * 16], 16 * sizeof(float));
  }
  if (auto ok = m.validate(int(nj)); !ok) return r.fail(ok.error().message);
  return out;
}

Result<ClipRoles> decode_clip_roles(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionClipRoles, kClipRolesSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t count = 0;
  if (!r.u32_in(count, 0, kMaxClipRoles, "role count")) return r.error();
  for (int k = 0; k < 3; ++k) {
    if (!r.zero_u32("reserved field")) return r.error();
  }
  ClipRoles roles;
  const size_t set_at = r.offset();
  if (!r.string(roles.clip_set, "clip set name")) return r.error();
  if (roles.clip_set.empty())
    return r.fail("clip set name at payload byte " + std::to_string(set_at) + " is empty");
  // Each entry is two strings, at least 4 + 1 bytes each.
  if (!r.fits(count, 10, "role")) return r.error();
  roles.entries.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    const std::string who = "role " + std::to_string(i);
    const size_t at = r.offset();
    ClipRoleEntry e;
    if (!r.string(e.role, who + " name")) return r.error();
    const size_t clip_at = r.offset();
    if (!r.string(e.clip, who + " clip name")) return r.error();
    if (e.role.empty())
      return r.fail(who + " name at payload byte " + std::to_string(at) + " is empty");
    if (e.clip.empty()) {
      return r.fail(who + " '" + e.role + "' clip name at payload byte " + std::to_string(clip_at) +
                    " is empty");
    }
    for (const ClipRoleEntry& earlier : roles.entries) {
      if (earlier.role == e.role) {
        return r.fail(who + " '" + e.role + "' at payload byte " + std::to_string(at) +
                      " repeats an earlier role");
      }
    }
    roles.entries.push_back(std::move(e));
  }
  if (!r.align() || !r.end()) return r.error();
  return roles;
}

const std::string* ClipRoles::clip_for(std::string_view role) const {
  for (const ClipRoleEntry& e : entries) {
    if (e.role == role) return &e.clip;
  }
  return nullptr;
}

Result<std::vector<std::string>> read_clip_names(const PackSection& section) {
  if (auto ok = check_section_kind(section, kSectionClipSet, kClipSetSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t count = 0;
  std::string set_name, skeleton;
  if (!read_clip_set_header(r, count, set_name, skeleton) || !r.fits(count, kMinClipBytes, "clip")) {
    return r.error();
  }
  std::vector<std::string> names;
  names.reserve(count);
  for (uint32_t c = 0; c < count; ++c) {
    const std::string who = "clip " + std::to_string(c);
    ClipRecordHeader h;
    if (!read_clip_record_header(r, who, h)) return r.error();
    const std::string named = who + " '" + h.name + "'";
    if (!r.skip(uint64_t(h.frames) * h.joints * 40, named + " frames") || !r.align()) return r.error();
    if ((h.flags & 2u) && (!r.skip(uint64_t(h.frames) * 12, named + " root track") || !r.align())) {
      return r.error();
    }
    names.push_back(std::move(h.name));
  }
  if (!r.end()) return r.error();
  return names;
}

Result<Skeleton> read_skeleton(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionSkeleton, name);
  if (!s) return make_error(missing(kSectionSkeleton, name));
  return decode_skeleton(*s);
}

Result<ClipSet> read_clip_set(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionClipSet, name);
  if (!s) return make_error(missing(kSectionClipSet, name));
  auto set = decode_clip_set(*s);
  if (!set) return set;
  const int joints = peek_skeleton_joints(pack, set->skeleton);
  if (joints >= 0 && !set->clips.empty() && set->clips.front().joint_count() != joints) {
    return make_error(section_label(*s) + "clips have " +
                      std::to_string(set->clips.front().joint_count()) + " joints but skeleton '" +
                      set->skeleton + "' in this pack has " + std::to_string(joints));
  }
  return set;
}

Result<MeshSection> read_mesh(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionMesh, name);
  if (!s) return make_error(missing(kSectionMesh, name));
  auto mesh = decode_mesh(*s);
  if (!mesh) return mesh;
  const int joints = peek_skeleton_joints(pack, mesh->skeleton);
  if (joints >= 0 && int(mesh->mesh.inverse_bind.size()) != joints) {
    return make_error(section_label(*s) + std::to_string(mesh->mesh.inverse_bind.size()) +
                      " inverse binds but skeleton '" + mesh->skeleton + "' in this pack has " +
                      std::to_string(joints) + " joints");
  }
  return mesh;
}

Result<ClipRoles> read_clip_roles(const Pack& pack, std::string_view name) {
  const PackSection* s = pack.find(kSectionClipRoles, name);
  if (!s) return make_error(missing(kSectionClipRoles, name));
  auto roles = decode_clip_roles(*s);
  if (!roles) return roles;
  const PackSection* set = pack.find(kSectionClipSet, roles->clip_set);
  if (!set || set->version != kClipSetSectionVersion) return roles;
  auto names = read_clip_names(*set);
  if (!names) return names.error();
  for (const ClipRoleEntry& e : roles->entries) {
    if (std::find(names->begin(), names->end(), e.clip) == names->end()) {
      return make_error(section_label(*s) + "role '" + e.role + "' names clip '" + e.clip +
                        "', which clip set '" + roles->clip_set + "' in this pack does not hold");
    }
  }
  return roles;
}

}  // namespace anima
