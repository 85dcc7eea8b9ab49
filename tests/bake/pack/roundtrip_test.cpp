// Round trip: PackWriter -> file -> Pack::open -> typed readers gives back exactly what was
// written, bit for bit, for every section kind (SKEL, CLIP, MESH, ROLE, LATM).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "../../test_util.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "anima/latent/model.h"
#include "anima/registry/registry.h"
#include "sample_content.h"

namespace anima::test {
namespace {

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_transform(const Transform& a, const Transform& b) {
  return same_bits(a.translation, b.translation) && same_bits(a.rotation, b.rotation) &&
         same_bits(a.scale, b.scale);
}

void check_same_skeleton(const Skeleton& a, const Skeleton& b) {
  REQUIRE(a.joint_count() == b.joint_count());
  for (int i = 0; i < a.joint_count(); ++i) {
    CHECK(a.names()[i] == b.names()[i]);
    CHECK(a.parents()[i] == b.parents()[i]);
    CHECK(a.mirror()[i] == b.mirror()[i]);
    CHECK(same_transform(a.rest_pose()[i], b.rest_pose()[i]));
  }
}

void check_same_clip(const Clip& a, const Clip& b) {
  CHECK(a.name() == b.name());
  CHECK(same_bits(a.sample_rate(), b.sample_rate()));
  CHECK(a.frame_count() == b.frame_count());
  CHECK(a.joint_count() == b.joint_count());
  CHECK(a.looping() == b.looping());
  CHECK(a.has_root_motion() == b.has_root_motion());
  REQUIRE(a.frames().size() == b.frames().size());
  size_t differing = 0;
  for (size_t i = 0; i < a.frames().size(); ++i)
    differing += !same_transform(a.frames()[i], b.frames()[i]);
  CHECK(differing == 0);
  REQUIRE(a.root_track().size() == b.root_track().size());
  for (size_t f = 0; f < a.root_track().size(); ++f) {
    CHECK(same_bits(a.root_track()[f].position, b.root_track()[f].position));
    CHECK(same_bits(a.root_track()[f].yaw, b.root_track()[f].yaw));
  }
}

void check_same_mesh(const MeshSection& a, const MeshSection& b) {
  CHECK(a.skeleton == b.skeleton);
  CHECK(a.mesh.name == b.mesh.name);
  const auto same_array = [](const auto& x, const auto& y) {
    return x.size() == y.size() &&
           (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  CHECK(same_array(a.mesh.positions, b.mesh.positions));
  CHECK(same_array(a.mesh.normals, b.mesh.normals));
  CHECK(same_array(a.mesh.colors, b.mesh.colors));
  CHECK(same_array(a.mesh.joints, b.mesh.joints));
  CHECK(same_array(a.mesh.weights, b.mesh.weights));
  CHECK(same_array(a.mesh.indices, b.mesh.indices));
  CHECK(same_array(a.mesh.inverse_bind, b.mesh.inverse_bind));
}

// Rotations with arbitrary (not exactly representable) unit quaternions, to prove that decoding
// does not perturb already-normalized data.
Clip generic_clip(int joints, int frames) {
  std::vector<Transform> data;
  uint32_t s = 12345;
  const auto next = [&s] {
    s = s * 1664525u + 1013904223u;
    return float(s >> 8) / float(1 << 24) * 2.0f - 1.0f;
  };
  for (int i = 0; i < joints * frames; ++i) {
    Transform t;
    t.translation = glm::vec3(next(), next(), next());
    t.rotation = glm::normalize(glm::quat(next(), next(), next(), next() + 2.0f));
    t.scale = glm::vec3(1.0f + 0.1f * next());
    data.push_back(t);
  }
  auto c = Clip::create("generic", 29.97f, joints, std::move(data));
  REQUIRE(c.ok());
  return std::move(c).value();
}

}  // namespace

TEST_CASE("pack round trip: skeleton, clip set and mesh come back exactly") {
  const Skeleton skeleton = sample_skeleton();
  const ClipSet clips = sample_clip_set();
  const MeshSection mesh = sample_mesh();
  ClipSet generic;
  generic.name = "generic";
  generic.skeleton = "elsewhere";
  generic.clips.push_back(generic_clip(7, 40));

  bake::PackWriter w;
  REQUIRE(w.add_skeleton("mannequin", skeleton).ok());
  REQUIRE(w.add_clip_set(clips).ok());
  REQUIRE(w.add_clip_set(generic).ok());
  REQUIRE(w.add_mesh("body", mesh).ok());
  const auto dir = scratch_dir("pack_roundtrip");
  const std::string path = (dir / "sub" / "roundtrip.anpk").string();
  REQUIRE(w.write_file(path).ok());

  auto bytes = read_file_bytes(path);
  REQUIRE(bytes.ok());
  CHECK(*bytes == w.bytes());
  CHECK(bytes->size() % 16 == 0);
  auto pack = Pack::open(*bytes);
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->format_version() == 1);
  REQUIRE(pack->sections().size() == 4);
  for (const PackSection& s : pack->sections()) {
    CHECK(s.offset % 16 == 0);
    CHECK(reinterpret_cast<uintptr_t>(s.data.data()) - reinterpret_cast<uintptr_t>(bytes->data()) ==
          s.offset);
  }
  CHECK(pack->find_all(kSectionClipSet).size() == 2);
  CHECK(pack->find(kSectionClipSet, "generic") == &pack->sections()[2]);
  CHECK(pack->find(kSectionMesh, "nope") == nullptr);

  auto sk = read_skeleton(*pack, "mannequin");
  REQUIRE_MESSAGE(sk.ok(), sk.error().message);
  check_same_skeleton(skeleton, *sk);

  auto set = read_clip_set(*pack, "moves");
  REQUIRE_MESSAGE(set.ok(), set.error().message);
  CHECK(set->name == "moves");
  CHECK(set->skeleton == "mannequin");
  REQUIRE(set->clips.size() == 3);
  for (size_t i = 0; i < 3; ++i) check_same_clip(clips.clips[i], set->clips[i]);
  CHECK(set->clips[0].has_root_motion());
  CHECK_FALSE(set->clips[0].looping());
  CHECK(set->clips[1].looping());
  CHECK_FALSE(set->clips[1].has_root_motion());

  auto gen = read_clip_set(*pack, "generic");
  REQUIRE_MESSAGE(gen.ok(), gen.error().message);
  check_same_clip(generic.clips[0], gen->clips[0]);

  auto m = read_mesh(*pack);
  REQUIRE_MESSAGE(m.ok(), m.error().message);
  check_same_mesh(mesh, *m);
}

TEST_CASE("pack round trip: a mesh without colours and an empty pack") {
  MeshSection mesh = sample_mesh();
  mesh.mesh.colors.clear();
  bake::PackWriter w;
  REQUIRE(w.add_mesh("plain", mesh).ok());
  const auto bytes = w.bytes();
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  auto m = read_mesh(*pack, "plain");
  REQUIRE_MESSAGE(m.ok(), m.error().message);
  CHECK(m->mesh.colors.empty());
  check_same_mesh(mesh, *m);

  const auto empty = bake::PackWriter().bytes();
  CHECK(empty.size() == 32);
  auto e = Pack::open(empty);
  REQUIRE(e.ok());
  CHECK(e->sections().empty());
  auto missing = read_skeleton(*e);
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().message == "pack: no SKEL section");
  auto missing_named = read_mesh(*e, "body");
  CHECK(missing_named.error().message == "pack: no MESH section named 'body'");
}

TEST_CASE("pack writer refuses what the reader would refuse") {
  bake::PackWriter w;
  CHECK(w.add_section(fourcc("ABCD"), 1, "", {}).error().message.find("name must be 1 to 31") !=
        std::string::npos);
  CHECK_FALSE(w.add_section(fourcc("ABCD"), 1, std::string(32, 'x'), {}).ok());
  CHECK(w.add_section(fourcc("ABCD"), 1, std::string(31, 'x'), {}).ok());
  CHECK_FALSE(w.add_section(fourcc("ABCD"), 1, "tab\there", {}).ok());
  CHECK_FALSE(w.add_section(0x00414243u, 1, "nul-tag", {}).ok());
  REQUIRE(w.add_section(fourcc("ABCD"), 1, "twice", {}).ok());
  CHECK(w.add_section(fourcc("ABCD"), 1, "twice", {}).error().message.find("added twice") !=
        std::string::npos);
  CHECK(w.add_section(fourcc("ABCE"), 1, "twice", {}).ok());  // same name, other tag: fine

  ClipSet mixed = sample_clip_set();
  mixed.clips.push_back(generic_clip(3, 2));
  CHECK(w.add_clip_set(mixed).error().message.find("has 3 joints") != std::string::npos);
  ClipSet long_name = sample_clip_set();
  long_name.name = std::string(40, 'c');
  CHECK_FALSE(w.add_clip_set(long_name).ok());

  MeshSection broken = sample_mesh();
  broken.mesh.indices.push_back(99);
  CHECK_FALSE(w.add_mesh("broken", broken).ok());
  // Nothing refused made it into the pack.
  const auto bytes = w.bytes();
  auto pack = Pack::open(bytes);
  REQUIRE(pack.ok());
  CHECK(pack->sections().size() == 3);
}

}  // namespace anima::test

namespace anima::test {
namespace {

template <class T>
bool same_values(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every field of the description, bit for bit.
void check_same_latent(const latent::LatentModelDesc& a, const latent::LatentModelDesc& b) {
  CHECK(a.skeleton == b.skeleton);
  CHECK(a.joint_count == b.joint_count);
  CHECK(a.latent_dim == b.latent_dim);
  CHECK(same_bits(a.sample_rate, b.sample_rate));
  CHECK(same_values(a.x, b.x));
  REQUIRE(a.clips.size() == b.clips.size());
  for (size_t i = 0; i < a.clips.size(); ++i) {
    CHECK(a.clips[i].name == b.clips[i].name);
    CHECK(a.clips[i].start == b.clips[i].start);
    CHECK(a.clips[i].count == b.clips[i].count);
    CHECK(a.clips[i].mirrored == b.clips[i].mirrored);
  }
  CHECK(same_values(a.pose_mean, b.pose_mean));
  CHECK(a.pose_channels == b.pose_channels);
  CHECK(same_values(a.pose_scale, b.pose_scale));
  CHECK(std::memcmp(a.alpha, b.alpha, sizeof a.alpha) == 0);
  CHECK(same_values(a.pose_weights, b.pose_weights));
  CHECK(same_values(a.pose_kinv, b.pose_kinv));
  CHECK(same_bits(a.mu_sigma, b.mu_sigma));
  CHECK(a.velocity_frames == b.velocity_frames);
  CHECK(a.velocity_channels == b.velocity_channels);
  CHECK(same_values(a.velocity_scale, b.velocity_scale));
  CHECK(std::memcmp(a.beta, b.beta, sizeof a.beta) == 0);
  CHECK(same_values(a.velocity_weights, b.velocity_weights));
  CHECK(same_values(a.velocity_kinv, b.velocity_kinv));
  CHECK(a.dynamics_input == b.dynamics_input);
  CHECK(std::memcmp(a.gamma, b.gamma, sizeof a.gamma) == 0);
  CHECK(a.dynamics_frames == b.dynamics_frames);
  CHECK(same_values(a.dynamics_weights, b.dynamics_weights));
  CHECK(same_values(a.dynamics_kinv, b.dynamics_kinv));
  CHECK(same_values(a.sparse_points, b.sparse_points));
  CHECK(same_values(a.sparse_weights, b.sparse_weights));
  CHECK(same_values(a.sparse_vinv, b.sparse_vinv));
}

}  // namespace

TEST_CASE("pack round trip: clip roles come back with every field") {
  const ClipRoles roles = sample_clip_roles();
  const auto bytes = sample_role_pack_bytes();
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto back = read_clip_roles(*pack, "moves");
  REQUIRE_MESSAGE(back.ok(), back.error().message);
  CHECK(back->clip_set == roles.clip_set);
  REQUIRE(back->entries.size() == roles.entries.size());
  for (size_t i = 0; i < roles.entries.size(); ++i) {
    CHECK(back->entries[i].role == roles.entries[i].role);
    CHECK(back->entries[i].clip == roles.entries[i].clip);
  }
  CHECK(*back == roles);
  REQUIRE(back->clip_for("run") != nullptr);
  CHECK(*back->clip_for("run") == "walk");
  CHECK(back->clip_for("jump") == nullptr);
  // No entries at all is a valid section too.
  ClipRoles none;
  none.clip_set = "elsewhere";
  bake::PackWriter w;
  REQUIRE(w.add_clip_roles("none", none).ok());
  const auto empty_bytes = w.bytes();
  auto empty_pack = Pack::open(empty_bytes, &default_section_registry());
  REQUIRE_MESSAGE(empty_pack.ok(), empty_pack.error().message);
  auto e = read_clip_roles(*empty_pack);
  REQUIRE(e.ok());
  CHECK(*e == none);
}

TEST_CASE("pack round trip: a latent model comes back with every field") {
  const latent::LatentModelDesc desc = sample_latent_desc();
  const auto bytes = sample_latent_pack_bytes();
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  auto model = latent::read_latent_model(*pack, "tiny");
  REQUIRE_MESSAGE(model.ok(), model.error().message);
  check_same_latent(desc, model->desc());
  CHECK(bake::encode_latent_model(model->desc()) == bake::encode_latent_model(desc));
}

TEST_CASE("pack writer refuses clip roles and latent models the reader would refuse") {
  bake::PackWriter w;
  REQUIRE(w.add_clip_set(sample_clip_set()).ok());
  ClipRoles r = sample_clip_roles();
  r.entries.push_back({"walk", "idle"});
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': role 'walk' is listed twice");
  r = sample_clip_roles();
  r.entries[1].clip = "wlak";
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': role 'walk' names clip 'wlak', which clip set 'moves' "
        "does not hold");
  r = sample_clip_roles();
  r.entries[0].role.clear();
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': role 0 has no name");
  r = sample_clip_roles();
  r.entries[0].clip.clear();
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': role 'idle' names no clip");
  r = sample_clip_roles();
  r.clip_set.clear();
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': no clip set named");
  r = sample_clip_roles();
  r.entries[2].role = std::string(256, 'r');
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': role name is 256 bytes (at most 255)");
  r = sample_clip_roles();
  r.entries[2].clip = std::string("a\0b", 3);
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': clip name contains a NUL byte");
  r = sample_clip_roles();
  r.entries.assign(kMaxClipRoles + 1, {"x", "walk"});
  CHECK(w.add_clip_roles("moves", r).error().message ==
        "pack writer: clip roles 'moves': 1025 roles (at most 1024)");
  // A clip set that is not in this writer is not checked (it may live in another pack).
  r = sample_clip_roles();
  r.clip_set = "other";
  r.entries[0].clip = "anything";
  CHECK(w.add_clip_roles("other", r).ok());

  latent::LatentModelDesc d = sample_latent_desc();
  d.pose_channels = {0, 0, 5};
  const auto bad = bake::add_latent_model(w, "bad", d);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.rfind("pack writer: latent model 'bad': latent model: pose_channels",
                                  0) == 0);
  d = sample_latent_desc();
  d.clips[0].name = std::string(300, 'c');
  CHECK(bake::add_latent_model(w, "long", d).error().message ==
        "pack writer: latent model 'long': clip name is 300 bytes (at most 255)");
  // Nothing refused made it into the pack.
  const auto bytes = w.bytes();
  auto pack = Pack::open(bytes, &default_section_registry());
  REQUIRE_MESSAGE(pack.ok(), pack.error().message);
  CHECK(pack->sections().size() == 2);
}

}  // namespace anima::test
