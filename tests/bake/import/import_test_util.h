// Helpers for the importer tests: a tiny glTF JSON builder (one base64-embedded buffer) and FK
// comparisons between clips.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/pose.h"
#include "anima/core/skeleton.h"

namespace anima::test {

inline std::string base64(const std::vector<unsigned char>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = in[i] << 16 | in[i + 1] << 8 | in[i + 2];
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = in[i] << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = in[i] << 16 | in[i + 1] << 8;
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

// Accumulates binary data and accessor/bufferView JSON; the test writes nodes, skins and
// animations by hand and calls json() to get the complete document.
class GltfFixture {
 public:
  // Adds float data as a new view + accessor; returns the accessor index.
  int floats(const std::vector<float>& v, const char* type, bool minmax = false) {
    return add(v.data(), v.size() * 4, 5126, type, v.size() / comps(type), minmax ? &v : nullptr);
  }
  int u16(const std::vector<uint16_t>& v, const char* type) {
    return add(v.data(), v.size() * 2, 5123, type, v.size() / comps(type), nullptr);
  }
  int u8(const std::vector<uint8_t>& v, const char* type) {
    return add(v.data(), v.size(), 5121, type, v.size() / comps(type), nullptr);
  }
  // Full document; `body` holds the remaining top-level members ("nodes": ..., ...).
  std::string json(const std::string& body) const {
    // tinygltf refuses an empty data URI, so an unused buffer carries four zero bytes.
    const std::vector<unsigned char> data =
        data_.empty() ? std::vector<unsigned char>(4, 0) : data_;
    std::string s = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" +
                    std::to_string(data.size()) +
                    ",\"uri\":\"data:application/octet-stream;base64," + base64(data) + "\"}]";
    s += ",\"bufferViews\":[" + views_ + "],\"accessors\":[" + accessors_ + "]";
    if (!body.empty()) s += "," + body;
    return s + "}";
  }

 private:
  static size_t comps(const std::string& t) {
    if (t == "SCALAR") return 1;
    if (t == "VEC2") return 2;
    if (t == "VEC3") return 3;
    if (t == "VEC4") return 4;
    return 16;
  }
  int add(const void* p, size_t bytes, int ctype, const char* type, size_t count,
          const std::vector<float>* minmax) {
    while (data_.size() % 4) data_.push_back(0);
    const size_t offset = data_.size();
    data_.resize(offset + bytes);
    std::memcpy(data_.data() + offset, p, bytes);
    if (!views_.empty()) views_ += ",";
    views_ += "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) +
              ",\"byteLength\":" + std::to_string(bytes) + "}";
    if (!accessors_.empty()) accessors_ += ",";
    accessors_ += "{\"bufferView\":" + std::to_string(view_count_) +
                  ",\"componentType\":" + std::to_string(ctype) +
                  ",\"count\":" + std::to_string(count) + ",\"type\":\"" + type + "\"";
    if (minmax) {
      const size_t c = comps(type);
      std::string lo, hi;
      for (size_t k = 0; k < c; ++k) {
        float a = (*minmax)[k], b = (*minmax)[k];
        for (size_t i = k; i < minmax->size(); i += c) {
          a = std::min(a, (*minmax)[i]);
          b = std::max(b, (*minmax)[i]);
        }
        lo += (k ? "," : "") + std::to_string(a);
        hi += (k ? "," : "") + std::to_string(b);
      }
      accessors_ += ",\"min\":[" + lo + "],\"max\":[" + hi + "]";
    }
    accessors_ += "}";
    ++view_count_;
    return accessor_count_++;
  }

  std::vector<unsigned char> data_;
  std::string views_, accessors_;
  int view_count_ = 0;
  int accessor_count_ = 0;
};

// Angle between two rotations, accurate down to 1e-7 rad (an acos of the dot product in float
// cannot resolve angles below about 7e-4 rad).
inline float rotation_angle(const glm::quat& a, const glm::quat& b) {
  const glm::dquat d = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return static_cast<float>(2.0 * std::atan2(v, std::fabs(d.w)));
}

// Largest model-space position and rotation differences between two clips on two skeletons
// with the same joints, over every `step`-th frame (and the last).
struct FkDiff {
  float position = 0.0f;
  float rotation = 0.0f;
  int frames_compared = 0;
};
inline FkDiff fk_diff(const Skeleton& sa, const Clip& a, const Skeleton& sb, const Clip& b,
                      int step = 1) {
  FkDiff d;
  REQUIRE(a.joint_count() == b.joint_count());
  REQUIRE(a.frame_count() == b.frame_count());
  const int n = a.joint_count();
  std::vector<Transform> ma(n), mb(n);
  const int last = a.frame_count() - 1;
  for (int f = 0;; f = std::min(f + step, last)) {
    fk_transforms(sa, a.frame(f), ma);
    fk_transforms(sb, b.frame(f), mb);
    for (int j = 0; j < n; ++j) {
      d.position = std::max(d.position, glm::length(ma[j].translation - mb[j].translation));
      d.rotation = std::max(d.rotation, rotation_angle(ma[j].rotation, mb[j].rotation));
    }
    ++d.frames_compared;
    if (f == last) break;
  }
  return d;
}

}  // namespace anima::test
