// Pack writer and section encoders: the byte-for-byte mirror of runtime/core/src/pack.cpp and
// sections.cpp (docs/pack-format.md). Every payload is written through the shared PayloadWriter.
#include "anima/bake/pack_writer.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "anima/bake/payload_writer.h"

namespace anima::bake {
namespace {

bool printable(char c) { return c >= 0x20 && c <= 0x7e; }

}  // namespace

std::vector<std::byte> encode_skeleton(const Skeleton& skeleton) {
  PayloadWriter w;
  const int n = skeleton.joint_count();
  w.u32(static_cast<uint32_t>(n));
  for (int k = 0; k < 3; ++k) w.u32(0);
  for (int16_t p : skeleton.parents()) w.u16(static_cast<uint16_t>(p));
  w.align();
  for (int16_t m : skeleton.mirror()) w.u16(static_cast<uint16_t>(m));
  w.align();
  for (const Transform& t : skeleton.rest_pose()) w.transform(t);
  for (const std::string& name : skeleton.names()) w.string(name);
  w.align();
  return w.take();
}

std::vector<std::byte> encode_clip_set(const ClipSet& clips) {
  PayloadWriter w;
  w.u32(static_cast<uint32_t>(clips.clips.size()));
  for (int k = 0; k < 3; ++k) w.u32(0);
  w.string(clips.name);
  w.string(clips.skeleton);
  w.align();
  for (const Clip& clip : clips.clips) {
    w.f32(clip.sample_rate());
    w.u32(static_cast<uint32_t>(clip.frame_count()));
    w.u32(static_cast<uint32_t>(clip.joint_count()));
    w.u32((clip.looping() ? 1u : 0u) | (clip.has_root_motion() ? 2u : 0u));
    w.string(clip.name());
    w.align();
    for (const Transform& t : clip.frames()) w.transform(t);
    w.align();
    if (clip.has_root_motion()) {
      for (const RootSample& r : clip.root_track()) {
        w.f32(r.position.x);
        w.f32(r.position.y);
        w.f32(r.yaw);
      }
      w.align();
    }
  }
  return w.take();
}

std::vector<std::byte> encode_mesh(const MeshSection& section) {
  const SkinnedMesh& m = section.mesh;
  PayloadWriter w;
  w.u32(static_cast<uint32_t>(m.positions.size()));
  w.u32(static_cast<uint32_t>(m.indices.size()));
  w.u32(static_cast<uint32_t>(m.inverse_bind.size()));
  w.u32(m.colors.empty() ? 0u : 1u);
  w.string(section.skeleton);
  w.string(m.name);
  w.align();
  for (const glm::vec3& p : m.positions) w.vec3(p);
  w.align();
  for (const glm::vec3& n : m.normals) w.vec3(n);
  w.align();
  if (!m.colors.empty()) {
    for (const glm::vec3& c : m.colors) w.vec3(c);
    w.align();
  }
  for (const glm::u16vec4& j : m.joints) {
    for (int k = 0; k < 4; ++k) w.u16(j[k]);
  }
  w.align();
  for (const glm::vec4& wt : m.weights) {
    for (int k = 0; k < 4; ++k) w.f32(wt[k]);
  }
  w.align();
  for (uint32_t i : m.indices) w.u32(i);
  w.align();
  for (const glm::mat4& ib : m.inverse_bind) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) w.f32(ib[c][r]);
    }
  }
  return w.take();
}

std::vector<std::byte> encode_clip_roles(const ClipRoles& roles) {
  PayloadWriter w;
  w.u32(static_cast<uint32_t>(roles.entries.size()));
  for (int k = 0; k < 3; ++k) w.u32(0);
  w.string(roles.clip_set);
  for (const ClipRoleEntry& e : roles.entries) {
    w.string(e.role);
    w.string(e.clip);
  }
  w.align();
  return w.take();
}

Result<void> PackWriter::add_section(uint32_t tag, uint16_t version, std::string name,
                                     std::vector<std::byte> payload) {
  const std::string who = "pack writer: section " + fourcc_string(tag) + " '" + name + "'";
  for (int i = 0; i < 4; ++i) {
    if (!printable(static_cast<char>(tag >> (8 * i)))) {
      return make_error(who + ": tag is not four printable ASCII characters");
    }
  }
  if (name.empty() || name.size() > pack_format::kMaxSectionName) {
    return make_error(who + ": name must be 1 to " + std::to_string(pack_format::kMaxSectionName) +
                      " bytes");
  }
  for (char c : name) {
    if (!printable(c)) return make_error(who + ": name has a non-printable byte");
  }
  for (const Entry& e : entries_) {
    if (e.tag == tag && e.name == name) return make_error(who + ": added twice");
  }
  if (entries_.size() >= pack_format::kMaxSections) {
    return make_error(who + ": a pack holds at most " + std::to_string(pack_format::kMaxSections) +
                      " sections");
  }
  entries_.push_back(Entry{tag, version, std::move(name), std::move(payload)});
  return {};
}

Result<void> PackWriter::add_skeleton(std::string name, const Skeleton& skeleton) {
  if (skeleton.joint_count() == 0) {
    return make_error("pack writer: skeleton '" + name + "' has no joints");
  }
  for (const std::string& joint : skeleton.names()) {
    if (auto ok = check_payload_string(joint, "pack writer: skeleton '" + name + "': joint name");
        !ok) {
      return ok;
    }
  }
  return add_section(kSectionSkeleton, kSkeletonSectionVersion, std::move(name),
                     encode_skeleton(skeleton));
}

Result<void> PackWriter::add_clip_set(const ClipSet& clips) {
  const std::string who = "pack writer: clip set '" + clips.name + "'";
  if (auto ok = check_payload_string(clips.skeleton, who + ": skeleton name"); !ok) return ok;
  for (size_t i = 0; i < clips.clips.size(); ++i) {
    const Clip& c = clips.clips[i];
    if (auto ok = check_payload_string(c.name(), who + ": clip name"); !ok) return ok;
    if (c.frame_count() == 0) return make_error(who + ": clip " + std::to_string(i) + " is empty");
    if (c.joint_count() != clips.clips.front().joint_count()) {
      return make_error(who + ": clip '" + c.name() + "' has " + std::to_string(c.joint_count()) +
                        " joints but clip '" + clips.clips.front().name() + "' has " +
                        std::to_string(clips.clips.front().joint_count()));
    }
  }
  return add_section(kSectionClipSet, kClipSetSectionVersion, clips.name, encode_clip_set(clips));
}

Result<void> PackWriter::add_mesh(std::string name, const MeshSection& mesh) {
  const std::string who = "pack writer: mesh '" + name + "'";
  if (auto ok = check_payload_string(mesh.skeleton, who + ": skeleton name"); !ok) return ok;
  if (auto ok = check_payload_string(mesh.mesh.name, who + ": mesh name"); !ok) return ok;
  const size_t joints = mesh.mesh.inverse_bind.size();
  if (joints == 0 || joints > size_t(Skeleton::kMaxJoints)) {
    return make_error(who + ": " + std::to_string(joints) + " inverse bind matrices");
  }
  if (auto ok = mesh.mesh.validate(static_cast<int>(joints)); !ok) {
    return make_error(who + ": " + ok.error().message);
  }
  return add_section(kSectionMesh, kMeshSectionVersion, std::move(name), encode_mesh(mesh));
}

Result<void> PackWriter::add_clip_roles(std::string name, const ClipRoles& roles) {
  const std::string who = "pack writer: clip roles '" + name + "'";
  if (roles.clip_set.empty()) return make_error(who + ": no clip set named");
  if (auto ok = check_payload_string(roles.clip_set, who + ": clip set name"); !ok) return ok;
  if (roles.entries.size() > kMaxClipRoles) {
    return make_error(who + ": " + std::to_string(roles.entries.size()) + " roles (at most " +
                      std::to_string(kMaxClipRoles) + ")");
  }
  for (size_t i = 0; i < roles.entries.size(); ++i) {
    const ClipRoleEntry& e = roles.entries[i];
    if (e.role.empty()) return make_error(who + ": role " + std::to_string(i) + " has no name");
    if (e.clip.empty()) return make_error(who + ": role '" + e.role + "' names no clip");
    if (auto ok = check_payload_string(e.role, who + ": role name"); !ok) return ok;
    if (auto ok = check_payload_string(e.clip, who + ": clip name"); !ok) return ok;
    for (size_t k = 0; k < i; ++k) {
      if (roles.entries[k].role == e.role)
        return make_error(who + ": role '" + e.role + "' is listed twice");
    }
  }
  // When this pack already holds the clip set, every clip named must be in it (what
  // read_clip_roles checks on the runtime side).
  for (const Entry& entry : entries_) {
    if (entry.tag != kSectionClipSet || entry.name != roles.clip_set) continue;
    PackSection set;
    set.tag = entry.tag;
    set.version = entry.version;
    set.name = entry.name;
    set.data = entry.payload;
    auto names = read_clip_names(set);
    if (!names) return make_error(who + ": " + names.error().message);
    for (const ClipRoleEntry& e : roles.entries) {
      if (std::find(names->begin(), names->end(), e.clip) == names->end()) {
        return make_error(who + ": role '" + e.role + "' names clip '" + e.clip +
                          "', which clip set '" + roles.clip_set + "' does not hold");
      }
    }
  }
  return add_section(kSectionClipRoles, kClipRolesSectionVersion, std::move(name),
                     encode_clip_roles(roles));
}

std::vector<std::byte> PackWriter::bytes() const {
  using namespace pack_format;
  const auto aligned = [](uint64_t x) { return (x + kAlignment - 1) / kAlignment * kAlignment; };
  std::vector<uint64_t> offsets;
  uint64_t cursor = aligned(kHeaderSize + entries_.size() * kSectionEntrySize);
  for (const Entry& e : entries_) {
    offsets.push_back(cursor);
    cursor = aligned(cursor + e.payload.size());
  }
  const uint64_t total = cursor;

  PayloadWriter w;
  for (char c : kMagic) w.u8(static_cast<uint8_t>(c));
  w.u16(kVersion);
  w.u8(kLittleEndian);
  w.u8(0);
  w.u32(static_cast<uint32_t>(entries_.size()));
  w.u32(0);
  w.u64(total);
  w.u64(0);  // file hash, filled in below
  for (size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    w.u32(e.tag);
    w.u16(e.version);
    w.u16(0);
    w.u64(offsets[i]);
    w.u64(e.payload.size());
    w.u64(pack_hash(e.payload));
    for (size_t k = 0; k < 32; ++k) w.u8(k < e.name.size() ? static_cast<uint8_t>(e.name[k]) : 0);
  }
  for (const Entry& e : entries_) {
    w.align();
    w.bytes(e.payload);
  }
  w.align();
  std::vector<std::byte> out = w.take();
  const uint64_t h = pack_hash(std::span<const std::byte>(out).subspan(kHeaderSize));
  for (int i = 0; i < 8; ++i) out[24 + i] = std::byte(uint8_t(h >> (8 * i)));
  return out;
}

Result<void> PackWriter::write_file(const std::string& path) const {
  return write_file_atomic(path, bytes());
}

Result<void> write_file_atomic(const std::string& path, const std::vector<std::byte>& bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) {
      return make_error(path + ": cannot create folder " + target.parent_path().string() + ": " +
                        ec.message());
    }
  }
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) return make_error(path + ": cannot create " + temp + ": " + std::strerror(errno));
  bool ok = bytes.empty() || std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int saved = ok ? 0 : errno;
  // Flush to the disk before the rename, so a crash cannot leave a renamed but empty file.
  if (ok && (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0)) {
    ok = false;
    saved = errno;
  }
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    saved = errno;
  }
  if (!ok) {
    fs::remove(temp, ec);
    return make_error(path + ": write failed: " + std::strerror(saved));
  }
  fs::rename(temp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(temp, ec);
    return make_error(path + ": cannot replace the file: " + why);
  }
  return {};
}

}  // namespace anima::bake
