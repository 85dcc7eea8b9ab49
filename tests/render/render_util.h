// What the render tests share: running anima-game as a player would (headless, scripted input),
// reading its report and screenshot, and counting pixels of a colour in a box. Each test file of
// the render suite includes this; a scene is one `headless_shot` and a few `count_pixels`.
#pragma once

#include <doctest/doctest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "png_test_util.h"
#include "test_util.h"

namespace anima::render_test {

namespace fs = std::filesystem;

struct Run {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

inline void ensure_runtime_dir() {
  // The Vulkan loader and Mesa warn on stderr when XDG_RUNTIME_DIR is unset.
  if (std::getenv("XDG_RUNTIME_DIR")) return;
  const fs::path d = fs::path(ANIMA_TEST_TMP) / "xdg-runtime";
  fs::create_directories(d);
  ::chmod(d.c_str(), 0700);
  ::setenv("XDG_RUNTIME_DIR", d.c_str(), 1);
}

// anima-game with `args`, its stdout and stderr kept in dir; `env` prefixes the command line.
inline Run run_game(const std::string& args, const fs::path& dir, const std::string& env = "") {
  ensure_runtime_dir();
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = env + (env.empty() ? "" : " ") +
                          quote(anima::test::bin_dir() + "/anima-game") + " " + args + " >" +
                          quote(out.string()) + " 2>" + quote(err.string());
  const int raw = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// The game's --report file: one key=value per line.
inline std::map<std::string, std::string> read_report(const fs::path& p) {
  std::map<std::string, std::string> kv;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

// "x0,y0,x1,y1" or "x,y" from a report value.
inline std::vector<float> numbers(const std::string& s) {
  std::vector<float> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stof(item));
  return out;
}

// Why no test can start the game on a Vulkan device ("" when one can): the loader, a driver or a
// device is missing. Probed once per process with a one-frame headless run of the built-in rig;
// any other failure of that run is left to the tests themselves to report.
inline const std::string& vulkan_missing() {
  static const std::string why = [] {
    const fs::path dir = fs::path(ANIMA_TEST_TMP) / "render-vulkan-probe" / std::to_string(::getpid());
    fs::create_directories(dir);
    const Run r = run_game("--builtin --headless --frames 1 --width 64 --height 64", dir);
    fs::remove_all(dir);
    if (r.status != 0 && r.err.find("no Vulkan") != std::string::npos) return r.err;
    return std::string();
  }();
  return why;
}

// " --frames N --input <samples/game/scripts/NAME>": the arguments of a scripted headless run.
inline std::string script_args(int frames, const std::string& script) {
  return " --frames " + std::to_string(frames) + " --input " +
         quote(std::string(ANIMA_GAME_SCRIPTS) + "/" + script);
}

// Why a case that needs these baked default packs cannot run ("" when all exist), for ANIMA_SKIP.
inline std::string packs_missing(std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const fs::path p = fs::path(ANIMA_PACKS_DIR) / name;
    if (!fs::exists(p)) return "needs " + p.string() + " (anima-bake build content)";
  }
  return "";
}

// The content flag: the baked humanoid when present, else the built-in rig.
inline std::string content_args() {
  const fs::path pack = fs::path(ANIMA_PACKS_DIR) / "humanoid.anpk";
  if (fs::exists(pack)) {
    MESSAGE("content: " << pack.string());
    return "--pack " + quote(pack.string());
  }
  MESSAGE("content: built-in rig (" << pack.string() << " not baked)");
  return "--builtin";
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> px;  // RGB
  glm::vec3 at(int x, int y) const {
    const unsigned char* p = &px[size_t(y * w + x) * 3];
    return glm::vec3(p[0], p[1], p[2]) / 255.0f;
  }
};

// Decodes a PNG (REQUIREs that it decodes).
inline Image load_png(const fs::path& p) {
  anima::test::PngImage png = anima::test::load_png_file(p);
  return Image{png.width, png.height, std::move(png.rgb)};
}

// Pixels in the box [x0, x1) × [y0, y1) (clipped to the image; the whole image by default) for
// which pred(colour, x, y) holds; colour channels in [0, 1].
template <class Pred>
int count_pixels(const Image& img, Pred pred, int x0 = 0, int y0 = 0, int x1 = INT_MAX, int y1 = INT_MAX) {
  int n = 0;
  for (int y = std::max(y0, 0); y < std::min(y1, img.h); ++y) {
    for (int x = std::max(x0, 0); x < std::min(x1, img.w); ++x) n += pred(img.at(x, y), x, y) ? 1 : 0;
  }
  return n;
}

inline glm::vec3 mean(const Image& img, int x0, int y0, int x1, int y1) {
  glm::dvec3 s(0.0);
  const auto add = [&](glm::vec3 c, int, int) {
    s += glm::dvec3(c);
    return true;
  };
  const int n = count_pixels(img, add, x0, y0, x1, y1);
  return n ? glm::vec3(s / double(n)) : glm::vec3(0.0f);
}

// Fraction of pixels in the box that differ from `ref` by more than `threshold` (max channel).
inline float differing(const Image& img, int x0, int y0, int x1, int y1, glm::vec3 ref, float threshold) {
  const auto off = [&](glm::vec3 c, int, int) {
    const glm::vec3 d = glm::abs(c - ref);
    return std::max(d.x, std::max(d.y, d.z)) > threshold;
  };
  const int n = count_pixels(img, [](glm::vec3, int, int) { return true; }, x0, y0, x1, y1);
  return n ? float(count_pixels(img, off, x0, y0, x1, y1)) / float(n) : 0.0f;
}

// Pixels in the box within `tol` (every channel) of the 8-bit colour `rgb`.
inline int count_colour(const Image& img, int x0, int y0, int x1, int y1, glm::ivec3 rgb, int tol) {
  return count_pixels(
      img,
      [&](glm::vec3 c, int, int) {
        const glm::ivec3 p(glm::round(c * 255.0f));
        return glm::all(glm::lessThanEqual(glm::abs(p - rgb), glm::ivec3(tol)));
      },
      x0, y0, x1, y1);
}

// A headless run that must succeed, leaving dir/NAME.png (w × h) and dir/NAME.txt (the report).
struct Shot {
  Run run;
  std::map<std::string, std::string> report;
  Image img;
};

inline Shot headless_shot(const fs::path& dir, const std::string& name, const std::string& args, int w, int h) {
  const fs::path png = dir / (name + ".png"), report = dir / (name + ".txt");
  Shot s;
  s.run = run_game(args + " --headless --width " + std::to_string(w) + " --height " + std::to_string(h) +
                       " --screenshot " + quote(png.string()) + " --report " + quote(report.string()),
                   dir);
  REQUIRE_MESSAGE(s.run.status == 0, s.run.err);
  s.report = read_report(report);
  s.img = load_png(png);
  REQUIRE(s.img.w == w);
  REQUIRE(s.img.h == h);
  return s;
}

// One line, prefixed with the program name, naming `what`.
inline void check_one_line_error(const Run& r, const std::string& what) {
  CHECK(r.status == 1);
  std::string err = r.err;
  while (!err.empty() && err.back() == '\n') err.pop_back();
  CHECK(err.find('\n') == std::string::npos);
  CHECK(err.rfind("anima-game: ", 0) == 0);
  CHECK(err.find(what) != std::string::npos);
  MESSAGE("error line: " << err);
}

// A --input script of key taps 0.1 s apart, one per character of `keys`, written to
// dir/NAME-input.txt.
inline fs::path tap_script(const fs::path& dir, const std::string& name, const std::string& keys) {
  std::string text;
  for (size_t i = 0; i < keys.size(); ++i) text += std::to_string(0.1 * double(i + 1)) + " key " + keys[i] + " tap\n";
  const fs::path p = dir / (name + "-input.txt");
  anima::test::write_text(p, text);
  return p;
}

}  // namespace anima::render_test
