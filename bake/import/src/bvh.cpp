// BVH importer. A single pass over the text: an iterative hierarchy parser (an explicit block
// stack, so deep nesting cannot exhaust the call stack) followed by a line-oriented motion parser
// that turns each motion line straight into one frame of local transforms. Memory grows only with
// lines actually present, never with the declared `Frames:` count.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "anima/bake/import.h"
#include "import_util.h"

namespace anima::bake {
namespace {

enum class Channel : uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

struct BvhJoint {
  std::string name;
  int parent = -1;
  int line = 0;
  bool has_offset = false;
  glm::dvec3 offset{0.0};
  std::vector<Channel> channels;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.front()) || s.front() == '\n')) s.remove_prefix(1);
  while (!s.empty() && (is_space(s.back()) || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

// Shows a token in a message without letting hostile bytes make it long or multi-line.
std::string quote(std::string_view token) {
  std::string out = "'";
  for (size_t i = 0; i < token.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    out += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (token.size() > 40) out += "...";
  return out + "'";
}

// Parses a whole token as a finite number (from_chars: locale-independent; '+' allowed).
bool parse_number(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size() && std::isfinite(out);
}

bool parse_int(std::string_view token, long long& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

bool parse_channel(std::string_view t, Channel& c) {
  static constexpr std::pair<const char*, Channel> kNames[] = {
      {"Xposition", Channel::kXpos}, {"Yposition", Channel::kYpos}, {"Zposition", Channel::kZpos},
      {"Xrotation", Channel::kXrot}, {"Yrotation", Channel::kYrot}, {"Zrotation", Channel::kZrot}};
  for (const auto& [name, value] : kNames) {
    if (iequals(t, name)) {
      c = value;
      return true;
    }
  }
  return false;
}

// Walks the text token by token, counting lines ('\n', "\r\n" and a lone '\r' each end one).
class Cursor {
 public:
  explicit Cursor(std::string_view text) : text_(text) {}

  int line() const { return line_; }
  size_t pos() const { return pos_; }

  // Next whitespace-separated token; empty at the end of the text. line() is its line afterwards.
  std::string_view token() {
    skip_space();
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    return text_.substr(start, pos_ - start);
  }
  // The rest of the current line, trimmed (joint names may contain spaces).
  std::string_view rest_of_line() {
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && !lone_cr(pos_)) ++pos_;
    return trim(text_.substr(start, pos_ - start));
  }
  // Skips to the start of the next line.
  void next_line() {
    rest_of_line();
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }
  // The next raw line (without its terminator) and whether one was left.
  bool read_line(std::string_view& out) {
    if (pos_ >= text_.size()) return false;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && !lone_cr(pos_)) ++pos_;
    out = text_.substr(start, pos_ - start);
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
    return true;
  }
  size_t remaining() const { return text_.size() - pos_; }

 private:
  bool lone_cr(size_t i) const {
    return text_[i] == '\r' && (i + 1 >= text_.size() || text_[i + 1] != '\n');
  }
  void skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n' || lone_cr(pos_)) {
        ++line_;
      } else if (!is_space(c)) {
        break;
      }
      ++pos_;
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, std::string_view source, const BvhOptions& options)
      : cur_(text), source_(source), options_(options) {}

  Result<ImportedAsset> run();

 private:
  Error error_at(int line, const std::string& what) const {
    return make_error(std::string(source_) + ":" + std::to_string(line) + ": " + what);
  }
  std::string where(int line) const { return std::string(source_) + ":" + std::to_string(line); }

  Result<void> parse_hierarchy();
  Result<void> parse_joint_header(bool root);
  Result<void> parse_offset();
  Result<void> parse_channels();
  Result<void> parse_motion(ImportedAsset& asset);
  Result<void> expect_open_brace(bool already_seen);
  void convert_frame(const double* values, Transform* out) const;

  struct Block {
    int joint;  // -1 for an End Site
    int line;
  };

  Cursor cur_;
  std::string_view source_;
  const BvhOptions& options_;
  std::vector<BvhJoint> joints_;
  std::vector<Block> stack_;
  std::unordered_map<std::string, int> name_lines_;
  std::vector<std::string> warnings_;
  size_t channel_count_ = 0;
};

Result<void> BvhParser::expect_open_brace(bool already_seen) {
  if (already_seen) return {};
  const std::string_view t = cur_.token();
  if (t != "{") {
    return error_at(cur_.line(),
                    "expected '{' but found " + (t.empty() ? "the end of the file" : quote(t)));
  }
  return {};
}

Result<void> BvhParser::parse_joint_header(bool root) {
  const int line = cur_.line();
  const char* keyword = root ? "ROOT" : "JOINT";
  if (root && !joints_.empty()) {
    return error_at(line, "a second ROOT: files with several skeletons are not supported");
  }
  if (!root && stack_.empty()) return error_at(line, "JOINT outside the ROOT block");
  if (!stack_.empty() && stack_.back().joint < 0) {
    return error_at(line, std::string(keyword) + " inside an End Site block");
  }
  if (joints_.size() >= static_cast<size_t>(Skeleton::kMaxJoints)) {
    return error_at(line, "more than " + std::to_string(Skeleton::kMaxJoints) + " joints");
  }
  std::string_view name = cur_.rest_of_line();
  bool brace = false;
  if (!name.empty() && name.back() == '{') {
    brace = true;
    name = trim(name.substr(0, name.size() - 1));
  }
  if (name.empty()) return error_at(line, std::string(keyword) + " needs a joint name");
  if (name.size() > static_cast<size_t>(Skeleton::kMaxNameLength) - 8) {
    return error_at(line, "joint name is longer than " +
                              std::to_string(Skeleton::kMaxNameLength - 8) + " bytes");
  }
  BvhJoint joint;
  joint.name = std::string(name);
  joint.line = line;
  joint.parent = stack_.empty() ? -1 : stack_.back().joint;
  if (auto it = name_lines_.find(joint.name); it != name_lines_.end()) {
    std::string renamed;
    for (int k = 2;; ++k) {
      renamed = joint.name + "_" + std::to_string(k);
      if (!name_lines_.count(renamed)) break;
    }
    warnings_.push_back(where(line) + ": joint name " + quote(joint.name) +
                        " repeats (first at line " + std::to_string(it->second) + "); renamed to " +
                        quote(renamed));
    joint.name = renamed;
  }
  name_lines_.emplace(joint.name, line);
  if (auto r = expect_open_brace(brace); !r) return r;
  stack_.push_back({static_cast<int>(joints_.size()), line});
  joints_.push_back(std::move(joint));
  return {};
}

Result<void> BvhParser::parse_offset() {
  const int line = cur_.line();
  if (stack_.empty()) return error_at(line, "OFFSET outside a joint block");
  glm::dvec3 v(0.0);
  for (int k = 0; k < 3; ++k) {
    const std::string_view t = cur_.token();
    if (t.empty() || !parse_number(t, v[k])) {
      return error_at(cur_.line(), "OFFSET needs 3 numbers; value " + std::to_string(k + 1) +
                                       " is " + (t.empty() ? "missing" : quote(t)));
    }
  }
  const int j = stack_.back().joint;
  if (j < 0) return {};  // End Site offsets only draw a bone tip.
  if (joints_[j].has_offset)
    return error_at(line, "second OFFSET for joint " + quote(joints_[j].name));
  joints_[j].has_offset = true;
  joints_[j].offset = v * static_cast<double>(options_.unit_scale);
  return {};
}

Result<void> BvhParser::parse_channels() {
  const int line = cur_.line();
  if (stack_.empty() || stack_.back().joint < 0) {
    return error_at(line, "CHANNELS outside a joint block");
  }
  BvhJoint& joint = joints_[stack_.back().joint];
  if (!joint.channels.empty())
    return error_at(line, "second CHANNELS for joint " + quote(joint.name));
  const std::string_view count_token = cur_.token();
  long long count = 0;
  if (!parse_int(count_token, count) || count < 0 || count > 6) {
    return error_at(line, "CHANNELS count must be 0 to 6, found " + quote(count_token));
  }
  unsigned seen = 0;
  for (long long k = 0; k < count; ++k) {
    const std::string_view t = cur_.token();
    Channel c;
    if (t.empty() || !parse_channel(t, c)) {
      return error_at(cur_.line(), "expected a channel name (Xposition ... Zrotation) but found " +
                                       (t.empty() ? std::string("the end of the file") : quote(t)));
    }
    if (seen & (1u << static_cast<unsigned>(c))) {
      return error_at(cur_.line(), "channel " + quote(t) + " listed twice");
    }
    seen |= 1u << static_cast<unsigned>(c);
    joint.channels.push_back(c);
  }
  channel_count_ += joint.channels.size();
  return {};
}

Result<void> BvhParser::parse_hierarchy() {
  std::string_view t = cur_.token();
  if (!iequals(t, "HIERARCHY")) {
    return error_at(cur_.line(), "expected HIERARCHY but found " +
                                     (t.empty() ? std::string("an empty file") : quote(t)));
  }
  for (;;) {
    t = cur_.token();
    const int line = cur_.line();
    if (t.empty()) {
      if (joints_.empty()) return error_at(line, "file ends before ROOT");
      if (stack_.empty()) return error_at(line, "file ends before MOTION");
      return error_at(
          line, "file ends inside the block opened at line " + std::to_string(stack_.back().line));
    }
    if (stack_.empty() && !joints_.empty()) {
      if (iequals(t, "MOTION")) return {};
      if (iequals(t, "ROOT")) return parse_joint_header(true);  // reports the second ROOT
      return error_at(line, "expected MOTION after the hierarchy but found " + quote(t));
    }
    if (iequals(t, "ROOT") || iequals(t, "JOINT")) {
      if (auto r = parse_joint_header(iequals(t, "ROOT")); !r) return r;
    } else if (iequals(t, "End")) {
      if (stack_.empty() || stack_.back().joint < 0) {
        return error_at(line, "End Site outside a joint block");
      }
      std::string_view rest = cur_.rest_of_line();
      bool brace = false;
      if (!rest.empty() && rest.back() == '{') {
        brace = true;
        rest = trim(rest.substr(0, rest.size() - 1));
      }
      if (!iequals(rest, "Site")) return error_at(line, "expected 'End Site'");
      if (auto r = expect_open_brace(brace); !r) return r;
      stack_.push_back({-1, line});
    } else if (iequals(t, "OFFSET")) {
      if (auto r = parse_offset(); !r) return r;
    } else if (iequals(t, "CHANNELS")) {
      if (auto r = parse_channels(); !r) return r;
    } else if (t == "}") {
      if (stack_.empty()) return error_at(line, "'}' without an open block");
      const Block b = stack_.back();
      if (b.joint >= 0 && !joints_[b.joint].has_offset) {
        return error_at(line, "joint " + quote(joints_[b.joint].name) + " (line " +
                                  std::to_string(b.line) + ") has no OFFSET");
      }
      stack_.pop_back();
    } else if (stack_.empty()) {
      return error_at(line, "expected ROOT but found " + quote(t));
    } else {
      return error_at(line,
                      "expected OFFSET, CHANNELS, JOINT, End Site or '}' but found " + quote(t));
    }
  }
}

void BvhParser::convert_frame(const double* values, Transform* out) const {
  for (size_t j = 0; j < joints_.size(); ++j) {
    const BvhJoint& joint = joints_[j];
    glm::dvec3 t = joint.offset;
    glm::dquat q(1.0, 0.0, 0.0, 0.0);
    for (const Channel c : joint.channels) {
      const double v = *values++;
      const double s = static_cast<double>(options_.unit_scale);
      switch (c) {
        case Channel::kXpos:
          t.x = v * s;
          break;
        case Channel::kYpos:
          t.y = v * s;
          break;
        case Channel::kZpos:
          t.z = v * s;
          break;
        case Channel::kXrot:
          q = q * glm::angleAxis(glm::radians(v), glm::dvec3(1, 0, 0));
          break;
        case Channel::kYrot:
          q = q * glm::angleAxis(glm::radians(v), glm::dvec3(0, 1, 0));
          break;
        case Channel::kZrot:
          q = q * glm::angleAxis(glm::radians(v), glm::dvec3(0, 0, 1));
          break;
      }
    }
    out[j].translation = glm::vec3(t);
    out[j].rotation = glm::quat(glm::normalize(q));
    out[j].scale = glm::vec3(1.0f);
  }
}

Result<void> BvhParser::parse_motion(ImportedAsset& asset) {
  // "Frames: N" (also "Frames : N").
  std::string_view t = cur_.token();
  const int frames_line = cur_.line();
  if (iequals(t, "Frames")) {
    if (cur_.token() != ":") return error_at(frames_line, "expected 'Frames:'");
  } else if (!iequals(t, "Frames:")) {
    return error_at(frames_line, "expected 'Frames:' after MOTION but found " +
                                     (t.empty() ? std::string("the end of the file") : quote(t)));
  }
  t = cur_.token();
  long long declared = 0;
  if (!parse_int(t, declared) || declared < 0) {
    return error_at(cur_.line(), "Frames: needs a non-negative whole number, found " + quote(t));
  }
  if (declared > Clip::kMaxFrames) {
    return error_at(frames_line, "Frames: " + std::to_string(declared) +
                                     " is more than the limit of " +
                                     std::to_string(Clip::kMaxFrames));
  }
  // "Frame Time: T" (also "Frame Time : T").
  t = cur_.token();
  const int time_line = cur_.line();
  if (!iequals(t, "Frame")) {
    return error_at(time_line, "expected 'Frame Time:' but found " +
                                   (t.empty() ? std::string("the end of the file") : quote(t)));
  }
  t = cur_.token();
  if (iequals(t, "Time")) {
    if (cur_.token() != ":") return error_at(time_line, "expected 'Frame Time:'");
  } else if (!iequals(t, "Time:")) {
    return error_at(time_line, "expected 'Frame Time:'");
  }
  t = cur_.token();
  double frame_time = 0.0;
  if (!parse_number(t, frame_time) || !(frame_time >= 1e-3) || frame_time > 3600.0) {
    return error_at(cur_.line(),
                    "Frame Time: must be a number of seconds in [0.001, 3600], found " + quote(t));
  }
  if (!cur_.rest_of_line().empty()) {
    return error_at(cur_.line(), "unexpected text after the Frame Time value");
  }
  cur_.next_line();

  const size_t joint_count = joints_.size();
  if (channel_count_ == 0 && declared > 0) {
    return error_at(frames_line, "the hierarchy declares no channels, so frames carry no data");
  }
  // Each value needs at least a digit and a separator, so the bytes left bound the frame count
  // before anything is allocated for it.
  const size_t per_frame = std::max<size_t>(2 * channel_count_, 1);
  const size_t max_lines = cur_.remaining() / per_frame + 1;
  const size_t transform_cap = kMaxImportTransforms / joint_count;
  std::vector<Transform> frames;
  frames.reserve(std::min({static_cast<size_t>(declared), max_lines, transform_cap}) * joint_count);

  std::vector<double> values(channel_count_);
  size_t frame_count = 0;
  int last_line = cur_.line();
  std::string_view line;
  while (channel_count_ > 0) {
    const int number = cur_.line();
    if (!cur_.read_line(line)) break;
    line = trim(line);
    if (line.empty()) continue;
    last_line = number;
    if (frame_count >= static_cast<size_t>(Clip::kMaxFrames) || frame_count >= transform_cap) {
      return error_at(
          number, "more than " + std::to_string(std::min<size_t>(Clip::kMaxFrames, transform_cap)) +
                      " motion frames for " + std::to_string(joint_count) + " joints");
    }
    size_t n = 0;
    size_t p = 0;
    while (p < line.size()) {
      while (p < line.size() && is_space(line[p])) ++p;
      if (p >= line.size()) break;
      size_t e = p;
      while (e < line.size() && !is_space(line[e])) ++e;
      const std::string_view token = line.substr(p, e - p);
      if (n < channel_count_ && !parse_number(token, values[n])) {
        return error_at(number, "motion frame " + std::to_string(frame_count + 1) + ": value " +
                                    std::to_string(n + 1) + " " + quote(token) +
                                    " is not a finite number");
      }
      ++n;
      p = e;
    }
    if (n != channel_count_) {
      return error_at(number, "motion frame " + std::to_string(frame_count + 1) + " has " +
                                  std::to_string(n) + " values, expected " +
                                  std::to_string(channel_count_) + " (one per channel)");
    }
    frames.resize(frames.size() + joint_count);
    convert_frame(values.data(), frames.data() + frames.size() - joint_count);
    ++frame_count;
  }

  const std::string header = "header says Frames: " + std::to_string(declared) + " (line " +
                             std::to_string(frames_line) + ")";
  if (frame_count < static_cast<size_t>(declared)) {
    return error_at(frame_count == 0 ? time_line + 1 : last_line + 1,
                    "expected motion frame " + std::to_string(frame_count + 1) +
                        " but the file ends; " + header + " but only " +
                        std::to_string(frame_count) + " motion lines follow");
  }
  if (frame_count > static_cast<size_t>(declared)) {
    warnings_.push_back(where(frames_line) + ": header says Frames: " + std::to_string(declared) +
                        " but " + std::to_string(frame_count) +
                        " motion lines follow; imported all " + std::to_string(frame_count));
  }
  if (frame_count == 0) {
    warnings_.push_back(where(frames_line) + ": no motion frames; imported the skeleton only");
    return {};
  }

  double rate = 1.0 / frame_time;
  if (std::fabs(rate - std::round(rate)) <= 5e-4 * rate) rate = std::round(rate);
  std::string clip_name = std::filesystem::path(std::string(source_)).stem().string();
  if (clip_name.empty()) clip_name = "clip";
  auto clip = Clip::create(std::move(clip_name), static_cast<float>(rate),
                           static_cast<int>(joint_count), std::move(frames));
  if (!clip) return error_at(frames_line, clip.error().message);
  asset.clips.push_back(std::move(clip.value()));
  return {};
}

Result<ImportedAsset> BvhParser::run() {
  if (!(std::isfinite(options_.unit_scale) && options_.unit_scale > 0.0f)) {
    return make_error(std::string(source_) + ": unit scale must be a positive number");
  }
  if (auto r = parse_hierarchy(); !r) return r.error();

  std::vector<std::string> names;
  std::vector<int16_t> parents;
  std::vector<Transform> rest;
  for (const BvhJoint& j : joints_) {
    names.push_back(j.name);
    parents.push_back(static_cast<int16_t>(j.parent));
    Transform t;
    t.translation = glm::vec3(j.offset);
    rest.push_back(t);
  }
  auto skeleton = Skeleton::create(std::move(names), std::move(parents), std::move(rest));
  if (!skeleton) return error_at(joints_.empty() ? 1 : joints_[0].line, skeleton.error().message);

  ImportedAsset asset;
  asset.skeleton = std::move(skeleton.value());
  if (auto r = parse_motion(asset); !r) return r.error();
  asset.warnings = std::move(warnings_);
  return asset;
}

}  // namespace

Result<ImportedAsset> parse_bvh(std::string_view text, std::string_view source,
                                const BvhOptions& options) {
  if (text.size() > options.max_file_bytes) {
    return make_error(std::string(source) + ": " + std::to_string(text.size()) +
                      " bytes is more than the limit of " + std::to_string(options.max_file_bytes));
  }
  // A UTF-8 byte order mark is harmless; skip it rather than report it as a token.
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  BvhParser parser(text, source, options);
  return parser.run();
}

Result<ImportedAsset> import_bvh(const std::string& path, const BvhOptions& options) {
  auto bytes = read_text_file(path, options.max_file_bytes);
  if (!bytes) return bytes.error();
  return parse_bvh(*bytes, path, options);
}

}  // namespace anima::bake
