// PayloadWriter: the one writer every bake-side section encoder uses (SKEL, CLIP, MESH, ROLE,
// LATM, ...): the exact mirror of anima::PayloadReader (anima/core/payload.h). Little-endian
// scalars, strings as a u32 byte length and the bytes (at most kMaxPayloadString, no NUL), zero
// padding to 16-byte payload offsets (docs/pack-format.md, "Payload encoding").
//
// Writing never fails; what the reader would refuse is refused before encoding by
// check_payload_string() (PackWriter::add_* calls it for every string it writes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/payload.h"
#include "anima/core/result.h"
#include "anima/core/transform.h"

namespace anima::bake {

// Refuses a string the payload reader would refuse: over kMaxPayloadString bytes, or holding a
// NUL byte. `what` names it in the message ("pack writer: clip set 'x': clip name").
Result<void> check_payload_string(std::string_view s, const std::string& what);

class PayloadWriter {
 public:
  void u8(uint8_t v) { out_.push_back(std::byte{v}); }
  void u16(uint16_t v);
  void i16(int16_t v) { u16(static_cast<uint16_t>(v)); }
  void u32(uint32_t v);
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void u64(uint64_t v);
  void f32(float v);
  void f64(double v);
  void vec3(const glm::vec3& v);
  // Translation, rotation (x, y, z, w), scale: 10 f32.
  void transform(const Transform& t);
  // u32 length and the bytes; callers check the string with check_payload_string first.
  void string(std::string_view s);
  // Zero bytes up to the next multiple of 16.
  void align();
  void bytes(std::span<const std::byte> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  // Arrays of scalars, each followed by nothing (call align() where the layout pads).
  void f64s(std::span<const double> v);
  void i32s(std::span<const int32_t> v);

  size_t size() const { return out_.size(); }
  std::vector<std::byte>& out() { return out_; }
  std::vector<std::byte> take() { return std::move(out_); }

 private:
  std::vector<std::byte> out_;
};

}  // namespace anima::bake
