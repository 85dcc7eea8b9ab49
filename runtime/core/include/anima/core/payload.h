// PayloadReader: the one bounds-checked reader every runtime section decoder uses (SKEL, CLIP,
// MESH, ROLE in core; LATM in latent; every future kind), so that all sections share one string
// encoding, one padding rule and one error style (docs/pack-format.md, "Payload encoding").
//
// The reader walks one payload front to back. Each method checks that the bytes it needs exist
// *before* it reads or allocates anything, so a hostile count can never make a decoder allocate
// more than the payload holds (arrays are sized from bytes that are present; callers bound element
// counts whose elements are variable-sized, such as strings, with need() or fits() first). On
// failure a method returns false after recording one line naming what was read and the payload
// byte offset; the decoder then returns error(), which prefixes the section label:
//   "section CLIP 'moves': clip 0 name needs 9 bytes at payload byte 36 but only 4 remain ..."
// Little-endian throughout; strings are a u32 byte length (0-255) and that many bytes, no
// terminator, no NUL inside; align() consumes zero padding up to the next multiple of 16.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/result.h"

namespace anima {

inline constexpr size_t kPayloadAlignment = 16;
inline constexpr size_t kMaxPayloadString = 255;  // bytes in one payload string

// "section CLIP 'moves': " — the prefix of every payload error.
std::string section_label(const PackSection& section);
// Refuses a section of another tag or of a version this build does not read:
// "section SKEL 'x': unknown section version 2 (this runtime reads version 1)".
Result<void> check_section_kind(const PackSection& section, uint32_t tag, uint16_t version);

class PayloadReader {
 public:
  explicit PayloadReader(const PackSection& section);
  // A payload outside a pack (tests, tools); `label` prefixes errors ("section ROLE 'x': ").
  PayloadReader(std::span<const std::byte> data, std::string label);

  size_t offset() const { return pos_; }
  size_t size() const { return data_.size(); }
  size_t remaining() const { return data_.size() - pos_; }
  std::span<const std::byte> data() const { return data_; }

  // The recorded failure with the section label; fail() records `message` first.
  Error error() const;
  Error fail(std::string message);

  // True when `bytes` more bytes exist; otherwise records why `what` cannot be read.
  bool need(uint64_t bytes, std::string_view what);
  // True when `count` elements of at least `min_bytes` each can fit in what remains
  // (overflow-safe); otherwise records "<what> count N cannot fit ...". Use before reserving
  // variable-size elements.
  bool fits(uint64_t count, uint64_t min_bytes, std::string_view what);

  bool u8(uint8_t& out, std::string_view what);
  bool u16(uint16_t& out, std::string_view what);
  bool u32(uint32_t& out, std::string_view what);
  bool u64(uint64_t& out, std::string_view what);
  bool i32(int32_t& out, std::string_view what);
  bool f32(float& out, std::string_view what);
  bool f64(double& out, std::string_view what);
  // A u32 that must be 0 (reserved fields).
  bool zero_u32(std::string_view what);
  // A u32 that must lie in [lo, hi]; the message names the value, the field and its byte offset.
  bool u32_in(uint32_t& out, uint32_t lo, uint32_t hi, std::string_view what);
  // u32 length (at most kMaxPayloadString), then that many bytes, none of them NUL.
  bool string(std::string& out, std::string_view what);
  // Zero padding up to the next 16-byte payload offset.
  bool align();
  // Moves past `bytes` bytes without reading them.
  bool skip(uint64_t bytes, std::string_view what);

  // `count` little-endian scalars, checked to exist before the vector is sized.
  bool i16s(std::vector<int16_t>& out, uint64_t count, std::string_view what);
  bool u16s(std::vector<uint16_t>& out, uint64_t count, std::string_view what);
  bool u32s(std::vector<uint32_t>& out, uint64_t count, std::string_view what);
  bool i32s(std::vector<int32_t>& out, uint64_t count, std::string_view what);
  bool f32s(std::vector<float>& out, uint64_t count, std::string_view what);
  bool f64s(std::vector<double>& out, uint64_t count, std::string_view what);

  // True when every byte was consumed; otherwise records the trailing byte count.
  bool end();

  // Unchecked little-endian loads at absolute payload offsets (callers checked with need()).
  uint16_t load_u16(size_t at) const;
  uint32_t load_u32(size_t at) const;
  uint64_t load_u64(size_t at) const;

 private:
  template <class T>
  bool scalars(std::vector<T>& out, uint64_t count, size_t width, std::string_view what);

  std::span<const std::byte> data_;
  std::string label_;
  std::string message_;
  size_t pos_ = 0;
};

}  // namespace anima
