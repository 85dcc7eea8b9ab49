// glTF 2.0 importer: the first skin's joints become the skeleton, every animation a clip sampled
// at a fixed rate, and the primitives bound to that skin one SkinnedMesh.
//
// Skeleton: skin joints in depth-first (preorder) order of the node tree. Non-joint nodes between
// two joints, and every ancestor above the root joint, are folded into the child joint's local
// transform (matrices multiplied, then decomposed to TRS), so model space equals glTF world space,
// which is where inverse bind matrices live. A skin with several top-level joints gets their
// nearest common ancestor node as its root joint, or a synthetic identity root when they share
// none.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_set>

#include "anima/bake/import.h"
#include "gltf_internal.h"
#include "import_util.h"

namespace anima::bake {
namespace {

using gltf::read_accessor;

constexpr unsigned kScalar = 1u << 1;
constexpr unsigned kVec3 = 1u << 3;
constexpr unsigned kVec4 = 1u << 4;
// Samples (tracks plus joint transforms, per frame) one file may ask for: a few seconds of work.
constexpr double kMaxSamplingWork = double(1 << 28);

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out;
}

struct SkeletonJoint {
  int node = -1;           // -1: synthetic root
  int parent = -1;         // joint index
  std::vector<int> chain;  // non-joint nodes folded in, top-down, applied before `node`
};

class GltfImporter {
 public:
  GltfImporter(const tinygltf::Model& model, std::string source, const GltfOptions& options)
      : m_(model), source_(std::move(source)), options_(options) {}

  Result<ImportedAsset> run();

 private:
  Error fail(const std::string& what) const { return make_error(source_ + ": " + what); }
  void warn(const std::string& what) { warnings_.push_back(source_ + ": " + what); }

  Result<void> build_parents();
  Result<void> build_skeleton(ImportedAsset& asset);
  Result<void> import_animations(ImportedAsset& asset);
  Result<void> import_animation(int index, std::string name, ImportedAsset& asset);
  Result<void> import_mesh(ImportedAsset& asset);
  Transform joint_local(const SkeletonJoint& j, const std::vector<Transform>& node_pose) const;

  const tinygltf::Model& m_;
  std::string source_;
  const GltfOptions& options_;
  std::vector<std::string> warnings_;
  std::vector<int> parent_;            // per node
  std::vector<Transform> node_rest_;   // per node, unit scale applied
  std::vector<SkeletonJoint> joints_;  // new joint order
  std::vector<int> skin_to_joint_;     // skin.joints index -> new joint index
  std::vector<int> node_to_joint_;     // node -> new joint index or -1
  std::vector<int> relevant_nodes_;    // nodes whose pose feeds a joint
  size_t transforms_used_ = 0;         // by the clips imported so far
  double work_used_ = 0.0;             // samples evaluated so far
};

Result<void> GltfImporter::build_parents() {
  const size_t n = m_.nodes.size();
  parent_.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int c : m_.nodes[i].children) {
      if (c < 0 || static_cast<size_t>(c) >= n) {
        return fail("node " + std::to_string(i) + " has child " + std::to_string(c) +
                    ", which does not exist");
      }
      if (static_cast<size_t>(c) == i)
        return fail("node " + std::to_string(c) + " is its own child");
      if (parent_[c] != -1) return fail("node " + std::to_string(c) + " has more than one parent");
      parent_[c] = static_cast<int>(i);
    }
  }
  // Every node has at most one parent now, so a walk upward either ends or cycles; n steps
  // decide which. Marking finished nodes keeps the whole check linear.
  std::vector<uint8_t> state(n, 0);  // 0 unknown, 1 on current walk, 2 reaches a root
  for (size_t i = 0; i < n; ++i) {
    std::vector<int> walk;
    int a = static_cast<int>(i);
    while (a >= 0 && state[a] == 0) {
      state[a] = 1;
      walk.push_back(a);
      a = parent_[a];
    }
    if (a >= 0 && state[a] == 1) return fail("node " + std::to_string(a) + " is its own ancestor");
    for (int w : walk) state[w] = 2;
  }
  node_rest_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    auto t = gltf::node_transform(m_, static_cast<int>(i), options_.unit_scale);
    if (!t) return fail(t.error().message);
    node_rest_[i] = *t;
  }
  return {};
}

Transform GltfImporter::joint_local(const SkeletonJoint& j,
                                    const std::vector<Transform>& node_pose) const {
  if (j.node < 0) return Transform{};
  if (j.chain.empty()) return node_pose[j.node];
  glm::dmat4 m(1.0);
  for (int c : j.chain) m = m * gltf::to_dmat4(node_pose[c]);
  m = m * gltf::to_dmat4(node_pose[j.node]);
  return gltf::decompose(m);
}

Result<void> GltfImporter::build_skeleton(ImportedAsset& asset) {
  if (m_.skins.empty()) return fail("no skin: the importer needs a skinned character");
  if (m_.skins.size() > 1) {
    warn(std::to_string(m_.skins.size()) + " skins; only skin 0 forms the skeleton");
  }
  const tinygltf::Skin& skin = m_.skins[0];
  const size_t n = m_.nodes.size();
  if (skin.joints.empty()) return fail("skin 0 has no joints");
  if (skin.joints.size() > static_cast<size_t>(Skeleton::kMaxJoints)) {
    return fail("skin 0 has " + std::to_string(skin.joints.size()) +
                " joints, more than the limit of " + std::to_string(Skeleton::kMaxJoints));
  }
  std::vector<int> skin_index(n, -1);
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    const int node = skin.joints[k];
    if (node < 0 || static_cast<size_t>(node) >= n) {
      return fail("skin 0 joint " + std::to_string(k) + " is node " + std::to_string(node) +
                  ", which does not exist");
    }
    if (skin_index[node] >= 0) {
      return fail("skin 0 lists node " + std::to_string(node) + " twice");
    }
    skin_index[node] = static_cast<int>(k);
  }
  // Top-level joints: no joint among their ancestors.
  std::vector<int> roots;
  for (int node : skin.joints) {
    int a = parent_[node];
    while (a >= 0 && skin_index[a] < 0) a = parent_[a];
    if (a < 0) roots.push_back(node);
  }
  int root_node = roots[0];
  bool synthetic = false;
  if (roots.size() > 1) {
    // Nearest common ancestor: the first ancestor of roots[0] that every root reaches.
    std::vector<uint32_t> reached(n, 0);
    for (int r : roots) {
      for (int a = parent_[r]; a >= 0; a = parent_[a]) ++reached[a];
    }
    root_node = -1;
    for (int a = parent_[roots[0]]; a >= 0 && root_node < 0; a = parent_[a]) {
      if (reached[a] == roots.size()) root_node = a;
    }
    if (root_node >= 0) {
      warn("skin 0 has " + std::to_string(roots.size()) +
           " top-level joints; their common ancestor node " + std::to_string(root_node) + " '" +
           m_.nodes[root_node].name + "' became the root joint");
    } else {
      synthetic = true;
      warn("skin 0 has " + std::to_string(roots.size()) +
           " top-level joints with no common ancestor; added a synthetic root joint");
    }
  }
  if (skin.joints.size() + (root_node >= 0 && skin_index[root_node] < 0 ? 1 : 0) +
          (synthetic ? 1 : 0) >
      static_cast<size_t>(Skeleton::kMaxJoints)) {
    return fail("skeleton would exceed " + std::to_string(Skeleton::kMaxJoints) + " joints");
  }

  // Preorder walk from the root(s); a node is emitted when it is a skin joint or the root.
  node_to_joint_.assign(n, -1);
  std::vector<int> stack;
  if (synthetic) {
    joints_.push_back(SkeletonJoint{});
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back(*it);
  } else {
    stack.push_back(root_node);
  }
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    if (skin_index[node] >= 0 || node == root_node) {
      SkeletonJoint j;
      j.node = node;
      j.parent = synthetic ? 0 : -1;
      int a = parent_[node];
      for (; a >= 0 && node_to_joint_[a] < 0; a = parent_[a]) j.chain.push_back(a);
      if (a >= 0) j.parent = node_to_joint_[a];
      std::reverse(j.chain.begin(), j.chain.end());
      node_to_joint_[node] = static_cast<int>(joints_.size());
      joints_.push_back(std::move(j));
    }
    const auto& children = m_.nodes[node].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
  }
  skin_to_joint_.resize(skin.joints.size());
  for (size_t k = 0; k < skin.joints.size(); ++k)
    skin_to_joint_[k] = node_to_joint_[skin.joints[k]];

  std::set<int> relevant;
  for (const SkeletonJoint& j : joints_) {
    if (j.node >= 0) relevant.insert(j.node);
    relevant.insert(j.chain.begin(), j.chain.end());
  }
  relevant_nodes_.assign(relevant.begin(), relevant.end());

  std::vector<std::string> names;
  std::vector<int16_t> parents;
  std::vector<Transform> rest;
  std::unordered_set<std::string> used;
  for (const SkeletonJoint& j : joints_) {
    std::string name = j.node >= 0 ? m_.nodes[j.node].name : std::string("root");
    if (name.size() > static_cast<size_t>(Skeleton::kMaxNameLength) - 8) {
      name.resize(Skeleton::kMaxNameLength - 8);
    }
    if (name.empty()) name = "node_" + std::to_string(j.node);
    if (used.count(name)) {
      std::string renamed;
      for (int k = 2;; ++k) {
        renamed = name + "_" + std::to_string(k);
        if (!used.count(renamed)) break;
      }
      warn("joint name '" + name + "' repeats; renamed to '" + renamed + "'");
      name = renamed;
    }
    used.insert(name);
    names.push_back(name);
    parents.push_back(static_cast<int16_t>(j.parent));
    rest.push_back(joint_local(j, node_rest_));
  }
  auto skeleton = Skeleton::create(std::move(names), std::move(parents), std::move(rest));
  if (!skeleton) return fail("skin 0: " + skeleton.error().message);
  asset.skeleton = std::move(*skeleton);
  return {};
}

// One animation channel ready to sample.
struct Track {
  int node = -1;
  int path = 0;           // 0 translation, 1 rotation, 2 scale
  int interpolation = 0;  // 0 LINEAR, 1 STEP, 2 CUBICSPLINE
  const std::vector<double>* times = nullptr;
  const std::vector<double>* values = nullptr;
};

// Index of the key interval holding t, with times snapped to keys within a few float ulps so
// that sampling exactly on a file's own keys never blends in a sliver of the neighbour.
void locate_key(const std::vector<double>& times, double t, size_t& k, double& w) {
  const size_t n = times.size();
  if (n == 1 || t <= times[0]) {
    k = 0;
    w = 0.0;
    return;
  }
  if (t >= times[n - 1]) {
    k = n - 1;
    w = 0.0;
    return;
  }
  k = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double eps = 2.5e-7 * std::max(1.0, std::fabs(t));
  const double t0 = times[k], t1 = times[k + 1];
  if (t - t0 <= eps) {
    w = 0.0;
  } else if (t1 - t <= eps) {
    k = k + 1;
    w = 0.0;
  } else {
    w = (t - t0) / (t1 - t0);
  }
}

void sample_track(const Track& track, double t, float unit_scale, Transform& out) {
  const int comps = track.path == 1 ? 4 : 3;
  const std::vector<double>& times = *track.times;
  const std::vector<double>& v = *track.values;
  size_t k;
  double w;
  locate_key(times, t, k, w);
  double r[4] = {0, 0, 0, 0};
  if (track.interpolation == 2) {
    // Keys hold (in-tangent, value, out-tangent) triples; Hermite basis over the interval.
    auto at = [&](size_t key, int part, int c) { return v[(key * 3 + part) * comps + c]; };
    if (w == 0.0) {
      for (int c = 0; c < comps; ++c) r[c] = at(k, 1, c);
    } else {
      const double dt = times[k + 1] - times[k];
      const double s = w, s2 = s * s, s3 = s2 * s;
      for (int c = 0; c < comps; ++c) {
        r[c] = (2 * s3 - 3 * s2 + 1) * at(k, 1, c) + (s3 - 2 * s2 + s) * dt * at(k, 2, c) +
               (-2 * s3 + 3 * s2) * at(k + 1, 1, c) + (s3 - s2) * dt * at(k + 1, 0, c);
      }
    }
  } else if (track.interpolation == 1 || w == 0.0) {
    for (int c = 0; c < comps; ++c) r[c] = v[k * comps + c];
  } else if (track.path == 1) {
    const glm::quat a(static_cast<float>(v[k * 4 + 3]), static_cast<float>(v[k * 4]),
                      static_cast<float>(v[k * 4 + 1]), static_cast<float>(v[k * 4 + 2]));
    const glm::quat b(static_cast<float>(v[k * 4 + 7]), static_cast<float>(v[k * 4 + 4]),
                      static_cast<float>(v[k * 4 + 5]), static_cast<float>(v[k * 4 + 6]));
    const float la = glm::length(a), lb = glm::length(b);
    const glm::quat q = (la > 1e-6f && lb > 1e-6f)
                            ? quat_slerp(a / la, b / lb, static_cast<float>(w))
                            : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    r[0] = q.x;
    r[1] = q.y;
    r[2] = q.z;
    r[3] = q.w;
  } else {
    for (int c = 0; c < comps; ++c)
      r[c] = v[k * comps + c] * (1.0 - w) + v[(k + 1) * comps + c] * w;
  }
  if (track.path == 0) {
    out.translation = glm::vec3(r[0], r[1], r[2]) * unit_scale;
  } else if (track.path == 2) {
    out.scale = glm::vec3(r[0], r[1], r[2]);
  } else {
    glm::dquat q(r[3], r[0], r[1], r[2]);
    const double len = glm::length(q);
    out.rotation = len > 1e-9 ? glm::quat(q / len) : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  }
}

// The rate of a uniform key grid shared by every track, or 0 when there is none.
double uniform_rate(const std::vector<Track>& tracks, double start) {
  double min_dt = 0.0;
  for (const Track& t : tracks) {
    for (size_t i = 1; i < t.times->size(); ++i) {
      const double dt = (*t.times)[i] - (*t.times)[i - 1];
      if (dt > 1e-6 && (min_dt == 0.0 || dt < min_dt)) min_dt = dt;
    }
  }
  if (min_dt <= 0.0) return 0.0;
  double rate = 1.0 / min_dt;
  if (std::fabs(rate - std::round(rate)) <= 5e-4 * rate) rate = std::round(rate);
  if (rate > 1000.0) return 0.0;
  for (const Track& t : tracks) {
    for (double time : *t.times) {
      const double f = (time - start) * rate;
      if (std::fabs(f - std::round(f)) > 1e-2) return 0.0;
    }
  }
  return rate;
}

Result<void> GltfImporter::import_animation(int index, std::string name, ImportedAsset& asset) {
  const tinygltf::Animation& anim = m_.animations[index];
  const std::string who = "animation " + std::to_string(index) + " '" + name + "'";
  // (sampler, components) -> (key times, values); std::map keeps the pointers tracks hold valid.
  std::map<std::pair<int, int>, std::pair<std::vector<double>, std::vector<double>>> sampler_data;
  std::vector<Track> tracks;
  for (size_t c = 0; c < anim.channels.size(); ++c) {
    const tinygltf::AnimationChannel& ch = anim.channels[c];
    const std::string cwho = who + " channel " + std::to_string(c);
    int path;
    if (ch.target_path == "translation") {
      path = 0;
    } else if (ch.target_path == "rotation") {
      path = 1;
    } else if (ch.target_path == "scale") {
      path = 2;
    } else {
      continue;  // morph weights and extensions do not move joints
    }
    if (ch.target_node < 0 || static_cast<size_t>(ch.target_node) >= m_.nodes.size()) {
      return fail(cwho + " targets node " + std::to_string(ch.target_node) +
                  ", which does not exist");
    }
    if (!std::binary_search(relevant_nodes_.begin(), relevant_nodes_.end(), ch.target_node))
      continue;
    if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= anim.samplers.size()) {
      return fail(cwho + " uses sampler " + std::to_string(ch.sampler) + ", which does not exist");
    }
    const tinygltf::AnimationSampler& s = anim.samplers[ch.sampler];
    Track track;
    track.node = ch.target_node;
    track.path = path;
    if (s.interpolation == "LINEAR" || s.interpolation.empty()) {
      track.interpolation = 0;
    } else if (s.interpolation == "STEP") {
      track.interpolation = 1;
    } else if (s.interpolation == "CUBICSPLINE") {
      track.interpolation = 2;
    } else {
      return fail(cwho + ": unknown interpolation '" + s.interpolation + "'");
    }
    // Samplers are read once each (per element width), however many channels share them.
    auto& slot = sampler_data[{ch.sampler, path == 1 ? 4 : 3}];
    if (slot.first.empty()) {
      const std::string swho = who + " sampler " + std::to_string(ch.sampler);
      auto input = read_accessor(m_, s.input, swho + " input", kScalar);
      if (!input) return fail(input.error().message);
      const std::vector<double>& times = input->values;
      for (size_t i = 1; i < times.size(); ++i) {
        if (times[i] < times[i - 1]) {
          return fail(swho + ": input times decrease at key " + std::to_string(i));
        }
      }
      if (times[0] < -1e6 || times.back() > 1e6) return fail(swho + ": key times beyond 1e6 s");
      auto output = read_accessor(m_, s.output, swho + " output", path == 1 ? kVec4 : kVec3);
      if (!output) return fail(output.error().message);
      const size_t expected = input->count * (track.interpolation == 2 ? 3 : 1);
      if (output->count != expected) {
        return fail(swho + ": output has " + std::to_string(output->count) +
                    " elements, expected " + std::to_string(expected) + " for " +
                    std::to_string(input->count) + " keys (" + s.interpolation + ")");
      }
      slot.first = std::move(input->values);
      slot.second = std::move(output->values);
    }
    track.times = &slot.first;
    track.values = &slot.second;
    // The spec allows one channel per node and path; a later duplicate replaces an earlier one,
    // which also bounds the track count by three per node.
    auto same_target = [&](const Track& t) { return t.node == track.node && t.path == track.path; };
    tracks.erase(std::remove_if(tracks.begin(), tracks.end(), same_target), tracks.end());
    tracks.push_back(track);
  }
  if (tracks.empty()) {
    warn(who + " animates no skeleton node; skipped");
    return {};
  }
  // Clip time is glTF time: the clip starts at 0 (viewers hold the first key until it comes) and
  // ends with the last key. Key times must not be negative by the spec; if some are, start there.
  double start = 0.0, end = 0.0;
  for (const Track& t : tracks) {
    start = std::min(start, t.times->front());
    end = std::max(end, t.times->back());
  }
  double rate = options_.sample_rate;
  if (options_.keep_uniform_rate) {
    if (const double r = uniform_rate(tracks, start); r > 0.0) rate = r;
  }
  const double frames_f = std::round((end - start) * rate) + 1.0;
  const size_t joint_count = joints_.size();
  // The transform bound covers every clip of the file together, so many animations cannot add
  // up to more than one huge one.
  if (frames_f > Clip::kMaxFrames ||
      frames_f * static_cast<double>(joint_count) >
          static_cast<double>(kMaxImportTransforms - transforms_used_)) {
    return fail(who + " lasts " + std::to_string(end - start) + " s: too many frames at " +
                std::to_string(rate) + " Hz for " + std::to_string(joint_count) +
                " joints (all clips together may hold " + std::to_string(kMaxImportTransforms) +
                " joint transforms)");
  }
  const size_t frames = static_cast<size_t>(frames_f);
  // Sampling costs frames * (tracks + joints + folded-in nodes); refuse what would take minutes.
  size_t per_frame = tracks.size() + joint_count;
  for (const SkeletonJoint& j : joints_) per_frame += j.chain.size();
  work_used_ += static_cast<double>(frames) * static_cast<double>(per_frame);
  if (work_used_ > kMaxSamplingWork) {
    return fail(who + ": " + std::to_string(frames) + " frames of " + std::to_string(per_frame) +
                " samples each takes the file past the sampling limit of " +
                std::to_string(static_cast<long long>(kMaxSamplingWork)));
  }
  std::vector<Transform> data(frames * joint_count);
  std::vector<Transform> pose = node_rest_;
  for (size_t f = 0; f < frames; ++f) {
    const double t = std::min(start + static_cast<double>(f) / rate, end);
    for (const Track& track : tracks) sample_track(track, t, options_.unit_scale, pose[track.node]);
    for (size_t j = 0; j < joint_count; ++j)
      data[f * joint_count + j] = joint_local(joints_[j], pose);
  }
  transforms_used_ += data.size();
  auto clip = Clip::create(std::move(name), static_cast<float>(rate), static_cast<int>(joint_count),
                           std::move(data));
  if (!clip) return fail(who + ": " + clip.error().message);
  asset.clips.push_back(std::move(*clip));
  return {};
}

Result<void> GltfImporter::import_animations(ImportedAsset& asset) {
  std::unordered_set<std::string> used;
  for (size_t a = 0; a < m_.animations.size(); ++a) {
    std::string name = m_.animations[a].name;
    if (name.empty()) name = "anim_" + std::to_string(a);
    if (used.count(name)) {
      std::string renamed;
      for (int k = 2;; ++k) {
        renamed = name + "_" + std::to_string(k);
        if (!used.count(renamed)) break;
      }
      warn("animation name '" + name + "' repeats; renamed to '" + renamed + "'");
      name = renamed;
    }
    used.insert(name);
    if (auto r = import_animation(static_cast<int>(a), name, asset); !r) return r;
  }
  return {};
}

Result<void> GltfImporter::import_mesh(ImportedAsset& asset) {
  // Inverse bind matrices of the joints that are not skin joints (promoted common ancestor,
  // synthetic root): the inverse of their rest model transform.
  std::vector<glm::mat4> extra(joints_.size(), glm::mat4(0.0f));
  std::vector<glm::dmat4> model(joints_.size());
  for (size_t j = 0; j < joints_.size(); ++j) {
    const glm::dmat4 local = gltf::to_dmat4(asset.skeleton.rest_pose()[j]);
    model[j] = joints_[j].parent < 0 ? local : model[joints_[j].parent] * local;
    const int node = joints_[j].node;
    const bool skin_joint =
        node >= 0 && std::find(m_.skins[0].joints.begin(), m_.skins[0].joints.end(), node) !=
                         m_.skins[0].joints.end();
    if (!skin_joint) extra[j] = glm::mat4(glm::inverse(model[j]));
  }
  return gltf::import_skinned_mesh(m_, source_, skin_to_joint_, options_.unit_scale,
                                   std::move(extra), warnings_, asset.mesh);
}

Result<ImportedAsset> GltfImporter::run() {
  if (!(std::isfinite(options_.unit_scale) && options_.unit_scale > 0.0f)) {
    return fail("unit scale must be a positive number");
  }
  if (!(options_.sample_rate > 0.0f && options_.sample_rate <= 1000.0f)) {
    return fail("sample rate must be in (0, 1000] Hz");
  }
  ImportedAsset asset;
  if (auto r = build_parents(); !r) return r.error();
  if (auto r = build_skeleton(asset); !r) return r.error();
  if (auto r = import_animations(asset); !r) return r.error();
  if (auto r = import_mesh(asset); !r) return r.error();
  asset.warnings.insert(asset.warnings.begin(), warnings_.begin(), warnings_.end());
  return asset;
}

// Images are never needed; skipping their decoding also keeps hostile image data out of stb.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

bool file_exists(const std::string& path, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
std::string keep_path(const std::string& path, void*) { return path; }
bool read_bounded(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                  void* user) {
  const size_t limit = *static_cast<const size_t*>(user);
  auto bytes = read_text_file(path, limit);
  if (!bytes) {
    if (err) *err += bytes.error().message + "\n";
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}
bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled while importing\n";
  return false;
}

}  // namespace

Result<ImportedAsset> parse_gltf(std::string_view bytes, std::string_view source,
                                 const GltfOptions& options) {
  const std::string src(source);
  if (bytes.size() > options.max_file_bytes || bytes.size() > 0xFFFFFFF0u) {
    return make_error(src + ": " + std::to_string(bytes.size()) +
                      " bytes is more than the limit of " +
                      std::to_string(std::min<size_t>(options.max_file_bytes, 0xFFFFFFF0u)));
  }
  if (bytes.empty()) return make_error(src + ": empty file");
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skip_image, nullptr);
    size_t limit = options.max_file_bytes;
    loader.SetFsCallbacks(
        tinygltf::FsCallbacks{&file_exists, &keep_path, &read_bounded, &refuse_write, &limit});
    const std::filesystem::path p(src);
    const std::string base_dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
    const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto size = static_cast<unsigned int>(bytes.size());
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, base_dir)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, base_dir);
  } catch (const std::exception& e) {
    return make_error(src + ": " + e.what());
  }
  if (!ok) {
    std::string msg = one_line(err.empty() ? std::string("not a valid glTF file") : err);
    return make_error(src + ": " + msg);
  }
  try {
    GltfImporter importer(model, src, options);
    auto asset = importer.run();
    if (asset && !warn.empty())
      asset->warnings.insert(asset->warnings.begin(), src + ": " + one_line(warn));
    return asset;
  } catch (const std::exception& e) {
    return make_error(src + ": " + e.what());
  }
}

Result<ImportedAsset> import_gltf(const std::string& path, const GltfOptions& options) {
  auto bytes = read_text_file(path, options.max_file_bytes);
  if (!bytes) return bytes.error();
  return parse_gltf(*bytes, path, options);
}

}  // namespace anima::bake
