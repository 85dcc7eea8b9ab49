// The shared bounds-checked payload reader (anima/core/payload.h).
#include "anima/core/payload.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace anima {

std::string section_label(const PackSection& s) {
  return "section " + fourcc_string(s.tag) + " '" + s.name + "': ";
}

Result<void> check_section_kind(const PackSection& s, uint32_t tag, uint16_t version) {
  if (s.tag != tag) {
    return make_error(section_label(s) + "is not a " + fourcc_string(tag) + " section");
  }
  if (s.version != version) {
    return make_error(section_label(s) + "unknown section version " + std::to_string(s.version) +
                      " (this runtime reads version " + std::to_string(version) + ")");
  }
  return {};
}

PayloadReader::PayloadReader(const PackSection& s) : data_(s.data), label_(section_label(s)) {}

PayloadReader::PayloadReader(std::span<const std::byte> data, std::string label)
    : data_(data), label_(std::move(label)) {}

Error PayloadReader::error() const { return make_error(label_ + message_); }

Error PayloadReader::fail(std::string message) {
  message_ = std::move(message);
  return error();
}

bool PayloadReader::need(uint64_t bytes, std::string_view what) {
  if (bytes <= remaining()) return true;
  message_ = std::string(what) + " needs " + std::to_string(bytes) + " bytes at payload byte " +
             std::to_string(pos_) + " but only " + std::to_string(remaining()) +
             " remain (payload is " + std::to_string(data_.size()) + " bytes)";
  return false;
}

bool PayloadReader::fits(uint64_t count, uint64_t min_bytes, std::string_view what) {
  if (min_bytes == 0 || count <= remaining() / min_bytes) return true;
  message_ = std::string(what) + " count " + std::to_string(count) + " cannot fit in the " +
             std::to_string(remaining()) + " bytes after payload byte " + std::to_string(pos_);
  return false;
}

uint16_t PayloadReader::load_u16(size_t at) const {
  return static_cast<uint16_t>(uint16_t(data_[at]) | uint16_t(data_[at + 1]) << 8);
}
uint32_t PayloadReader::load_u32(size_t at) const {
  return uint32_t(data_[at]) | uint32_t(data_[at + 1]) << 8 | uint32_t(data_[at + 2]) << 16 |
         uint32_t(data_[at + 3]) << 24;
}
uint64_t PayloadReader::load_u64(size_t at) const {
  return uint64_t(load_u32(at)) | uint64_t(load_u32(at + 4)) << 32;
}

bool PayloadReader::u8(uint8_t& out, std::string_view what) {
  if (!need(1, what)) return false;
  out = static_cast<uint8_t>(data_[pos_]);
  pos_ += 1;
  return true;
}
bool PayloadReader::u16(uint16_t& out, std::string_view what) {
  if (!need(2, what)) return false;
  out = load_u16(pos_);
  pos_ += 2;
  return true;
}
bool PayloadReader::u32(uint32_t& out, std::string_view what) {
  if (!need(4, what)) return false;
  out = load_u32(pos_);
  pos_ += 4;
  return true;
}
bool PayloadReader::u64(uint64_t& out, std::string_view what) {
  if (!need(8, what)) return false;
  out = load_u64(pos_);
  pos_ += 8;
  return true;
}
bool PayloadReader::i32(int32_t& out, std::string_view what) {
  uint32_t v = 0;
  if (!u32(v, what)) return false;
  out = static_cast<int32_t>(v);
  return true;
}
bool PayloadReader::f32(float& out, std::string_view what) {
  uint32_t bits = 0;
  if (!u32(bits, what)) return false;
  out = std::bit_cast<float>(bits);
  return true;
}
bool PayloadReader::f64(double& out, std::string_view what) {
  uint64_t bits = 0;
  if (!u64(bits, what)) return false;
  out = std::bit_cast<double>(bits);
  return true;
}

bool PayloadReader::zero_u32(std::string_view what) {
  const size_t at = pos_;
  uint32_t v = 0;
  if (!u32(v, what)) return false;
  if (v == 0) return true;
  message_ = std::string(what) + " at payload byte " + std::to_string(at) + " is " +
             std::to_string(v) + " (expected 0)";
  return false;
}

bool PayloadReader::u32_in(uint32_t& out, uint32_t lo, uint32_t hi, std::string_view what) {
  const size_t at = pos_;
  if (!u32(out, what)) return false;
  if (out >= lo && out <= hi) return true;
  message_ = std::string(what) + " " + std::to_string(out) + " at payload byte " +
             std::to_string(at) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) +
             "]";
  return false;
}

bool PayloadReader::string(std::string& out, std::string_view what) {
  const size_t at = pos_;
  uint32_t len = 0;
  if (!u32(len, std::string(what) + " length")) return false;
  if (len > kMaxPayloadString) {
    message_ = std::string(what) + " at payload byte " + std::to_string(at) + " claims " +
               std::to_string(len) + " bytes (at most " + std::to_string(kMaxPayloadString) + ")";
    return false;
  }
  if (!need(len, what)) return false;
  const char* p = reinterpret_cast<const char*>(data_.data() + pos_);
  if (std::memchr(p, 0, len) != nullptr) {
    message_ =
        std::string(what) + " at payload byte " + std::to_string(at) + " contains a NUL byte";
    return false;
  }
  out.assign(p, len);
  pos_ += len;
  return true;
}

bool PayloadReader::align() {
  const size_t pad = (kPayloadAlignment - pos_ % kPayloadAlignment) % kPayloadAlignment;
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

bool PayloadReader::skip(uint64_t bytes, std::string_view what) {
  if (!need(bytes, what)) return false;
  pos_ += static_cast<size_t>(bytes);
  return true;
}

template <class T>
bool PayloadReader::scalars(std::vector<T>& out, uint64_t count, size_t width,
                            std::string_view what) {
  // Checked by division so that no count can overflow the byte total.
  if (count > remaining() / width) {
    const uint64_t bytes = count > UINT64_MAX / width ? UINT64_MAX : count * width;
    return need(bytes, what);
  }
  out.resize(static_cast<size_t>(count));
  for (size_t i = 0; i < out.size(); ++i, pos_ += width) {
    if constexpr (sizeof(T) == 2) {
      out[i] = static_cast<T>(load_u16(pos_));
    } else if constexpr (std::is_same_v<T, float>) {
      out[i] = std::bit_cast<float>(load_u32(pos_));
    } else if constexpr (std::is_same_v<T, double>) {
      out[i] = std::bit_cast<double>(load_u64(pos_));
    } else {
      out[i] = static_cast<T>(load_u32(pos_));
    }
  }
  return true;
}

bool PayloadReader::i16s(std::vector<int16_t>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 2, what);
}
bool PayloadReader::u16s(std::vector<uint16_t>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 2, what);
}
bool PayloadReader::u32s(std::vector<uint32_t>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 4, what);
}
bool PayloadReader::i32s(std::vector<int32_t>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 4, what);
}
bool PayloadReader::f32s(std::vector<float>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 4, what);
}
bool PayloadReader::f64s(std::vector<double>& out, uint64_t count, std::string_view what) {
  return scalars(out, count, 8, what);
}

bool PayloadReader::end() {
  if (pos_ == data_.size()) return true;
  message_ = std::to_string(remaining()) +
             " unexpected bytes after the last field at payload byte " + std::to_string(pos_);
  return false;
}

}  // namespace anima
