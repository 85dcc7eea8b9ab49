// anima-bake policy MODEL.anpk -o POLICY.anpk [--model NAME] [--name NAME] [--task heading|strike]
//   [--set key=value]... [--report report.json] [--quiet] [--options]
// Bakes a latent controller (docs/controllers.md): value iteration and Bellman-error refinement
// over the LATM model of MODEL.anpk. Writes a pack holding every section of MODEL.anpk (the
// skeleton and the model the policy is bound to) plus the PLCY section NAME (default: the output's
// stem). Progress: one updating line on a terminal (refinement step, sweep, Bellman residual,
// samples, time), a plain line per phase otherwise. Errors: one line, exit 1, nothing written.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "anima/bake/pack_writer.h"
#include "anima/bake/policy/policy_bake.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/latent/model.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct PolicyArgs {
  std::string input, output, model, name, task = "heading", report;
  std::vector<std::string> sets;
  bool quiet = false, list = false;
};

void run_policy(const PolicyArgs& a) {
  namespace bp = bake::policy;
  constexpr const char* kCmd = "policy";
  if (a.list) {
    std::printf("%s", bp::policy_option_help().c_str());
    return;
  }
  if (a.input.empty() || a.output.empty()) {
    fail(kCmd, "expected MODEL.anpk and -o POLICY.anpk (see anima-bake policy --help)");
    return;
  }
  bp::PolicyBakeOptions o;
  if (a.task == "strike") {
    o.task = control::TaskKind::kStrike;
  } else if (a.task != "heading") {
    fail(kCmd, "unknown --task '" + a.task + "' (expected heading or strike)");
    return;
  }
  for (const std::string& kv : a.sets) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      fail(kCmd, "--set expects key=value, got '" + kv + "' (keys: anima-bake policy --options)");
      return;
    }
    if (auto r = bp::set_policy_option(o, kv.substr(0, eq), kv.substr(eq + 1)); !r) {
      fail(kCmd, r.error().message);
      return;
    }
  }
  const std::string name =
      a.name.empty() ? std::filesystem::path(a.output).stem().string() : a.name;
  if (name.empty() || name.size() > pack_format::kMaxSectionName) {
    fail(kCmd, "--name must have 1 to " + std::to_string(pack_format::kMaxSectionName) + " bytes");
    return;
  }
  auto buffer = PackBuffer::read_file(a.input);
  if (!buffer) {
    fail(kCmd, buffer.error().message);
    return;
  }
  auto pack = buffer->open();
  if (!pack) {
    fail(kCmd, a.input + ": " + pack.error().message);
    return;
  }
  const PackSection* ms = pack->find(latent::kSectionLatentModel, a.model);
  if (!ms) {
    fail(kCmd, a.input + ": no LATM section" + (a.model.empty() ? "" : " named '" + a.model + "'") +
                   " (train one with anima-bake embed)");
    return;
  }
  auto model = latent::decode_latent_model(*ms);
  if (!model) {
    fail(kCmd, a.input + ": " + model.error().message);
    return;
  }
  if (o.task == control::TaskKind::kStrike) {
    auto skeleton = read_skeleton(*pack);
    if (!skeleton) {
      fail(kCmd, a.input + ": the strike task needs the skeleton: " + skeleton.error().message);
      return;
    }
    if (auto ok = bp::resolve_strike_joint(o, *skeleton); !ok) {
      fail(kCmd, ok.error().message);
      return;
    }
  }
  const bool tty = !a.quiet && isatty(fileno(stderr));
  const char* last_phase = "";
  o.progress = [&](const bp::PolicyProgress& p) {
    if (a.quiet) return;
    char line[200];
    if (std::string_view(p.phase) == "expansion") {
      std::snprintf(line, sizeof line, "refine %d/%d  %-11s  pose-variance anchors %d/%d  %.1f s",
                    p.refine_step, p.refine_steps, p.phase, p.anchors_done, p.anchors, p.elapsed_seconds);
    } else {
      std::snprintf(line, sizeof line,
                    "refine %d/%d  %-11s  sweep %4d  Bellman residual %.3g  %d samples  %.1f s",
                    p.refine_step, p.refine_steps, p.phase, p.sweep, p.residual, p.samples,
                    p.elapsed_seconds);
    }
    if (tty) {
      std::fprintf(stderr, "\r\033[K%s", line);
      std::fflush(stderr);
    } else if (std::string_view(p.phase) != last_phase || std::string_view(p.phase) == "done") {
      std::fprintf(stderr, "anima-bake policy: %s\n", line);
    }
    last_phase = p.phase;
  };
  auto r = bp::bake_policy(*model, ms->name, o);
  if (tty) std::fprintf(stderr, "\n");
  if (!r) {
    fail(kCmd, a.input + ": " + r.error().message);
    return;
  }
  bake::PackWriter w;
  for (const PackSection& s : pack->sections()) {
    if (s.tag == control::kSectionPolicy && s.name == name) continue;  // replaced
    std::vector<std::byte> bytes(s.data.begin(), s.data.end());
    if (auto ok = w.add_section(s.tag, s.version, s.name, std::move(bytes)); !ok) {
      fail(kCmd, ok.error().message);
      return;
    }
  }
  if (auto ok = bp::add_policy(w, name, r->desc); !ok) {
    fail(kCmd, ok.error().message);
    return;
  }
  if (!a.report.empty()) {
    const std::string json = bp::policy_report_json(*r, o);
    std::vector<std::byte> rb(json.size());
    for (size_t i = 0; i < json.size(); ++i) rb[i] = std::byte(static_cast<unsigned char>(json[i]));
    if (auto ok = bake::write_file_atomic(a.report, rb); !ok) {
      fail(kCmd, ok.error().message);
      return;
    }
  }
  if (auto ok = w.write_file(a.output); !ok) {
    fail(kCmd, ok.error().message);
    return;
  }
  if (!a.quiet) {
    const bp::RefineStat& last = r->steps.back();
    std::printf("anima-bake policy: wrote %s: policy '%s' for model '%s', %d samples x %d cells, "
                "%d sweeps (residual %.3g) in the last step, %.1f s\n",
                a.output.c_str(), name.c_str(), ms->name.c_str(), r->desc.sample_count(),
                r->desc.cells(), last.sweeps, last.residual, r->seconds);
    const bp::ExpansionStat& e = r->expansion;
    if (e.degree > 0) {
      std::printf("anima-bake policy: pose variance: degree-%d expansions (%d terms) around %d anchors, "
                  "radius %.4g, fitted in %.1f s; held-out c_y |error| mean %.2g, max %.2g\n",
                  e.degree, e.terms, e.anchors, e.radius, e.seconds, e.heldout_mean_error, e.heldout_max_error);
    }
  }
}

}  // namespace

void register_policy(CLI::App& app) {
  auto a = std::make_shared<PolicyArgs>();
  auto* cmd = app.add_subcommand("policy", "Bake a latent controller policy (value iteration) for a latent model");
  cmd->add_option("model", a->input, "pack with a LATM latent model (anima-bake embed)");
  cmd->add_option("-o,--output", a->output, "pack to write (the input's sections + PLCY)");
  cmd->add_option("--model", a->model, "LATM section name (default: the first)");
  cmd->add_option("--name", a->name, "PLCY section name (default: the output's file stem)");
  cmd->add_option("--task", a->task, "task: heading (directional locomotion) or strike (with --set joint=NAME)");
  cmd->add_option("--set", a->sets, "any option as key=value (repeat; list: --options)");
  cmd->add_option("--report", a->report, "write a JSON report of the bake");
  cmd->add_flag("--quiet", a->quiet, "print nothing but errors");
  cmd->add_flag("--options", a->list, "list every option key with its default and exit");
  cmd->callback([a] { run_policy(*a); });
}

}  // namespace anima::tools
