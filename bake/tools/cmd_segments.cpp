// anima-bake segments (--walk FILE... | --dance LEADER FOLLOWER...) -o DB.anpk [--scale S]
//   [--trim N] [--rate HZ] [--threshold T] [--segments N] [--mirror] [--cuts CUTS.csv]
//   [--tempo BPM:OFFSET]... [--separation M] [--demo CLIP...]
// Builds a segment database (docs/segments.md): walks are cut at footplants (or at the frames a
// cut list gives), dances every two beats (tempo given per pair or detected); instances are
// clustered with complete linkage; the pack holds SKEL, CLIP (the source clips) and SEGD, all
// named after the output's stem. Errors: one line "anima-bake segments: <message>", exit 1,
// nothing written.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/segments/build.h"
#include "commands.h"

namespace anima::tools {
namespace {

namespace bs = bake::segments;

struct SegmentsArgs {
  std::vector<std::string> walk, dance, tempos, demo;
  std::string output, cuts;
  float scale = 1.0f, rate = 30.0f, threshold = 0.0f, separation = 0.2f;
  int trim = 0, segments = 0;
  bool mirror = false;
};

// CUTS.csv: one line per clip, "name,frame,frame,..." (name = the file's stem; frames at --rate);
// '#' starts a comment line.
Result<std::map<std::string, std::vector<int>>> read_cuts(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot be read");
  std::map<std::string, std::vector<int>> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string name, item;
    std::getline(s, name, ',');
    std::vector<int> frames;
    while (std::getline(s, item, ',')) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || v < 0 || v > (1 << 20)) {
        return make_error(path + ":" + std::to_string(n) + ": expected a frame number, got '" + item + "'");
      }
      if (!frames.empty() && v <= frames.back()) {
        return make_error(path + ":" + std::to_string(n) + ": cut frames must increase");
      }
      frames.push_back(int(v));
    }
    if (name.empty() || frames.size() < 2) {
      return make_error(path + ":" + std::to_string(n) + ": expected name,frame,frame[,...]");
    }
    out[name] = frames;
  }
  return out;
}

Result<bake::ImportedAsset> load(const std::string& path, const SegmentsArgs& a) {
  auto asset = bake::import_file(path, a.scale);
  if (!asset) return asset.error();
  if (asset->clips.empty()) return make_error(path + ": holds no motion");
  asset->clips[0] = bs::prepare_clip(asset->clips[0], a.rate, a.trim);
  return asset;
}

void run_segments(const SegmentsArgs& a) {
  const char* cmd = "segments";
  if (a.output.empty() || a.walk.empty() == a.dance.empty()) {
    fail(cmd, "expected --walk FILE... or --dance LEADER FOLLOWER..., and -o DB.anpk");
    return;
  }
  if (!(a.rate > 0.0f && a.rate <= 240.0f) || !(a.scale > 0.0f) || a.trim < 0 ||
      !(a.threshold >= 0.0f) || a.segments < 0 || !(a.separation > 0.0f)) {
    fail(cmd, "--rate, --scale and --separation must be positive; --trim, --threshold and --segments >= 0");
    return;
  }
  if (a.dance.size() % 2 != 0) {
    fail(cmd, "--dance takes files in pairs: LEADER FOLLOWER [LEADER FOLLOWER ...]");
    return;
  }
  const std::string name = std::filesystem::path(a.output).stem().string();
  if (name.empty() || name.size() > pack_format::kMaxSectionName) {
    fail(cmd, "the output's stem must have 1 to 64 bytes");
    return;
  }
  bs::BuildOptions o;
  o.rate = a.rate;
  o.cluster_threshold = a.threshold;
  o.max_segments = a.segments;
  o.mirror = a.mirror;
  o.hip_separation = a.separation;
  std::map<std::string, std::vector<int>> cuts;
  if (!a.cuts.empty()) {
    auto c = read_cuts(a.cuts);
    if (!c) return fail(cmd, c.error().message);
    cuts = std::move(*c);
  }
  Result<bs::BuiltDatabase> built = make_error("");
  Skeleton skeleton;
  if (!a.walk.empty()) {
    std::vector<bs::WalkExample> ex;
    for (const std::string& f : a.walk) {
      auto asset = load(f, a);
      if (!asset) return fail(cmd, asset.error().message);
      if (ex.empty()) skeleton = asset->skeleton;
      if (asset->skeleton.joint_count() != skeleton.joint_count()) {
        return fail(cmd, f + ": its skeleton differs from " + a.walk[0] + "'s");
      }
      bs::WalkExample w{std::move(asset->clips[0]), {}};
      if (auto it = cuts.find(std::filesystem::path(f).stem().string()); it != cuts.end()) {
        w.cuts = it->second;
      }
      ex.push_back(std::move(w));
    }
    built = bs::build_walk_database(skeleton, std::move(ex), name, o);
  } else {
    if (!a.tempos.empty() && a.tempos.size() != a.dance.size() / 2) {
      return fail(cmd, "give one --tempo BPM:OFFSET per dance pair, or none to detect them");
    }
    std::vector<bs::DanceExample> ex;
    Skeleton leader;
    for (size_t i = 0; i < a.dance.size(); i += 2) {
      auto l = load(a.dance[i], a);
      if (!l) return fail(cmd, l.error().message);
      auto f = load(a.dance[i + 1], a);
      if (!f) return fail(cmd, f.error().message);
      if (ex.empty()) leader = l->skeleton, skeleton = f->skeleton;
      if (f->skeleton.joint_count() != skeleton.joint_count() ||
          l->skeleton.joint_count() != leader.joint_count()) {
        return fail(cmd, a.dance[i] + ": its skeletons differ from the first pair's");
      }
      bs::DanceExample d{std::move(l->clips[0]), std::move(f->clips[0]), {}};
      if (!a.tempos.empty()) {
        const std::string& t = a.tempos[i / 2];
        float bpm = 0.0f, off = 0.0f;
        char extra = 0;
        if (std::sscanf(t.c_str(), "%f:%f%c", &bpm, &off, &extra) != 2 || !(bpm >= 30.0f && bpm <= 400.0f) ||
            !std::isfinite(off)) {
          return fail(cmd, "--tempo expects BPM:OFFSET (30 to 400 beats per minute, seconds), got '" + t + "'");
        }
        d.tempo = {bpm, off};
      }
      ex.push_back(std::move(d));
    }
    built = bs::build_dance_database(leader, skeleton, std::move(ex), name, o);
  }
  if (!built) return fail(cmd, built.error().message);
  std::vector<Clip> demo;
  for (const std::string& f : a.demo) {
    auto asset = load(f, a);
    if (!asset) return fail(cmd, asset.error().message);
    demo.push_back(std::move(asset->clips[0]));
  }
  auto bytes = bs::database_pack(skeleton, *built, &demo);
  if (!bytes) return fail(cmd, bytes.error().message);
  if (auto ok = bake::write_file_atomic(a.output, *bytes); !ok) return fail(cmd, ok.error().message);
  for (const std::string& n : built->notes) std::printf("  %s\n", n.c_str());
  std::printf("anima-bake segments: wrote %s: %u instances clustered to %zu segments\n",
              a.output.c_str(), built->db.raw_instances, built->db.segments.size());
}

}  // namespace

void register_segments(CLI::App& app) {
  auto args = std::make_shared<SegmentsArgs>();
  CLI::App* c = app.add_subcommand("segments", "Build a segment database for example-based control (docs/segments.md)");
  c->add_option("--walk", args->walk, "Walk clips (BVH or glTF), cut at footplants");
  c->add_option("--dance", args->dance, "Dance pairs: LEADER FOLLOWER [LEADER FOLLOWER ...], cut every two beats");
  c->add_option("-o,--output", args->output, "Output pack")->required();
  c->add_option("--scale", args->scale, "Metres per file unit (CMU: 0.056444; CMU salsa pairs: 1.4)");
  c->add_option("--trim", args->trim, "Source frames to drop at the start (CMU's T-pose: 1)");
  c->add_option("--rate", args->rate, "Database rate in Hz (default 30)");
  c->add_option("--threshold", args->threshold, "Complete-linkage threshold, mean squared metres per frame (0: no clustering)");
  c->add_option("--segments", args->segments, "Cluster to exactly this many segments");
  c->add_flag("--mirror", args->mirror, "Add every example mirrored left/right");
  c->add_option("--cuts", args->cuts, "Explicit cuts: lines 'name,frame,frame,...' (name = file stem)");
  c->add_option("--tempo", args->tempos, "Per dance pair BPM:OFFSET (default: detected from the motion)");
  c->add_option("--demo", args->demo, "Control clips stored beside the database (CLIP NAME_demo), e.g. a held-out leader for the game's dance mode");
  c->add_option("--separation", args->separation, "Walk control: normalised hip separation in metres (default 0.2)");
  c->callback([args] { run_segments(*args); });
}

}  // namespace anima::tools
