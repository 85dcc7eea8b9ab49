// anima-bake cleanup: the cleaned pack keeps every other section, cleans only the clips asked for,
// and bad input gets one error line, a non-zero exit and no output file.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "../../test_util.h"
#include "anima/bake/cleanup.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

using namespace anima;
namespace fs = std::filesystem;

namespace {

fs::path authored(const fs::path& dir) {
  const auto r = test::run_bake("author humanoid -o " + (dir / "h.anpk").string(), dir);
  REQUIRE(r.status == 0);
  return dir / "h.anpk";
}

ClipSet clips_of(const fs::path& path, std::vector<std::byte>& bytes) {
  bytes = read_file_bytes(path.string()).value();
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  return read_clip_set(*pack).value();
}

bool same_frames(const Clip& a, const Clip& b) {
  return a.frames().size() == b.frames().size() &&
         std::memcmp(a.frames().data(), b.frames().data(), sizeof(Transform) * a.frames().size()) == 0;
}

}  // namespace

TEST_CASE("anima-bake cleanup: cleans the named clips, copies every other section") {
  const fs::path dir = test::scratch_dir("bake-cleanup");
  const fs::path in = authored(dir);
  const fs::path out = dir / "clean.anpk";
  const auto r = test::run_bake("cleanup " + in.string() + " --clip walk --clip run -o " + out.string(), dir);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("walk") != std::string::npos);
  std::vector<std::byte> a, b;
  const ClipSet before = clips_of(in, a), after = clips_of(out, b);
  REQUIRE(before.clips.size() == after.clips.size());
  for (size_t i = 0; i < before.clips.size(); ++i) {
    const Clip& x = before.clips[i];
    const Clip& y = after.clips[i];
    CAPTURE(x.name());
    CHECK(x.name() == y.name());
    CHECK(x.frame_count() == y.frame_count());
    CHECK(x.looping() == y.looping());
    const bool cleaned = x.name() == "walk" || x.name() == "run";
    CHECK(same_frames(x, y) == !cleaned);  // the walk and run changed, the others did not
  }
  auto pa = Pack::open(a), pb = Pack::open(b);
  REQUIRE(pa.ok());
  REQUIRE(pb.ok());
  REQUIRE(pa->sections().size() == pb->sections().size());
  for (size_t i = 0; i < pa->sections().size(); ++i) {
    CHECK(pa->sections()[i].tag == pb->sections()[i].tag);
    CHECK(pa->sections()[i].name == pb->sections()[i].name);
    if (pa->sections()[i].tag != kSectionClipSet) CHECK(pa->sections()[i].hash == pb->sections()[i].hash);
  }
  // Deterministic: the same command gives the same bytes.
  const fs::path again = dir / "again.anpk";
  REQUIRE(test::run_bake("cleanup -q " + in.string() + " --clip walk --clip run -o " + again.string(), dir).status == 0);
  CHECK(test::read_text(again) == test::read_text(out));
}

TEST_CASE("anima-bake cleanup: bad input is one error line and writes nothing") {
  const fs::path dir = test::scratch_dir("bake-cleanup");
  const fs::path in = authored(dir);
  const fs::path out = dir / "out.anpk";
  test::write_text(dir / "garbage.anpk", "not a pack at all");
  const std::pair<std::string, std::string> cases[] = {
      {"cleanup " + in.string() + " --clip nosuch -o " + out.string(), "no clip 'nosuch'"},
      {"cleanup " + in.string() + " --clip walk --clip walk -o " + out.string(), "asked for twice"},
      {"cleanup " + (dir / "missing.anpk").string() + " -o " + out.string(), "missing.anpk"},
      {"cleanup " + (dir / "garbage.anpk").string() + " -o " + out.string(), "garbage.anpk"},
      {"cleanup " + in.string() + " --contact-speed -1 -o " + out.string(), "--contact-speed"},
      {"cleanup " + in.string() + " --release-cone 120 -o " + out.string(), "--release-cone"},
  };
  for (const auto& [args, expect] : cases) {
    CAPTURE(args);
    const auto r = test::run_bake(args, dir);
    CHECK(r.status != 0);
    CHECK(r.err.rfind("anima-bake cleanup: ", 0) == 0);
    CHECK(r.err.find(expect) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(out));
  }
}
