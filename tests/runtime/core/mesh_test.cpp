#include "anima/core/mesh.h"

#include <doctest/doctest.h>

#include <limits>
#include <string>

using namespace anima;

namespace {

constexpr int kJoints = 3;

// One quad (two triangles) bound to joints 0 and 2: valid as built.
SkinnedMesh quad() {
  SkinnedMesh m;
  m.name = "quad";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals = std::vector<glm::vec3>(4, glm::vec3(0, 0, 1));
  m.joints = std::vector<glm::u16vec4>(4, glm::u16vec4(0, 2, 0, 0));
  m.weights = {{1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}, {0.25f, 0.75f, 0, 0}, {0, 1, 0, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.inverse_bind = std::vector<glm::mat4>(kJoints, glm::mat4(1.0f));
  return m;
}

std::string error_of(const SkinnedMesh& m, int joints = kJoints) {
  const Result<void> r = m.validate(joints);
  return r.ok() ? std::string() : r.error().message;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("SkinnedMesh::validate accepts a valid mesh, with and without colours") {
  SkinnedMesh m = quad();
  CHECK(error_of(m).empty());
  CHECK(m.vertex_count() == 4);
  m.colors = std::vector<glm::vec3>(4, glm::vec3(0.5f));
  CHECK(error_of(m).empty());
  // Weights need only sum to 1 within 1e-3.
  m.weights[0] = {0.9995f, 0, 0, 0};
  CHECK(error_of(m).empty());
}

TEST_CASE("SkinnedMesh::validate rejects each broken rule") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  SkinnedMesh m;

  SUBCASE("no vertices") {
    m = quad();
    m.positions.clear();
    m.normals.clear();
    m.joints.clear();
    m.weights.clear();
    CHECK(contains(error_of(m), "mesh 'quad': no vertices"));
  }
  SUBCASE("attribute arrays of different lengths") {
    for (int which = 0; which < 4; ++which) {
      m = quad();
      if (which == 0) m.normals.pop_back();
      if (which == 1) m.joints.push_back({});
      if (which == 2) m.weights.pop_back();
      if (which == 3) m.colors = std::vector<glm::vec3>(3, glm::vec3(1.0f));
      CHECK(contains(error_of(m), "vertex attribute arrays have different lengths"));
    }
  }
  SUBCASE("index count") {
    m = quad();
    m.indices.clear();
    CHECK(contains(error_of(m), "index count 0 is not a non-zero multiple of 3"));
    m.indices = {0, 1, 2, 3};
    CHECK(contains(error_of(m), "index count 4"));
  }
  SUBCASE("index out of range") {
    m = quad();
    m.indices[4] = 4;
    CHECK(contains(error_of(m), "index 4 = 4 is out of range (4 vertices)"));
    m.indices[4] = 0xFFFFFFFFu;
    CHECK(contains(error_of(m), "index 4 = 4294967295"));
  }
  SUBCASE("inverse bind count") {
    m = quad();
    m.inverse_bind.pop_back();
    CHECK(contains(error_of(m), "2 inverse bind matrices for 3 joints"));
    m = quad();
    CHECK(contains(error_of(m, 4), "3 inverse bind matrices for 4 joints"));
  }
  SUBCASE("joint index out of range, even with zero weight") {
    m = quad();
    m.joints[2][3] = 3;
    CHECK(contains(error_of(m), "vertex 2 references joint 3 of 3"));
  }
  SUBCASE("negative or non-finite weights") {
    m = quad();
    m.weights[1] = {1.5f, -0.5f, 0, 0};
    CHECK(contains(error_of(m), "vertex 1 has an invalid weight"));
    m.weights[1] = {nan, 1, 0, 0};
    CHECK(contains(error_of(m), "vertex 1 has an invalid weight"));
    m.weights[1] = {inf, 0, 0, 0};
    CHECK(contains(error_of(m), "vertex 1 has an invalid weight"));
  }
  SUBCASE("weights that do not sum to one") {
    m = quad();
    m.weights[3] = {0.5f, 0.4f, 0, 0};
    CHECK(contains(error_of(m), "vertex 3 weights sum to 0.9"));
    m.weights[3] = {0, 0, 0, 0};
    CHECK(contains(error_of(m), "vertex 3 weights sum to 0"));
  }
  SUBCASE("non-finite positions, normals and colours") {
    m = quad();
    m.positions[2].y = nan;
    CHECK(contains(error_of(m), "vertex 2 is not finite"));
    m = quad();
    m.normals[1].z = inf;
    CHECK(contains(error_of(m), "vertex 1 is not finite"));
    m = quad();
    m.colors = std::vector<glm::vec3>(4, glm::vec3(1.0f));
    m.colors[3].x = nan;
    CHECK(contains(error_of(m), "vertex 3 is not finite"));
  }
  SUBCASE("non-finite inverse bind matrix") {
    m = quad();
    m.inverse_bind[1][3][0] = nan;
    CHECK(contains(error_of(m), "inverse bind matrix of joint 1 is not finite"));
  }
}
