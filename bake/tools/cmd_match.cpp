// anima-bake match-db PACK -o OUT.anpk [--clips a,b | --all-clips] [--name N] [--quiet]
//                      [--rate HZ] [--drop-first N]
//                      [--left-foot J] [--right-foot J] [--hip J] [--weights w0,w1,w2,w3,w4]
// Builds the motion-matching feature database (MTCH, docs/matching.md) from a character pack and
// writes OUT: the input's sections plus the MTCH section. Default clips: those bound to the idle,
// walk* and run* roles of the pack's ROLE section (the locomotion clips the latent controllers
// use). Clips without root motion get it extracted; --rate resamples and --drop-first drops
// leading frames (a capture's T-pose) from every clip; the clip set is then rewritten.
//
// anima-bake match-rollout PACK [--method matching|latent] [--tasks T.csv | --seed S] [--steps N]
//                      [--speed V] [--export ROLLOUT.glb] [--brute-force] [--cut] [--no-foot-lock]
//                      [--start-sample K]
// Runs the motion-matching method on the pack's database (or, with --method latent, the latent
// controller of the pack's PLCY) against a heading script (t,heading; or a seeded random one) at
// 30 Hz through one harness (bake/matching/rollout.h) and prints searches, transitions, the task
// reward of the latent evaluation, the facing error and the time to within 10 degrees of each new
// heading; --export writes the rollout as glTF.
// Errors: one line "anima-bake <cmd>: <message>", exit 1, nothing written.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anima/bake/import.h"
#include "anima/bake/matching/database.h"
#include "anima/bake/matching/rollout.h"
#include "anima/bake/pack_writer.h"
#include "anima/character/character_model.h"
#include "anima/control/controller.h"
#include "anima/control/policy.h"
#include "anima/core/random.h"
#include "anima/core/sections.h"
#include "anima/latent/model.h"
#include "anima/matching/motion_matching.h"
#include "anima/registry/registry.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct MatchDbArgs {
  std::string pack, output, name;
  std::vector<std::string> clips;
  double rate = 0.0;
  int drop_first = 0;
  std::string left_foot = "LeftFoot", right_foot = "RightFoot", hip = "Hips";
  std::vector<float> weights;
  bool all_clips = false, quiet = false;
};

void run_match_db(const MatchDbArgs& a) {
  const char* cmd = "match-db";
  auto buffer = PackBuffer::read_file(a.pack);
  if (!buffer) return fail(cmd, buffer.error().message);
  auto pack = buffer->open(&default_section_registry());
  if (!pack) return fail(cmd, a.pack + ": " + pack.error().message);
  auto model = CharacterModel::from_pack(*pack);
  if (!model) return fail(cmd, a.pack + ": " + model.error().message);
  if (a.rate != 0.0 && !(a.rate > 0.0 && a.rate <= 1000.0)) {
    return fail(cmd, "--rate: expected a rate in (0, 1000] Hz");
  }
  if (a.drop_first < 0) return fail(cmd, "--drop-first: expected a frame count >= 0");
  if (!a.weights.empty() && a.weights.size() != anima::matching::kBlockCount) {
    return fail(cmd,
                "--weights: expected 5 weights (foot positions, foot velocities, hip "
                "velocity, trajectory positions, trajectory directions)");
  }
  // The CLIP section CharacterModel::from_pack bound: the first one for this skeleton.
  const PackSection* clip_section = nullptr;
  for (const PackSection* s : pack->find_all(kSectionClipSet)) {
    auto set = decode_clip_set(*s);
    if (set && set->skeleton == model->name()) {
      clip_section = s;
      break;
    }
  }
  // The clips, prepared: leading frames dropped, resampled, root motion extracted.
  bool rewritten = false;
  std::vector<Clip> clips;
  for (const Clip& c : model->clips()) {
    Clip clip = c;
    if (a.drop_first > 0) {
      if (clip.frame_count() <= a.drop_first + 1) {
        return fail(cmd, a.pack + ": clip '" + c.name() + "' has " +
                             std::to_string(c.frame_count()) + " frames, --drop-first " +
                             std::to_string(a.drop_first) + " leaves too few");
      }
      const size_t j = static_cast<size_t>(c.joint_count());
      std::vector<Transform> frames(c.frames().begin() + static_cast<long>(j * a.drop_first),
                                    c.frames().end());
      std::vector<RootSample> root;
      if (c.has_root_motion())
        root.assign(c.root_track().begin() + a.drop_first, c.root_track().end());
      auto r = Clip::create(c.name(), c.sample_rate(), c.joint_count(), std::move(frames),
                            std::move(root), c.looping());
      if (!r) return fail(cmd, r.error().message);
      clip = std::move(*r);
      rewritten = true;
    }
    if (a.rate > 0.0 && std::abs(clip.sample_rate() - a.rate) > 1e-6) {
      clip = clip_resample(clip, static_cast<float>(a.rate));
      rewritten = true;
    }
    if (!clip.has_root_motion()) {
      clip = clip_extract_root_motion(clip);
      rewritten = true;
    }
    clips.push_back(std::move(clip));
  }
  // Which clips to index.
  std::vector<Clip> chosen;
  if (a.all_clips && !a.clips.empty()) return fail(cmd, "give either --clips or --all-clips");
  if (a.all_clips) {
    chosen = clips;
  } else if (!a.clips.empty()) {
    for (const std::string& n : a.clips) {
      const int i = model->find_clip(n);
      if (i < 0) return fail(cmd, a.pack + ": no clip '" + n + "'");
      chosen.push_back(clips[static_cast<size_t>(i)]);
    }
  } else {
    for (const int i : bake::matching::default_match_clips(*model)) {
      chosen.push_back(clips[static_cast<size_t>(i)]);
    }
    if (chosen.empty()) {
      return fail(cmd,
                  a.pack + ": no idle, walk or run roles in the pack; name the clips with --clips");
    }
  }
  bake::matching::MatchBuildOptions o;
  o.left_foot = a.left_foot;
  o.right_foot = a.right_foot;
  o.hip = a.hip;
  if (!a.weights.empty()) std::copy(a.weights.begin(), a.weights.end(), o.weights.begin());
  const std::string set_name = clip_section ? clip_section->name : model->name();
  auto desc =
      bake::matching::build_match_database(model->skeleton(), model->name(), set_name, chosen, o);
  if (!desc) return fail(cmd, a.pack + ": " + desc.error().message);
  bake::PackWriter w;
  for (const PackSection& s : pack->sections()) {
    if (s.tag == anima::matching::kSectionMatchDatabase) continue;  // replaced
    if (rewritten && s.tag == kSectionClipSet && s.name == set_name) {
      ClipSet set{set_name, model->name(), clips};
      if (auto r = w.add_clip_set(set); !r) return fail(cmd, r.error().message);
      continue;
    }
    if (auto r = w.add_section(s.tag, s.version, s.name, {s.data.begin(), s.data.end()}); !r) {
      return fail(cmd, r.error().message);
    }
  }
  const std::string name = a.name.empty() ? model->name() : a.name;
  if (auto r = bake::matching::add_match_database(w, name, *desc); !r)
    return fail(cmd, r.error().message);
  // Check what the runtime will read before writing anything.
  const std::vector<std::byte> bytes = w.bytes();
  auto check = Pack::open(bytes, &default_section_registry());
  if (!check) return fail(cmd, check.error().message);
  if (auto asset = anima::matching::MatchingAsset::from_pack(*check, name); !asset) {
    return fail(cmd, asset.error().message);
  }
  if (auto r = bake::write_file_atomic(a.output, bytes); !r) return fail(cmd, r.error().message);
  if (a.quiet) return;
  std::printf("anima-bake match-db: wrote %s: %d entries (%.2f s) from %zu clips%s\n",
              a.output.c_str(), desc->entry_count(),
              desc->entry_count() / double(desc->sample_rate), chosen.size(),
              rewritten ? ", clip set rewritten" : "");
}

struct RolloutArgs {
  std::string pack, tasks, export_path, database, write_tasks, method = "matching";
  double max_adjust = 1.5;
  int start_sample = -1;
  uint32_t seed = 1;
  int steps = 1000;
  double speed = 1.3;
  bool brute = false, cut = false, no_lock = false;
};

void run_match_rollout(const RolloutArgs& a) {
  const char* cmd = "match-rollout";
  if (a.steps < 2 || a.steps > 1000000) return fail(cmd, "--steps: expected 2 to 1000000 frames");
  if (!(a.speed >= 0.0 && a.speed <= 20.0)) return fail(cmd, "--speed: expected 0 to 20 m/s");
  if (!(a.max_adjust >= 0.0 && a.max_adjust <= 100.0))
    return fail(cmd, "--max-adjust: expected 0 to 100 rad/s");
  auto buffer = PackBuffer::read_file(a.pack);
  if (!buffer) return fail(cmd, buffer.error().message);
  auto pack = buffer->open(&default_section_registry());
  if (!pack) return fail(cmd, a.pack + ": " + pack.error().message);
  std::vector<bake::matching::HeadingChange> script;
  if (!a.tasks.empty()) {
    auto s = bake::matching::read_heading_script(a.tasks);
    if (!s) return fail(cmd, s.error().message);
    script = std::move(*s);
  } else {
    script = bake::matching::random_heading_script(a.seed, a.steps / 30.0f);
  }
  // The method: motion matching on the pack's MTCH, or the latent controller of its PLCY.
  std::unique_ptr<anima::matching::MatchingAsset> asset;
  std::unique_ptr<anima::matching::MotionMatching> mm;
  std::optional<control::PackPolicy> latent;
  std::unique_ptr<control::LatentController> controller;
  MotionMethod* method = nullptr;
  const Skeleton* skeleton = nullptr;
  if (a.method == "matching") {
    auto made = anima::matching::MatchingAsset::from_pack(*pack, a.database);
    if (!made) return fail(cmd, a.pack + ": " + made.error().message);
    asset = std::move(*made);
    anima::matching::MatchingParams p;
    if (a.brute) p.search_mode = anima::matching::SearchMode::kBruteForce;
    p.inertialize = !a.cut;
    p.foot_locking = !a.no_lock;
    p.max_adjust = static_cast<float>(a.max_adjust);
    mm = asset->make_method(p);
    method = mm.get();
    skeleton = &asset->model.skeleton();
  } else {
    auto bound = control::read_pack_policy(*pack, a.database);
    if (!bound) return fail(cmd, a.pack + ": " + bound.error().message);
    latent = std::move(*bound);
    const control::Policy* policy = latent->policy.get();
    // The start state anima-bake evaluate's first seed uses (its SplitMix64 seeded 1), unless set.
    control::ControllerParams cp;
    cp.start_sample = a.start_sample != -1
                          ? a.start_sample
                          : int(SplitMix64{1}.next() % uint64_t(policy->sample_count()));
    if (cp.start_sample < 0 || cp.start_sample >= policy->sample_count()) {
      return fail(cmd, "--start-sample: the policy has " + std::to_string(policy->sample_count()) +
                           " samples");
    }
    auto c = control::make_latent_controller(latent->skeleton, *policy, cp);
    if (!c) return fail(cmd, a.pack + ": " + c.error().message);
    controller = std::move(*c);
    method = controller.get();
    skeleton = &latent->skeleton;
  }
  bake::matching::RolloutOptions o;
  o.steps = a.steps;
  o.speed = static_cast<float>(a.speed);
  auto r = bake::matching::rollout(*method, *skeleton, script, o,
                                   a.method == "matching" ? "motion_matching" : "latent_controller");
  if (!r) return fail(cmd, r.error().message);
  if (!a.export_path.empty()) {
    auto src = bake::unpack_asset(buffer->bytes(), a.pack);
    const SkinnedMesh* mesh = src && src->mesh ? &*src->mesh : nullptr;
    if (auto e = bake::export_gltf(a.export_path, *skeleton, {r->clip}, mesh); !e) {
      return fail(cmd, e.error().message);
    }
  }
  if (!a.write_tasks.empty()) {
    const std::string csv = bake::matching::heading_script_csv(script);
    const auto* b = reinterpret_cast<const std::byte*>(csv.data());
    if (auto w = bake::write_file_atomic(a.write_tasks, {b, b + csv.size()}); !w)
      return fail(cmd, w.error().message);
  }
  std::vector<double> us = r->advance_us;
  std::sort(us.begin(), us.end());
  std::printf(
      "anima-bake match-rollout: %s, %d frames, %zu heading changes, %d searches, %d "
      "transitions, advance median %.2f us, p99 %.2f us\n",
      a.method.c_str(), a.steps, script.size() - 1, mm ? mm->searches() : 0,
      mm ? mm->transitions() : 0, us[us.size() / 2], us[us.size() * 99 / 100]);
  std::printf("  task reward %.1f over %d steps (exp(-%.0f |travel direction error|) per step)\n",
              r->reward, a.steps - 1, double(o.kappa));
  double reach = 0.0;
  int reached = 0;
  std::string list;
  for (float t : r->time_to_10deg) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.2f", list.empty() ? "" : " ", double(t));
    list += t < 0.0f ? (list.empty() ? "never" : " never") : buf;
    if (t >= 0.0f) reach += t, ++reached;
  }
  std::printf(
      "  facing error (>= 1.5 s after a change) %.2f deg; reached within 10 deg %d of %zu "
      "changes, mean %.2f s: %s\n",
      double(r->mean_error_deg), reached, r->time_to_10deg.size(), reached ? reach / reached : 0.0,
      list.c_str());
  if (!a.export_path.empty()) std::printf("  wrote %s\n", a.export_path.c_str());
}

}  // namespace

void register_match(CLI::App& app) {
  auto db = std::make_shared<MatchDbArgs>();
  auto* c = app.add_subcommand(
      "match-db", "Build the motion-matching feature database (MTCH) of a character pack");
  c->add_option("pack", db->pack, "character pack (skeleton, clips, roles)")->required();
  c->add_option("-o,--output", db->output, "pack to write (the input's sections + MTCH)")
      ->required();
  c->add_option("--clips", db->clips, "clips to index (default: the idle, walk* and run* roles)")
      ->delimiter(',');
  c->add_flag("--all-clips", db->all_clips, "index every clip of the pack");
  c->add_flag("--quiet", db->quiet, "print nothing on success");
  c->add_option("--name", db->name, "MTCH section name (default: the character's)");
  c->add_option("--rate", db->rate, "resample every clip to this rate in Hz first");
  c->add_option("--drop-first", db->drop_first, "drop this many leading frames of every clip");
  c->add_option("--left-foot", db->left_foot, "left foot joint (default LeftFoot)");
  c->add_option("--right-foot", db->right_foot, "right foot joint (default RightFoot)");
  c->add_option("--hip", db->hip, "hip joint for the hip velocity (default Hips)");
  c->add_option("--weights", db->weights, "5 block weights")->delimiter(',');
  c->callback([db] { run_match_db(*db); });

  auto ro = std::make_shared<RolloutArgs>();
  auto* r =
      app.add_subcommand("match-rollout", "Roll motion matching out against a heading script");
  r->add_option("pack", ro->pack, "pack with an MTCH section (anima-bake match-db)")->required();
  r->add_option("--tasks", ro->tasks, "heading script CSV (t,heading; s, rad; a header line)");
  r->add_option("--seed", ro->seed, "seed of the random script (without --tasks)");
  r->add_option("--steps", ro->steps, "frames at 30 Hz (default 1000)");
  r->add_option("--speed", ro->speed, "speed asked for, m/s (default 1.3)");
  r->add_option("--method", ro->method,
                "matching (the pack's MTCH) or latent (the latent controller of its PLCY)")
      ->check(CLI::IsMember({"matching", "latent"}));
  r->add_option("--start-sample", ro->start_sample,
                "--method latent: the policy sample to start from (default: evaluate's first seed's)");
  r->add_option("--database", ro->database,
                "MTCH (or with --method latent PLCY) section name (default: the first)");
  r->add_option("--export", ro->export_path, "write the rollout as glTF (.glb)");
  r->add_option("--write-tasks", ro->write_tasks, "write the script used (t,heading CSV)");
  r->add_option("--max-adjust", ro->max_adjust,
                "rad/s of facing pulled towards the simulation (default 1.5; 0: the clips alone)");
  r->add_flag("--brute-force", ro->brute, "search without the acceleration structure");
  r->add_flag("--cut", ro->cut, "transitions without inertialization");
  r->add_flag("--no-foot-lock", ro->no_lock, "no foot locking");
  r->callback([ro] { run_match_rollout(*ro); });
}

}  // namespace anima::tools
