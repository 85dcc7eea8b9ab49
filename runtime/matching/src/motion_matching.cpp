// Motion matching as a MotionMethod (motion_matching.h).
#include "anima/matching/motion_matching.h"

#include <algorithm>
#include <cmath>

#include "anima/character/frame.h"
#include "anima/constraints/two_bone_ik.h"
#include "anima/core/pose.h"

namespace anima::matching {

Result<std::vector<int>> bind_database(const CharacterModel& model, const MatchDatabase& db) {
  const MatchDatabaseDesc& d = db.desc();
  std::vector<int> clips;
  for (const MatchRange& r : d.ranges) {
    const int c = model.find_clip(r.clip);
    if (c < 0) {
      return make_error("motion matching: character '" + model.name() + "' has no clip '" + r.clip +
                        "' (the database's range)");
    }
    const Clip& clip = model.clips()[static_cast<size_t>(c)];
    if (r.first_frame + r.count > clip.frame_count()) {
      return make_error("motion matching: the database's range of clip '" + r.clip +
                        "' ends at frame " + std::to_string(r.first_frame + r.count) +
                        " but the clip has " + std::to_string(clip.frame_count()) + " frames");
    }
    if (std::abs(clip.sample_rate() - d.sample_rate) > 1e-3f * d.sample_rate) {
      return make_error("motion matching: clip '" + r.clip + "' is sampled at " +
                        std::to_string(clip.sample_rate()) + " Hz, the database at " +
                        std::to_string(d.sample_rate) + " Hz");
    }
    if (r.looping != clip.looping()) {
      return make_error("motion matching: clip '" + r.clip + "' looping differs from the database");
    }
    clips.push_back(c);
  }
  const Skeleton& sk = model.skeleton();
  for (const std::string* j : {&d.left_foot, &d.right_foot, &d.hip}) {
    if (sk.find(*j) < 0) {
      return make_error("motion matching: skeleton of '" + model.name() + "' has no joint '" + *j +
                        "'");
    }
  }
  for (const std::string* j : {&d.left_foot, &d.right_foot}) {
    const int f = sk.find(*j);
    const int k = sk.parents()[static_cast<size_t>(f)];
    if (k <= 0 || sk.parents()[static_cast<size_t>(k)] < 0) {
      return make_error("motion matching: foot joint '" + *j +
                        "' needs a knee and a thigh above it");
    }
  }
  return clips;
}

MotionMatching::MotionMatching(const CharacterModel& model, const MatchDatabase& db,
                               std::vector<int> clips, const MatchingParams& params)
    : model_(&model), db_(&db), clips_(std::move(clips)), params_(params) {
  const int n = model.skeleton().joint_count();
  inert_.resize(n);
  scratch_.resize(static_cast<size_t>(n));
  scratch_prev_.resize(static_cast<size_t>(n));
  model_space_.resize(static_cast<size_t>(n));
  const Skeleton& sk = model.skeleton();
  const std::string* feet[2] = {&db.desc().left_foot, &db.desc().right_foot};
  for (int s = 0; s < 2; ++s) {
    foot_[s] = sk.find(*feet[s]);
    knee_[s] = sk.parents()[static_cast<size_t>(foot_[s])];
    thigh_[s] = sk.parents()[static_cast<size_t>(knee_[s])];
  }
  reset();
}

void MotionMatching::reset() {
  range_ = 0;
  time_ = 0.0f;
  entry_ = 0;
  started_ = false;
  search_timer_ = 0.0f;
  last_goal_ = {};
  sim_ = {};
  query_ = {};
  last_search_ = {};
  searches_ = 0;
  transitions_ = 0;
  lock_[0] = lock_[1] = {};
  inert_.reset();
}

int MotionMatching::entry_for(int range, float time) const {
  const MatchRange& r = db_->range(range);
  const Clip& clip = model_->clips()[static_cast<size_t>(clips_[static_cast<size_t>(range)])];
  int frame = static_cast<int>(std::lround(time * clip.sample_rate()));
  if (r.looping && clip.frame_count() > 1) frame %= clip.frame_count() - 1;
  const int i = std::clamp(frame - r.first_frame, 0, r.count - 1);
  return db_->range_start(range) + i;
}

void MotionMatching::build_query(const RootState& root, const TrajectoryGoal& goal) {
  const std::span<const float> pose = db_->features(entry_);
  std::copy(pose.begin(), pose.begin() + kTrajectoryFirst, query_.begin());
  const MatchDatabaseDesc& d = db_->desc();
  for (int h = 0; h < kTrajectorySamples; ++h) {
    const float t = d.horizons[static_cast<size_t>(h)];
    const glm::vec2 p =
        world_to_heading(root.yaw, predict_displacement(sim_, goal, params_.velocity_half_life, t));
    const TrajectoryState s =
        predict_state(sim_, goal, params_.velocity_half_life, params_.rotation_half_life, t);
    const float rel = s.yaw - root.yaw;
    query_[static_cast<size_t>(15 + 2 * h)] = p.x;
    query_[static_cast<size_t>(16 + 2 * h)] = p.y;
    query_[static_cast<size_t>(21 + 2 * h)] = std::sin(rel);
    query_[static_cast<size_t>(22 + 2 * h)] = std::cos(rel);
  }
  db_->normalize(query_, kTrajectoryFirst, kFeatureCount);
}

void MotionMatching::jump_to(int entry) {
  const int r = db_->range_of(entry);
  const MatchRange& m = db_->range(r);
  const Clip& clip = model_->clips()[static_cast<size_t>(clips_[static_cast<size_t>(r)])];
  const float rate = clip.sample_rate();
  range_ = r;
  time_ = static_cast<float>(m.first_frame + (entry - db_->range_start(r))) / rate;
  entry_ = entry;
  if (params_.inertialize) {
    clip_sample(clip, time_, scratch_);
    clip_sample(clip, time_ - 1.0f / rate, scratch_prev_);
    inert_.transition(scratch_, scratch_prev_, 1.0f / rate);
  } else {
    inert_.reset();
  }
  ++transitions_;
}

bool MotionMatching::advance(float dt, const Task& task, const RootState& root,
                             std::span<Transform> local_pose, RootDelta& delta) {
  if (local_pose.size() != scratch_.size() || clips_.empty()) return false;
  dt = std::clamp(std::isfinite(dt) ? dt : 0.0f, 0.0f, kMaxFrameStep);

  // The goal from the task: speed along the heading, or stand facing where the simulation faces.
  TrajectoryGoal goal{{0.0f, 0.0f}, started_ ? sim_.yaw : root.yaw};
  if (const HeadingTask* h = task.get<HeadingTask>();
      h && std::isfinite(h->heading) && std::isfinite(h->speed) && h->speed >= params_.idle_speed) {
    goal.yaw = wrap_angle(h->heading);
    goal.velocity = h->speed * glm::vec2(std::sin(goal.yaw), std::cos(goal.yaw));
  }
  bool force = false;
  if (!started_) {
    sim_ = {};
    sim_.yaw = root.yaw;
    started_ = true;
    force = true;
  } else if (std::abs(wrap_angle(goal.yaw - last_goal_.yaw)) > params_.sharp_turn ||
             std::abs(glm::length(goal.velocity) - glm::length(last_goal_.velocity)) >
                 params_.sharp_speed) {
    force = true;
  }
  last_goal_ = goal;

  // Search.
  const MatchRange& cur = db_->range(range_);
  const Clip* clip = &model_->clips()[static_cast<size_t>(clips_[static_cast<size_t>(range_)])];
  const int frame_now = static_cast<int>(std::lround(time_ * clip->sample_rate()));
  const bool ended = !cur.looping && frame_now >= cur.first_frame + cur.count - 1;
  entry_ = entry_for(range_, time_);
  search_timer_ -= dt;
  if (force || ended || search_timer_ <= 0.0f) {
    build_query(root, goal);
    last_search_ = db_->search(query_, params_.search_mode);
    ++searches_;
    search_timer_ = params_.search_interval;
    const int best = last_search_.entry;
    if (best >= 0) {
      const int br = db_->range_of(best);
      int gap = std::abs(best - entry_);
      if (cur.looping) gap = std::min(gap, cur.count - gap);
      const bool near = br == range_ && gap <= params_.keep_window && !ended;
      if (!near) {
        jump_to(best);
        clip = &model_->clips()[static_cast<size_t>(clips_[static_cast<size_t>(range_)])];
      }
    }
  }

  // Simulation step.
  sim_ = predict_state(sim_, goal, params_.velocity_half_life, params_.rotation_half_life, dt);

  // Play.
  float t1 = time_ + dt;
  if (!clip->looping()) t1 = std::min(t1, clip->duration());
  delta = clip_root_delta(*clip, time_, t1);
  time_ = clip->looping() && clip->duration() > 0.0f ? std::fmod(t1, clip->duration()) : t1;
  clip_sample(*clip, time_, local_pose);
  inert_.half_life = params_.inertialize_half_life;
  inert_.apply(dt, local_pose);
  entry_ = entry_for(range_, time_);

  // Facing adjustment towards the simulation.
  if (dt > 0.0f && params_.max_adjust > 0.0f) {
    const float residual = wrap_angle(sim_.yaw - (root.yaw + delta.yaw));
    const float gain = 1.0f - std::exp2(-dt / std::max(params_.adjust_half_life, 1e-3f));
    const float cap = params_.max_adjust * dt;
    delta.yaw += std::clamp(residual * gain, -cap, cap);
  }

  if (params_.foot_locking) {
    RootState after = root;
    after.position += heading_to_world(root.yaw, delta.translation);
    after.yaw = root.yaw + delta.yaw;
    apply_foot_locks(dt, after, local_pose);
  } else {
    lock_[0] = lock_[1] = {};
  }
  return true;
}

void MotionMatching::apply_foot_locks(float dt, const RootState& root, std::span<Transform> pose) {
  fk_transforms(model_->skeleton(), pose, model_space_);
  const uint8_t contacts = db_->contacts(entry_);
  for (int s = 0; s < 2; ++s) {
    FootLock& L = lock_[s];
    const bool contact = (contacts & (s == 0 ? kContactLeft : kContactRight)) != 0;
    const glm::vec3 animated = model_space_[static_cast<size_t>(foot_[s])].translation;
    auto to_world = [&](const glm::vec3& p) {
      const glm::vec2 w = root.position + heading_to_world(root.yaw, {p.x, p.z});
      return glm::vec3(w.x, p.y, w.y);
    };
    auto to_model = [&](const glm::vec3& p) {
      const glm::vec2 l = world_to_heading(root.yaw, glm::vec2(p.x, p.z) - root.position);
      return glm::vec3(l.x, p.y, l.y);
    };
    if (contact && !L.was_contact && !L.locked) {
      L.locked = true;
      L.position = to_world(animated + L.offset);
    }
    glm::vec3 target;
    if (L.locked) {
      target = to_model(L.position);
      if (!contact || glm::length(target - animated) > params_.unlock_radius) {
        L.locked = false;
        L.offset = target - animated;
        L.offset_velocity = glm::vec3(0.0f);
      }
    }
    if (!L.locked) {
      spring_decay(L.offset, L.offset_velocity, params_.unlock_half_life, dt);
      target = animated + L.offset;
    }
    L.was_contact = contact;
    if (glm::length(target - animated) < 1e-5f) continue;
    const size_t a = static_cast<size_t>(thigh_[s]), b = static_cast<size_t>(knee_[s]),
                 c = static_cast<size_t>(foot_[s]);
    // The leg reaches the target in its own bend plane (a straight leg only swings).
    constraints::TwoBoneIKInput in;
    in.start = model_space_[a];
    in.mid = model_space_[b];
    in.end = model_space_[c];
    in.target = target;
    const glm::vec3 bend = glm::cross(in.mid.translation - in.start.translation,
                                      in.end.translation - in.mid.translation);
    if (glm::dot(bend, bend) > 1e-10f) {
      in.mid_axis = glm::conjugate(in.mid.rotation) * glm::normalize(bend);
    } else {
      in.max_bend = 0.0f;
    }
    constraints::apply_two_bone_ik(constraints::solve_two_bone_ik(in), int(a), int(b), pose);
  }
}

MethodStatus MotionMatching::status() const {
  MethodStatus s;
  s.state = glm::length(last_goal_.velocity) > 0.0f ? "match" : "match idle";
  s.clip = clips_.empty() ? -1 : clips_[static_cast<size_t>(range_)];
  s.clip_time = time_;
  s.previous_clip = -1;
  s.blend = 1.0f;
  return s;
}

size_t MotionMatching::memory_bytes() const {
  const size_t n = scratch_.size();
  return sizeof(*this) + clips_.capacity() * sizeof(int) +
         (scratch_.capacity() + scratch_prev_.capacity() + model_space_.capacity()) *
             sizeof(Transform) +
         n * (4 * sizeof(glm::vec3) + 2 * sizeof(Transform));
}

Result<std::unique_ptr<MotionMatching>> make_motion_matching(const CharacterModel& model,
                                                             const MatchDatabase& db,
                                                             const MatchingParams& params) {
  auto clips = bind_database(model, db);
  if (!clips) return clips.error();
  return std::make_unique<MotionMatching>(model, db, std::move(*clips), params);
}

Result<std::unique_ptr<MatchingAsset>> MatchingAsset::from_pack(const Pack& pack,
                                                                std::string_view database_name) {
  auto db = read_match_database(pack, database_name);
  if (!db) return db.error();
  auto model = CharacterModel::from_pack(pack, db->desc().skeleton);
  if (!model) return model.error();
  auto asset = std::make_unique<MatchingAsset>();
  asset->model = std::move(*model);
  asset->database = std::move(*db);
  auto clips = bind_database(asset->model, asset->database);
  if (!clips) return clips.error();
  asset->clips = std::move(*clips);
  return asset;
}

std::unique_ptr<MotionMatching> MatchingAsset::make_method(const MatchingParams& params) const {
  return std::make_unique<MotionMatching>(model, database, clips, params);
}

}  // namespace anima::matching
