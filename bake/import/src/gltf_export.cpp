// glTF 2.0 exporter: skeleton as a node tree (TRS), one skin, the mesh when given, one animation
// per clip with LINEAR samplers on the clip's own frame times.
//
// Spec points viewers and the Khronos validator check: every buffer view starts 4-byte aligned,
// vertex attribute views carry byteStride and the ARRAY_BUFFER target, index views carry
// ELEMENT_ARRAY_BUFFER and no stride, POSITION and every animation input have min/max, normals are
// unit length, rotations are unit quaternions kept sign-continuous along each track.
// Channels that equal the rest pose in every frame of every clip are left out (BVH bone offsets,
// unit scales); the node's own TRS already holds that value, so every clip still plays as stored.
#include <cstring>
#include <sstream>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pose.h"
#include "gltf_internal.h"
#include "import_util.h"

namespace anima::bake {
namespace {

class GltfBuilder {
 public:
  GltfBuilder() { model_.buffers.emplace_back(); }

  // Appends raw bytes as a new buffer view, 4-byte aligned; returns its index.
  int add_view(const void* data, size_t bytes, int target, size_t stride) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.byteStride = stride;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  int add_accessor(int view, int component_type, int type, size_t count,
                   std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = 0;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model_.accessors.push_back(std::move(a));
    return static_cast<int>(model_.accessors.size() - 1);
  }

  // Float vectors (VEC3/VEC4/MAT4/SCALAR) tightly packed; vertex attributes get stride+target.
  template <class T>
  int add_floats(const std::vector<T>& v, int type, bool vertex_attribute, bool bounds) {
    constexpr int comps = static_cast<int>(sizeof(T) / sizeof(float));
    std::vector<double> lo, hi;
    if (bounds && !v.empty()) {
      const float* f = reinterpret_cast<const float*>(v.data());
      lo.assign(f, f + comps);
      hi.assign(f, f + comps);
      for (size_t i = 0; i < v.size(); ++i) {
        for (int c = 0; c < comps; ++c) {
          lo[c] = std::min(lo[c], static_cast<double>(f[i * comps + c]));
          hi[c] = std::max(hi[c], static_cast<double>(f[i * comps + c]));
        }
      }
    }
    const int view = add_view(v.data(), v.size() * sizeof(T),
                              vertex_attribute ? TINYGLTF_TARGET_ARRAY_BUFFER : 0,
                              vertex_attribute ? sizeof(T) : 0);
    return add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, v.size(), std::move(lo),
                        std::move(hi));
  }

  tinygltf::Model& model() { return model_; }

 private:
  tinygltf::Model model_;
};

bool same(const glm::vec3& a, const glm::vec3& b) { return a == b; }
bool same(const glm::quat& a, const glm::quat& b) {
  return (a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w) ||
         (a.x == -b.x && a.y == -b.y && a.z == -b.z && a.w == -b.w);
}

// Local joint transforms of every frame, with the root-motion track baked back onto joint 0.
std::vector<Transform> baked_frames(const Clip& clip) {
  std::vector<Transform> frames(clip.frames().begin(), clip.frames().end());
  if (!clip.has_root_motion()) return frames;
  const int jc = clip.joint_count();
  for (int f = 0; f < clip.frame_count(); ++f) {
    const RootSample& r = clip.root_track()[f];
    Transform heading;
    heading.translation = glm::vec3(r.position.x, 0.0f, r.position.y);
    heading.rotation = quat_from_yaw(r.yaw);
    Transform& root = frames[static_cast<size_t>(f) * jc];
    root = transform_mul(heading, root);
  }
  return frames;
}

}  // namespace

Result<void> export_gltf(const std::string& path, const Skeleton& skeleton,
                         const std::vector<Clip>& clips, const SkinnedMesh* mesh) {
  return export_gltf(path, skeleton, clips, mesh, {});
}

Result<void> export_gltf(const std::string& path, const Skeleton& skeleton,
                         const std::vector<Clip>& clips, const SkinnedMesh* mesh,
                         const std::vector<GltfStaticMesh>& statics) {
  for (const GltfStaticMesh& sm : statics) {
    if (sm.positions.empty() || sm.normals.size() != sm.positions.size() || sm.indices.size() % 3) {
      return make_error(path + ": static mesh '" + sm.name + "' needs positions, one normal each and whole triangles");
    }
    for (uint32_t i : sm.indices) {
      if (i >= sm.positions.size()) return make_error(path + ": static mesh '" + sm.name + "' has an index past its vertices");
    }
  }
  const int n = skeleton.joint_count();
  if (n == 0) return make_error(path + ": cannot export an empty skeleton");
  const std::string ext = lower_extension(path);
  if (ext != ".glb" && ext != ".gltf") {
    return make_error(path + ": output must end in .glb or .gltf");
  }
  for (const Clip& c : clips) {
    if (c.joint_count() != n) {
      return make_error(path + ": clip '" + c.name() + "' has " + std::to_string(c.joint_count()) +
                        " joints but the skeleton has " + std::to_string(n));
    }
  }
  if (mesh) {
    if (auto r = mesh->validate(n); !r) return make_error(path + ": " + r.error().message);
  }

  GltfBuilder b;
  tinygltf::Model& m = b.model();
  m.asset.version = "2.0";
  m.asset.generator = "anima-bake";

  // Joints: nodes 0..n-1 in skeleton order.
  const auto rest = skeleton.rest_pose();
  for (int j = 0; j < n; ++j) {
    tinygltf::Node node;
    node.name = skeleton.names()[j];
    const Transform& t = rest[j];
    if (t.translation != glm::vec3(0.0f))
      node.translation = {t.translation.x, t.translation.y, t.translation.z};
    if (!same(t.rotation, glm::quat(1.0f, 0.0f, 0.0f, 0.0f))) {
      node.rotation = {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w};
    }
    if (t.scale != glm::vec3(1.0f)) node.scale = {t.scale.x, t.scale.y, t.scale.z};
    m.nodes.push_back(std::move(node));
  }
  for (int j = 1; j < n; ++j) m.nodes[skeleton.parents()[j]].children.push_back(j);
  tinygltf::Scene scene;
  scene.name = "anima";
  scene.nodes.push_back(0);

  // Skin. Inverse bind matrices from the mesh, else from the rest pose.
  std::vector<glm::mat4> inverse_bind;
  if (mesh) {
    inverse_bind = mesh->inverse_bind;
  } else {
    std::vector<glm::mat4> model_space(n);
    fk_matrices(skeleton, rest, model_space);
    for (const glm::mat4& mm : model_space) inverse_bind.push_back(glm::inverse(mm));
  }
  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.skeleton = 0;
  for (int j = 0; j < n; ++j) skin.joints.push_back(j);
  skin.inverseBindMatrices = b.add_floats(inverse_bind, TINYGLTF_TYPE_MAT4, false, false);
  m.skins.push_back(std::move(skin));

  if (mesh) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.add_floats(mesh->positions, TINYGLTF_TYPE_VEC3, true, true);
    std::vector<glm::vec3> normals = mesh->normals;
    for (glm::vec3& v : normals) {
      const float len = glm::length(v);
      v = len > 1e-12f ? v / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    prim.attributes["NORMAL"] = b.add_floats(normals, TINYGLTF_TYPE_VEC3, true, false);
    if (!mesh->colors.empty()) {
      prim.attributes["COLOR_0"] = b.add_floats(mesh->colors, TINYGLTF_TYPE_VEC3, true, false);
    }
    const int jv = b.add_view(mesh->joints.data(), mesh->joints.size() * sizeof(glm::u16vec4),
                              TINYGLTF_TARGET_ARRAY_BUFFER, sizeof(glm::u16vec4));
    prim.attributes["JOINTS_0"] = b.add_accessor(jv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                 TINYGLTF_TYPE_VEC4, mesh->joints.size());
    prim.attributes["WEIGHTS_0"] = b.add_floats(mesh->weights, TINYGLTF_TYPE_VEC4, true, false);
    const int iv = b.add_view(mesh->indices.data(), mesh->indices.size() * sizeof(uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    prim.indices = b.add_accessor(iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                  mesh->indices.size());
    tinygltf::Material material;
    material.name = "anima";
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    m.materials.push_back(std::move(material));
    prim.material = 0;
    tinygltf::Mesh gm;
    gm.name = mesh->name.empty() ? "mesh" : mesh->name;
    gm.primitives.push_back(std::move(prim));
    tinygltf::Node mesh_node;
    mesh_node.name = gm.name;
    m.meshes.push_back(std::move(gm));
    mesh_node.mesh = 0;
    mesh_node.skin = 0;
    m.nodes.push_back(std::move(mesh_node));
    scene.nodes.push_back(n);
  }
  for (const GltfStaticMesh& sm : statics) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.add_floats(sm.positions, TINYGLTF_TYPE_VEC3, true, true);
    prim.attributes["NORMAL"] = b.add_floats(sm.normals, TINYGLTF_TYPE_VEC3, true, false);
    const int iv = b.add_view(sm.indices.data(), sm.indices.size() * sizeof(uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    prim.indices = b.add_accessor(iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                  sm.indices.size());
    tinygltf::Material material;
    material.name = sm.name;
    material.pbrMetallicRoughness.baseColorFactor = {sm.color.x, sm.color.y, sm.color.z, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.9;
    prim.material = static_cast<int>(m.materials.size());
    m.materials.push_back(std::move(material));
    tinygltf::Mesh gm;
    gm.name = sm.name;
    gm.primitives.push_back(std::move(prim));
    tinygltf::Node node;
    node.name = sm.name;
    node.mesh = static_cast<int>(m.meshes.size());
    m.meshes.push_back(std::move(gm));
    scene.nodes.push_back(static_cast<int>(m.nodes.size()));
    m.nodes.push_back(std::move(node));
  }
  m.scenes.push_back(std::move(scene));
  m.defaultScene = 0;

  // Which (joint, path) channels ever leave the rest pose.
  std::vector<std::vector<Transform>> baked;
  baked.reserve(clips.size());
  std::vector<uint8_t> moves_t(n, 0), moves_r(n, 0), moves_s(n, 0);
  moves_r[0] = 1;  // every animation needs at least one channel
  for (const Clip& c : clips) {
    baked.push_back(baked_frames(c));
    const auto& frames = baked.back();
    for (size_t i = 0; i < frames.size(); ++i) {
      const int j = static_cast<int>(i % n);
      moves_t[j] |= !same(frames[i].translation, rest[j].translation);
      moves_r[j] |= !same(frames[i].rotation, rest[j].rotation);
      moves_s[j] |= !same(frames[i].scale, rest[j].scale);
    }
  }
  for (size_t ci = 0; ci < clips.size(); ++ci) {
    const Clip& c = clips[ci];
    const auto& frames = baked[ci];
    const int fc = c.frame_count();
    tinygltf::Animation anim;
    anim.name = c.name().empty() ? "clip_" + std::to_string(ci) : c.name();
    std::vector<float> times(fc);
    for (int f = 0; f < fc; ++f)
      times[f] = static_cast<float>(f / static_cast<double>(c.sample_rate()));
    const int input = b.add_view(times.data(), times.size() * sizeof(float), 0, 0);
    const int input_acc =
        b.add_accessor(input, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, times.size(),
                       {static_cast<double>(times.front())}, {static_cast<double>(times.back())});
    auto add_channel = [&](int joint, const char* target, int output) {
      tinygltf::AnimationSampler s;
      s.input = input_acc;
      s.output = output;
      s.interpolation = "LINEAR";
      anim.samplers.push_back(std::move(s));
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(anim.samplers.size() - 1);
      ch.target_node = joint;
      ch.target_path = target;
      anim.channels.push_back(std::move(ch));
    };
    for (int j = 0; j < n; ++j) {
      if (moves_t[j]) {
        std::vector<glm::vec3> v(fc);
        for (int f = 0; f < fc; ++f) v[f] = frames[static_cast<size_t>(f) * n + j].translation;
        add_channel(j, "translation", b.add_floats(v, TINYGLTF_TYPE_VEC3, false, false));
      }
      if (moves_r[j]) {
        std::vector<glm::quat> v(fc);
        for (int f = 0; f < fc; ++f) {
          const glm::quat q = glm::normalize(frames[static_cast<size_t>(f) * n + j].rotation);
          v[f] = f == 0 ? q : quat_align(q, v[f - 1]);
        }
        add_channel(j, "rotation", b.add_floats(v, TINYGLTF_TYPE_VEC4, false, false));
      }
      if (moves_s[j]) {
        std::vector<glm::vec3> v(fc);
        for (int f = 0; f < fc; ++f) v[f] = frames[static_cast<size_t>(f) * n + j].scale;
        add_channel(j, "scale", b.add_floats(v, TINYGLTF_TYPE_VEC3, false, false));
      }
    }
    m.animations.push_back(std::move(anim));
  }

  std::ostringstream out;
  try {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, ext == ".gltf", ext == ".glb")) {
      return make_error(path + ": tinygltf could not serialize the model");
    }
  } catch (const std::exception& e) {
    return make_error(path + ": " + e.what());
  }
  const std::string s = out.str();
  std::vector<std::byte> bytes(s.size());
  std::memcpy(bytes.data(), s.data(), s.size());
  return write_file_atomic(path, bytes);
}

}  // namespace anima::bake
