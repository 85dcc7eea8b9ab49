// Feature database build and MTCH encoder (anima/bake/matching/database.h).
#include "anima/bake/matching/database.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "anima/bake/payload_writer.h"
#include "anima/core/pose.h"
#include "anima/matching/trajectory.h"

namespace anima::bake::matching {

using anima::matching::kBlocks;
using anima::matching::kFeatureCount;
using anima::matching::kTrajectorySamples;
using anima::matching::MatchDatabase;
using anima::matching::MatchDatabaseDesc;
using anima::matching::MatchRange;

namespace {

// Samples clips at times: world positions of the feet and hip, heading-local positions.
struct Sampler {
  const Skeleton& skeleton;
  int joints[3];  // left foot, right foot, hip
  std::vector<Transform> local, model;

  // Model-space (heading-local) positions at t, and world positions.
  void at(const Clip& clip, float t, glm::vec3 (&heading)[3], glm::vec3 (&world)[3]) {
    clip_sample(clip, t, local);
    fk_transforms(skeleton, local, model);
    const RootSample r = clip.has_root_motion() ? clip_sample_root(clip, t) : RootSample{};
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = model[static_cast<size_t>(joints[k])].translation;
      heading[k] = p;
      const glm::vec2 g = r.position + anima::matching::heading_to_world(r.yaw, {p.x, p.z});
      world[k] = {g.x, p.y, g.y};
    }
  }
};

}  // namespace

Result<MatchDatabaseDesc> build_match_database(const Skeleton& skeleton,
                                               const std::string& skeleton_name,
                                               const std::string& clip_set,
                                               std::span<const Clip> clips,
                                               const MatchBuildOptions& o) {
  auto bad = [](const std::string& m) { return make_error("match database: " + m); };
  if (clips.empty()) return bad("no clips to index");
  Sampler sampler{skeleton,
                  {skeleton.find(o.left_foot), skeleton.find(o.right_foot), skeleton.find(o.hip)},
                  {},
                  {}};
  const std::string* names[3] = {&o.left_foot, &o.right_foot, &o.hip};
  for (int k = 0; k < 3; ++k) {
    if (sampler.joints[k] < 0) {
      return bad("skeleton '" + skeleton_name + "' has no joint '" + *names[k] +
                 "' (set it with --left-foot / --right-foot / --hip)");
    }
  }
  const size_t n_joints = static_cast<size_t>(skeleton.joint_count());
  sampler.local.resize(n_joints);
  sampler.model.resize(n_joints);
  MatchDatabaseDesc d;
  d.skeleton = skeleton_name;
  d.clip_set = clip_set;
  d.left_foot = o.left_foot;
  d.right_foot = o.right_foot;
  d.hip = o.hip;
  d.sample_rate = clips[0].sample_rate();
  d.horizons = o.horizons;
  d.weights = o.weights;
  std::vector<float> raw;
  std::vector<float> foot_height, foot_speed;  // per entry and side
  for (const Clip& clip : clips) {
    if (clip.joint_count() != skeleton.joint_count()) {
      return bad("clip '" + clip.name() + "' animates " + std::to_string(clip.joint_count()) +
                 " joints, the skeleton has " + std::to_string(skeleton.joint_count()));
    }
    if (std::abs(clip.sample_rate() - d.sample_rate) > 1e-3f * d.sample_rate) {
      return bad("clip '" + clip.name() + "' is sampled at " + std::to_string(clip.sample_rate()) +
                 " Hz, clip '" + clips[0].name() + "' at " + std::to_string(d.sample_rate) +
                 " Hz (resample them to one rate)");
    }
    const int count = clip.looping() ? clip.frame_count() - 1 : clip.frame_count() - o.end_margin;
    if (count < 1) {
      return bad("clip '" + clip.name() + "' has " + std::to_string(clip.frame_count()) +
                 " frames, too few to index (a non-looping clip needs more than " +
                 std::to_string(o.end_margin) + ")");
    }
    d.ranges.push_back(MatchRange{clip.name(), 0, count, clip.looping()});
    const float rate = clip.sample_rate(), h = 1.0f / rate;
    for (int f = 0; f < count; ++f) {
      const float t = static_cast<float>(f) / rate;
      float t0 = t - h, t1 = t + h;
      if (!clip.looping()) {
        t0 = std::max(t0, 0.0f);
        t1 = std::min(t1, clip.duration());
      }
      glm::vec3 pos[3], world[3], pos0[3], world0[3], pos1[3], world1[3];
      sampler.at(clip, t, pos, world);
      sampler.at(clip, t0, pos0, world0);
      sampler.at(clip, t1, pos1, world1);
      const RootSample r = clip.has_root_motion() ? clip_sample_root(clip, t) : RootSample{};
      const float inv = t1 > t0 ? 1.0f / (t1 - t0) : 0.0f;
      glm::vec3 vel[3];
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 v = (world1[k] - world0[k]) * inv;
        const glm::vec2 l = anima::matching::world_to_heading(r.yaw, {v.x, v.z});
        vel[k] = {l.x, v.y, l.y};
      }
      const size_t base = raw.size();
      raw.resize(base + kFeatureCount);
      float* e = raw.data() + base;
      for (int k = 0; k < 2; ++k) {
        for (int a = 0; a < 3; ++a) {
          e[3 * k + a] = pos[k][a];
          e[6 + 3 * k + a] = vel[k][a];
        }
        foot_height.push_back(pos[k].y);
        foot_speed.push_back(std::hypot(vel[k].x, vel[k].z));
      }
      for (int a = 0; a < 3; ++a) e[12 + a] = vel[2][a];
      for (int s = 0; s < kTrajectorySamples; ++s) {
        const RootSample fr = clip.has_root_motion()
                                  ? clip_sample_root(clip, t + o.horizons[static_cast<size_t>(s)])
                                  : RootSample{};
        const glm::vec2 p = anima::matching::world_to_heading(r.yaw, fr.position - r.position);
        e[15 + 2 * s] = p.x;
        e[16 + 2 * s] = p.y;
        e[21 + 2 * s] = std::sin(fr.yaw - r.yaw);
        e[22 + 2 * s] = std::cos(fr.yaw - r.yaw);
      }
    }
  }
  const size_t n = raw.size() / kFeatureCount;
  for (float x : raw) {
    if (!std::isfinite(x)) return bad("a feature is not finite (check the clips for NaNs)");
  }
  // Mean per feature, one scale per block.
  d.mean.assign(kFeatureCount, 0.0f);
  d.scale.assign(kFeatureCount, 1.0f);
  std::vector<double> mean(kFeatureCount, 0.0), var(kFeatureCount, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < kFeatureCount; ++k)
      mean[static_cast<size_t>(k)] += raw[i * kFeatureCount + static_cast<size_t>(k)];
  }
  for (double& m : mean) m /= double(n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < kFeatureCount; ++k) {
      const double x =
          raw[i * kFeatureCount + static_cast<size_t>(k)] - mean[static_cast<size_t>(k)];
      var[static_cast<size_t>(k)] += x * x;
    }
  }
  for (const auto& block : kBlocks) {
    double s = 0.0;
    for (int k = block.first; k < block.first + block.size; ++k)
      s += std::sqrt(var[static_cast<size_t>(k)] / double(n));
    s /= block.size;
    // A block that never varies (one clip, no turning) keeps scale 1: its distances stay in units.
    const float scale = s > 1e-6 ? static_cast<float>(s) : 1.0f;
    for (int k = block.first; k < block.first + block.size; ++k) {
      d.mean[static_cast<size_t>(k)] = static_cast<float>(mean[static_cast<size_t>(k)]);
      d.scale[static_cast<size_t>(k)] = scale;
    }
  }
  d.features = raw;
  for (size_t i = 0; i < n; ++i) {
    for (size_t b = 0; b < kBlocks.size(); ++b) {
      for (int k = kBlocks[b].first; k < kBlocks[b].first + kBlocks[b].size; ++k) {
        float& x = d.features[i * kFeatureCount + static_cast<size_t>(k)];
        x = (x - d.mean[static_cast<size_t>(k)]) / d.scale[static_cast<size_t>(k)] * d.weights[b];
      }
    }
  }
  // Contacts against the data's ground.
  std::vector<float> sorted = foot_height;
  std::sort(sorted.begin(), sorted.end());
  const float ground = sorted[sorted.size() / 20];
  d.contacts.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      const size_t at = 2 * i + static_cast<size_t>(k);
      if (foot_height[at] < ground + o.contact_height && foot_speed[at] < o.contact_speed) {
        d.contacts[i] |= k == 0 ? anima::matching::kContactLeft : anima::matching::kContactRight;
      }
    }
  }
  if (auto db = MatchDatabase::create(d); !db) return db.error();
  return d;
}

std::vector<std::byte> encode_match_database(const MatchDatabaseDesc& d) {
  PayloadWriter w;
  w.string(d.skeleton);
  w.string(d.clip_set);
  w.string(d.left_foot);
  w.string(d.right_foot);
  w.string(d.hip);
  w.f32(d.sample_rate);
  for (float h : d.horizons) w.f32(h);
  for (float x : d.weights) w.f32(x);
  w.u32(kFeatureCount);
  w.u32(static_cast<uint32_t>(d.ranges.size()));
  w.u32(static_cast<uint32_t>(d.entry_count()));
  for (const MatchRange& r : d.ranges) {
    w.string(r.clip);
    w.u32(static_cast<uint32_t>(r.first_frame));
    w.u32(static_cast<uint32_t>(r.count));
    w.u32(r.looping ? 1u : 0u);
  }
  w.align();
  for (float x : d.mean) w.f32(x);
  for (float x : d.scale) w.f32(x);
  for (float x : d.features) w.f32(x);
  for (uint8_t c : d.contacts) w.u8(c);
  w.align();
  return w.take();
}

Result<void> add_match_database(PackWriter& writer, std::string name, const MatchDatabaseDesc& d) {
  for (const std::string* s : {&d.skeleton, &d.clip_set, &d.left_foot, &d.right_foot, &d.hip}) {
    if (auto ok = check_payload_string(*s, "pack writer: match database '" + name + "'"); !ok)
      return ok;
  }
  for (const MatchRange& r : d.ranges) {
    if (auto ok =
            check_payload_string(r.clip, "pack writer: match database '" + name + "': clip name");
        !ok)
      return ok;
  }
  if (auto db = MatchDatabase::create(d); !db)
    return make_error("pack writer: " + db.error().message);
  return writer.add_section(anima::matching::kSectionMatchDatabase,
                            anima::matching::kMatchDatabaseSectionVersion, std::move(name),
                            encode_match_database(d));
}

std::vector<int> default_match_clips(const CharacterModel& model) {
  std::vector<int> out;
  for (int r = 0; r < static_cast<int>(ClipRole::kCount); ++r) {
    const std::string_view role = role_name(static_cast<ClipRole>(r));
    const int c = model.clip_for(static_cast<ClipRole>(r));
    if (c >= 0 && (role == "idle" || role.starts_with("walk") || role.starts_with("run"))) out.push_back(c);
  }
  return out;
}

}  // namespace anima::bake::matching
