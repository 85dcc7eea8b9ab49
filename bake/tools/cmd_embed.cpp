// anima-bake embed PACK [--clips a,b,...] -o MODEL.anpk [--name NAME] [--preset P]
//   [--latent-dim q] [--wc W] [--seed S] [--iterations N] [--mirror | --no-mirror]
//   [--set key=value]... [--report report.json] [--quiet] [--options]
// Trains the latent motion model (docs/latent-model.md) on clips of a pack and writes a pack
// holding the skeleton (SKEL, same name) and the model (LATM named NAME, default the output's
// stem). Progress: one updating line on a terminal, a plain line every 10 iterations otherwise,
// nothing with --quiet. Errors: one line "anima-bake embed: <message>", exit 1, nothing written.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "anima/bake/import.h"
#include "anima/bake/latent/embed.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/sections.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct EmbedArgs {
  std::string input;
  std::string output;
  std::string name;
  std::string clips;
  std::string preset;
  int latent_dim = 0;
  double wc = -1.0;
  long long seed = -1;
  int iterations = -1;
  bool mirror = false;
  bool no_mirror = false;
  std::vector<std::string> sets;
  std::string report;
  bool quiet = false;
  bool list = false;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= s.size()) {
    const size_t comma = s.find(',', at);
    const std::string item = s.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

std::string duration(double s) {
  char b[32];
  if (s < 120.0) {
    std::snprintf(b, sizeof b, "%.1f s", s);
  } else {
    std::snprintf(b, sizeof b, "%d min %02d s", int(s) / 60, int(s) % 60);
  }
  return b;
}

void run_embed(const EmbedArgs& a) {
  namespace bl = bake::latent;
  if (a.list) {
    std::printf("%s", bl::embed_option_help().c_str());
    return;
  }
  if (a.input.empty() || a.output.empty()) {
    fail("embed", "expected PACK and -o MODEL.anpk (see anima-bake embed --help)");
    return;
  }
  bl::EmbedOptions o;
  auto apply = [&](Result<void> r) {
    if (!r) fail("embed", r.error().message);
    return r.ok();
  };
  if (!a.preset.empty() && !apply(bl::apply_embed_preset(o, a.preset))) return;
  if (a.latent_dim != 0 && !apply(bl::set_embed_option(o, "latent_dim", std::to_string(a.latent_dim)))) return;
  if (a.wc >= 0.0 && !apply(bl::set_embed_option(o, "connectivity_weight", std::to_string(a.wc)))) return;
  if (a.wc < 0.0 && a.wc != -1.0) {
    fail("embed", "--wc must be >= 0");
    return;
  }
  if (a.seed >= 0 && !apply(bl::set_embed_option(o, "seed", std::to_string(a.seed)))) return;
  if (a.iterations >= 0 && !apply(bl::set_embed_option(o, "iterations", std::to_string(a.iterations)))) return;
  if (a.mirror && a.no_mirror) {
    fail("embed", "--mirror and --no-mirror contradict each other");
    return;
  }
  if (a.mirror) o.dataset.mirror = true;
  if (a.no_mirror) o.dataset.mirror = false;
  for (const std::string& kv : a.sets) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      fail("embed", "--set expects key=value, got '" + kv + "' (keys: anima-bake embed --options)");
      return;
    }
    if (!apply(bl::set_embed_option(o, kv.substr(0, eq), kv.substr(eq + 1)))) return;
  }
  const std::string name =
      a.name.empty() ? std::filesystem::path(a.output).stem().string() : a.name;
  if (name.empty() || name.size() > pack_format::kMaxSectionName) {
    fail("embed", "--name must have 1 to " + std::to_string(pack_format::kMaxSectionName) +
                      " bytes");
    return;
  }

  // Skeleton and clips.
  auto bytes = read_file_bytes(a.input);
  if (!bytes) {
    fail("embed", bytes.error().message);
    return;
  }
  auto asset = bake::unpack_asset(*bytes, a.input);
  if (!asset) {
    fail("embed", asset.error().message);
    return;
  }
  auto pack = Pack::open(*bytes);
  std::string skeleton_name = "skeleton";
  if (pack) {
    if (auto set = read_clip_set(*pack); set) skeleton_name = set->skeleton;
  }
  std::vector<Clip> clips;
  const std::vector<std::string> wanted = split_list(a.clips);
  if (wanted.empty()) {
    clips = asset->clips;
  } else {
    for (const std::string& w : wanted) {
      const Clip* found = nullptr;
      for (const Clip& c : asset->clips) {
        if (c.name() == w) found = &c;
      }
      if (!found) {
        std::string have;
        for (const Clip& c : asset->clips) have += (have.empty() ? "" : ", ") + c.name();
        fail("embed", a.input + ": no clip named '" + w + "' (clips: " + have + ")");
        return;
      }
      clips.push_back(*found);
    }
  }
  if (clips.empty()) {
    fail("embed", a.input + ": no clips to embed");
    return;
  }

  const bool tty = !a.quiet && isatty(fileno(stderr));
  double last_line = -1e9;
  o.train.progress = [&](const bl::TrainProgress& p) {
    if (a.quiet) return;
    const double per = p.elapsed_seconds / p.iteration;
    const double left = per * (p.max_iterations - p.iteration);
    char line[200];
    std::snprintf(line, sizeof line,
                  "iteration %d/%d  objective %.6g  |g| %.3g  %s elapsed, at most %s left",
                  p.iteration, p.max_iterations, p.objective, p.gradient_norm,
                  duration(p.elapsed_seconds).c_str(), duration(left).c_str());
    if (tty) {
      std::fprintf(stderr, "\r\033[K%s", line);
      std::fflush(stderr);
    } else if (p.iteration % 10 == 0 || p.elapsed_seconds - last_line > 30.0) {
      std::fprintf(stderr, "anima-bake embed: %s\n", line);
      last_line = p.elapsed_seconds;
    }
  };
  if (!a.quiet) {
    size_t frames = 0;
    for (const Clip& c : clips) frames += size_t(c.frame_count());
    std::fprintf(stderr, "anima-bake embed: %zu clip(s), %zu source frames%s, latent dim %d\n",
                 clips.size(), frames, o.dataset.mirror ? " (mirrored x2)" : "",
                 o.objective.latent_dim);
  }
  auto e = bl::embed(asset->skeleton, skeleton_name, clips, o);
  if (tty) std::fprintf(stderr, "\n");
  if (!e) {
    fail("embed", a.input + ": " + e.error().message);
    return;
  }
  bake::PackWriter w;
  if (auto r = w.add_skeleton(skeleton_name, asset->skeleton); !r) {
    fail("embed", r.error().message);
    return;
  }
  if (auto r = bl::add_latent_model(w, name, e->model); !r) {
    fail("embed", r.error().message);
    return;
  }
  if (!a.report.empty()) {
    const std::string json = bl::embedding_report_json(*e);
    std::vector<std::byte> rb(json.size());
    for (size_t i = 0; i < json.size(); ++i) rb[i] = std::byte(static_cast<unsigned char>(json[i]));
    if (auto r = bake::write_file_atomic(a.report, rb); !r) {
      fail("embed", r.error().message);
      return;
    }
  }
  if (auto r = w.write_file(a.output); !r) {
    fail("embed", r.error().message);
    return;
  }
  if (!a.quiet) {
    std::printf(
        "anima-bake embed: wrote %s: model '%s', %d frames, q=%d, %d iterations in %s (%s), "
        "log posterior %.6g -> %.6g, K_d mean between clips %.3g vs neighbours %.3g\n",
        a.output.c_str(), name.c_str(), e->dataset.frame_count, e->objective.latent_dim,
        e->train.iterations, duration(e->train.seconds).c_str(), e->train.stop_reason.c_str(),
        e->train.initial_terms.total(), e->train.final_terms.total(),
        e->connectivity.mean_between_segments, e->connectivity.mean_temporal_neighbors);
  }
}

}  // namespace

void register_embed(CLI::App& app) {
  auto a = std::make_shared<EmbedArgs>();
  auto* cmd = app.add_subcommand(
      "embed", "Train the latent motion model (GPLVM + connectivity prior) on a pack's clips");
  cmd->add_option("pack", a->input, "pack with a skeleton and clips");
  cmd->add_option("-o,--output", a->output, "model pack to write (SKEL + LATM)");
  cmd->add_option("--clips", a->clips, "comma-separated clip names (default: every clip)");
  cmd->add_option("--name", a->name, "LATM section name (default: the output's file stem)");
  cmd->add_option("--preset", a->preset, "locomotion (q=4, mirrored) or strikes (q=5)");
  cmd->add_option("--latent-dim", a->latent_dim, "latent dimension q");
  cmd->add_option("--wc", a->wc, "connectivity weight w_c (0 disables the prior)");
  cmd->add_option("--seed", a->seed, "seed of the initial jitter");
  cmd->add_option("--iterations", a->iterations, "maximum L-BFGS iterations");
  cmd->add_flag("--mirror", a->mirror, "add mirrored copies of the clips");
  cmd->add_flag("--no-mirror", a->no_mirror, "no mirrored copies (overrides the preset)");
  cmd->add_option("--set", a->sets, "any option as key=value (repeat; list: --options)");
  cmd->add_option("--report", a->report, "write a JSON report of the training");
  cmd->add_flag("--quiet", a->quiet, "print nothing but errors");
  cmd->add_flag("--options", a->list, "list every option key with its default and exit");
  cmd->callback([a] { run_embed(*a); });
}

}  // namespace anima::tools
