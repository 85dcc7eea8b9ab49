// anima-bake interpret (--path PATH.csv | --leader LEADER.bvh) -o OUT.glb [--db DB.anpk]
//   [--rate HZ] [--stretch S] [-k K] [--beam W] [--scale S] [--trim N] [--no-foot-cleanup] [--quiet]
// Example-based control (docs/segments.md): interprets a control motion with a segment database
// (the dynamic program at --rate, refined at the database rate), prints the chosen segments and
// writes the assembled motion as glTF. --path reads a CSV "t,x,z" (header line, seconds and
// metres) performed on the ground and uses the walk database (default: built from the default
// humanoid's walks); --leader reads a recorded leader and needs a dance database (--db).
// The assembled motion's planted feet are pinned by the constraints module's foot-skate cleanup
// (foot_cleanup_clip: automatic contacts, fitted floor) unless --no-foot-cleanup.
// Errors: one line "anima-bake interpret: <message>", exit 1, nothing written.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "anima/bake/import.h"
#include "anima/bake/segments/build.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/content/humanoid.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/segments/interpret.h"
#include "commands.h"

namespace anima::tools {
namespace {

namespace bs = bake::segments;
namespace sg = anima::segments;

struct InterpretArgs {
  std::string path, leader, output, db;
  float rate = 0.0f, stretch = -1.0f, k = 4.0f, beam = 0.0f, scale = 1.0f;
  int trim = 0;
  bool quiet = false, no_cleanup = false;
};

bool parse_float(const std::string& s, float& out) {
  char* end = nullptr;
  out = std::strtof(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(out);
}

std::string trim_ws(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// PATH.csv: "t,x,z" then rows of seconds and metres, t strictly increasing. Resampled to `rate`.
Result<std::vector<float>> read_path_csv(const std::string& path, float rate) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) return make_error(path + ":1: empty file (expected the header t,x,z)");
  {
    std::string h;
    for (char c : line) {
      if (c != ' ' && c != '\t' && c != '\r') h += char(std::tolower(static_cast<unsigned char>(c)));
    }
    if (h != "t,x,z") return make_error(path + ":1: expected the header 't,x,z', got '" + trim_ws(line) + "'");
  }
  std::vector<float> t, xz;
  for (int n = 2; std::getline(in, line); ++n) {
    if (trim_ws(line).empty()) continue;
    std::stringstream s(line);
    std::string item;
    float v[3];
    int k = 0;
    while (std::getline(s, item, ',')) {
      if (k >= 3 || !parse_float(trim_ws(item), v[k])) {
        return make_error(path + ":" + std::to_string(n) + ": expected three numbers t,x,z, got '" + trim_ws(line) + "'");
      }
      ++k;
    }
    if (k != 3) return make_error(path + ":" + std::to_string(n) + ": expected three numbers t,x,z, got '" + trim_ws(line) + "'");
    if (!t.empty() && !(v[0] > t.back())) {
      return make_error(path + ":" + std::to_string(n) + ": t must increase (" + trim_ws(item) + ")");
    }
    if (std::abs(v[1]) > 1e5f || std::abs(v[2]) > 1e5f || v[0] > 3600.0f || v[0] < -3600.0f) {
      return make_error(path + ":" + std::to_string(n) + ": value out of range");
    }
    t.push_back(v[0]);
    xz.push_back(v[1]);
    xz.push_back(v[2]);
  }
  if (t.size() < 2) return make_error(path + ": needs at least two rows after the header");
  const int frames = int(std::lround((t.back() - t.front()) * rate)) + 1;
  if (frames < 3) return make_error(path + ": the path lasts under two frames");
  std::vector<float> out(size_t(frames) * 2);
  size_t seg = 0;
  for (int f = 0; f < frames; ++f) {
    const float tt = t.front() + float(f) / rate;
    while (seg + 2 < t.size() && t[seg + 1] < tt) ++seg;
    const float u = std::clamp((tt - t[seg]) / (t[seg + 1] - t[seg]), 0.0f, 1.0f);
    out[size_t(2 * f)] = xz[2 * seg] + (xz[2 * seg + 2] - xz[2 * seg]) * u;
    out[size_t(2 * f + 1)] = xz[2 * seg + 1] + (xz[2 * seg + 3] - xz[2 * seg + 1]) * u;
  }
  return out;
}

void run_interpret(const InterpretArgs& a) {
  const char* cmd = "interpret";
  if (a.path.empty() == a.leader.empty()) return fail(cmd, "expected exactly one of --path PATH.csv and --leader LEADER.bvh");
  if (!(a.k >= 0.0f) || !(a.beam >= 0.0f) || !(a.scale > 0.0f) || a.trim < 0) {
    return fail(cmd, "-k and --beam must be >= 0, --scale > 0, --trim >= 0");
  }
  // The database: a pack, or the default humanoid walks.
  sg::SegmentDatabase db;
  Skeleton skeleton;
  std::vector<Clip> clips;
  std::optional<SkinnedMesh> mesh;
  if (!a.db.empty()) {
    auto bytes = read_file_bytes(a.db);
    if (!bytes) return fail(cmd, bytes.error().message);
    auto pack = Pack::open(*bytes);
    if (!pack) return fail(cmd, a.db + ": " + pack.error().message);
    auto d = sg::read_segment_database(*pack);
    if (!d) return fail(cmd, a.db + ": " + d.error().message);
    auto set = read_clip_set(*pack, d->clip_set);
    if (!set) return fail(cmd, a.db + ": " + set.error().message);
    auto sk = read_skeleton(*pack, set->skeleton);
    if (!sk) return fail(cmd, a.db + ": " + sk.error().message);
    db = std::move(*d);
    clips = std::move(set->clips);
    skeleton = std::move(*sk);
  } else {
    if (!a.leader.empty()) return fail(cmd, "--leader needs a dance database: --db DB.anpk (anima-bake segments --dance)");
    auto h = content::author_character("humanoid");
    if (!h) return fail(cmd, h.error().message);
    auto built = bs::default_walk_database(h->skeleton, h->clips, {});
    if (!built) return fail(cmd, built.error().message);
    db = std::move(built->db);
    clips = std::move(built->clips.clips);
    skeleton = h->skeleton;
    mesh = h->mesh;
  }
  const bool walk = db.kind == sg::ControlKind::kWalkHips;
  if (walk != !a.path.empty()) {
    return fail(cmd, std::string("the database is a ") + (walk ? "walk" : "dance") +
                         " database; use " + (walk ? "--path" : "--leader"));
  }
  // The control at the database rate.
  std::vector<float> control;
  if (walk) {
    auto pts = read_path_csv(a.path, db.sample_rate);
    if (!pts) return fail(cmd, pts.error().message);
    control.resize(pts->size() * 3);
    sg::control_from_path(*pts, db.hip_separation, control);
  } else {
    auto asset = bake::import_file(a.leader, a.scale);
    if (!asset) return fail(cmd, asset.error().message);
    if (asset->clips.empty()) return fail(cmd, a.leader + ": holds no motion");
    control = bs::leader_control(asset->skeleton, bs::prepare_clip(asset->clips[0], db.sample_rate, a.trim));
    if (control.empty()) return fail(cmd, a.leader + ": the skeleton lacks hand or foot joints");
  }
  const int frames = int(control.size() / (size_t(db.control_points) * 3));
  const float rate = a.rate > 0.0f ? a.rate : (walk ? 10.0f : 7.5f);
  const float stretch = a.stretch >= 0.0f ? a.stretch : (walk ? 0.2f : 0.15f);
  auto coarse = sg::Interpreter::create(db, rate, stretch);
  if (!coarse) return fail(cmd, coarse.error().message);
  auto full = sg::Interpreter::create(db, db.sample_rate, stretch);
  if (!full) return fail(cmd, full.error().message);
  sg::SolveOptions so;
  so.continuity_weight = a.k;
  so.beam_width = a.beam;
  const auto t0 = std::chrono::steady_clock::now();
  auto result = sg::interpret_multirate(*coarse, *full, control, frames, so);
  const double solve = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!result) return fail(cmd, result.error().message);
  auto out = sg::assemble(db, clips, *result, "interpreted");
  if (!out) return fail(cmd, out.error().message);
  constraints::ClipCleanupStats cleanup;
  if (!a.no_cleanup) {
    auto legs = constraints::FootCleanup::find_legs(skeleton);
    if (!legs) return fail(cmd, "foot cleanup: " + legs.error().message + " (--no-foot-cleanup skips it)");
    auto cleaned = constraints::foot_cleanup_clip(skeleton, out->clip, *legs, {}, true, &cleanup);
    if (!cleaned) return fail(cmd, "foot cleanup: " + cleaned.error().message);
    out->clip = std::move(*cleaned);
  }
  if (auto ok = bake::export_gltf(a.output, skeleton, {out->clip}, mesh ? &*mesh : nullptr); !ok) {
    return fail(cmd, ok.error().message);
  }
  if (!a.quiet) {
    std::printf("  %4s  %7s  %7s  %7s  %-28s  %5s  %8s\n", "#", "start s", "end s", "segment",
                "source clip @ frame", "label", "D");
    int i = 0;
    for (const sg::Placement& p : result->segments) {
      const sg::Segment& g = db.segments[size_t(p.segment)];
      char src[64];
      std::snprintf(src, sizeof src, "%s @ %u", clips[g.clip].name().c_str(), g.start);
      std::printf("  %4d  %7.2f  %7.2f  %7d  %-28s  %5u  %8.4f\n", i++, p.start / db.sample_rate,
                  p.end / db.sample_rate, p.segment, src, g.label, double(p.distance));
    }
  }
  std::printf("anima-bake interpret: wrote %s: %.2f s, %zu segments from %zu, score %.4g, "
              "solved in %.3f s (%d pairs at %.3g Hz)\n",
              a.output.c_str(), (frames - 1) / db.sample_rate, result->segments.size(),
              db.segments.size(), result->score, solve, coarse->pair_count(), double(rate));
  if (!a.no_cleanup && !a.quiet) {
    std::printf("  foot cleanup: floor %.3f m, %d of %d frames with a planted point, %d unreached\n",
                double(cleanup.ground_height), cleanup.contact_frames, frames, cleanup.unreached_frames);
  }
}

}  // namespace

void register_interpret(CLI::App& app) {
  auto args = std::make_shared<InterpretArgs>();
  CLI::App* c = app.add_subcommand("interpret", "Interpret a path or a dance leader with a segment database (docs/segments.md)");
  c->add_option("--path", args->path, "CSV 't,x,z' (header line; seconds, metres): a walk performed on the ground");
  c->add_option("--leader", args->leader, "A recorded dance leader (BVH or glTF); needs --db");
  c->add_option("-o,--output", args->output, "Output .glb")->required();
  c->add_option("--db", args->db, "Segment database pack (default for --path: the humanoid's walks)");
  c->add_option("--rate", args->rate, "Solve rate in Hz (default 10 walk, 7.5 dance)");
  c->add_option("--stretch", args->stretch, "Stretch limit in seconds (default 0.2 walk, 0.15 dance)");
  c->add_option("-k", args->k, "Continuity weight k (default 4)");
  c->add_option("--beam", args->beam, "Beam width w (0: exact)");
  c->add_option("--scale", args->scale, "--leader: metres per file unit (CMU salsa pairs: 1.4)");
  c->add_option("--trim", args->trim, "--leader: source frames to drop at the start");
  c->add_flag("--no-foot-cleanup", args->no_cleanup, "Keep the assembled motion's foot skate (no constraints-module cleanup)");
  c->add_flag("--quiet", args->quiet, "Only the summary line");
  c->callback([args] { run_interpret(*args); });
}

}  // namespace anima::tools
