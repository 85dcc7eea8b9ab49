// anima-bake plot MODEL -o latent.png [--name NAME] [--size PIXELS] [--cells N]
// Draws a latent model's first dimensions, points coloured by clip over the reconstruction
// variance (anima/bake/latent/plot.h). Errors: one line "anima-bake plot: <message>", exit 1.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "anima/bake/latent/plot.h"
#include "anima/bake/preview.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "commands.h"

namespace anima::tools {
namespace {

struct PlotArgs {
  std::string input;
  std::string output;
  std::string name;
  int size = 520;
  int cells = 104;
};

void run_plot(const PlotArgs& a) {
  auto bytes = read_file_bytes(a.input);
  if (!bytes) {
    fail("plot", bytes.error().message);
    return;
  }
  auto pack = Pack::open(*bytes);
  if (!pack) {
    fail("plot", a.input + ": " + pack.error().message);
    return;
  }
  auto model = anima::latent::read_latent_model(*pack, a.name);
  if (!model) {
    fail("plot", a.input + ": " + model.error().message);
    return;
  }
  bake::latent::PlotOptions o;
  o.panel_size = a.size;
  o.cells = a.cells;
  const PackSection* s = pack->find(anima::latent::kSectionLatentModel, a.name);
  o.title = (s ? s->name : std::string("model")) + ": " + std::to_string(model->frame_count()) +
            " frames, q=" + std::to_string(model->latent_dim());
  auto image = bake::latent::render_latent_plot(*model, o);
  if (!image) {
    fail("plot", image.error().message);
    return;
  }
  if (auto r = bake::write_png(a.output, *image); !r) {
    fail("plot", r.error().message);
    return;
  }
  std::printf("anima-bake plot: wrote %s (%dx%d)\n", a.output.c_str(), image->width,
              image->height);
}

}  // namespace

void register_plot(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand(
      "plot", "Plot a latent model's first dimensions over its reconstruction variance (PNG)");
  cmd->add_option("model", a->input, "model pack (LATM section)")->required();
  cmd->add_option("-o,--output", a->output, "PNG to write")->required();
  cmd->add_option("--name", a->name, "LATM section name (default: the first)");
  cmd->add_option("--size", a->size, "panel size in pixels (64..4096)");
  cmd->add_option("--cells", a->cells, "background cells per panel side");
  cmd->callback([a] { run_plot(*a); });
}

}  // namespace anima::tools
