// SectionRegistry and the core module's section kinds: SKEL, CLIP, MESH and ROLE, each with its
// validation and its description for `anima-bake dump` (anima/core/section_registry.h).
#include "anima/core/section_registry.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>
#include <optional>

#include "anima/core/payload.h"
#include "anima/core/sections.h"

namespace anima {

Result<void> SectionRegistry::add(const SectionKind& kind) {
  const std::string who =
      "section registry: " + fourcc_string(kind.tag) + " version " + std::to_string(kind.version);
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<uint8_t>(kind.tag >> (8 * i));
    if (c < 0x20 || c > 0x7e) return make_error(who + ": tag is not four printable characters");
  }
  if (!kind.validate || !kind.describe || !kind.title) {
    return make_error(who + ": validate, describe and title are required");
  }
  if (find(kind.tag, kind.version)) return make_error(who + ": registered twice");
  kinds_.push_back(&kind);
  return {};
}

Result<void> SectionRegistry::add(std::span<const SectionKind> kinds) {
  for (const SectionKind& k : kinds) {
    if (auto ok = add(k); !ok) return ok;
  }
  return {};
}

const SectionKind* SectionRegistry::find(uint32_t tag, uint16_t version) const {
  for (const SectionKind* k : kinds_) {
    if (k->tag == tag && k->version == version) return k;
  }
  return nullptr;
}

const SectionKind* SectionRegistry::find(uint32_t tag) const {
  for (const SectionKind* k : kinds_) {
    if (k->tag == tag) return k;
  }
  return nullptr;
}

std::vector<uint16_t> SectionRegistry::versions(uint32_t tag) const {
  std::vector<uint16_t> out;
  for (const SectionKind* k : kinds_) {
    if (k->tag == tag) out.push_back(k->version);
  }
  return out;
}

Result<void> SectionRegistry::validate(const Pack& pack, const PackSection& section) const {
  if (const SectionKind* k = find(section.tag, section.version)) return k->validate(pack, section);
  const std::vector<uint16_t> known = versions(section.tag);
  if (known.empty()) return {};  // unknown tag: allowed
  std::string list;
  for (uint16_t v : known) list += (list.empty() ? "" : ", ") + std::to_string(v);
  return make_error(section_label(section) + "unknown section version " +
                    std::to_string(section.version) + " (this runtime reads version " + list + ")");
}

Result<void> SectionRegistry::validate_all(const Pack& pack) const {
  for (const PackSection& s : pack.sections()) {
    if (auto ok = validate(pack, s); !ok) return ok;
  }
  return {};
}

// printf into a std::string.
void append_printf(std::string& out, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n > 0) {
    const size_t at = out.size();
    out.resize(at + size_t(n) + 1);
    std::vsnprintf(out.data() + at, size_t(n) + 1, format, args);
    out.resize(at + size_t(n));
  }
  va_end(args);
}

namespace {

constexpr auto put = append_printf;

std::string v3(const glm::vec3& v, int digits) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.*f, %.*f, %.*f)", digits, double(v.x), digits, double(v.y),
                digits, double(v.z));
  return buf;
}

std::string q4(const glm::quat& q, int digits) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.*f, %.*f, %.*f, %.*f)", digits, double(q.x), digits,
                double(q.y), digits, double(q.z), digits, double(q.w));
  return buf;
}

double degrees(float radians) { return double(radians) * 180.0 / std::numbers::pi; }

void dump_skeleton(const Skeleton& sk, bool full, std::string& out) {
  const int n = sk.joint_count();
  std::vector<int> depth(size_t(n), 0);
  size_t width = 5;
  for (int i = 0; i < n; ++i) {
    const int p = sk.parents()[size_t(i)];
    depth[size_t(i)] = p < 0 ? 0 : depth[size_t(p)] + 1;
    width = std::max(width, size_t(depth[size_t(i)]) * 2 + sk.names()[size_t(i)].size());
  }
  const int digits = full ? 6 : 4;
  put(out, "  %5s  %-*s  %6s  %-16s  %-28s  %-36s  %s\n", "joint", int(width), "name", "parent",
      "mirror", "translation (m)", "rotation (x, y, z, w)", "scale");
  for (int i = 0; i < n; ++i) {
    const auto k = size_t(i);
    const std::string name = std::string(size_t(depth[k]) * 2, ' ') + sk.names()[k];
    const int m = sk.mirror()[k];
    const std::string mirror = m == i ? "(self)" : sk.names()[size_t(m)];
    const Transform& t = sk.rest_pose()[k];
    put(out, "  %5d  %-*s  %6d  %-16s  %-28s  %-36s  %s\n", i, int(width), name.c_str(),
        sk.parents()[k], mirror.c_str(), v3(t.translation, digits).c_str(),
        q4(t.rotation, digits).c_str(), v3(t.scale, digits).c_str());
  }
}

void dump_clip_set(const ClipSet& set, const Skeleton* skeleton, bool full, std::string& out) {
  size_t width = 4;
  for (const Clip& c : set.clips) width = std::max(width, c.name().size());
  put(out, "  %-*s  %9s  %7s  %12s  %-4s  %s\n", int(width), "clip", "rate (Hz)", "frames",
      "duration (s)", "loop", "root motion");
  for (const Clip& c : set.clips) {
    std::string root = "none";
    if (c.has_root_motion()) {
      const RootSample& a = c.root_track().front();
      const RootSample& b = c.root_track().back();
      const glm::vec2 d = b.position - a.position;
      char buf[160];
      std::snprintf(buf, sizeof buf, "travel %.3f m (x %.3f, z %.3f), turn %.1f deg",
                    double(glm::length(d)), double(d.x), double(d.y), degrees(b.yaw - a.yaw));
      root = buf;
    }
    put(out, "  %-*s  %9.3f  %7d  %12.4f  %-4s  %s\n", int(width), c.name().c_str(),
        double(c.sample_rate()), c.frame_count(), double(c.duration()), c.looping() ? "yes" : "no",
        root.c_str());
  }
  if (!full) return;
  const bool named =
      skeleton && skeleton->joint_count() == (set.clips.empty() ? 0 : set.clips[0].joint_count());
  for (const Clip& c : set.clips) {
    put(out, "  clip '%s':\n", c.name().c_str());
    for (int f = 0; f < c.frame_count(); ++f) {
      put(out, "    frame %d (t = %.6f s)", f, double(f / c.sample_rate()));
      if (c.has_root_motion()) {
        const RootSample& r = c.root_track()[size_t(f)];
        put(out, "  root x %.6f z %.6f yaw %.6f", double(r.position.x), double(r.position.y),
            double(r.yaw));
      }
      out += '\n';
      const auto frame = c.frame(f);
      for (size_t j = 0; j < frame.size(); ++j) {
        const std::string joint = named ? std::string(skeleton->names()[j]) : std::to_string(j);
        put(out, "      %-20s  t %s  r %s  s %s\n", joint.c_str(),
            v3(frame[j].translation, 6).c_str(), q4(frame[j].rotation, 6).c_str(),
            v3(frame[j].scale, 6).c_str());
      }
    }
  }
}

void dump_mesh(const MeshSection& ms, bool full, std::string& out) {
  const SkinnedMesh& m = ms.mesh;
  glm::vec3 lo(0.0f), hi(0.0f);
  if (!m.positions.empty()) lo = hi = m.positions.front();
  for (const glm::vec3& p : m.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  std::vector<bool> used(m.inverse_bind.size(), false);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    for (int k = 0; k < 4; ++k) {
      if (m.weights[v][k] > 0.0f && m.joints[v][k] < used.size()) used[m.joints[v][k]] = true;
    }
  }
  put(out, "  mesh '%s' bound to skeleton '%s'\n", m.name.c_str(), ms.skeleton.c_str());
  put(out,
      "  %zu vertices, %zu indices (%zu triangles), colours %s, %zu inverse binds, "
      "%zu joints with weight\n",
      m.vertex_count(), m.indices.size(), m.indices.size() / 3, m.colors.empty() ? "no" : "yes",
      m.inverse_bind.size(), size_t(std::count(used.begin(), used.end(), true)));
  put(out, "  bounds min %s max %s (m)\n", v3(lo, 4).c_str(), v3(hi, 4).c_str());
  if (!full) return;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    put(out, "    vertex %zu  p %s  n %s", v, v3(m.positions[v], 6).c_str(),
        v3(m.normals[v], 6).c_str());
    if (!m.colors.empty()) put(out, "  c %s", v3(m.colors[v], 6).c_str());
    const auto& j = m.joints[v];
    const auto& w = m.weights[v];
    put(out, "  joints (%u, %u, %u, %u)  weights (%.6f, %.6f, %.6f, %.6f)\n", j[0], j[1], j[2],
        j[3], double(w[0]), double(w[1]), double(w[2]), double(w[3]));
  }
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    put(out, "    triangle %zu  (%u, %u, %u)\n", t / 3, m.indices[t], m.indices[t + 1],
        m.indices[t + 2]);
  }
  for (size_t j = 0; j < m.inverse_bind.size(); ++j) {
    put(out, "    inverse bind %zu (columns)", j);
    for (int c = 0; c < 4; ++c) {
      const glm::vec4& col = m.inverse_bind[j][c];
      put(out, "  (%.6f, %.6f, %.6f, %.6f)", double(col.x), double(col.y), double(col.z),
          double(col.w));
    }
    out += '\n';
  }
}

// The heading continuation of a section that did not decode.
void describe_error(const char* title, const Error& e, std::string& out) {
  put(out, "%s\n  error: %s\n", title, e.message.c_str());
}

constexpr const char* kSkeletonTitle = "skeleton";
constexpr const char* kClipSetTitle = "clip set";
constexpr const char* kMeshTitle = "skinned mesh";
constexpr const char* kClipRolesTitle = "clip roles";

Result<void> validate_skeleton(const Pack&, const PackSection& s) {
  auto r = decode_skeleton(s);
  if (!r) return r.error();
  return {};
}
Result<void> validate_clip_set(const Pack& pack, const PackSection& s) {
  auto r = read_clip_set(pack, s.name);
  if (!r) return r.error();
  return {};
}
Result<void> validate_mesh(const Pack& pack, const PackSection& s) {
  auto r = read_mesh(pack, s.name);
  if (!r) return r.error();
  return {};
}
Result<void> validate_clip_roles(const Pack& pack, const PackSection& s) {
  auto r = read_clip_roles(pack, s.name);
  if (!r) return r.error();
  return {};
}

void describe_skeleton(const Pack&, const PackSection& s, const DescribeOptions& o,
                       std::string& out) {
  auto sk = decode_skeleton(s);
  if (!sk) return describe_error(kSkeletonTitle, sk.error(), out);
  put(out, "%s, %d joints\n", kSkeletonTitle, sk->joint_count());
  dump_skeleton(*sk, o.full, out);
}

void describe_clip_set(const Pack& pack, const PackSection& s, const DescribeOptions& o,
                       std::string& out) {
  auto set = read_clip_set(pack, s.name);
  if (!set) return describe_error(kClipSetTitle, set.error(), out);
  put(out, "%s for skeleton '%s', %zu clips\n", kClipSetTitle, set->skeleton.c_str(),
      set->clips.size());
  std::optional<Skeleton> skeleton;
  if (o.full && !set->skeleton.empty()) {
    if (auto sk = read_skeleton(pack, set->skeleton)) skeleton = std::move(sk).value();
  }
  dump_clip_set(*set, skeleton ? &*skeleton : nullptr, o.full, out);
}

void describe_mesh(const Pack& pack, const PackSection& s, const DescribeOptions& o,
                   std::string& out) {
  auto mesh = read_mesh(pack, s.name);
  if (!mesh) return describe_error(kMeshTitle, mesh.error(), out);
  put(out, "%s\n", kMeshTitle);
  dump_mesh(*mesh, o.full, out);
}

void describe_clip_roles(const Pack& pack, const PackSection& s, const DescribeOptions&,
                         std::string& out) {
  auto roles = read_clip_roles(pack, s.name);
  if (!roles) return describe_error(kClipRolesTitle, roles.error(), out);
  const bool present = pack.find(kSectionClipSet, roles->clip_set) != nullptr;
  put(out, "%s for clip set '%s'%s, %zu roles\n", kClipRolesTitle, roles->clip_set.c_str(),
      present ? "" : " (not in this pack)", roles->entries.size());
  size_t width = 4;
  for (const ClipRoleEntry& e : roles->entries) width = std::max(width, e.role.size());
  if (!roles->entries.empty()) put(out, "  %-*s  %s\n", int(width), "role", "clip");
  for (const ClipRoleEntry& e : roles->entries) {
    put(out, "  %-*s  %s\n", int(width), e.role.c_str(), e.clip.c_str());
  }
}

constexpr SectionKind kCoreKinds[] = {
    {kSectionSkeleton, kSkeletonSectionVersion, kSkeletonTitle, validate_skeleton,
     describe_skeleton},
    {kSectionClipSet, kClipSetSectionVersion, kClipSetTitle, validate_clip_set, describe_clip_set},
    {kSectionMesh, kMeshSectionVersion, kMeshTitle, validate_mesh, describe_mesh},
    {kSectionClipRoles, kClipRolesSectionVersion, kClipRolesTitle, validate_clip_roles,
     describe_clip_roles},
};

}  // namespace

std::span<const SectionKind> core_section_kinds() { return kCoreKinds; }

}  // namespace anima
