// anima-bake export PACK -o OUT.glb [--clips a,b]
// Writes a pack's skeleton, clips and skinned mesh as glTF 2.0 (.glb, or .gltf with an embedded
// buffer) that Blender and glTF viewers open: one animation per clip, root motion baked back onto
// the root joint. --clips keeps only the named clips, in that order.
// Errors: one line "anima-bake export: <file>: <message>" on stderr, exit 1, nothing written.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "anima/bake/import.h"
#include "anima/core/pack.h"
#include "commands.h"

namespace anima::tools {
namespace {
struct ExportArgs {
  std::string pack;
  std::string output;
  std::vector<std::string> clips;
};

void run_export(const ExportArgs& a) {
  auto bytes = read_file_bytes(a.pack);
  if (!bytes) {
    fail("export", bytes.error().message);
    return;
  }
  auto asset = bake::unpack_asset(*bytes, a.pack);
  if (!asset) {
    fail("export", asset.error().message);
    return;
  }
  std::vector<Clip> clips;
  if (a.clips.empty()) {
    clips = asset->clips;
  } else {
    for (const std::string& name : a.clips) {
      const Clip* found = nullptr;
      for (const Clip& c : asset->clips) {
        if (c.name() == name) found = &c;
      }
      if (!found) {
        std::string have;
        for (const Clip& c : asset->clips) have += (have.empty() ? "" : ", ") + c.name();
        fail("export", a.pack + ": no clip '" + name +
                           "' (the pack has: " + (have.empty() ? std::string("none") : have) + ")");
        return;
      }
      clips.push_back(*found);
    }
  }
  const SkinnedMesh* mesh = asset->mesh ? &*asset->mesh : nullptr;
  if (auto r = bake::export_gltf(a.output, asset->skeleton, clips, mesh); !r) {
    fail("export", r.error().message);
    return;
  }
  std::printf("anima-bake export: wrote %s: %d joints, %zu animation(s)%s\n", a.output.c_str(),
              asset->skeleton.joint_count(), clips.size(), mesh ? ", skinned mesh" : "");
}
}  // namespace

void register_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Export a pack's skeleton, clips and mesh as glTF");
  cmd->add_option("pack", args->pack, "Pack file (.anpk)")->required();
  cmd->add_option("-o,--output", args->output, "Output .glb or .gltf")->required();
  cmd->add_option("--clips", args->clips, "Comma-separated clip names to export (default: all)")
      ->delimiter(',');
  cmd->callback([args] { run_export(*args); });
}
}  // namespace anima::tools
