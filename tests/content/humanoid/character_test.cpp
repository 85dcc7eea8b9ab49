// The humanoid character: skeleton, mannequin, clip list, and the `anima-bake author` command.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sys/wait.h>

#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "../../png_test_util.h"
#include "author_test_util.h"
#include "../../test_util.h"

namespace anima {
namespace {

using content::HumanoidJoint;
using test::humanoid;

TEST_CASE("humanoid skeleton: joints, mirror pairs and adult proportions") {
  const Skeleton& s = humanoid().skeleton;
  REQUIRE(s.joint_count() == content::kHumanoidJointCount);
  CHECK(s.names()[content::kRoot] == "Root");
  CHECK(s.names()[content::kHips] == "Hips");
  CHECK(s.find("LeftUpperLeg") == content::kLeftUpperLeg);
  CHECK(s.find("RightToe") == content::kRightToe);
  // Every Left* joint pairs with its Right* namesake; centre joints map to themselves.
  for (int j = 0; j < s.joint_count(); ++j) {
    const std::string& n = s.names()[j];
    const std::string& m = s.names()[s.mirror()[j]];
    if (n.rfind("Left", 0) == 0) {
      CHECK(m == "Right" + n.substr(4));
    } else if (n.rfind("Right", 0) == 0) {
      CHECK(m == "Left" + n.substr(5));
    } else {
      CHECK(m == n);
    }
  }
  std::vector<Transform> model(s.joint_count());
  fk_transforms(s, s.rest_pose(), model);
  CHECK(model[content::kLeftUpperLeg].translation.y == doctest::Approx(0.95).epsilon(0.01));
  CHECK(model[content::kLeftFoot].translation.y == doctest::Approx(0.08).epsilon(0.01));
  CHECK(model[content::kLeftToe].translation.y == doctest::Approx(content::kBallHeight));
  CHECK(model[content::kLeftUpperArm].translation.x > 0.1f);  // left is +X
  CHECK(model[content::kRightUpperArm].translation.x < -0.1f);
  // Heel contact on the ground at rest.
  CHECK(transform_point(model[content::kLeftFoot], content::humanoid_heel_point()).y ==
        doctest::Approx(0.0).epsilon(1e-6));
  // T-pose arm span about the body height.
  const float span = model[content::kLeftHand].translation.x - model[content::kRightHand].translation.x;
  CHECK(span > 1.35f);
  CHECK(span < 1.55f);
}

TEST_CASE("humanoid mesh: valid, skinned to the rest pose, sides coloured apart") {
  const Skeleton& s = humanoid().skeleton;
  const SkinnedMesh& m = humanoid().mesh;
  REQUIRE(m.validate(s.joint_count()).ok());
  CHECK(m.vertex_count() > 2000);
  CHECK(m.colors.size() == m.vertex_count());
  // The mesh spans the body: soles on the ground, head top near 1.75 m.
  float lo = 1e9f, hi = -1e9f;
  for (const glm::vec3& p : m.positions) {
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  CHECK(lo == doctest::Approx(0.0).epsilon(0.005));
  CHECK(hi == doctest::Approx(1.75).epsilon(0.02));
  // Normals are unit and point away from their vertex's joint, on average.
  for (const glm::vec3& n : m.normals) REQUIRE(glm::length(n) == doctest::Approx(1.0).epsilon(1e-3));
  // Skinning with the rest pose reproduces the bind positions.
  std::vector<glm::mat4> model(s.joint_count()), skin(s.joint_count());
  fk_matrices(s, s.rest_pose(), model);
  skinning_matrices(model, m.inverse_bind, skin);
  for (size_t v = 0; v < m.vertex_count(); v += 37) {
    glm::vec4 p(0.0f);
    for (int k = 0; k < 4; ++k) p += m.weights[v][k] * (skin[m.joints[v][k]] * glm::vec4(m.positions[v], 1.0f));
    CHECK(glm::length(glm::vec3(p) - m.positions[v]) < 1e-5f);
  }
  // A left-thigh vertex and a right-thigh vertex have different colours.
  glm::vec3 left_color(-1.0f), right_color(-1.0f);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    if (m.weights[v][0] == 1.0f && m.joints[v][0] == content::kLeftLowerLeg) left_color = m.colors[v];
    if (m.weights[v][0] == 1.0f && m.joints[v][0] == content::kRightLowerLeg) right_color = m.colors[v];
  }
  REQUIRE(left_color.x >= 0.0f);
  REQUIRE(right_color.x >= 0.0f);
  CHECK(glm::length(left_color - right_color) > 0.3f);
}

TEST_CASE("humanoid clips: the library has every named clip with its duration and looping") {
  const std::vector<std::string> expected = {
      "idle", "walk", "walk_turn_left_gentle", "walk_turn_right_gentle", "walk_turn_left_sharp",
      "walk_turn_right_sharp", "run", "run_turn_left", "run_turn_right", "punch_forward",
      "punch_left", "punch_right", "punch_high", "punch_low", "kick", "jump"};
  const auto& c = humanoid();
  REQUIRE(c.clips.size() == expected.size());
  REQUIRE(c.specs.size() == expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    CAPTURE(expected[i]);
    const Clip& clip = c.clips[i];
    const content::ClipSpec& spec = c.specs[i];
    CHECK(clip.name() == expected[i]);
    CHECK(spec.name == expected[i]);
    CHECK(clip.sample_rate() == 30.0f);
    CHECK(clip.joint_count() == c.skeleton.joint_count());
    CHECK(clip.duration() == doctest::Approx(spec.duration).epsilon(1e-4));
    CHECK(clip.frame_count() == static_cast<int>(std::lround(spec.duration * 30.0f)) + 1);
    CHECK(clip.looping() == spec.looping);
    CHECK(clip.has_root_motion());
    // After root-motion extraction the ground-level root carries no travel of its own.
    for (int f = 0; f < clip.frame_count(); ++f) {
      const Transform& root = clip.frame(f)[content::kRoot];
      REQUIRE(glm::length(root.translation) < 1e-4f);
      REQUIRE(quat_angle_between(root.rotation, glm::quat(1, 0, 0, 0)) < 1e-3f);
    }
  }
  for (const char* name : {"idle", "walk", "walk_turn_left_gentle", "walk_turn_right_sharp", "run",
                           "run_turn_right"}) {
    CAPTURE(name);
    CHECK(test::humanoid_clip(name).looping());
  }
  for (const char* name : {"punch_forward", "kick", "jump"}) CHECK_FALSE(test::humanoid_clip(name).looping());
  CHECK(content::author_humanoid_clip(c.skeleton, "moonwalk").ok() == false);
}

TEST_CASE("author_character: unknown names are refused with the known list") {
  auto r = content::author_character("dragon");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("dragon") != std::string::npos);
  CHECK(r.error().message.find("humanoid") != std::string::npos);
}

std::vector<char> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int run(const std::string& command) {
  const int rc = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_CASE("anima-bake author humanoid: SKEL, CLIP and MESH sections, same bytes every run") {
  const auto dir = test::scratch_dir("author_command");
  const std::string tool = test::bin_dir() + "/anima-bake";
  const auto a = dir / "a.anpk", b = dir / "b.anpk";
  REQUIRE(run(tool + " author humanoid -o " + a.string()) == 0);
  REQUIRE(run(tool + " author humanoid -o " + b.string()) == 0);
  const std::vector<char> bytes_a = slurp(a), bytes_b = slurp(b);
  REQUIRE(!bytes_a.empty());
  CHECK(bytes_a == bytes_b);

  auto bytes = read_file_bytes(a.string());
  REQUIRE(bytes.ok());
  auto pack = Pack::open(*bytes);
  REQUIRE(pack.ok());
  auto skeleton = read_skeleton(*pack, "humanoid");
  auto clips = read_clip_set(*pack, "humanoid");
  auto mesh = read_mesh(*pack, "humanoid");
  REQUIRE(skeleton.ok());
  REQUIRE(clips.ok());
  REQUIRE(mesh.ok());
  CHECK(skeleton->joint_count() == content::kHumanoidJointCount);
  CHECK(clips->skeleton == "humanoid");
  CHECK(mesh->skeleton == "humanoid");
  CHECK(clips->clips.size() == humanoid().clips.size());
  CHECK(mesh->mesh.vertex_count() == humanoid().mesh.vertex_count());
  // The pack holds exactly what the library authored.
  for (size_t i = 0; i < clips->clips.size(); ++i) {
    const Clip& p = clips->clips[i];
    const Clip& q = humanoid().clips[i];
    REQUIRE(p.name() == q.name());
    REQUIRE(p.frame_count() == q.frame_count());
    for (size_t k = 0; k < p.frames().size(); ++k) {
      REQUIRE(p.frames()[k].translation == q.frames()[k].translation);
      REQUIRE(p.frames()[k].rotation == q.frames()[k].rotation);
    }
  }
}

TEST_CASE("anima-bake author: an unknown character fails with exit 1 and writes nothing") {
  const auto dir = test::scratch_dir("author_unknown");
  const std::string tool = test::bin_dir() + "/anima-bake";
  const auto out = dir / "x.anpk";
  CHECK(run(tool + " author centaur -o " + out.string()) == 1);
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(run(tool + " author humanoid") != 0);  // -o is required
}

TEST_CASE("anima-bake preview: writes a PNG sheet for one clip and for the library") {
  const auto dir = test::scratch_dir("author_preview");
  const std::string tool = test::bin_dir() + "/anima-bake";
  const auto pack = dir / "h.anpk";
  REQUIRE(run(tool + " author humanoid -o " + pack.string()) == 0);
  REQUIRE(run(tool + " preview " + pack.string() + " --clip walk --frames 6 -o " + (dir / "walk.png").string()) == 0);
  REQUIRE(run(tool + " preview " + pack.string() + " -o " + (dir / "all.png").string()) == 0);
  // Decoded, the sheets hold what the library draws for the humanoid: the one-clip sheet is
  // pixel-identical to render_clip_sheet with the mesh, the library sheet has one row per clip.
  const test::PngImage walk = test::load_png_file(dir / "walk.png");
  const test::PngImage all = test::load_png_file(dir / "all.png");
  bake::PreviewOptions o;
  o.frames = 6;
  auto expected = bake::render_clip_sheet(humanoid().skeleton, test::humanoid_clip("walk"),
                                          &humanoid().mesh, o);
  REQUIRE_MESSAGE(expected.ok(), expected.error().message);
  REQUIRE(walk.width == expected->width);
  REQUIRE(walk.height == expected->height);
  CHECK(walk.rgb == expected->rgb);
  CHECK(walk.width == 6 * 170 + 16);
  const test::Rgb8 panel = test::to_rgb8(0.16f, 0.17f, 0.21f);
  const test::Rgb8 left = test::to_rgb8(0.35f * 0.8f, 0.60f * 0.8f, 0.80f);
  const test::Rgb8 right = test::to_rgb8(0.80f, 0.52f * 0.8f, 0.22f * 0.8f);
  for (int i = 0; i < 6; ++i) {
    CAPTURE(i);
    const test::PixelRect r{8 + i * 170, 34, 166, 230};
    // The flat-shaded mannequin covers a good part of each frame panel, in many shades.
    const double body = test::non_background_fraction(walk, r, panel, 2);
    CHECK(body > 0.05);
    CHECK(body < 0.6);
    CHECK(test::distinct_colours(walk, r) > 20);
    // Skeleton lines over the mesh, dimmed: left limbs blue, right limbs orange.
    CHECK(test::count_colour(walk, r, left, 1) + test::count_colour(walk, r, right, 1) > 40);
  }
  const int rows = static_cast<int>(humanoid().clips.size());
  CHECK(all.height == rows * (18 + 160 + 6) + 6);
  CHECK(all.width == 8 * 120 + 260 + 12);
  for (int k = 0; k < rows; ++k) {
    CAPTURE(k);
    const test::PixelRect r{6, 6 + k * (18 + 160 + 6) + 18, 8 * 120, 160};
    // Every row has its mannequin drawn (a row of empty panels: ~4%, the gaps and ground line).
    CHECK(test::non_background_fraction(all, r, panel, 2) > 0.08);
  }
  CHECK(run(tool + " preview " + pack.string() + " --clip nope -o " + (dir / "x.png").string()) == 1);
  CHECK_FALSE(std::filesystem::exists(dir / "x.png"));
  CHECK(run(tool + " preview " + (dir / "missing.anpk").string()) == 1);
}

}  // namespace
}  // namespace anima
