// anima-bake preview PACK [--clip NAME] [-o out.png] [--frames N] [--no-mesh]: draws a contact
// sheet of a pack's clips (anima/bake/preview.h) and prints each clip's statistics on stdout.
// With --clip: one clip as side-view frames, a side strip and a top strip; without: one row per
// clip. Uses the pack's first skeleton and clip set and, when present, the mesh bound to it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>

#include "anima/bake/preview.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "commands.h"

namespace anima::tools {
namespace {
struct PreviewArgs {
  std::string pack;
  std::string clip;
  std::string output = "preview.png";
  int frames = 8;
  bool no_mesh = false;
};

Result<void> run_preview(const PreviewArgs& a) {
  auto bytes = read_file_bytes(a.pack);
  if (!bytes) return bytes.error();
  auto pack = Pack::open(*bytes);
  if (!pack) return make_error(a.pack + ": " + pack.error().message);
  auto clips = read_clip_set(*pack);
  if (!clips) return make_error(a.pack + ": " + clips.error().message);
  auto skeleton = read_skeleton(*pack, clips->skeleton);
  if (!skeleton) return make_error(a.pack + ": " + skeleton.error().message);
  std::optional<SkinnedMesh> mesh;
  for (const PackSection* s : pack->find_all(kSectionMesh)) {
    auto m = decode_mesh(*s);
    if (m && m->skeleton == clips->skeleton) {
      mesh = std::move(m->mesh);
      break;
    }
  }
  bake::PreviewOptions options;
  options.frames = a.frames;
  options.mesh = !a.no_mesh;
  const SkinnedMesh* mesh_ptr = mesh ? &*mesh : nullptr;
  Result<bake::Image> image = make_error("no image");
  if (!a.clip.empty()) {
    const Clip* found = nullptr;
    for (const Clip& c : clips->clips) {
      if (c.name() == a.clip) found = &c;
    }
    if (!found) {
      std::string names;
      for (const Clip& c : clips->clips) names += (names.empty() ? "" : ", ") + c.name();
      return make_error(a.pack + ": no clip named '" + a.clip + "' (clips: " + names + ")");
    }
    std::fputs(bake::format_clip_stats(bake::clip_stats(*skeleton, *found)).c_str(), stdout);
    image = bake::render_clip_sheet(*skeleton, *found, mesh_ptr, options);
  } else {
    for (const Clip& c : clips->clips) {
      std::fputs(bake::format_clip_stats(bake::clip_stats(*skeleton, c)).c_str(), stdout);
    }
    image = bake::render_library_sheet(*skeleton, clips->clips, mesh_ptr, options);
  }
  if (!image) return image.error();
  if (auto ok = bake::write_png(a.output, *image); !ok) return ok;
  std::printf("wrote %s (%dx%d)\n", a.output.c_str(), image->width, image->height);
  return {};
}
}  // namespace

void register_preview(CLI::App& app) {
  auto args = std::make_shared<PreviewArgs>();
  auto* cmd = app.add_subcommand("preview", "Draw a contact sheet (PNG) of a pack's clips");
  cmd->add_option("pack", args->pack, "Pack file to read")->required();
  cmd->add_option("--clip", args->clip, "Draw one clip in detail (default: every clip, one row each)");
  cmd->add_option("-o,--output", args->output, "PNG file to write (default preview.png)");
  cmd->add_option("--frames", args->frames, "Evenly spaced frames per clip (1..64, default 8)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--no-mesh", args->no_mesh, "Draw the skeleton only");
  cmd->callback([args] {
    if (auto ok = run_preview(*args); !ok) fail("preview", ok.error().message);
  });
}
}  // namespace anima::tools
