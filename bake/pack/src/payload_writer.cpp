// The shared section payload writer (anima/bake/payload_writer.h).
#include "anima/bake/payload_writer.h"

#include <bit>

namespace anima::bake {

Result<void> check_payload_string(std::string_view s, const std::string& what) {
  if (s.size() > kMaxPayloadString) {
    return make_error(what + " is " + std::to_string(s.size()) + " bytes (at most " +
                      std::to_string(kMaxPayloadString) + ")");
  }
  if (s.find('\0') != std::string_view::npos) return make_error(what + " contains a NUL byte");
  return {};
}

void PayloadWriter::u16(uint16_t v) {
  u8(uint8_t(v));
  u8(uint8_t(v >> 8));
}
void PayloadWriter::u32(uint32_t v) {
  for (int i = 0; i < 4; ++i) u8(uint8_t(v >> (8 * i)));
}
void PayloadWriter::u64(uint64_t v) {
  for (int i = 0; i < 8; ++i) u8(uint8_t(v >> (8 * i)));
}
void PayloadWriter::f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
void PayloadWriter::f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
void PayloadWriter::vec3(const glm::vec3& v) {
  f32(v.x);
  f32(v.y);
  f32(v.z);
}
void PayloadWriter::transform(const Transform& t) {
  vec3(t.translation);
  f32(t.rotation.x);
  f32(t.rotation.y);
  f32(t.rotation.z);
  f32(t.rotation.w);
  vec3(t.scale);
}
void PayloadWriter::string(std::string_view s) {
  u32(static_cast<uint32_t>(s.size()));
  for (char c : s) u8(static_cast<uint8_t>(c));
}
void PayloadWriter::align() {
  while (out_.size() % kPayloadAlignment != 0) u8(0);
}
void PayloadWriter::f64s(std::span<const double> v) {
  for (double x : v) f64(x);
}
void PayloadWriter::i32s(std::span<const int32_t> v) {
  for (int32_t x : v) i32(x);
}

}  // namespace anima::bake
