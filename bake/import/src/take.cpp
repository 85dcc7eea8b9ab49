// Junk leading frames and frame ranges of a take (anima/bake/take.h).
#include "anima/bake/take.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

#include "anima/core/transform.h"

namespace anima::bake {
namespace {

constexpr float kDegPerRad = 57.29578f;

// Largest local rotation change of any joint between frames f and f + 1, and that joint.
float step_deg(const Clip& clip, int f, int* joint) {
  const auto a = clip.frame(f), b = clip.frame(f + 1);
  float worst = 0.0f;
  for (int j = 0; j < clip.joint_count(); ++j) {
    const float angle = quat_angle_between(a[j].rotation, b[j].rotation) * kDegPerRad;
    if (angle > worst) {
      worst = angle;
      if (joint) *joint = j;
    }
  }
  return worst;
}

std::optional<int> parse_int(std::string_view s) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

}  // namespace

LeadingJunk detect_leading_junk(const Clip& clip) {
  LeadingJunk out;
  const int n = clip.frame_count();
  if (n < kLeadingJunkWindow + 8) return out;
  std::vector<float> later;
  for (int f = kLeadingJunkWindow; f + 1 < n; ++f) later.push_back(step_deg(clip, f, nullptr));
  const size_t k = later.size() / 2;
  std::nth_element(later.begin(), later.begin() + static_cast<std::ptrdiff_t>(k), later.end());
  const float typical = later[k];
  const float limit = std::max(kLeadingJunkMinDeg, kLeadingJunkFactor * typical);
  for (int f = 0; f < kLeadingJunkWindow; ++f) {
    int joint = -1;
    const float step = step_deg(clip, f, &joint);
    if (step > limit) {
      out.frames = f + 1;
      out.jump_deg = step;
      out.joint = joint;
    }
  }
  out.typical_deg = typical;
  return out;
}

Result<Clip> clip_frames(const Clip& clip, int start, int end, std::string name) {
  if (start < 0 || end > clip.frame_count() || end - start < 1) {
    return make_error("frames " + std::to_string(start) + ":" + std::to_string(end) +
                      " are not a range inside the clip's " + std::to_string(clip.frame_count()) +
                      " frames");
  }
  const size_t j = static_cast<size_t>(clip.joint_count());
  std::vector<Transform> frames(clip.frames().begin() + static_cast<std::ptrdiff_t>(start * j),
                                clip.frames().begin() + static_cast<std::ptrdiff_t>(end * j));
  std::vector<RootSample> root;
  if (clip.has_root_motion()) {
    root.assign(clip.root_track().begin() + start, clip.root_track().begin() + end);
  }
  return Clip::create(std::move(name), clip.sample_rate(), clip.joint_count(), std::move(frames),
                      std::move(root), false);
}

Result<ClipCut> parse_clip_cut(std::string_view text) {
  const auto bad = [&](const std::string& why) {
    return make_error("'" + std::string(text) + "': " + why +
                      " (expected NAME=START:END, NAME=START: or NAME=CLIP@START:END, frames of the "
                      "file, END exclusive)");
  };
  const size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) return bad("no clip name");
  ClipCut cut;
  cut.name = std::string(text.substr(0, eq));
  std::string_view range = text.substr(eq + 1);
  if (const size_t at = range.rfind('@'); at != std::string_view::npos) {
    cut.source = std::string(range.substr(0, at));
    if (cut.source.empty()) return bad("empty source clip name before '@'");
    range = range.substr(at + 1);
  }
  const size_t colon = range.find(':');
  if (colon == std::string_view::npos) return bad("no ':' between the first and end frame");
  const auto start = parse_int(range.substr(0, colon));
  if (!start) return bad("the first frame is not a whole number >= 0");
  cut.start = *start;
  const std::string_view end_text = range.substr(colon + 1);
  if (!end_text.empty()) {
    const auto end = parse_int(end_text);
    if (!end) return bad("the end frame is not a whole number >= 0");
    if (*end <= cut.start) return bad("the end frame must be after the first");
    cut.end = *end;
  }
  return cut;
}

Result<void> apply_take_options(ImportedAsset& asset, const TakeOptions& options,
                                std::string_view source) {
  const std::string src(source);
  // Junk per source clip, found before anything is cut: frame numbers stay the file's.
  std::vector<int> first_kept(asset.clips.size(), 0);
  for (size_t i = 0; i < asset.clips.size(); ++i) {
    const Clip& c = asset.clips[i];
    const LeadingJunk junk = detect_leading_junk(c);
    if (junk.frames == 0) continue;
    const std::string frames =
        junk.frames == 1 ? "frame 0 ends" : "frames 0-" + std::to_string(junk.frames - 1) + " end";
    char numbers[160];
    std::snprintf(numbers, sizeof numbers,
                  "joint '%s' turns %.0f deg in one frame; median of later frames %.1f deg",
                  junk.joint >= 0 ? asset.skeleton.names()[junk.joint].c_str() : "?",
                  junk.jump_deg, junk.typical_deg);
    const std::string line = src + ": clip '" + c.name() + "': " + frames +
                             " in a pose discontinuity (" + numbers +
                             "), like the T-pose a capture converter prepends; " +
                             (options.keep_leading_junk
                                  ? "kept (--keep-leading-frames)"
                                  : "dropped (--keep-leading-frames keeps them)");
    asset.warnings.emplace_back(line);
    if (!options.keep_leading_junk) first_kept[i] = junk.frames;
  }

  std::vector<Clip> out;
  if (options.cuts.empty()) {
    for (size_t i = 0; i < asset.clips.size(); ++i) {
      const Clip& c = asset.clips[i];
      if (first_kept[i] == 0) {
        out.push_back(c);
        continue;
      }
      auto cut = clip_frames(c, first_kept[i], c.frame_count(), c.name());
      if (!cut) return make_error(src + ": clip '" + c.name() + "': " + cut.error().message);
      out.push_back(std::move(cut).value());
    }
    asset.clips = std::move(out);
    return {};
  }

  for (const ClipCut& cut : options.cuts) {
    const std::string what = src + ": cut '" + cut.name + "'";
    if (std::any_of(out.begin(), out.end(), [&](const Clip& c) { return c.name() == cut.name; })) {
      return make_error(what + ": the name is given twice");
    }
    size_t index = 0;
    if (cut.source.empty()) {
      if (asset.clips.size() != 1) {
        std::string names;
        for (const Clip& c : asset.clips) names += (names.empty() ? "" : ", ") + c.name();
        return make_error(what + ": the file has " + std::to_string(asset.clips.size()) +
                          " clips (" + names + "); name one as NAME=CLIP@START:END");
      }
    } else {
      const auto it = std::find_if(asset.clips.begin(), asset.clips.end(),
                                   [&](const Clip& c) { return c.name() == cut.source; });
      if (it == asset.clips.end()) return make_error(what + ": no clip '" + cut.source + "'");
      index = static_cast<size_t>(it - asset.clips.begin());
    }
    const Clip& c = asset.clips[index];
    const int end = cut.end < 0 ? c.frame_count() : cut.end;
    if (end > c.frame_count() || cut.start >= end) {
      return make_error(what + ": frames " + std::to_string(cut.start) + ":" +
                        std::to_string(end) + " are outside clip '" + c.name() + "' (frames 0:" +
                        std::to_string(c.frame_count()) + ")");
    }
    const int start = std::max(cut.start, first_kept[index]);
    if (start >= end) {
      return make_error(what + ": frames " + std::to_string(cut.start) + ":" +
                        std::to_string(end) +
                        " are all junk leading frames (--keep-leading-frames keeps them)");
    }
    auto r = clip_frames(c, start, end, cut.name);
    if (!r) return make_error(what + ": " + r.error().message);
    out.push_back(std::move(r).value());
  }
  asset.clips = std::move(out);
  return {};
}

}  // namespace anima::bake
