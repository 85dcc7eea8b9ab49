// What a host does with untrusted pack bytes, shared by the pack fuzzer (tests/fuzz/fuzz_pack.cpp)
// and the regression test that replays its findings (tests/runtime/registry/
// fuzz_regressions_test.cpp): open the pack with and without the default section registry, decode
// every section, use what decodes; then the same after re-sealing the hashes (so mutations reach
// the structural and payload checks behind them); then the raw bytes as each typed payload.
// Must never crash, hang or allocate unboundedly, whatever the bytes. Needs anima_registry
// (every runtime section kind), so it is not for the core-only suite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/pack.h"
#include "anima/core/sections.h"
#include "anima/latent/model.h"
#include "anima/latent/predict.h"
#include "anima/registry/registry.h"
#include "pack_bytes.h"

namespace anima::test {

// Uses a decoded clip the way the runtime would, so that broken invariants surface as sanitizer
// reports rather than passing silently.
inline void use_clip_set(const ClipSet& set) {
  std::vector<Transform> pose;
  for (const Clip& c : set.clips) {
    pose.resize(size_t(c.joint_count()));
    clip_sample(c, 0.5f * c.duration(), pose);
    clip_sample(c, -1.0f, pose);
    (void)clip_sample_root(c, 2.5f * c.duration() + 0.1f);
  }
}

// Evaluates a decoded latent model at its first training point, as a controller would.
inline void use_latent_model(const latent::LatentModel& m) {
  if (m.frame_count() == 0) return;
  latent::LatentWorkspace ws(m);
  std::vector<float> x(size_t(m.latent_dim()));
  for (int i = 0; i < m.latent_dim(); ++i) x[size_t(i)] = float(m.latent_point(0)[size_t(i)]);
  std::vector<float> y(size_t(m.pose_dim()));
  (void)latent::latent_pose_mean(m, x, ws, y);
  (void)latent::latent_pose_variance(m, x, ws);
  std::vector<float> next(x.size());
  (void)latent::latent_dynamics(m, x, x, ws, next);
  (void)latent::latent_pose_sparse(m, x, ws, y);
}

// Returns how many sections decoded (tests use it to prove the path was exercised).
inline int exercise_pack(const Pack& pack) {
  int decoded = 0;
  for (const PackSection& s : pack.sections()) {
    if (s.tag == kSectionSkeleton) {
      decoded += decode_skeleton(s).ok();
    } else if (s.tag == kSectionClipSet) {
      if (auto set = read_clip_set(pack, s.name)) {
        use_clip_set(*set);
        ++decoded;
      }
    } else if (s.tag == kSectionMesh) {
      decoded += read_mesh(pack, s.name).ok();
    } else if (s.tag == kSectionClipRoles) {
      decoded += read_clip_roles(pack, s.name).ok();
    } else if (s.tag == latent::kSectionLatentModel) {
      if (auto m = latent::decode_latent_model(s)) {
        use_latent_model(*m);
        ++decoded;
      }
    }
  }
  (void)read_skeleton(pack);
  (void)read_clip_set(pack, "no such clip set");
  return decoded;
}

inline int exercise_pack_bytes(std::span<const std::byte> data) {
  int decoded = 0;
  if (auto pack = Pack::open(data)) decoded += exercise_pack(*pack);
  std::vector<std::byte> sealed(data.begin(), data.end());
  reseal_pack(sealed);
  if (auto pack = Pack::open(sealed)) decoded += exercise_pack(*pack);
  // The registry path: every known section validated at open (result not counted: it decodes
  // the same sections again).
  (void)Pack::open(sealed, &default_section_registry());
  // The raw bytes as each payload kind.
  PackSection raw;
  raw.version = 1;
  raw.name = "fuzz";
  raw.data = data;
  raw.tag = kSectionSkeleton;
  decoded += decode_skeleton(raw).ok();
  raw.tag = kSectionClipSet;
  // A clip set must carry its section's name; take it from the payload so that decoding goes on.
  if (data.size() >= 20) {
    const uint64_t len = le_load(data.data() + 16, 4);
    if (len <= data.size() - 20)
      raw.name.assign(reinterpret_cast<const char*>(data.data() + 20), len);
  }
  if (auto set = decode_clip_set(raw)) {
    use_clip_set(*set);
    ++decoded;
  }
  raw.tag = kSectionMesh;
  decoded += decode_mesh(raw).ok();
  raw.tag = kSectionClipRoles;
  decoded += decode_clip_roles(raw).ok();
  raw.tag = latent::kSectionLatentModel;
  if (auto m = latent::decode_latent_model(raw)) {
    use_latent_model(*m);
    ++decoded;
  }
  return decoded;
}

}  // namespace anima::test
