// Section decoders for SKEL, CLIP and MESH v1 (docs/pack-format.md). Every read goes through
// PayloadReader, which checks the bytes exist before it reads them and before anything is
// allocated for them, so a hostile count can never make a decoder allocate more than a small
// multiple of the payload size.
#include "anima/core/sections.h"

#include <bit>
#include <cmath>
#include <cstring>

namespace anima {
namespace {

constexpr size_t kAlign = 16;
constexpr size_t kMaxPayloadString = 255;

std::string section_label(const PackSection& s) {
  return "section " + fourcc_string(s.tag) + " '" + s.name + "': ";
}

// Sequential, bounds-checked reader over one payload. Methods return false after recording an
// error that names the payload byte offset; callers return error() straight away.
class PayloadReader {
 public:
  explicit PayloadReader(const PackSection& s) : data_(s.data), label_(section_label(s)) {}

  size_t offset() const { return pos_; }
  size_t remaining() const { return data_.size() - pos_; }
  Error error() const { return make_error(label_ + message_); }
  Error fail(std::string message) {
    message_ = std::move(message);
    return error();
  }

  // True when `bytes` more bytes exist; otherwise records why `what` cannot be read.
  bool need(uint64_t bytes, const std::string& what) {
    if (bytes <= remaining()) return true;
    message_ = what + " needs " + std::to_string(bytes) + " bytes at payload byte " +
               std::to_string(pos_) + " but only " + std::to_string(remaining()) +
               " remain (payload is " + std::to_string(data_.size()) + " bytes)";
    return false;
  }
  bool u32(uint32_t& out, const std::string& what) {
    if (!need(4, what)) return false;
    out = load_u32(pos_);
    pos_ += 4;
    return true;
  }
  bool zero_u32(const std::string& what) {
    const size_t at = pos_;
    uint32_t v = 0;
    if (!u32(v, what)) return false;
    if (v == 0) return true;
    message_ = what + " at payload byte " + std::to_string(at) + " is " + std::to_string(v) +
               " (expected 0)";
    return false;
  }
  bool f32(float& out, const std::string& what) {
    uint32_t bits = 0;
    if (!u32(bits, what)) return false;
    out = std::bit_cast<float>(bits);
    return true;
  }
  // u32 byte length, then that many bytes (no terminator, no NUL inside, at most 255).
  bool string(std::string& out, const std::string& what) {
    const size_t at = pos_;
    uint32_t len = 0;
    if (!u32(len, what + " length")) return false;
    if (len > kMaxPayloadString) {
      message_ = what + " at payload byte " + std::to_string(at) + " claims " +
                 std::to_string(len) + " bytes (at most " + std::to_string(kMaxPayloadString) + ")";
      return false;
    }
    if (!need(len, what)) return false;
    out.assign(reinterpret_cast<const char*>(data_.data() + pos_), len);
    if (out.find('\0') != std::string::npos) {
      message_ = what + " at payload byte " + std::to_string(at) + " contains a NUL byte";
      return false;
    }
    pos_ += len;
    return true;
  }
  // Zero padding up to the next 16-byte boundary of the payload.
  bool align() {
    const size_t pad = (kAlign - pos_ % kAlign) % kAlign;
    if (!need(pad, "alignment padding")) return false;
    for (size_t i = 0; i < pad; ++i) {
      if (data_[pos_ + i] != std::byte{0}) {
        message_ = "padding byte at payload byte " + std::to_string(pos_ + i) + " is not zero";
        return false;
      }
    }
    pos_ += pad;
    return true;
  }
  // `count` little-endian scalars of 2 or 4 bytes, converted with `convert`.
  template <class T, class Convert>
  bool array(std::vector<T>& out, uint64_t count, size_t width, const std::string& what,
             Convert convert) {
    if (!need(count * width, what)) return false;  // callers keep count < 2^40: no overflow
    out.resize(static_cast<size_t>(count));
    for (size_t i = 0; i < out.size(); ++i) {
      out[i] = convert(pos_);
      pos_ += width;
    }
    return true;
  }
  bool floats(std::vector<float>& out, uint64_t count, const std::string& what) {
    return array(out, count, 4, what,
                 [this](size_t at) { return std::bit_cast<float>(load_u32(at)); });
  }
  bool end() {
    if (pos_ == data_.size()) return true;
    message_ = std::to_string(remaining()) +
               " unexpected bytes after the last field at payload byte " + std::to_string(pos_);
    return false;
  }

  uint16_t load_u16(size_t at) const {
    return static_cast<uint16_t>(uint16_t(data_[at]) | uint16_t(data_[at + 1]) << 8);
  }
  uint32_t load_u32(size_t at) const {
    return uint32_t(data_[at]) | uint32_t(data_[at + 1]) << 8 | uint32_t(data_[at + 2]) << 16 |
           uint32_t(data_[at + 3]) << 24;
  }

 private:
  std::span<const std::byte> data_;
  std::string label_;
  std::string message_;
  size_t pos_ = 0;
};

Result<void> check_kind(const PackSection& s, uint32_t tag, uint16_t version) {
  if (s.tag != tag) {
    return make_error(section_label(s) + "is not a " + fourcc_string(tag) + " section");
  }
  if (s.version != version) {
    return make_error(section_label(s) + "unknown section version " + std::to_string(s.version) +
                      " (this runtime reads version " + std::to_string(version) + ")");
  }
  return {};
}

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

}  // namespace

Result<Skeleton> decode_skeleton(const PackSection& section) {
  if (auto ok = check_kind(section, kSectionSkeleton, kSkeletonSectionVersion); !ok) {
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
  const auto i16 = [&r](size_t at) { return static_cast<int16_t>(r.load_u16(at)); };
  if (!r.array(parents, n, 2, "parent indices", i16) || !r.align()) return r.error();
  if (!r.array(mirror, n, 2, "mirror map", i16) || !r.align()) return r.error();
  if (!r.floats(rest, uint64_t(n) * 10, "rest pose")) return r.error();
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
  if (auto ok = check_kind(section, kSectionClipSet, kClipSetSectionVersion); !ok) {
    return ok.error();
  }
  PayloadReader r(section);
  uint32_t count = 0;
  if (!r.u32(count, "clip count")) return r.error();
  for (int k = 0; k < 3; ++k) {
    if (!r.zero_u32("reserved field")) return r.error();
  }
  ClipSet set;
  if (!r.string(set.name, "clip set name") || !r.string(set.skeleton, "skeleton name") ||
      !r.align()) {
    return r.error();
  }
  if (set.name != section.name) {
    return r.fail("clip set name '" + set.name + "' differs from the section name");
  }
  // The smallest clip record (header, empty name, one frame of one joint) is 80 bytes.
  constexpr uint64_t kMinClipBytes = 80;
  if (uint64_t(count) * kMinClipBytes > r.remaining()) {
    return r.fail("clip count " + std::to_string(count) + " cannot fit in the " +
                  std::to_string(r.remaining()) + " bytes after payload byte " +
                  std::to_string(r.offset()));
  }
  set.clips.reserve(count);
  for (uint32_t c = 0; c < count; ++c) {
    const std::string who = "clip " + std::to_string(c);
    const size_t at = r.offset();
    float rate = 0.0f;
    uint32_t frames = 0, joints = 0, flags = 0;
    if (!r.f32(rate, who + " sample rate") || !r.u32(frames, who + " frame count") ||
        !r.u32(joints, who + " joint count") || !r.u32(flags, who + " flags")) {
      return r.error();
    }
    std::string name;
    if (!r.string(name, who + " name") || !r.align()) return r.error();
    const std::string named = who + " '" + name + "'";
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
    if (!r.floats(values, uint64_t(frames) * joints * 10, named + " frames") || !r.align()) {
      return r.error();
    }
    std::vector<RootSample> root;
    if (flags & 2u) {
      if (!r.floats(root_values, uint64_t(frames) * 3, named + " root track") || !r.align()) {
        return r.error();
      }
      root.resize(frames);
      for (size_t f = 0; f < frames; ++f) {
        root[f].position = glm::vec2(root_values[f * 3], root_values[f * 3 + 1]);
        root[f].yaw = root_values[f * 3 + 2];
      }
    }
    auto clip = Clip::create(std::move(name), rate, int(joints), to_transforms(values),
                             std::move(root), (flags & 1u) != 0);
    if (!clip) return r.fail(clip.error().message);
    set.clips.push_back(std::move(clip).value());
  }
  if (!r.end()) return r.error();
  return set;
}

Result<MeshSection> decode_mesh(const PackSection& section) {
  if (auto ok = check_kind(section, kSectionMesh, kMeshSectionVersion); !ok) return ok.error();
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
    if (!r.floats(f, uint64_t(v) * 3, what) || !r.align()) return false;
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
  if (!r.array(joints, uint64_t(v) * 4, 2, "joint indices",
               [&r](size_t at) { return r.load_u16(at); }) ||
      !r.align()) {
    return r.error();
  }
  m.joints.resize(v);
  for (size_t i = 0; i < v; ++i) {
    m.joints[i] =
        glm::u16vec4(joints[i * 4], joints[i * 4 + 1], joints[i * 4 + 2], joints[i * 4 + 3]);
  }
  if (!r.floats(f, uint64_t(v) * 4, "weights") || !r.align()) return r.error();
  m.weights.resize(v);
  for (size_t i = 0; i < v; ++i) {
    m.weights[i] = glm::vec4(f[i * 4], f[i * 4 + 1], f[i * 4 + 2], f[i * 4 + 3]);
  }
  if (!r.array(m.indices, ni, 4, "indices", [&r](size_t at) { return r.load_u32(at); }) ||
      !r.align()) {
    return r.error();
  }
  if (!r.floats(f, uint64_t(nj) * 16, "inverse bind matrices") || !r.end()) return r.error();
  m.inverse_bind.resize(nj);
  for (size_t j = 0; j < nj; ++j) {
    std::memcpy(&m.inverse_bind[j][0][0], &f[j * 16], 16 * sizeof(float));
  }
  if (auto ok = m.validate(int(nj)); !ok) return r.fail(ok.error().message);
  return out;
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

}  // namespace anima
