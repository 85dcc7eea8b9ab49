// Real captures and characters from ../shared/motiondata: every .bvh, .glb and .gltf file there
// imports completely, round-trips file -> pack -> glTF -> pack within 1e-4 m and 1e-4 rad of
// model-space joint positions and rotations (frames subsampled for the comparison), and exports.
// Derived files (some sources are non-commercial, no-derivatives) go only to the build's scratch
// folder and are deleted when each case ends.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "../bake/import/import_test_util.h"
#include "../test_util.h"
#include "anima/bake/import.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"

namespace fs = std::filesystem;
using namespace anima;
using anima::bake::ImportedAsset;

namespace {

// Metres per file unit, by top-level folder (LICENSES.md): CMU units are about 0.0564 m; the
// assimp and Bandai files are in centimetres; the salsa pairs and glTF files are in metres.
float unit_scale_for(const fs::path& relative) {
  const std::string top = relative.begin()->string();
  if (top == "cmu") return 0.0564f;
  if (top == "other" || top == "noncommercial") return 0.01f;
  return 1.0f;
}

std::vector<fs::path> motion_files(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext == ".bvh" || ext == ".glb" || ext == ".gltf") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

ImportedAsset via_pack(const ImportedAsset& a, const std::string& source) {
  auto bytes = bake::pack_asset(a, "asset");
  REQUIRE_MESSAGE(bytes.ok(), source << ": " << bytes.error().message);
  auto back = bake::unpack_asset(*bytes, source);
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  return std::move(*back);
}

struct FileResult {
  int joints = 0;
  size_t clips = 0;
  size_t frames = 0;
  float position = 0.0f;
  float rotation = 0.0f;
  std::vector<std::string> warnings;
  std::vector<std::string> clip_names;
  bool mesh = false;
};

// Import, pack, export, re-import, pack, compare. Returns what the tests below check further.
FileResult round_trip(const fs::path& file, const fs::path& relative, const fs::path& scratch) {
  FileResult res;
  const float scale = unit_scale_for(relative);
  bake::ImportOptions options;
  options.unit_scale = scale;
  auto imported = bake::import_file(file.string(), options);
  REQUIRE_MESSAGE(imported.ok(), imported.error().message);
  res.warnings = imported->warnings;
  res.joints = imported->skeleton.joint_count();
  res.clips = imported->clips.size();
  res.mesh = imported->mesh.has_value();
  for (const Clip& c : imported->clips) {
    res.frames += static_cast<size_t>(c.frame_count());
    res.clip_names.push_back(c.name());
  }
  const ImportedAsset packed = via_pack(*imported, relative.string());

  const fs::path glb = scratch / (file.stem().string() + ".glb");
  auto w = bake::export_gltf(glb.string(), packed.skeleton, packed.clips,
                             packed.mesh ? &*packed.mesh : nullptr);
  REQUIRE_MESSAGE(w.ok(), w.error().message);
  bake::GltfOptions go;
  go.keep_uniform_rate = true;  // every exported clip sits on its own rate's key grid
  auto back = bake::import_gltf(glb.string(), go);
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  const ImportedAsset again = via_pack(*back, glb.string());
  fs::remove(glb);

  REQUIRE(again.skeleton.joint_count() == res.joints);
  for (int j = 0; j < res.joints; ++j) {
    CHECK(again.skeleton.names()[j] == packed.skeleton.names()[j]);
    CHECK(again.skeleton.parents()[j] == packed.skeleton.parents()[j]);
  }
  REQUIRE(again.clips.size() == packed.clips.size());
  for (size_t c = 0; c < packed.clips.size(); ++c) {
    const Clip& a = packed.clips[c];
    const Clip& b = again.clips[c];
    CAPTURE(a.name());
    CHECK(b.name() == a.name());
    CHECK(b.sample_rate() == doctest::Approx(a.sample_rate()).epsilon(1e-5));
    REQUIRE(b.frame_count() == a.frame_count());
    const int step = std::max(1, a.frame_count() / 150);
    const test::FkDiff d = test::fk_diff(packed.skeleton, a, again.skeleton, b, step);
    res.position = std::max(res.position, d.position);
    res.rotation = std::max(res.rotation, d.rotation);
  }
  CHECK(again.mesh.has_value() == packed.mesh.has_value());
  if (packed.mesh && again.mesh) {
    CHECK(again.mesh->positions == packed.mesh->positions);
    CHECK(again.mesh->indices == packed.mesh->indices);
    CHECK(again.mesh->joints == packed.mesh->joints);
    CHECK(again.mesh->inverse_bind == packed.mesh->inverse_bind);
  }
  return res;
}

}  // namespace

TEST_CASE("realdata: every BVH and glTF file imports, round-trips and exports") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  const fs::path scratch = test::scratch_dir("realdata_import");
  const auto files = motion_files(dir);
  CHECK(files.size() >= 30);
  std::map<std::string, FileResult> results;
  for (const fs::path& file : files) {
    const fs::path relative = fs::relative(file, dir);
    CAPTURE(relative.string());
    const auto t0 = std::chrono::steady_clock::now();
    FileResult r = round_trip(file, relative, scratch);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(r.position < 1e-4f);
    CHECK(r.rotation < 1e-4f);
    MESSAGE(relative.string() << ": " << r.joints << " joints, " << r.clips << " clips, "
                              << r.frames << " frames; max error " << r.position << " m, "
                              << r.rotation << " rad; " << secs << " s");
    results[relative.generic_string()] = std::move(r);
  }
  fs::remove_all(scratch);

  // What LICENSES.md says about the files.
  for (const auto& entry : results) {
    const std::string& name = entry.first;  // not a structured binding: clang 14 cannot capture it
    const FileResult& r = entry.second;
    CAPTURE(name);
    if (name.rfind("cmu/", 0) == 0) {
      CHECK(r.joints == 31);
      CHECK(r.clips == 1);
    }
    if (name.rfind("pairs/", 0) == 0) CHECK(r.joints == 43);
    if (name.rfind("noncommercial/", 0) == 0) CHECK(r.joints == 22);
  }
  if (results.count("other/assimp_Boxing_Toes.bvh")) {
    const FileResult& boxing = results["other/assimp_Boxing_Toes.bvh"];
    CHECK(boxing.joints == 21);
    CHECK(boxing.frames == 3070);
    REQUIRE(boxing.warnings.size() == 1);
    CHECK(boxing.warnings[0].find(":128: header says Frames: 3069 but 3070 motion lines follow") !=
          std::string::npos);
  }
  if (results.count("gltf/Fox.glb")) {
    const FileResult& fox = results["gltf/Fox.glb"];
    CHECK(fox.joints == 24);
    CHECK(fox.clip_names == std::vector<std::string>{"Survey", "Walk", "Run"});
    CHECK(fox.mesh);
  }
  if (results.count("gltf/CesiumMan.glb")) {
    CHECK(results["gltf/CesiumMan.glb"].joints == 19);
    CHECK(results["gltf/CesiumMan.glb"].clips == 1);
    CHECK(results["gltf/CesiumMan.glb"].mesh);
  }
  if (results.count("gltf/RiggedSimple.glb")) CHECK(results["gltf/RiggedSimple.glb"].mesh);
}

TEST_CASE("realdata: CesiumMan and its Blender re-export sample to the same poses") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  // The original (matrix nodes above the skeleton, LINEAR keys from 1/24 s) and Blender's
  // re-export (other node order, STEP samplers, scale channels, keys from 0) describe the same
  // walk: sampled at 30 Hz on glTF's timeline they agree in model space.
  const fs::path a = fs::path(dir) / "gltf/CesiumMan.glb";
  const fs::path b = fs::path(dir) / "gltf/CesiumMan_blender_reexport.glb";
  REQUIRE_MESSAGE(fs::is_regular_file(a), a.string() << " is missing from the motion data");
  REQUIRE_MESSAGE(fs::is_regular_file(b), b.string() << " is missing from the motion data");
  auto ia = bake::import_gltf(a.string());
  auto ib = bake::import_gltf(b.string());
  REQUIRE_MESSAGE(ia.ok(), ia.error().message);
  REQUIRE_MESSAGE(ib.ok(), ib.error().message);
  CHECK(ia->clips[0].sample_rate() == 30.0f);
  REQUIRE(ia->skeleton.joint_count() == ib->skeleton.joint_count());
  REQUIRE(ia->clips[0].frame_count() == 61);  // 0 .. 2 s
  REQUIRE(ib->clips[0].frame_count() == 61);
  for (int j = 0; j < ia->skeleton.joint_count(); ++j) {
    CHECK(ib->skeleton.find(ia->skeleton.names()[j]) >= 0);
  }
  const int frames = 61;
  std::vector<Transform> ma(ia->skeleton.joint_count()), mb(ma.size());
  float worst = 0.0f;
  for (int f = 0; f < frames; ++f) {
    fk_transforms(ia->skeleton, ia->clips[0].frame(f), ma);
    fk_transforms(ib->skeleton, ib->clips[0].frame(f), mb);
    for (size_t j = 0; j < ma.size(); ++j) {
      worst = std::max(worst, glm::length(ma[j].translation - mb[j].translation));
    }
  }
  MESSAGE("largest joint distance between the two files: " << worst << " m");
  CHECK(worst < 1e-4f);
}

TEST_CASE("realdata: anima-bake import and export on a CMU capture") {
  ANIMA_REQUIRE_MOTIONDATA(dir);
  const fs::path src = fs::path(dir) / "cmu/cmu_09_05_run.bvh";
  REQUIRE_MESSAGE(fs::is_regular_file(src), src.string() << " is missing from the motion data");
  const fs::path scratch = test::scratch_dir("realdata_cli");
  const std::string bake = test::bin_dir() + "/anima-bake";
  const std::string pack = (scratch / "run.anpk").string();
  const std::string glb = (scratch / "run.glb").string();
  CHECK(std::system((bake + " import " + src.string() + " -o " + pack +
                     " --scale 0.0564 --rate 30 >/dev/null")
                        .c_str()) == 0);
  CHECK(std::system((bake + " export " + pack + " -o " + glb + " >/dev/null").c_str()) == 0);
  auto back = bake::import_gltf(glb);
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  CHECK(back->skeleton.joint_count() == 31);
  CHECK(back->clips[0].sample_rate() == 30.0f);
  fs::remove_all(scratch);
}
