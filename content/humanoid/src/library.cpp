// The humanoid clip library: which clips exist, how each is made, and the character assembly.
#include <utility>

#include "actions.h"
#include "anima/content/humanoid.h"
#include "authoring_math.h"
#include "gait.h"

namespace anima::content {
namespace {

// Tunables of the library (docs/content.md lists them with the measured results).
constexpr float kGentleWalkTurn = deg(40.0f);  // rad/s
constexpr float kSharpWalkTurn = deg(90.0f);   // rad/s
constexpr float kRunTurn = deg(60.0f);         // rad/s
constexpr int kWalkCycles = 2;
constexpr int kRunCycles = 2;

ClipSpec locomotion(std::string name, const GaitStyle& style, float turn_rate, int cycles) {
  ClipSpec s;
  s.name = std::move(name);
  s.kind = ClipKind::kLocomotion;
  s.looping = true;
  s.duration = style.cycle_s * static_cast<float>(cycles);
  s.speed = style.speed_mps;
  s.turn_rate = turn_rate;
  s.cycles = cycles;
  return s;
}

ClipSpec mirrored(ClipSpec of, std::string name) {
  ClipSpec s = of;
  s.mirror_of = of.name;
  s.name = std::move(name);
  s.turn_rate = -of.turn_rate;
  return s;
}

ClipSpec action(std::string name, float duration, bool looping = false) {
  ClipSpec s;
  s.name = std::move(name);
  s.kind = ClipKind::kAction;
  s.duration = duration;
  s.looping = looping;
  return s;
}

const GaitStyle* style_for(const ClipSpec& spec) {
  return spec.name.rfind("run", 0) == 0 ? &run_style() : &walk_style();
}

}  // namespace

std::vector<ClipSpec> humanoid_clip_specs() {
  const GaitStyle& walk = walk_style();
  const GaitStyle& run = run_style();
  const ClipSpec gentle = locomotion("walk_turn_left_gentle", walk, kGentleWalkTurn, kWalkCycles);
  const ClipSpec sharp = locomotion("walk_turn_left_sharp", walk, kSharpWalkTurn, kWalkCycles);
  const ClipSpec run_left = locomotion("run_turn_left", run, kRunTurn, kRunCycles);
  ClipSpec idle = action("idle", kIdleDuration_s, true);
  idle.kind = ClipKind::kIdle;
  std::vector<ClipSpec> specs = {
      idle,
      locomotion("walk", walk, 0.0f, kWalkCycles),
      gentle,
      mirrored(gentle, "walk_turn_right_gentle"),
      sharp,
      mirrored(sharp, "walk_turn_right_sharp"),
      locomotion("run", run, 0.0f, kRunCycles),
      run_left,
      mirrored(run_left, "run_turn_right"),
  };
  for (const StrikeSpec& s : humanoid_strikes()) {
    specs.push_back(action(s.clip, strike_duration(s.clip)));
  }
  specs.push_back(action("jump", kJumpDuration_s));
  return specs;
}

Result<Clip> author_humanoid_clip(const Skeleton& skeleton, std::string_view name) {
  const std::vector<ClipSpec> specs = humanoid_clip_specs();
  for (const ClipSpec& spec : specs) {
    if (spec.name != name) continue;
    if (!spec.mirror_of.empty()) {
      Result<Clip> source = author_humanoid_clip(skeleton, spec.mirror_of);
      if (!source.ok()) return source;
      return clip_mirror(*source, skeleton, spec.name);
    }
    Clip world;
    if (spec.kind == ClipKind::kLocomotion) {
      GaitRequest r;
      r.name = spec.name;
      r.style = style_for(spec);
      r.turn_rate = spec.turn_rate;
      r.cycles = spec.cycles;
      world = author_gait(skeleton, r);
    } else {
      Result<Clip> c = author_action(skeleton, spec.name);
      if (!c.ok()) return c;
      world = std::move(c).value();
    }
    return clip_extract_root_motion(world);
  }
  return make_error("humanoid: no clip named '" + std::string(name) + "'");
}

std::vector<std::string> authored_character_names() { return {"humanoid"}; }

Result<AuthoredCharacter> author_character(std::string_view name) {
  if (name != "humanoid") {
    std::string known;
    for (const std::string& n : authored_character_names()) known += (known.empty() ? "" : ", ") + n;
    return make_error("unknown character '" + std::string(name) + "' (known: " + known + ")");
  }
  AuthoredCharacter c;
  c.name = "humanoid";
  c.skeleton = humanoid_skeleton();
  c.mesh = humanoid_mesh(c.skeleton);
  c.specs = humanoid_clip_specs();
  c.strikes = humanoid_strikes();
  for (const ClipSpec& spec : c.specs) {
    // Mirrors reuse the clip they reflect (listed earlier) instead of authoring it again.
    const Clip* source = nullptr;
    for (const Clip& done : c.clips) {
      if (!spec.mirror_of.empty() && done.name() == spec.mirror_of) source = &done;
    }
    if (source) {
      c.clips.push_back(clip_mirror(*source, c.skeleton, spec.name));
      continue;
    }
    Result<Clip> clip = author_humanoid_clip(c.skeleton, spec.name);
    if (!clip.ok()) return clip.error();
    c.clips.push_back(std::move(clip).value());
  }
  return c;
}

}  // namespace anima::content
