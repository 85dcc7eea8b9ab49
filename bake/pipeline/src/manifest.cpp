// Manifest parsing, validation and expansion into bake steps (anima/bake/manifest.h).
//
// Every entry of a manifest section is handled by a step kind from kKinds below: the kind names
// the fields it accepts and turns the entry into one step (inputs, anima-bake arguments,
// references to other entries). Adding a step kind is adding one row and one expand function;
// docs/content-pipeline.md walks through it. Errors inside this file are thrown as ManifestError
// and turned into an Error at the public boundary, so nothing throws across the API.
#include "anima/bake/manifest.h"

#include <algorithm>
#include <span>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <queue>
#include <set>
#include <sstream>
#include <utility>

#include "anima/bake/clip_roles.h"
#include "anima/core/clip.h"

namespace anima::bake {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct ManifestError {
  std::string message;
};

[[noreturn]] void throw_error(std::string message) { throw ManifestError{std::move(message)}; }

// Quotes a user string for a message, keeping the message one printable line.
std::string quote(std::string_view s) {
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < 80; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      out += '?';
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > 80) out += "...";
  return out + "'";
}

// Shortest round-trip digits in plain notation ("0.056444", "1000000"), for command lines and
// messages alike; the buffer fits any double in fixed notation.
std::string format_number(double v) {
  char buf[400];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::to_string(v);
}

// "'a'", "'a' or 'b'", "one of 'a', 'b', 'c'".
std::string alternatives(const std::vector<std::string_view>& names) {
  if (names.size() == 1) return quote(names[0]);
  if (names.size() == 2) return quote(names[0]) + " or " + quote(names[1]);
  std::string out = "one of ";
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + quote(names[i]);
  return out;
}

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + std::string(names[i]);
  return out;
}

// A name becomes a file name (<name>.anpk) and a section name inside packs.
bool valid_name(std::string_view s) {
  if (s.empty() || s.size() > 64 || s[0] == '.' || s[0] == '-') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

// ---------------------------------------------------------------------------------------------
// Parsing with a depth limit and duplicate-key detection (nlohmann keeps the last duplicate
// silently, which would hide a copy-paste mistake).

class ParseGuard {
 public:
  explicit ParseGuard(std::string source) : source_(std::move(source)) {}

  bool operator()(int /*depth*/, Json::parse_event_t event, Json& parsed) {
    using E = Json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        if (frames_.size() >= static_cast<size_t>(kMaxManifestDepth)) {
          throw_error(source_ + ": " + path() + ": nested deeper than " +
                      std::to_string(kMaxManifestDepth) + " levels");
        }
        frames_.push_back(Frame{event == E::object_start, {}, 0, {}});
        break;
      case E::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw_error(source_ + ": " + path() + ": duplicate key");
        }
        break;
      }
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        advance();
        break;
      case E::value:
        advance();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool object;
    std::string key;
    size_t index;
    std::set<std::string> keys;
  };

  void advance() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }

  std::string path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.object) {
        if (!f.key.empty() || &f != &frames_.back()) out += (out.empty() ? "" : ".") + f.key;
      } else {
        out += "[" + std::to_string(f.index) + "]";
      }
    }
    return out.empty() ? "(top level)" : out;
  }

  std::string source_;
  std::vector<Frame> frames_;
};

Json parse_json(std::string_view text, const std::string& source) {
  if (text.size() > kMaxManifestBytes) {
    throw_error(source + ": manifest is " + std::to_string(text.size()) +
                " bytes, more than the limit of " + std::to_string(kMaxManifestBytes));
  }
  ParseGuard guard(source);
  try {
    return Json::parse(text.begin(), text.end(), std::ref(guard), true, false);
  } catch (const Json::parse_error& e) {
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    throw_error(source + ": invalid JSON: " + what);
  } catch (const Json::exception& e) {
    throw_error(source + ": invalid JSON: " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Expansion context and entry reader.

struct Draft {
  std::string section;
  std::string path;  // "characters[0]"
  std::string kind_label;
  std::string name;
  std::vector<std::string> inputs;
  std::vector<std::pair<std::string, std::string>> refs;  // (JSON path of the field, entry name)
  std::vector<std::string> ref_sections;                  // the section each ref must name
  std::vector<std::string> args;
  bool needs_motiondata = false;
};

class Context {
 public:
  Context(std::string source, fs::path base_dir, fs::path out_dir, const PlanOptions& options,
          const Json& root)
      : source_(std::move(source)),
        base_dir_(std::move(base_dir)),
        out_dir_(std::move(out_dir)),
        options_(options),
        root_(root) {}

  // The entry of `section` named `name` and its JSON path ("models[0]"), or nullptr. For a kind
  // that takes another entry's fields (a matching database indexes an embed model's clips).
  const Json* find_entry(const std::string& section, const std::string& name,
                         std::string& path) const {
    if (!root_.contains(section) || !root_.at(section).is_array()) return nullptr;
    const Json& list = root_.at(section);
    for (size_t i = 0; i < list.size(); ++i) {
      const Json& e = list[i];
      if (e.is_object() && e.contains("name") && e.at("name").is_string() &&
          e.at("name").get<std::string>() == name) {
        path = section + "[" + std::to_string(i) + "]";
        return &e;
      }
    }
    return nullptr;
  }

  [[noreturn]] void error(const std::string& path, const std::string& what) const {
    throw_error(source_ + ": " + path + ": " + what);
  }
  const std::string& source() const { return source_; }

  std::string output_for(const std::string& name) const {
    return (out_dir_ / (name + ".anpk")).lexically_normal().string();
  }

  // Resolves a manifest path: relative to the manifest's folder, or under the motion data folder
  // for "$motiondata/...". Checks that the file exists unless the entry will be skipped.
  std::string resolve(const std::string& raw, const std::string& path, Draft& draft) const {
    if (raw.empty()) error(path, "expected a non-empty path");
    if (std::any_of(raw.begin(), raw.end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
      error(path, "path contains a control character");
    }
    fs::path resolved;
    static constexpr std::string_view kMotiondata = "$motiondata/";
    if (raw.rfind(kMotiondata, 0) == 0) {
      if (options_.motiondata_dir.empty()) {
        draft.needs_motiondata = true;
        return raw;
      }
      resolved = fs::absolute(fs::path(options_.motiondata_dir)) / raw.substr(kMotiondata.size());
    } else if (raw[0] == '$') {
      error(path, "unknown variable in " + quote(raw) + " (only $motiondata/ is defined)");
    } else {
      const fs::path p(raw);
      resolved = p.is_absolute() ? p : base_dir_ / p;
    }
    resolved = resolved.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec)) {
      error(path, quote(raw) + " is not a file (looked for " + resolved.string() + ")");
    }
    return resolved.string();
  }

 private:
  std::string source_;
  fs::path base_dir_;
  fs::path out_dir_;
  const PlanOptions& options_;
  const Json& root_;
};

// Typed access to one entry object. Field presence is checked against the kind's field list
// before any getter runs, so a misspelt field is reported as unknown rather than ignored.
class Entry {
 public:
  Entry(const Json& obj, std::string path, const Context& ctx)
      : obj_(obj), path_(std::move(path)), ctx_(ctx) {}

  std::string field(std::string_view key) const { return path_ + "." + std::string(key); }
  bool has(std::string_view key) const { return obj_.contains(key); }
  const Json& json(std::string_view key) const { return obj_.at(key); }
  const std::string& path() const { return path_; }

  [[noreturn]] void error(std::string_view key, const std::string& what) const {
    ctx_.error(field(key), what);
  }

  void check_fields(const std::vector<std::string_view>& allowed) const {
    for (const auto& [key, value] : obj_.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        ctx_.error(field(key), "unknown field (expected " + join(allowed) + ")");
      }
    }
  }

  std::optional<std::string> string(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    const Json& v = obj_.at(key);
    if (!v.is_string()) error(key, std::string("expected a string, got ") + v.type_name());
    return v.get<std::string>();
  }
  std::string required_string(std::string_view key, const std::string& expected) const {
    auto s = string(key);
    if (!s) error(key, "missing (expected " + expected + ")");
    return *s;
  }
  std::string name(std::string_view key, bool required) const {
    auto s = string(key);
    if (!s) {
      if (required) error(key, "missing (expected a name)");
      return {};
    }
    if (!valid_name(*s)) {
      error(key, quote(*s) +
                     " is not a valid name (1-64 of A-Z a-z 0-9 _ - ., not starting with . or -)");
    }
    return *s;
  }
  // A number in (lo, hi] when lo_open, else [lo, hi].
  std::optional<double> number(std::string_view key, double lo, double hi, bool lo_open) const {
    if (!has(key)) return std::nullopt;
    const Json& v = obj_.at(key);
    if (!v.is_number()) error(key, std::string("expected a number, got ") + v.type_name());
    const double d = v.get<double>();
    const bool above = lo_open ? d > lo : d >= lo;
    if (!std::isfinite(d) || !above || d > hi) {
      error(key, format_number(d) + " is out of range (expected " + (lo_open ? "> " : ">= ") +
                     format_number(lo) + " and <= " + format_number(hi) + ")");
    }
    return d;
  }
  std::optional<bool> boolean(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    const Json& v = obj_.at(key);
    if (!v.is_boolean()) error(key, std::string("expected true or false, got ") + v.type_name());
    return v.get<bool>();
  }
  std::vector<std::string> strings(std::string_view key, bool names) const {
    std::vector<std::string> out;
    if (!has(key)) return out;
    const Json& v = obj_.at(key);
    if (!v.is_array())
      error(key, std::string("expected an array of strings, got ") + v.type_name());
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string where = std::string(key) + "[" + std::to_string(i) + "]";
      if (!v[i].is_string())
        error(where, std::string("expected a string, got ") + v[i].type_name());
      std::string s = v[i].get<std::string>();
      if (names && !valid_name(s)) error(where, quote(s) + " is not a valid name");
      if (std::find(out.begin(), out.end(), s) != out.end())
        error(where, quote(s) + " is listed twice");
      out.push_back(std::move(s));
    }
    return out;
  }

 private:
  const Json& obj_;
  std::string path_;
  const Context& ctx_;
};

// ---------------------------------------------------------------------------------------------
// Step kinds.

using ExpandFn = void (*)(const Entry& e, Draft& d, const Context& ctx);

struct KindInfo {
  std::string_view section;
  std::string_view kind;                 // value of the section's kind field
  std::vector<std::string_view> fields;  // kind-specific fields besides the common ones
  ExpandFn expand;
};

struct SectionInfo {
  std::string_view name;
  std::string_view kind_field;    // "source" or "kind"
  std::string_view default_kind;  // used when the kind field is absent; "" = required
  std::string_view singular;      // for messages: "character"
};

constexpr SectionInfo kSections[] = {
    {"characters", "source", "", "character"},
    {"clip_sets", "kind", "clips", "clip set"},
    {"models", "kind", "", "model"},
};

// Every entry accepts these besides its kind's fields: extra declared inputs (files the step
// reads that its command line does not name, e.g. a .gltf's .bin buffers) and a comment.
constexpr std::string_view kCommonFields[] = {"name", "inputs", "comment"};

// characters[].roles: {"idle": "idle", "walk": "walk", ...} -> --role idle=idle --role walk=walk
// (in role-name order: JSON objects are unordered, and sorted keys keep step keys stable). Keys
// must be known role names (anima::kClipRoleNames); values clip names. Whether each clip exists is
// known only once the character is built, so the step checks that (anima-bake author/import --role)
// and fails naming the role and clip.
void add_role_args(const Entry& e, Draft& d) {
  if (!e.has("roles")) return;
  const Json& roles = e.json("roles");
  if (!roles.is_object()) {
    e.error("roles", std::string("expected an object mapping role names to clip names, got ") +
                         roles.type_name());
  }
  for (const auto& [role, clip] : roles.items()) {
    const std::string where = "roles." + role;
    if (!is_known_clip_role(role)) {
      e.error(where,
              "unknown role " + quote(role) + " (expected one of " + known_clip_roles_text() + ")");
    }
    if (!clip.is_string()) {
      e.error(where, std::string("expected a clip name, got ") + clip.type_name());
    }
    const std::string name = clip.get<std::string>();
    if (name.empty() || name.size() > 255 || std::any_of(name.begin(), name.end(), [](char c) {
          return static_cast<unsigned char>(c) < 0x20 || c == ';';
        })) {
      e.error(where, "expected a clip name of 1-255 bytes without control characters or ';'");
    }
    d.args.insert(d.args.end(), {"--role", role + "=" + name});
  }
}

// characters[].cuts: [{"name": N, "start": F, "end": F, "clip": C}, ...] -> --cut N=[C@]F:F, in
// the order listed (the pack's clip order). Frames are the file's own, end exclusive and optional
// (to the last frame), clip optional (the file's only clip). Whether the frames exist is known
// only once the file is read, so anima-bake import checks that and fails the step naming the cut.
void add_cut_args(const Entry& e, Draft& d) {
  if (!e.has("cuts")) return;
  const Json& cuts = e.json("cuts");
  if (!cuts.is_array() || cuts.empty()) {
    e.error("cuts", std::string("expected a non-empty array of {\"name\", \"start\", \"end\"} "
                                "objects, got ") +
                        cuts.type_name());
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < cuts.size(); ++i) {
    const std::string where = "cuts[" + std::to_string(i) + "]";
    const Json& c = cuts[i];
    if (!c.is_object()) e.error(where, std::string("expected an object, got ") + c.type_name());
    for (const auto& [key, value] : c.items()) {
      if (key != "name" && key != "start" && key != "end" && key != "clip") {
        e.error(where + "." + key, "unknown field (expected name, start, end, clip)");
      }
    }
    auto text = [&](const char* key, bool required) -> std::string {
      if (!c.contains(key)) {
        if (required) e.error(where + "." + key, "missing (expected a clip name)");
        return {};
      }
      if (!c.at(key).is_string()) {
        e.error(where + "." + key, std::string("expected a string, got ") + c.at(key).type_name());
      }
      std::string v = c.at(key).get<std::string>();
      if (v.empty() || v.size() > 255 || std::any_of(v.begin(), v.end(), [](char ch) {
            return static_cast<unsigned char>(ch) < 0x20 || ch == ';' || ch == '=' || ch == '@';
          })) {
        e.error(where + "." + key,
                "expected a clip name of 1-255 bytes without control characters, ';', '=' or '@'");
      }
      return v;
    };
    auto frame = [&](const char* key, bool required) -> std::optional<long long> {
      if (!c.contains(key)) {
        if (required) e.error(where + "." + key, "missing (expected a frame number)");
        return std::nullopt;
      }
      const Json& v = c.at(key);
      if (!v.is_number_integer() || v.get<long long>() < 0 ||
          v.get<long long>() > Clip::kMaxFrames) {
        e.error(where + "." + key, "expected a whole frame number from 0 to " +
                                       std::to_string(Clip::kMaxFrames));
      }
      return v.get<long long>();
    };
    const std::string name = text("name", true);
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      e.error(where + ".name", quote(name) + " is cut twice");
    }
    names.push_back(name);
    const std::string clip = text("clip", false);
    const long long start = *frame("start", true);
    const auto end = frame("end", false);
    if (end && *end <= start) e.error(where + ".end", "must be after start");
    d.args.insert(d.args.end(),
                  {"--cut", name + "=" + (clip.empty() ? "" : clip + "@") + std::to_string(start) +
                                ":" + (end ? std::to_string(*end) : "")});
  }
}

// characters[]: {"source": "author", "program": P, "roles": {...}}
//   -> anima-bake author P -o OUT [--role ROLE=CLIP]...
void expand_author(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "author";
  std::string program = e.name("program", false);
  if (program.empty()) program = d.name;
  d.args = {"author", program, "-o", ctx.output_for(d.name)};
  add_role_args(e, d);
}

// characters[]: {"source": "file", "file": F, "scale": S, "rate": HZ, "cuts": [...],
//                "keep_leading_frames": bool, "roles": {...}}
//   -> anima-bake import F -o OUT [--scale S] [--rate HZ] [--cut N=F:F]... [--keep-leading-frames]
//      [--role ROLE=CLIP]...
void expand_import(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "import";
  const std::string file =
      ctx.resolve(e.required_string("file", "a BVH or glTF path"), e.field("file"), d);
  d.inputs.push_back(file);
  d.args = {"import", file, "-o", ctx.output_for(d.name)};
  if (auto s = e.number("scale", 0.0, 1e6, true)) {
    d.args.insert(d.args.end(), {"--scale", format_number(*s)});
  }
  if (auto r = e.number("rate", 0.0, 1000.0, true)) {
    d.args.insert(d.args.end(), {"--rate", format_number(*r)});
  }
  add_cut_args(e, d);
  if (e.boolean("keep_leading_frames").value_or(false)) d.args.emplace_back("--keep-leading-frames");
  add_role_args(e, d);
}

// clip_sets[]: {"character": C, "clips": [...], "rate": HZ, "mirror": bool}
//   -> anima-bake clips C.anpk -o OUT --name NAME [--clip X]... [--rate HZ] [--mirror]
void expand_clip_set(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "clips";
  const std::string character = e.name("character", true);
  const std::string pack = ctx.output_for(character);
  d.inputs.push_back(pack);
  d.refs.emplace_back(e.field("character"), character);
  d.ref_sections.emplace_back("characters");
  d.args = {"clips", pack, "-o", ctx.output_for(d.name), "--name", d.name};
  for (const std::string& clip : e.strings("clips", true)) {
    d.args.insert(d.args.end(), {"--clip", clip});
  }
  if (auto r = e.number("rate", 0.0, 1000.0, true)) {
    d.args.insert(d.args.end(), {"--rate", format_number(*r)});
  }
  if (e.boolean("mirror").value_or(false)) d.args.emplace_back("--mirror");
}

// An "options" object as --set key=value arguments of `command`, checking key names against
// `known` and value types (each value's range is checked by the command before it reads anything).
void add_option_args(const Entry& e, Draft& d, std::span<const std::string_view> known_keys,
                     const std::string& command) {
  if (!e.has("options")) return;
  const Json& options = e.json("options");
  if (!options.is_object()) {
    e.error("options", std::string("expected an object, got ") + options.type_name());
  }
  const std::vector<std::string_view> known(known_keys.begin(), known_keys.end());
  for (const auto& [key, value] : options.items()) {
    const std::string where = "options." + key;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      e.error(where, "unknown " + command + " option (expected " + join(known) +
                         "; anima-bake " + command + " --options explains each)");
    }
    std::string text;
    if (value.is_boolean()) {
      text = value.get<bool>() ? "true" : "false";
    } else if (value.is_number()) {
      const double v = value.get<double>();
      if (!std::isfinite(v)) e.error(where, "expected a finite number");
      text = format_number(v);
    } else if (value.is_string()) {
      text = value.get<std::string>();
      if (text.empty() || std::any_of(text.begin(), text.end(), [](char c) {
            return static_cast<unsigned char>(c) < 0x20 || c == ';';
          })) {
        e.error(where, "expected a non-empty string without control characters or ';'");
      }
    } else if (value.is_array()) {  // dynamics_gamma: [variance, inverse width, noise]
      for (size_t i = 0; i < value.size(); ++i) {
        if (!value[i].is_number() || !std::isfinite(value[i].get<double>())) {
          e.error(where + "[" + std::to_string(i) + "]",
                  std::string("expected a number, got ") + value[i].type_name());
        }
        text += (i ? "," : "") + format_number(value[i].get<double>());
      }
      if (text.empty()) e.error(where, "expected a non-empty array of numbers");
    } else {
      e.error(where, std::string("expected a number, true/false, a string or an array of "
                                 "numbers, got ") +
                         value.type_name());
    }
    d.args.insert(d.args.end(), {"--set", key + "=" + text});
  }
}

// An entry's source: exactly one of "character" or "clip_set", whose pack becomes the step's input.
std::string source_pack(const Entry& e, Draft& d, const Context& ctx) {
  const bool from_character = e.has("character");
  if (from_character == e.has("clip_set")) {
    e.error(from_character ? "clip_set" : "character",
            from_character ? "give either character or clip_set, not both"
                           : "missing (expected the name of a character or a clip set)");
  }
  const std::string field = from_character ? "character" : "clip_set";
  const std::string source = e.name(field, true);
  const std::string pack = ctx.output_for(source);
  d.inputs.push_back(pack);
  d.refs.emplace_back(e.field(field), source);
  d.ref_sections.emplace_back(from_character ? "characters" : "clip_sets");
  return pack;
}

// models[]: {"kind": "embed", "character": C | "clip_set": S, "clips": [...], "preset": P,
//            "options": {"latent_dim": 4, "mirror": false, "iterations": 300, ...}}
//   -> anima-bake embed C.anpk -o OUT --name NAME --quiet [--clips a,b,...] [--preset P]
//      [--set key=value]...
// The option keys are those of `anima-bake embed --options` (kEmbedOptionKeys; a test keeps the
// two lists equal). Keys and value types are checked here; each value's range is checked by
// anima-bake embed before it reads anything (a bad one fails the step with a one-line message).
void expand_embed(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "embed";
  const std::string pack = source_pack(e, d, ctx);
  d.args = {"embed", pack, "-o", ctx.output_for(d.name), "--name", d.name, "--quiet"};
  const std::vector<std::string> clips = e.strings("clips", true);
  if (!clips.empty()) {
    std::string list;
    for (const std::string& c : clips) list += (list.empty() ? "" : ",") + c;
    d.args.insert(d.args.end(), {"--clips", list});
  }
  if (auto preset = e.string("preset")) {
    if (*preset != "locomotion" && *preset != "strikes") {
      e.error("preset", "expected 'locomotion' or 'strikes', got " + quote(*preset));
    }
    d.args.insert(d.args.end(), {"--preset", *preset});
  }
  add_option_args(e, d, kEmbedOptionKeys, "embed");
}

// models[]: {"kind": "policy", "model": M, "task": "heading", "options": {"discount": 0.98, ...}}
//   -> anima-bake policy M.anpk -o OUT --name NAME --model M --quiet [--task T] [--set key=value]...
// M is a models[] "embed" entry; the output holds M's skeleton and model and the PLCY section.
void expand_policy(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "policy";
  const std::string model = e.name("model", true);
  const std::string pack = ctx.output_for(model);
  d.inputs.push_back(pack);
  d.refs.emplace_back(e.field("model"), model);
  d.ref_sections.emplace_back("models");
  d.args = {"policy", pack, "-o", ctx.output_for(d.name), "--name", d.name, "--model", model, "--quiet"};
  if (auto task = e.string("task")) {
    if (*task != "heading" && *task != "strike") {
      e.error("task", "expected 'heading' or 'strike', got " + quote(*task));
    }
    d.args.insert(d.args.end(), {"--task", *task});
  }
  add_option_args(e, d, kPolicyOptionKeys, "policy");
}

// clip_sets[]: {"kind": "cleanup", "character": C | "clip_set": S, "clips": [...],
//              "options": {"contact_height": 0.03, "release_cone": 69, "ground": 0, ...}}
//   -> anima-bake cleanup C.anpk -o OUT --quiet [--clip X]... [--contact-height V]...
// Foot-skate cleanup (docs/constraints.md): the source's pack with the named clips (all when
// omitted) cleaned and every other section copied. Options are anima-bake cleanup's thresholds
// (underscores for dashes); their ranges are checked by the command before it reads anything.
void expand_cleanup(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "cleanup";
  const std::string pack = source_pack(e, d, ctx);
  d.args = {"cleanup", pack, "-o", ctx.output_for(d.name), "--quiet"};
  for (const std::string& clip : e.strings("clips", true)) d.args.insert(d.args.end(), {"--clip", clip});
  if (!e.has("options")) return;
  const Json& options = e.json("options");
  if (!options.is_object()) e.error("options", std::string("expected an object, got ") + options.type_name());
  for (const auto& [key, value] : options.items()) {
    if (std::find(std::begin(kCleanupOptionKeys), std::end(kCleanupOptionKeys), key) ==
        std::end(kCleanupOptionKeys)) {
      e.error("options." + key, "unknown cleanup option (expected " +
                                    join(std::vector<std::string_view>(std::begin(kCleanupOptionKeys),
                                                                       std::end(kCleanupOptionKeys))) +
                                    ")");
    }
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      e.error("options." + key, std::string("expected a finite number, got ") + value.type_name());
    }
    std::string flag = "--" + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    d.args.insert(d.args.end(), {flag, format_number(value.get<double>())});
  }
}

// models[]: {"kind": "matching", "model": M | "character": C | "clip_set": S, "clips": [...],
//            "options": {"rate": 30, "drop_first": 1, "left_foot": J, "weights": [5 numbers], ...}}
//   -> anima-bake match-db SRC.anpk -o OUT --name NAME --quiet (--clips a,b,... | --all-clips)
//      [--rate HZ] [--drop-first N] [--left-foot J] [--right-foot J] [--hip J] [--weights w,...]
// The motion-matching feature database (docs/matching.md): the source pack with an MTCH section.
// With "model" (an "embed" entry) it indexes exactly that model's clips from that model's source
// pack, so both methods are baked from the same data; it depends on the source's step only (not on
// the training). Omitted clips mean every clip of the source, as for embed.
void expand_matching(const Entry& e, Draft& d, const Context& ctx) {
  d.kind_label = "matching";
  std::string pack;
  std::vector<std::string> clips;
  if (e.has("model")) {
    for (const char* other : {"character", "clip_set", "clips"}) {
      if (e.has(other)) e.error(other, "give either model or character/clip_set and clips, not both");
    }
    const std::string model = e.name("model", true);
    std::string model_path;
    const Json* m = ctx.find_entry("models", model, model_path);
    if (!m) e.error("model", "no model named " + quote(model));
    const bool embed = m->contains("kind") && m->at("kind").is_string() &&
                       m->at("kind").get<std::string>() == "embed";
    if (!embed) e.error("model", quote(model) + " is " + model_path + ", expected an embed model");
    const Entry source(*m, model_path, ctx);  // its fields are validated by its own expansion
    pack = source_pack(source, d, ctx);
    clips = source.strings("clips", true);
  } else {
    pack = source_pack(e, d, ctx);
    clips = e.strings("clips", true);
  }
  d.args = {"match-db", pack, "-o", ctx.output_for(d.name), "--name", d.name, "--quiet"};
  if (clips.empty()) {
    d.args.emplace_back("--all-clips");
  } else {
    std::string list;
    for (const std::string& c : clips) list += (list.empty() ? "" : ",") + c;
    d.args.insert(d.args.end(), {"--clips", list});
  }
  if (!e.has("options")) return;
  const Json& options = e.json("options");
  if (!options.is_object()) e.error("options", std::string("expected an object, got ") + options.type_name());
  const std::vector<std::string_view> known(std::begin(kMatchingOptionKeys), std::end(kMatchingOptionKeys));
  for (const auto& [key, value] : options.items()) {
    const std::string where = "options." + key;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      e.error(where, "unknown matching option (expected " + join(known) + ")");
    }
    std::string text;
    if (key == "left_foot" || key == "right_foot" || key == "hip") {
      if (!value.is_string()) e.error(where, std::string("expected a joint name, got ") + value.type_name());
      text = value.get<std::string>();
      if (text.empty() || text.size() > 255 || std::any_of(text.begin(), text.end(), [](char c) {
            return static_cast<unsigned char>(c) < 0x20;
          })) {
        e.error(where, "expected a joint name of 1-255 bytes without control characters");
      }
    } else if (key == "weights") {
      if (!value.is_array() || value.size() != 5) {
        e.error(where, "expected an array of 5 numbers (foot positions, foot velocities, hip "
                       "velocity, trajectory positions, trajectory directions)");
      }
      for (size_t i = 0; i < value.size(); ++i) {
        if (!value[i].is_number() || !std::isfinite(value[i].get<double>()) || value[i].get<double>() < 0) {
          e.error(where + "[" + std::to_string(i) + "]", "expected a number >= 0");
        }
        text += (i ? "," : "") + format_number(value[i].get<double>());
      }
    } else {
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        e.error(where, std::string("expected a finite number, got ") + value.type_name());
      }
      text = format_number(value.get<double>());
    }
    std::string flag = "--" + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    d.args.insert(d.args.end(), {flag, text});
  }
}

const std::vector<KindInfo>& kinds() {
  static const std::vector<KindInfo> k = {
      {"characters", "author", {"source", "program", "roles"}, expand_author},
      {"characters",
       "file",
       {"source", "file", "scale", "rate", "cuts", "keep_leading_frames", "roles"},
       expand_import},
      {"clip_sets", "clips", {"kind", "character", "clips", "rate", "mirror"}, expand_clip_set},
      {"clip_sets", "cleanup", {"kind", "character", "clip_set", "clips", "options"}, expand_cleanup},
      {"models",
       "embed",
       {"kind", "character", "clip_set", "clips", "preset", "options"},
       expand_embed},
      {"models", "policy", {"kind", "model", "task", "options"}, expand_policy},
      {"models",
       "matching",
       {"kind", "model", "character", "clip_set", "clips", "options"},
       expand_matching},
  };
  return k;
}

Draft expand_entry(const SectionInfo& section, const Json& obj, const std::string& path,
                   const Context& ctx) {
  if (!obj.is_object()) ctx.error(path, std::string("expected an object, got ") + obj.type_name());
  Entry e(obj, path, ctx);
  std::vector<std::string_view> known;
  for (const KindInfo& k : kinds()) {
    if (k.section == section.name) known.push_back(k.kind);
  }
  std::string kind_name;
  if (auto k = e.string(section.kind_field)) {
    kind_name = *k;
  } else if (!section.default_kind.empty()) {
    kind_name = section.default_kind;
  } else if (known.empty()) {
    e.error(section.kind_field, "missing (no " + std::string(section.singular) +
                                    " kinds exist yet in this anima-bake)");
  } else {
    e.error(section.kind_field, "missing (expected " + alternatives(known) + ")");
  }
  const KindInfo* kind = nullptr;
  for (const KindInfo& k : kinds()) {
    if (k.section == section.name && k.kind == kind_name) kind = &k;
  }
  if (!kind) {
    if (known.empty()) {
      e.error(section.kind_field, "unknown kind " + quote(kind_name) + " (no " +
                                      std::string(section.singular) +
                                      " kinds exist yet in this anima-bake)");
    }
    e.error(section.kind_field, "expected " + alternatives(known) + ", got " + quote(kind_name));
  }
  std::vector<std::string_view> allowed(std::begin(kCommonFields), std::end(kCommonFields));
  for (std::string_view f : kind->fields) {
    if (std::find(allowed.begin(), allowed.end(), f) == allowed.end()) allowed.push_back(f);
  }
  if (std::find(allowed.begin(), allowed.end(), section.kind_field) == allowed.end()) {
    allowed.push_back(section.kind_field);
  }
  e.check_fields(allowed);
  (void)e.string("comment");

  Draft d;
  d.section = std::string(section.name);
  d.path = path;
  d.name = e.name("name", true);
  kind->expand(e, d, ctx);
  const std::vector<std::string> extra = e.strings("inputs", false);
  for (size_t i = 0; i < extra.size(); ++i) {
    d.inputs.push_back(ctx.resolve(extra[i], e.field("inputs") + "[" + std::to_string(i) + "]", d));
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Whole-manifest checks: names, references, order, skipping.

ContentPlan assemble(std::vector<Draft> drafts, const Context& ctx) {
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < drafts.size(); ++i) {
    auto [it, inserted] = by_name.emplace(drafts[i].name, i);
    if (!inserted) {
      ctx.error(drafts[i].path + ".name",
                quote(drafts[i].name) + " is already the name of " + drafts[it->second].path);
    }
  }
  std::vector<std::vector<size_t>> deps(drafts.size());
  for (size_t i = 0; i < drafts.size(); ++i) {
    for (size_t r = 0; r < drafts[i].refs.size(); ++r) {
      const auto& [field, name] = drafts[i].refs[r];
      const std::string& want = drafts[i].ref_sections[r];
      auto it = by_name.find(name);
      const SectionInfo* want_info = nullptr;
      for (const SectionInfo& s : kSections) {
        if (s.name == want) want_info = &s;
      }
      const std::string singular = want_info ? std::string(want_info->singular) : want;
      if (it == by_name.end()) ctx.error(field, "no " + singular + " named " + quote(name));
      if (drafts[it->second].section != want) {
        ctx.error(field,
                  quote(name) + " is " + drafts[it->second].path + ", expected a " + singular);
      }
      if (it->second == i) ctx.error(field, "an entry cannot depend on itself");
      deps[i].push_back(it->second);
    }
  }

  // Kahn's algorithm, always taking the earliest ready entry so the order follows the manifest.
  std::vector<size_t> pending(drafts.size());
  std::vector<std::vector<size_t>> users(drafts.size());
  for (size_t i = 0; i < drafts.size(); ++i) {
    pending[i] = deps[i].size();
    for (size_t d : deps[i]) users[d].push_back(i);
  }
  std::priority_queue<size_t, std::vector<size_t>, std::greater<>> ready;
  for (size_t i = 0; i < drafts.size(); ++i) {
    if (pending[i] == 0) ready.push(i);
  }
  std::vector<size_t> order;
  while (!ready.empty()) {
    const size_t i = ready.top();
    ready.pop();
    order.push_back(i);
    for (size_t u : users[i]) {
      if (--pending[u] == 0) ready.push(u);
    }
  }
  if (order.size() != drafts.size()) {
    size_t start = 0;
    while (pending[start] == 0) ++start;
    std::vector<size_t> seen;
    size_t at = start;
    while (std::find(seen.begin(), seen.end(), at) == seen.end()) {
      seen.push_back(at);
      for (size_t d : deps[at]) {
        if (pending[d] != 0) {
          at = d;
          break;
        }
      }
    }
    std::string cycle = quote(drafts[at].name);
    for (auto it = std::find(seen.begin(), seen.end(), at) + 1; it != seen.end(); ++it) {
      cycle += " -> " + quote(drafts[*it].name);
    }
    ctx.error(drafts[at].path, "dependency cycle: " + cycle + " -> " + quote(drafts[at].name));
  }

  ContentPlan plan;
  plan.manifest = ctx.source();
  std::vector<bool> skipped(drafts.size(), false);
  std::vector<size_t> step_of(drafts.size(), 0);
  std::map<std::string, std::string> output_owner;
  for (size_t i : order) {
    Draft& d = drafts[i];
    bool skip = d.needs_motiondata;
    for (size_t dep : deps[i]) skip = skip || skipped[dep];
    if (skip) {
      skipped[i] = true;
      plan.skipped.push_back(d.path + " " + quote(d.name) + " (needs motion data)");
      continue;
    }
    BakeStep step;
    step.id = d.kind_label + " " + d.name;
    step.entry = d.path;
    step.output = ctx.output_for(d.name);
    step.inputs = std::move(d.inputs);
    step.args = std::move(d.args);
    for (size_t dep : deps[i]) step.deps.push_back(step_of[dep]);
    std::sort(step.deps.begin(), step.deps.end());
    step.deps.erase(std::unique(step.deps.begin(), step.deps.end()), step.deps.end());
    output_owner[step.output] = d.path;
    step_of[i] = plan.steps.size();
    plan.steps.push_back(std::move(step));
  }
  // A source file that is also some step's output would be overwritten by the bake.
  for (const BakeStep& s : plan.steps) {
    for (const std::string& in : s.inputs) {
      auto it = output_owner.find(in);
      if (it == output_owner.end()) continue;
      bool from_dep = false;
      for (size_t d : s.deps) from_dep = from_dep || plan.steps[d].output == in;
      if (!from_dep) {
        ctx.error(s.entry, "input " + in + " is also the output of " + it->second);
      }
    }
  }
  return plan;
}

ContentPlan plan_impl(std::string_view text, const std::string& source, const fs::path& base_dir,
                      const fs::path& out_dir, const PlanOptions& options) {
  const Json root = parse_json(text, source);
  if (!root.is_object()) {
    throw_error(source + ": expected a JSON object at the top level, got " + root.type_name());
  }
  const Context ctx(source, base_dir, out_dir, options, root);
  std::vector<std::string_view> top = {"anima_manifest", "comment"};
  for (const SectionInfo& s : kSections) top.push_back(s.name);
  for (const auto& [key, value] : root.items()) {
    if (std::find(top.begin(), top.end(), key) == top.end()) {
      ctx.error(key, "unknown key (expected " + join(top) + ")");
    }
  }
  if (!root.contains("anima_manifest")) {
    ctx.error("anima_manifest", "missing (expected " + std::to_string(kManifestVersion) + ")");
  }
  const Json& version = root.at("anima_manifest");
  if (!version.is_number_integer()) {
    ctx.error("anima_manifest", std::string("expected the integer ") +
                                    std::to_string(kManifestVersion) + ", got " +
                                    version.type_name());
  }
  if (version.get<int64_t>() != kManifestVersion) {
    ctx.error("anima_manifest", "version " + std::to_string(version.get<int64_t>()) +
                                    " is not supported (this anima-bake reads version " +
                                    std::to_string(kManifestVersion) + ")");
  }
  if (root.contains("comment") && !root.at("comment").is_string()) {
    ctx.error("comment", std::string("expected a string, got ") + root.at("comment").type_name());
  }

  std::vector<Draft> drafts;
  for (const SectionInfo& section : kSections) {
    if (!root.contains(section.name)) continue;
    const Json& list = root.at(section.name);
    const std::string name(section.name);
    if (!list.is_array())
      ctx.error(name, std::string("expected an array, got ") + list.type_name());
    if (drafts.size() + list.size() > kMaxManifestEntries) {
      ctx.error(name, "more than " + std::to_string(kMaxManifestEntries) + " entries");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      drafts.push_back(expand_entry(section, list[i], name + "[" + std::to_string(i) + "]", ctx));
    }
  }
  return assemble(std::move(drafts), ctx);
}

fs::path absolute_normal(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(fs::path(p), ec);
  return (ec ? fs::path(p) : a).lexically_normal();
}

}  // namespace

Result<ContentPlan> plan_manifest(std::string_view text, std::string_view source,
                                  const std::string& base_dir, const std::string& out_dir,
                                  const PlanOptions& options) {
  if (out_dir.empty()) return make_error("output folder: expected a non-empty path");
  try {
    return plan_impl(text, std::string(source), absolute_normal(base_dir), absolute_normal(out_dir),
                     options);
  } catch (const ManifestError& e) {
    return make_error(e.message);
  } catch (const std::exception& e) {
    // Filesystem or allocation failures: still one line naming the manifest.
    return make_error(std::string(source) + ": " + e.what());
  }
}

Result<ContentPlan> plan_content(const std::string& content, const std::string& out_dir,
                                 const PlanOptions& options) {
  std::error_code ec;
  fs::path manifest(content);
  if (!fs::exists(manifest, ec)) {
    return make_error(manifest.lexically_normal().string() +
                      ": no such file or folder (expected a manifest, or a folder holding " +
                      kDefaultManifestName + ")");
  }
  if (fs::is_directory(manifest, ec)) manifest /= kDefaultManifestName;
  const std::string source = manifest.lexically_normal().string();
  if (!fs::is_regular_file(manifest, ec)) {
    return make_error(source + ": no such manifest file");
  }
  const auto size = fs::file_size(manifest, ec);
  if (ec) return make_error(source + ": cannot read: " + ec.message());
  if (size > kMaxManifestBytes) {
    return make_error(source + ": manifest is " + std::to_string(size) +
                      " bytes, more than the limit of " + std::to_string(kMaxManifestBytes));
  }
  std::ifstream in(manifest, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) return make_error(source + ": cannot read");
  const fs::path base = manifest.parent_path().empty() ? fs::path(".") : manifest.parent_path();
  return plan_manifest(text.str(), source, base.string(), out_dir, options);
}

}  // namespace anima::bake
