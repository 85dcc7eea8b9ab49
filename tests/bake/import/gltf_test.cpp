// glTF importer: skin joints as the skeleton (depth-first order, non-joint ancestors folded in,
// matrix nodes), inverse bind matrices and JOINTS_0 remapped, STEP / LINEAR / CUBICSPLINE samplers
// against hand-computed values, several animations, and one-line errors on malformed files.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "anima/bake/import.h"
#include "anima/core/pose.h"
#include "import_test_util.h"

using namespace anima;
using anima::bake::parse_gltf;
using anima::test::GltfFixture;

namespace {

const float kH = std::sqrt(0.5f);  // cos 45 = sin 45

void check_vec(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
  CAPTURE(a.x);
  CAPTURE(a.y);
  CAPTURE(a.z);
  CHECK(glm::length(a - b) < tol);
}
void check_quat(const glm::quat& a, const glm::quat& b, float tol = 1e-5f) {
  CHECK(anima::test::rotation_angle(a, b) < tol);
}

// The character used by most cases:
//   node 0 Armature (non-joint; T(1,0,0), S(2))
//     node 1 hips (joint; matrix = T(0,1,0) * Ry(90))
//       node 2 mid (non-joint; T(0,0.5,0))
//         node 3 spine (joint; T(0,1,0))
//       node 4 leg (joint; T(0.2,-0.1,0))
//   node 5 body (mesh 0, skin 0, T(100,0,0): ignored for skinned meshes)
// skin 0 lists the joints out of order: [spine, hips, leg].
std::string character_json(GltfFixture& fx, const std::string& animations) {
  // Inverse bind matrices (column-major): translate(-10 * (k + 1), 0, 0) for skin joint k.
  std::vector<float> ibm;
  for (int k = 0; k < 3; ++k) {
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -10.0f * (k + 1), 0, 0, 1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  const int a_ibm = fx.floats(ibm, "MAT4");
  const int a_pos = fx.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", true);
  const int a_joints = fx.u8({0, 0, 0, 0, 1, 0, 0, 0, 2, 1, 0, 0}, "VEC4");
  const int a_weights = fx.floats({1, 0, 0, 0, 2, 0, 0, 0, 0.5f, 0.5f, 0, 0}, "VEC4");
  const int a_idx = fx.u16({0, 1, 2}, "SCALAR");
  // Ry(90) as a column-major matrix with translation (0,1,0).
  const std::string matrix = "[0,0,-1,0, 0,1,0,0, 1,0,0,0, 0,1,0,1]";
  std::string body =
      "\"scene\":0,\"scenes\":[{\"nodes\":[0,5]}],"
      "\"nodes\":["
      "{\"name\":\"Armature\",\"translation\":[1,0,0],\"scale\":[2,2,2],\"children\":[1]},"
      "{\"name\":\"hips\",\"matrix\":" +
      matrix +
      ",\"children\":[2,4]},"
      "{\"name\":\"mid\",\"translation\":[0,0.5,0],\"children\":[3]},"
      "{\"name\":\"spine\",\"translation\":[0,1,0]},"
      "{\"name\":\"leg\",\"translation\":[0.2,-0.1,0]},"
      "{\"name\":\"body\",\"mesh\":0,\"skin\":0,\"translation\":[100,0,0]}],"
      "\"skins\":[{\"joints\":[3,1,4],\"inverseBindMatrices\":" +
      std::to_string(a_ibm) +
      "}],"
      "\"meshes\":[{\"name\":\"body\",\"primitives\":[{\"attributes\":{\"POSITION\":" +
      std::to_string(a_pos) + ",\"JOINTS_0\":" + std::to_string(a_joints) +
      ",\"WEIGHTS_0\":" + std::to_string(a_weights) + "},\"indices\":" + std::to_string(a_idx) +
      "}]}]";
  if (!animations.empty()) body += ",\"animations\":" + animations;
  return fx.json(body);
}

// Two animations: "walk" (STEP rotation on leg, CUBICSPLINE translation on spine, plus channels
// the importer must ignore) and an unnamed one (LINEAR translation on leg, LINEAR rotation on
// spine).
std::string animated_character() {
  GltfFixture fx;
  const int t01 = fx.floats({0, 1}, "SCALAR", true);
  const int t02 = fx.floats({0, 2}, "SCALAR", true);
  const int step_rot = fx.floats({0, 0, 0, 1, 0, 0, kH, kH}, "VEC4");
  // CUBICSPLINE keys: (in, value, out) per key.
  const int cubic =
      fx.floats({9, 9, 9, 0, 1, 0, 4, 3, 0, /* key 1 */ 0, 1, 0, 0, 2, 0, 9, 9, 9}, "VEC3");
  const int lin_t = fx.floats({0, 0, 0, 2, 0, 0}, "VEC3");
  const int lin_r = fx.floats({0, 0, 0, 1, 0, kH, 0, kH}, "VEC4");
  const int weights_out = fx.floats({0, 1}, "SCALAR");
  auto S = [](int i) { return std::to_string(i); };
  const std::string anims =
      "[{\"name\":\"walk\",\"samplers\":["
      "{\"input\":" +
      S(t01) + ",\"output\":" + S(step_rot) +
      ",\"interpolation\":\"STEP\"},"
      "{\"input\":" +
      S(t01) + ",\"output\":" + S(cubic) +
      ",\"interpolation\":\"CUBICSPLINE\"},"
      "{\"input\":" +
      S(t01) + ",\"output\":" + S(weights_out) +
      "}],"
      "\"channels\":["
      "{\"sampler\":0,\"target\":{\"node\":4,\"path\":\"rotation\"}},"
      "{\"sampler\":1,\"target\":{\"node\":3,\"path\":\"translation\"}},"
      "{\"sampler\":2,\"target\":{\"node\":5,\"path\":\"weights\"}},"
      "{\"sampler\":0,\"target\":{\"node\":5,\"path\":\"rotation\"}}]},"
      "{\"samplers\":["
      "{\"input\":" +
      S(t02) + ",\"output\":" + S(lin_t) +
      "},"
      "{\"input\":" +
      S(t02) + ",\"output\":" + S(lin_r) +
      ",\"interpolation\":\"LINEAR\"}],"
      "\"channels\":["
      "{\"sampler\":0,\"target\":{\"node\":4,\"path\":\"translation\"}},"
      "{\"sampler\":1,\"target\":{\"node\":3,\"path\":\"rotation\"}}]}]";
  return character_json(fx, anims);
}

bake::GltfOptions at_rate(float hz) {
  bake::GltfOptions o;
  o.sample_rate = hz;
  return o;
}

}  // namespace

TEST_CASE("gltf: skin joints in depth-first order, ancestors and matrix nodes folded in") {
  GltfFixture fx;
  auto r = parse_gltf(character_json(fx, ""), "char.gltf");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  const Skeleton& s = r->skeleton;
  REQUIRE(s.joint_count() == 3);
  CHECK(s.names()[0] == "hips");
  CHECK(s.names()[1] == "spine");
  CHECK(s.names()[2] == "leg");
  CHECK(s.parents()[1] == 0);
  CHECK(s.parents()[2] == 0);
  // hips = Armature * matrix: T(1,0,0) S(2) * T(0,1,0) Ry(90).
  const Transform& hips = s.rest_pose()[0];
  check_vec(hips.translation, {1, 2, 0});
  check_quat(hips.rotation, glm::quat(kH, 0, kH, 0));
  check_vec(hips.scale, {2, 2, 2});
  // spine = mid * spine: T(0, 1.5, 0).
  check_vec(s.rest_pose()[1].translation, {0, 1.5f, 0});
  check_vec(s.rest_pose()[2].translation, {0.2f, -0.1f, 0});
  // Model space: spine at hips + Ry(90) * 2 * (0,1.5,0) = (1, 5, 0).
  std::vector<Transform> model(3);
  fk_transforms(s, s.rest_pose(), model);
  check_vec(model[1].translation, {1, 5, 0});
  CHECK(r->clips.empty());
}

TEST_CASE("gltf: mesh with remapped joints, normalized weights, computed normals, reordered IBMs") {
  GltfFixture fx;
  auto r = parse_gltf(character_json(fx, ""), "char.gltf");
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  REQUIRE(r->mesh.has_value());
  const SkinnedMesh& m = *r->mesh;
  CHECK(m.name == "body");
  REQUIRE(m.vertex_count() == 3);
  check_vec(m.positions[1], {1, 0, 0});  // the mesh node's T(100,0,0) does not apply
  // Skin joint k -> skeleton joint: spine(0) -> 1, hips(1) -> 0, leg(2) -> 2.
  CHECK(m.joints[0][0] == 1);
  CHECK(m.joints[1][0] == 0);
  CHECK(m.joints[2][0] == 2);
  CHECK(m.joints[2][1] == 0);
  CHECK(m.weights[1][0] == doctest::Approx(1.0f));
  CHECK(m.weights[2][0] == doctest::Approx(0.5f));
  for (const glm::vec3& n : m.normals) check_vec(n, {0, 0, 1});
  REQUIRE(m.indices.size() == 3);
  REQUIRE(m.inverse_bind.size() == 3);
  CHECK(m.inverse_bind[0][3][0] == doctest::Approx(-20.0f));  // hips was skin joint 1
  CHECK(m.inverse_bind[1][3][0] == doctest::Approx(-10.0f));  // spine was skin joint 0
  CHECK(m.inverse_bind[2][3][0] == doctest::Approx(-30.0f));
  CHECK(m.colors.empty());
  CHECK(m.validate(3).ok());
}

TEST_CASE("gltf: STEP, CUBICSPLINE and LINEAR samplers, two animations") {
  auto r = parse_gltf(animated_character(), "anim.gltf", at_rate(2.0f));
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  REQUIRE(r->clips.size() == 2);
  const Clip& walk = r->clips[0];
  CHECK(walk.name() == "walk");
  CHECK(walk.sample_rate() == 2.0f);
  REQUIRE(walk.frame_count() == 3);  // t = 0, 0.5, 1
  // STEP: the leg keeps key 0 until t = 1.
  check_quat(walk.frame(0)[2].rotation, glm::quat(1, 0, 0, 0));
  check_quat(walk.frame(1)[2].rotation, glm::quat(1, 0, 0, 0));
  check_quat(walk.frame(2)[2].rotation, glm::quat(kH, 0, 0, kH));
  // CUBICSPLINE at s = 0.5 over dt = 1: h00 = h01 = 0.5, h10 = 0.125, h11 = -0.125:
  //   x = 0.125 * 4 = 0.5;  y = 0.5 * 1 + 0.125 * 3 + 0.5 * 2 - 0.125 * 1 = 1.75.
  // The spine's local adds the folded-in mid node's (0, 0.5, 0).
  check_vec(walk.frame(0)[1].translation, {0, 1.5f, 0});
  check_vec(walk.frame(1)[1].translation, {0.5f, 2.25f, 0});
  check_vec(walk.frame(2)[1].translation, {0, 2.5f, 0});
  // Untouched joints keep the rest pose.
  check_vec(walk.frame(1)[0].translation, r->skeleton.rest_pose()[0].translation);
  check_vec(walk.frame(1)[2].translation, {0.2f, -0.1f, 0});

  const Clip& second = r->clips[1];
  CHECK(second.name() == "anim_1");
  REQUIRE(second.frame_count() == 5);  // t = 0 .. 2 at 2 Hz
  check_vec(second.frame(1)[2].translation, {0.5f, 0, 0});
  check_vec(second.frame(4)[2].translation, {2, 0, 0});
  // LINEAR rotation is a slerp: half-way from identity to Ry(90) is Ry(45).
  const float c = std::cos(glm::radians(22.5f)), sn = std::sin(glm::radians(22.5f));
  check_quat(second.frame(2)[1].rotation, glm::quat(c, 0, sn, 0));
  check_quat(second.frame(1)[1].rotation,
             glm::quat(std::cos(glm::radians(11.25f)), 0, std::sin(glm::radians(11.25f)), 0));
}

TEST_CASE("gltf: keep_uniform_rate samples on the file's own key grid") {
  bake::GltfOptions o = at_rate(30.0f);
  o.keep_uniform_rate = true;
  auto r = parse_gltf(animated_character(), "anim.gltf", o);
  REQUIRE_MESSAGE(r.ok(), r.error().message);
  CHECK(r->clips[0].sample_rate() == 1.0f);
  CHECK(r->clips[0].frame_count() == 2);
  CHECK(r->clips[1].sample_rate() == 0.5f);
  auto plain = parse_gltf(animated_character(), "anim.gltf", at_rate(30.0f));
  REQUIRE(plain.ok());
  CHECK(plain->clips[0].frame_count() == 31);
}

TEST_CASE("gltf: several top-level joints get their common ancestor or a synthetic root") {
  SUBCASE("common ancestor becomes the root joint") {
    GltfFixture fx;
    const std::string j = fx.json(
        "\"nodes\":[{\"name\":\"Rig\",\"translation\":[0,1,0],\"children\":[1,2]},"
        "{\"name\":\"a\",\"translation\":[1,0,0]},{\"name\":\"b\",\"translation\":[-1,0,0]}],"
        "\"skins\":[{\"joints\":[1,2]}]");
    auto r = parse_gltf(j, "roots.gltf");
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    REQUIRE(r->skeleton.joint_count() == 3);
    CHECK(r->skeleton.names()[0] == "Rig");
    check_vec(r->skeleton.rest_pose()[0].translation, {0, 1, 0});
    REQUIRE(r->warnings.size() == 1);
    CHECK(r->warnings[0].find("common ancestor node 0 'Rig' became the root joint") !=
          std::string::npos);
  }
  SUBCASE("no common ancestor: synthetic root") {
    GltfFixture fx;
    const std::string j = fx.json(
        "\"nodes\":[{\"name\":\"a\",\"translation\":[1,0,0]},{\"name\":\"b\"}],"
        "\"skins\":[{\"joints\":[0,1]}]");
    auto r = parse_gltf(j, "roots.gltf");
    REQUIRE_MESSAGE(r.ok(), r.error().message);
    REQUIRE(r->skeleton.joint_count() == 3);
    CHECK(r->skeleton.names()[0] == "root");
    CHECK(r->skeleton.parents()[1] == 0);
    CHECK(r->skeleton.parents()[2] == 0);
    check_vec(r->skeleton.rest_pose()[1].translation, {1, 0, 0});
  }
}

TEST_CASE("gltf: unit scale applies to translations, positions and inverse bind matrices") {
  GltfFixture fx;
  bake::GltfOptions o;
  o.unit_scale = 0.5f;
  auto r = parse_gltf(character_json(fx, ""), "char.gltf", o);
  REQUIRE(r.ok());
  check_vec(r->skeleton.rest_pose()[0].translation, {0.5f, 1, 0});
  check_vec(r->mesh->positions[1], {0.5f, 0, 0});
  CHECK(r->mesh->inverse_bind[1][3][0] == doctest::Approx(-5.0f));
}

TEST_CASE("gltf: malformed files give one-line errors naming the file") {
  auto err = [](const std::string& text) {
    auto r = parse_gltf(text, "bad.gltf");
    REQUIRE_FALSE(r.ok());
    const std::string m = r.error().message;
    CHECK(m.rfind("bad.gltf: ", 0) == 0);
    CHECK(m.find('\n') == std::string::npos);
    return m;
  };
  err("{");
  err("");
  err("glTF\x02\0\0\0");
  CHECK(err("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"name\":\"a\"}]}").find("no skin") !=
        std::string::npos);
  {
    GltfFixture fx;
    CHECK(err(fx.json("\"nodes\":[{\"children\":[2]},{\"children\":[2]},{}],\"skins\":[{\"joints\":"
                      "[2]}]"))
              .find("node 2 has more than one parent") != std::string::npos);
  }
  {
    GltfFixture fx;
    const std::string m = err(
        fx.json("\"nodes\":[{\"children\":[1]},{\"children\":[0]}],\"skins\":[{\"joints\":[0]}]"));
    CHECK(m.find("is its own ancestor") != std::string::npos);
  }
  {
    GltfFixture fx;
    CHECK(err(fx.json("\"nodes\":[{\"name\":\"a\"}],\"skins\":[{\"joints\":[3]}]"))
              .find("skin 0 joint 0 is node 3, which does not exist") != std::string::npos);
  }
  {
    // Accessor reaching past its buffer view.
    GltfFixture fx;
    const int t = fx.floats({0, 1}, "SCALAR");
    const int v = fx.floats({0, 0, 0, 1}, "VEC4");
    std::string j = fx.json(
        "\"nodes\":[{\"name\":\"a\"}],\"skins\":[{\"joints\":[0]}],\"animations\":[{\"samplers\":[{"
        "\"input\":" +
        std::to_string(t) + ",\"output\":" + std::to_string(v) +
        "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"rotation\"}}]}]");
    const std::string m = err(j);  // one rotation for two keys
    CHECK(m.find("output has 1 elements, expected 2") != std::string::npos);
    const size_t at = j.find("\"count\":1,\"type\":\"VEC4\"");
    REQUIRE(at != std::string::npos);
    j.replace(at, 9, "\"count\":5");
    CHECK(err(j).find("exceed bufferView 1 of 16 bytes") != std::string::npos);
  }
  {
    GltfFixture fx;
    std::string j = character_json(fx, "");
    const size_t at = j.find("\"joints\":[3,1,4]");
    j.replace(at, 16, "\"joints\":[3,1]  ");
    const std::string m = err(j);
    CAPTURE(m);
    CHECK(m.find("uses joint 2 but skin 0 has 2 joints") != std::string::npos);
  }
}

TEST_CASE("gltf: import_file dispatches on the extension") {
  auto r = bake::import_file("/nonexistent/thing.fbx");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message ==
        "/nonexistent/thing.fbx: unknown file type '.fbx' (expected .bvh, .gltf or .glb)");
  r = bake::import_file("/nonexistent/thing.GLB");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("cannot open") != std::string::npos);
}
