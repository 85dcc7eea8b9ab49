// anima-plan: prints a manifest's bake steps for CMake. It accepts exactly the command line of
// `anima-bake build MANIFEST -o OUT --list --format FORMAT [--motiondata DIR]`, so
// cmake/AnimaBake.cmake can run either program, and it shares that command's expansion code.
#include <cstdio>
#include <string>
#include <string_view>

#include "anima/bake/manifest.h"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "anima-plan: %s (usage: anima-plan build MANIFEST -o OUT --list --format cmake "
               "[--motiondata DIR])\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) != "build") return usage("expected 'build'");
  std::string manifest, out, format = "text";
  anima::bake::PlanOptions options;
  bool list = false;
  for (int i = 2; i < argc; ++i) {
    const std::string_view a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--list") {
      list = true;
    } else if ((a == "-o" || a == "--output") && has_value) {
      out = argv[++i];
    } else if (a == "--format" && has_value) {
      format = argv[++i];
    } else if (a == "--motiondata" && has_value) {
      options.motiondata_dir = argv[++i];
    } else if (!a.empty() && a[0] != '-' && manifest.empty()) {
      manifest = a;
    } else {
      return usage(("unexpected argument '" + std::string(a) + "'").c_str());
    }
  }
  if (!list || manifest.empty() || out.empty()) return usage("missing arguments");
  auto fmt = anima::bake::parse_step_list_format(format);
  if (!fmt) return usage(fmt.error().message.c_str());
  auto plan = anima::bake::plan_content(manifest, out, options);
  if (!plan) {
    std::fprintf(stderr, "anima-plan: %s\n", plan.error().message.c_str());
    return 1;
  }
  auto text = anima::bake::format_steps(*plan, *fmt);
  if (!text) {
    std::fprintf(stderr, "anima-plan: %s\n", text.error().message.c_str());
    return 1;
  }
  std::fwrite(text->data(), 1, text->size(), stdout);
  return 0;
}
