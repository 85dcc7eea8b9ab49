// Pack text dump (anima/bake/dump.h).
#include "anima/bake/dump.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>
#include <optional>

#include "anima/core/pack.h"
#include "anima/core/sections.h"

namespace anima::bake {
namespace {

// printf into a std::string.
void put(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void put(std::string& out, const char* format, ...) {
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

void dump_raw(const PackSection& s, size_t limit, std::string& out) {
  const size_t n = std::min(limit, s.data.size());
  for (size_t row = 0; row < n; row += 16) {
    put(out, "  %06zx ", row);
    std::string text;
    for (size_t k = row; k < row + 16; ++k) {
      if (k < n) {
        const unsigned b = unsigned(s.data[k]);
        put(out, " %02x", b);
        text += (b >= 0x20 && b <= 0x7e) ? char(b) : '.';
      } else {
        out += "   ";
      }
    }
    put(out, "  |%s|\n", text.c_str());
  }
  if (n < s.data.size()) put(out, "  ... %zu more bytes (--full shows all)\n", s.data.size() - n);
}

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

}  // namespace

Result<void> dump_pack(std::span<const std::byte> bytes, const DumpOptions& options,
                       std::string& result) {
  auto pack = Pack::open(bytes);
  if (!pack) return pack.error();
  std::string out;
  const auto sections = pack->sections();
  put(out, "ANPK format version %u, little-endian, %zu sections, %llu bytes, file hash 0x%016llx\n",
      unsigned(pack->format_version()), sections.size(),
      static_cast<unsigned long long>(pack->file_size()),
      static_cast<unsigned long long>(pack->file_hash()));
  size_t width = 4;
  for (const PackSection& s : sections) width = std::max(width, s.name.size());
  put(out, "  %3s  %-4s  %5s  %-*s  %10s  %10s  %s\n", "#", "tag", "ver", int(width), "name",
      "offset", "size", "hash");
  for (size_t i = 0; i < sections.size(); ++i) {
    const PackSection& s = sections[i];
    put(out, "  %3zu  %-4s  %5u  %-*s  %10llu  %10zu  0x%016llx\n", i, fourcc_string(s.tag).c_str(),
        unsigned(s.version), int(width), s.name.c_str(), static_cast<unsigned long long>(s.offset),
        s.data.size(), static_cast<unsigned long long>(s.hash));
  }

  std::optional<Error> first_error;
  const auto note_error = [&](const Error& e) {
    put(out, "  error: %s\n", e.message.c_str());
    if (!first_error) first_error = e;
  };
  for (size_t i = 0; i < sections.size(); ++i) {
    const PackSection& s = sections[i];
    put(out, "\nsection %zu %s '%s' (version %u, %zu bytes)", i, fourcc_string(s.tag).c_str(),
        s.name.c_str(), unsigned(s.version), s.data.size());
    const bool known =
        s.tag == kSectionSkeleton || s.tag == kSectionClipSet || s.tag == kSectionMesh;
    const uint16_t readable = s.tag == kSectionSkeleton  ? kSkeletonSectionVersion
                              : s.tag == kSectionClipSet ? kClipSetSectionVersion
                                                         : kMeshSectionVersion;
    if (!known || s.version != readable) {
      if (!known) {
        out += ": unknown section type, shown raw\n";
      } else {
        put(out, ": version %u is not readable by this build (it reads %u), shown raw\n",
            unsigned(s.version), unsigned(readable));
      }
      dump_raw(s, options.full ? s.data.size() : options.raw_preview, out);
      continue;
    }
    if (s.tag == kSectionSkeleton) {
      auto sk = decode_skeleton(s);
      if (!sk) {
        out += ": skeleton\n";
        note_error(sk.error());
        continue;
      }
      put(out, ": skeleton, %d joints\n", sk->joint_count());
      dump_skeleton(*sk, options.full, out);
    } else if (s.tag == kSectionClipSet) {
      auto set = read_clip_set(*pack, s.name);
      if (!set) {
        out += ": clip set\n";
        note_error(set.error());
        continue;
      }
      put(out, ": clip set for skeleton '%s', %zu clips\n", set->skeleton.c_str(),
          set->clips.size());
      std::optional<Skeleton> skeleton;
      if (options.full && !set->skeleton.empty()) {
        if (auto sk = read_skeleton(*pack, set->skeleton)) skeleton = std::move(sk).value();
      }
      dump_clip_set(*set, skeleton ? &*skeleton : nullptr, options.full, out);
    } else {
      auto mesh = read_mesh(*pack, s.name);
      if (!mesh) {
        out += ": skinned mesh\n";
        note_error(mesh.error());
        continue;
      }
      out += ": skinned mesh\n";
      dump_mesh(*mesh, options.full, out);
    }
  }
  result += out;
  if (first_error) return *first_error;
  return {};
}

}  // namespace anima::bake
