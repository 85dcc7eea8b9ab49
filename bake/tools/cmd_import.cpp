// anima-bake import FILE -o OUT.anpk [--scale S] [--name NAME] [--rate HZ] [--role ROLE=CLIP]...
//     [--cut NAME=START:END]... [--keep-leading-frames]
// Imports a BVH or glTF file and writes its skeleton, clips and (glTF) skinned mesh as one pack
// (SKEL, CLIP and MESH sections named NAME, default the file stem). Each --role maps a role name
// (idle, walk, ..., jump; anima/bake/clip_roles.h) to one of the imported clips; with any, the pack
// also holds a ROLE section NAME for clip set NAME. --rate resamples every clip
// (glTF animations are then sampled at HZ directly); without it BVH clips keep 1 / Frame Time and
// glTF animations keep their own uniform key rate (30 Hz when keys are not uniform).
// Junk leading frames (a pose discontinuity at the start, like the T-pose CMU conversions
// prepend) are dropped with a warning unless --keep-leading-frames; each --cut makes one named
// clip of a frame range of the file (anima/bake/take.h), and with any the pack holds only those.
// Errors: one line "anima-bake import: <file>:<line>: <message>" on stderr, exit 1, nothing
// written. Warnings (tolerated quirks) go to stderr as "anima-bake import: warning: ...".
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "anima/bake/clip_roles.h"
#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/take.h"
#include "anima/core/pack.h"
#include "commands.h"

namespace anima::tools {
namespace {
struct ImportArgs {
  std::string input;
  std::string output;
  float scale = 1.0f;
  std::string name;
  float rate = 0.0f;
  std::vector<std::string> roles;  // ROLE=CLIP
  std::vector<std::string> cuts;   // NAME=[CLIP@]START:END
  bool keep_leading = false;
};

void run_import(const ImportArgs& a) {
  if (!(std::isfinite(a.scale) && a.scale > 0.0f)) {
    fail("import", "--scale must be a positive number, got " + std::to_string(a.scale));
    return;
  }
  if (a.rate != 0.0f && !(a.rate > 0.0f && a.rate <= 1000.0f)) {
    fail("import", "--rate must be in (0, 1000] Hz, got " + std::to_string(a.rate));
    return;
  }
  const std::string name = a.name.empty() ? bake::section_name_from_path(a.input) : a.name;
  if (name.size() > pack_format::kMaxSectionName) {
    fail("import", "--name '" + name + "' is longer than " +
                       std::to_string(pack_format::kMaxSectionName) + " bytes");
    return;
  }
  bake::TakeOptions take;
  take.keep_leading_junk = a.keep_leading;
  for (const std::string& text : a.cuts) {
    auto cut = bake::parse_clip_cut(text);
    if (!cut) {
      fail("import", "--cut " + cut.error().message);
      return;
    }
    take.cuts.push_back(std::move(cut).value());
  }
  bake::ImportOptions options;
  options.unit_scale = a.scale;
  if (a.rate > 0.0f) {
    options.gltf_sample_rate = a.rate;
    options.gltf_keep_uniform_rate = false;
  }
  auto asset = bake::import_file(a.input, options);
  if (!asset) {
    fail("import", asset.error().message);
    return;
  }
  if (auto r = bake::apply_take_options(*asset, take, a.input); !r) {
    fail("import", r.error().message);
    return;
  }
  for (const std::string& w : asset->warnings) {
    std::fprintf(stderr, "anima-bake import: warning: %s\n", w.c_str());
  }
  if (a.rate > 0.0f) {
    for (Clip& c : asset->clips) {
      if (c.sample_rate() != a.rate) c = clip_resample(c, a.rate);
    }
  }
  std::optional<ClipRoles> roles;
  if (!a.roles.empty()) {
    std::vector<std::string> clips;
    for (const Clip& c : asset->clips) clips.push_back(c.name());
    auto parsed = bake::parse_role_args(a.roles, name, clips);
    if (!parsed) {
      fail("import", a.input + ": " + parsed.error().message);
      return;
    }
    roles = std::move(parsed).value();
  }
  auto bytes = bake::pack_asset(*asset, name, roles ? &*roles : nullptr);
  if (!bytes) {
    fail("import", a.input + ": " + bytes.error().message);
    return;
  }
  if (auto r = bake::write_file_atomic(a.output, *bytes); !r) {
    fail("import", r.error().message);
    return;
  }
  size_t frames = 0;
  for (const Clip& c : asset->clips) frames += static_cast<size_t>(c.frame_count());
  std::printf(
      "anima-bake import: wrote %s: skeleton '%s' (%d joints), %zu clip(s), %zu frames%s%s\n",
      a.output.c_str(), name.c_str(), asset->skeleton.joint_count(), asset->clips.size(), frames,
      asset->mesh
          ? (", mesh of " + std::to_string(asset->mesh->vertex_count()) + " vertices").c_str()
          : "",
      roles ? (", " + std::to_string(roles->entries.size()) + " role(s)").c_str() : "");
}
}  // namespace

void register_import(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand("import", "Import a BVH or glTF file into a pack (.anpk)");
  cmd->add_option("file", args->input, "Source file: .bvh, .gltf or .glb")->required();
  cmd->add_option("-o,--output", args->output, "Pack to write")->required();
  cmd->add_option("--scale", args->scale, "Unit scale applied to every length (e.g. 0.01 for cm)");
  cmd->add_option("--name", args->name, "Section name (default: the file stem)");
  cmd->add_option("--rate", args->rate, "Resample every clip to this rate in Hz (default: keep)");
  cmd->add_option("--role", args->roles,
                  "ROLE=CLIP: what an imported clip is for (repeatable; writes a ROLE section)")
      ->allow_extra_args(false);
  cmd->add_option("--cut", args->cuts,
                  "NAME=START:END: a clip cut from the take, frames of the file, END exclusive "
                  "(NAME=START: to the end, NAME=CLIP@START:END for a file with several clips; "
                  "repeatable; with any the pack holds only the cuts)")
      ->allow_extra_args(false);
  cmd->add_flag("--keep-leading-frames", args->keep_leading,
                "Keep leading frames that end in a pose discontinuity (a converter's T-pose)");
  cmd->callback([args] { run_import(*args); });
}
}  // namespace anima::tools
