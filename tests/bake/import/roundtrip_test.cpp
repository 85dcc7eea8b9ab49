// Round trips through packs and glTF: BVH -> pack -> glTF -> pack and glTF -> pack -> glTF -> pack
// keep every joint's model-space position within 1e-4 m and rotation within 1e-4 rad, frame by
// frame; the exported files follow the glTF layout rules viewers rely on.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../../test_util.h"
#include "anima/bake/import.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "import_test_util.h"

using namespace anima;
using anima::bake::ImportedAsset;
namespace fs = std::filesystem;

namespace {

// Five joints, rotation orders ZXY / XYZ / YZX / ZYX, a six-channel child, an End Site, 40 frames
// of large smooth motion at 60 Hz (angles past 180 degrees, root travelling 9 m).
std::string test_bvh() {
  std::string t =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n\tJOINT LeftUpLeg\n\t{\n\t\tOFFSET 0.09 -0.05 "
      "0\n\t\tCHANNELS 3 "
      "Xrotation Yrotation Zrotation\n\t\tJOINT LeftLeg\n\t\t{\n\t\t\tOFFSET 0 -0.4 0.02\n\t\t\t"
      "CHANNELS 3 Yrotation Zrotation Xrotation\n\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 -0.4 0\n"
      "\t\t\t}\n\t\t}\n\t}\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 0.1 0\n\t\tCHANNELS 6 Xposition "
      "Yposition Zposition Zrotation Xrotation Yrotation\n\t\tJOINT Head\n\t\t{\n\t\t\tOFFSET 0 "
      "0.3 "
      "0.05\n\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n\t\t}\n\t}\n}\nMOTION\nFrames: 40\n"
      "Frame Time: 0.0166667\n";
  for (int f = 0; f < 40; ++f) {
    const double s = f / 40.0 * 6.2831853;
    const double v[21] = {std::sin(s),
                          0.9 + 0.03 * std::cos(2 * s),
                          1.5 * s,
                          20 * std::sin(s),
                          170 * std::cos(s),
                          -175 + 30 * s,
                          45 * std::sin(s),
                          -80 * std::cos(s),
                          10 * s,
                          60 * std::sin(2 * s),
                          -120 * std::sin(s),
                          5 * std::cos(s),
                          0.005 * std::sin(s),
                          0.1 + 0.01 * std::cos(s),
                          0.001 * s,
                          15 * std::sin(s),
                          -30 * std::cos(s),
                          89.9 * std::sin(s),
                          40 * std::cos(3 * s),
                          -60 * std::sin(s),
                          10};
    for (double x : v) t += std::to_string(x) + " ";
    t += "\n";
  }
  return t;
}

ImportedAsset through_pack(const ImportedAsset& a, const std::string& name) {
  auto bytes = bake::pack_asset(a, name);
  REQUIRE_MESSAGE(bytes.ok(), bytes.error().message);
  auto back = bake::unpack_asset(*bytes, name + ".anpk");
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  return std::move(*back);
}

ImportedAsset through_gltf(const ImportedAsset& a, const fs::path& file, float rate) {
  const SkinnedMesh* mesh = a.mesh ? &*a.mesh : nullptr;
  auto w = bake::export_gltf(file.string(), a.skeleton, a.clips, mesh);
  REQUIRE_MESSAGE(w.ok(), w.error().message);
  bake::GltfOptions o;
  o.sample_rate = rate;
  auto r = bake::import_gltf(file.string(), o);
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  return std::move(*r);
}

void check_same_skeleton(const Skeleton& a, const Skeleton& b) {
  REQUIRE(a.joint_count() == b.joint_count());
  for (int j = 0; j < a.joint_count(); ++j) {
    CHECK(a.names()[j] == b.names()[j]);
    CHECK(a.parents()[j] == b.parents()[j]);
    CHECK(glm::length(a.rest_pose()[j].translation - b.rest_pose()[j].translation) < 1e-6f);
    CHECK(test::rotation_angle(a.rest_pose()[j].rotation, b.rest_pose()[j].rotation) < 1e-6f);
  }
}

std::vector<unsigned char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

uint32_t u32_at(const std::vector<unsigned char>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

}  // namespace

TEST_CASE("roundtrip: BVH -> pack -> glTF -> pack keeps FK poses within 1e-4") {
  const auto dir = test::scratch_dir("roundtrip_bvh");
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE_MESSAGE(bvh.ok(), bvh.error().message);
  const Clip& original = bvh->clips[0];
  CHECK(original.sample_rate() == 60.0f);
  const ImportedAsset packed = through_pack(*bvh, "walk");
  const ImportedAsset gltf = through_gltf(packed, dir / "walk.glb", original.sample_rate());
  const ImportedAsset again = through_pack(gltf, "walk");
  check_same_skeleton(bvh->skeleton, again.skeleton);
  REQUIRE(again.clips.size() == 1);
  CHECK(again.clips[0].name() == "walk");
  CHECK(again.clips[0].sample_rate() == original.sample_rate());
  const test::FkDiff d = test::fk_diff(bvh->skeleton, original, again.skeleton, again.clips[0]);
  CHECK(d.frames_compared == 40);
  CHECK(d.position < 1e-4f);
  CHECK(d.rotation < 1e-4f);
  MESSAGE("max position error " << d.position << " m, rotation " << d.rotation << " rad");
  // The exporter invents inverse bind matrices from the rest pose when there is no mesh; no mesh
  // comes back.
  CHECK_FALSE(again.mesh.has_value());
}

TEST_CASE("roundtrip: glTF with mesh -> pack -> glTF -> pack") {
  const auto dir = test::scratch_dir("roundtrip_gltf");
  // Reuse the BVH skeleton and give it a mesh: a quad per joint, bound to that joint and its
  // parent, with colours.
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE(bvh.ok());
  ImportedAsset a = std::move(*bvh);
  const int n = a.skeleton.joint_count();
  SkinnedMesh mesh;
  mesh.name = "mannequin";
  std::vector<glm::mat4> model(n);
  fk_matrices(a.skeleton, a.skeleton.rest_pose(), model);
  for (int j = 0; j < n; ++j) {
    const glm::vec3 p(model[j][3]);
    const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
    for (int k = 0; k < 4; ++k) {
      mesh.positions.push_back(p + glm::vec3(k & 1 ? 0.05f : -0.05f, k & 2 ? 0.05f : -0.05f, 0));
      mesh.normals.push_back({0, 0, 1});
      mesh.colors.push_back({0.2f * j, 0.5f, 1.0f - 0.1f * k});
      const int parent = std::max<int>(a.skeleton.parents()[j], 0);
      mesh.joints.push_back(glm::u16vec4(j, parent, 0, 0));
      mesh.weights.push_back(glm::vec4(0.75f, 0.25f, 0, 0));
    }
    mesh.indices.insert(mesh.indices.end(),
                        {base, base + 1, base + 2, base + 2, base + 1, base + 3});
  }
  for (const glm::mat4& m : model) mesh.inverse_bind.push_back(glm::inverse(m));
  REQUIRE(mesh.validate(n).ok());
  a.mesh = mesh;

  const ImportedAsset first = through_gltf(through_pack(a, "m"), dir / "a.glb", 60.0f);
  const ImportedAsset second = through_gltf(through_pack(first, "m"), dir / "b.gltf", 60.0f);
  check_same_skeleton(a.skeleton, second.skeleton);
  REQUIRE(second.mesh.has_value());
  const SkinnedMesh& m2 = *second.mesh;
  CHECK(m2.name == "mannequin");
  REQUIRE(m2.vertex_count() == mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    CHECK(m2.positions[v] == mesh.positions[v]);
    CHECK(m2.normals[v] == mesh.normals[v]);
    CHECK(m2.joints[v] == mesh.joints[v]);
    CHECK(glm::length(m2.weights[v] - mesh.weights[v]) < 1e-6f);
    CHECK(glm::length(m2.colors[v] - mesh.colors[v]) < 1e-6f);
  }
  CHECK(m2.indices == mesh.indices);
  for (int j = 0; j < n; ++j) CHECK(m2.inverse_bind[j] == mesh.inverse_bind[j]);
  const test::FkDiff d = test::fk_diff(a.skeleton, a.clips[0], second.skeleton, second.clips[0]);
  CHECK(d.position < 1e-4f);
  CHECK(d.rotation < 1e-4f);
}

TEST_CASE("roundtrip: the root-motion track is baked back onto the root joint") {
  const auto dir = test::scratch_dir("roundtrip_root");
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE(bvh.ok());
  const Clip& c = bvh->clips[0];
  // A hand-made track: travel along +X while turning; the root's local transform keeps the rest.
  std::vector<RootSample> track(c.frame_count());
  for (int f = 0; f < c.frame_count(); ++f) {
    track[f].position = {0.05f * f, -0.02f * f};
    track[f].yaw = 0.1f * f;
  }
  std::vector<Transform> frames(c.frames().begin(), c.frames().end());
  auto with_root = Clip::create("moving", c.sample_rate(), c.joint_count(), frames, track);
  REQUIRE(with_root.ok());
  auto w = bake::export_gltf((dir / "m.glb").string(), bvh->skeleton, {*with_root});
  REQUIRE_MESSAGE(w.ok(), w.error().message);
  bake::GltfOptions o;
  o.sample_rate = c.sample_rate();
  auto back = bake::import_gltf((dir / "m.glb").string(), o);
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  const Clip& b = back->clips[0];
  CHECK_FALSE(b.has_root_motion());
  for (int f = 0; f < c.frame_count(); ++f) {
    Transform heading;
    heading.translation = {track[f].position.x, 0, track[f].position.y};
    heading.rotation = quat_from_yaw(track[f].yaw);
    const Transform expect = transform_mul(heading, c.frame(f)[0]);
    CHECK(glm::length(b.frame(f)[0].translation - expect.translation) < 1e-5f);
    CHECK(test::rotation_angle(b.frame(f)[0].rotation, expect.rotation) < 1e-5f);
  }
}

TEST_CASE("export: the .glb follows the layout rules viewers check") {
  const auto dir = test::scratch_dir("export_layout");
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE(bvh.ok());
  SkinnedMesh mesh;
  mesh.name = "tri";
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  mesh.normals = {{0, 0, 2}, {0, 0, 1}, {0, 0, 1}};  // not unit: the exporter normalizes
  mesh.joints = {glm::u16vec4(0), glm::u16vec4(1, 0, 0, 0), glm::u16vec4(4, 0, 0, 0)};
  mesh.weights = {glm::vec4(1, 0, 0, 0), glm::vec4(1, 0, 0, 0), glm::vec4(1, 0, 0, 0)};
  mesh.indices = {0, 1, 2};
  mesh.inverse_bind.assign(5, glm::mat4(1.0f));
  const fs::path file = dir / "layout.glb";
  auto w = bake::export_gltf(file.string(), bvh->skeleton, bvh->clips, &mesh);
  REQUIRE_MESSAGE(w.ok(), w.error().message);

  const std::vector<unsigned char> b = read_all(file);
  REQUIRE(b.size() > 28);
  CHECK(std::memcmp(b.data(), "glTF", 4) == 0);
  CHECK(u32_at(b, 4) == 2);
  CHECK(u32_at(b, 8) == b.size());
  const uint32_t json_len = u32_at(b, 12);
  CHECK(u32_at(b, 16) == 0x4E4F534Au);
  CHECK(json_len % 4 == 0);
  const size_t bin_at = 20 + json_len;
  REQUIRE(bin_at + 8 <= b.size());
  CHECK(u32_at(b, bin_at + 4) == 0x004E4942u);
  CHECK(u32_at(b, bin_at) % 4 == 0);
  CHECK(bin_at + 8 + u32_at(b, bin_at) == b.size());
  const auto j = nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + json_len);

  CHECK(j["asset"]["version"] == "2.0");
  CHECK(j["buffers"][0]["byteLength"].get<size_t>() <= u32_at(b, bin_at));
  for (const auto& view : j["bufferViews"]) CHECK(view.value("byteOffset", 0) % 4 == 0);
  const auto& prim = j["meshes"][0]["primitives"][0];
  const auto& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
  REQUIRE(pos.contains("min"));
  REQUIRE(pos.contains("max"));
  CHECK(pos["max"][1].get<double>() == 2.0);
  for (const char* attr : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) {
    CAPTURE(attr);
    const auto& acc = j["accessors"][prim["attributes"][attr].get<int>()];
    const auto& view = j["bufferViews"][acc["bufferView"].get<int>()];
    CHECK(view["target"] == 34962);
    CHECK(view["byteStride"].get<int>() % 4 == 0);
  }
  const auto& idx_view =
      j["bufferViews"][j["accessors"][prim["indices"].get<int>()]["bufferView"].get<int>()];
  CHECK(idx_view["target"] == 34963);
  CHECK_FALSE(idx_view.contains("byteStride"));
  REQUIRE(j["animations"].size() == 1);
  CHECK(j["animations"][0]["name"] == "walk");
  for (const auto& s : j["animations"][0]["samplers"]) {
    const auto& in = j["accessors"][s["input"].get<int>()];
    CHECK(in.contains("min"));
    CHECK(in.contains("max"));
    CHECK(s.value("interpolation", "LINEAR") == "LINEAR");
  }
  // Spine and Hips move their translations; LeftUpLeg never leaves its offset, so it has no
  // translation channel (its node TRS holds the offset).
  int translation_channels = 0;
  for (const auto& ch : j["animations"][0]["channels"]) {
    if (ch["target"]["path"] == "translation") ++translation_channels;
  }
  CHECK(translation_channels == 2);
  CHECK(j["skins"][0]["joints"].size() == 5);
  CHECK(j["nodes"][5]["skin"] == 0);
  // The normals came out unit length.
  auto back = bake::import_gltf(file.string());
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  CHECK(back->mesh->normals[0] == glm::vec3(0, 0, 1));
}

TEST_CASE("export: bad requests fail with one line and write nothing") {
  const auto dir = test::scratch_dir("export_errors");
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE(bvh.ok());
  auto r = bake::export_gltf((dir / "x.fbx").string(), bvh->skeleton, bvh->clips);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("output must end in .glb or .gltf") != std::string::npos);
  auto one = bake::parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: "
      "0.1\n1\n",
      "one.bvh");
  REQUIRE(one.ok());
  r = bake::export_gltf((dir / "x.glb").string(), bvh->skeleton, one->clips);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("clip 'one' has 1 joints but the skeleton has 5") !=
        std::string::npos);
  r = bake::export_gltf("/proc/anima-no-such-dir/x.glb", bvh->skeleton, bvh->clips);
  CHECK_FALSE(r.ok());
  CHECK(fs::is_empty(dir));
}

TEST_CASE("gltf: truncated and corrupted .glb files fail cleanly") {
  const auto dir = test::scratch_dir("gltf_corrupt");
  auto bvh = bake::parse_bvh(test_bvh(), "walk.bvh");
  REQUIRE(bvh.ok());
  const fs::path file = dir / "walk.glb";
  REQUIRE(bake::export_gltf(file.string(), bvh->skeleton, bvh->clips).ok());
  const std::vector<unsigned char> b = read_all(file);
  const std::string bytes(b.begin(), b.end());
  auto check = [](const Result<ImportedAsset>& r) {
    if (r.ok()) return;
    CHECK(r.error().message.rfind("c.glb: ", 0) == 0);
    CHECK(r.error().message.find('\n') == std::string::npos);
  };
  int failed = 0;
  for (size_t n = 0; n < bytes.size(); n += 1 + n / 16) {
    auto r = bake::parse_gltf(std::string_view(bytes).substr(0, n), "c.glb");
    failed += !r.ok();
    check(r);
  }
  CHECK(failed > 0);
  for (size_t at = 0; at < bytes.size(); at += 1 + at / 32) {
    std::string c = bytes;
    c[at] = static_cast<char>(c[at] ^ 0x5A);
    check(bake::parse_gltf(c, "c.glb"));
  }
}
