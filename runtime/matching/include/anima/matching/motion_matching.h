// Motion matching (Clavet 2016; Holden's open implementation, 2021) as a MotionMethod.
//
// Each frame the method plays one database clip forward. Every `search_interval` seconds, or at
// once when the input changes sharply (the heading by more than `sharp_turn`, the speed by more
// than `sharp_speed`) or the playing range ends, it builds a query — the pose part (foot
// positions and velocities, hip velocity) from the entry playing now, the trajectory part from
// the spring prediction of the HeadingTask at the database's three horizons — and searches the
// database. When the best entry is not the one already playing (within `keep_window` frames of
// it), playback jumps there and the jump is inertialized (anima/character/inertialize.h). The
// character's facing is pulled towards the simulated one with `adjust_half_life` (bounded by
// `max_adjust`), so the heading converges even where no clip turns by exactly the right amount.
// Foot locking: while the database marks a foot in contact, the foot is held where the contact
// began by two-bone IK on its leg (released beyond `unlock_radius`), and the lock's offset decays
// with `unlock_half_life` when it ends.
//
// Reads HeadingTask {heading, speed}; no task or a speed below idle_speed stands still (the
// search then asks for zero velocity). Allocation-free and deterministic per advance; the model
// and database are shared read-only between characters and must outlive the method.
#pragma once

#include <memory>
#include <vector>

#include "anima/character/character_model.h"
#include "anima/character/inertialize.h"
#include "anima/character/method.h"
#include "anima/core/pack.h"
#include "anima/matching/database.h"
#include "anima/matching/trajectory.h"

namespace anima::matching {

struct MatchingParams {
  float search_interval = 0.1f;        // s between searches
  float sharp_turn = 0.5f;             // rad of heading input change that searches at once
  float sharp_speed = 0.75f;           // m/s of speed input change that searches at once
  float velocity_half_life = 0.27f;    // s, trajectory velocity spring
  float rotation_half_life = 0.27f;    // s, trajectory facing spring
  float idle_speed = 0.2f;             // m/s, below this the goal velocity is zero
  int keep_window = 3;                 // frames: a best entry this close to the playing one is kept
  bool inertialize = true;             // false: transitions cut (for comparison)
  float inertialize_half_life = 0.1f;  // s
  float adjust_half_life = 0.2f;       // s, facing pulled towards the simulated facing
  float max_adjust = 1.5f;             // rad/s, at most this much extra turn
  bool foot_locking = true;
  float unlock_radius = 0.2f;     // m, a locked foot further than this from its animation lets go
  float unlock_half_life = 0.1f;  // s, the lock offset's decay after release
  SearchMode search_mode = SearchMode::kAccelerated;
};

// Check that `db` belongs to `model`: its clips exist with enough frames, its joints exist, the
// rates agree. Returns the clip index per range, or the error.
Result<std::vector<int>> bind_database(const CharacterModel& model, const MatchDatabase& db);

class MotionMatching final : public MotionMethod {
 public:
  // Use make_motion_matching (which binds and checks first).
  MotionMatching(const CharacterModel& model, const MatchDatabase& db, std::vector<int> clips,
                 const MatchingParams& params);

  const char* name() const override { return "motion matching"; }
  void reset() override;
  bool advance(float dt, const Task& task, const RootState& root, std::span<Transform> local_pose,
               RootDelta& delta) override;
  MethodStatus status() const override;

  MatchingParams& params() { return params_; }
  const MatchingParams& params() const { return params_; }
  int current_entry() const { return entry_; }
  int searches() const { return searches_; }
  int transitions() const { return transitions_; }
  const SearchResult& last_search() const { return last_search_; }
  // The query of the last search (normalised), for tests and tools.
  const Features& last_query() const { return query_; }
  const TrajectoryState& trajectory() const { return sim_; }
  bool foot_locked(int side) const { return lock_[side & 1].locked; }
  // Bytes this character holds (buffers, state).
  size_t memory_bytes() const;

 private:
  struct FootLock {
    bool locked = false;
    glm::vec3 position{0.0f};                       // world, where the lock holds the foot
    glm::vec3 offset{0.0f}, offset_velocity{0.0f};  // decaying after release (model space)
    bool was_contact = false;
  };
  void build_query(const RootState& root, const TrajectoryGoal& goal);
  void jump_to(int entry);
  int entry_for(int range, float time) const;
  void apply_foot_locks(float dt, const RootState& root_after, std::span<Transform> pose);

  const CharacterModel* model_;
  const MatchDatabase* db_;
  std::vector<int> clips_;  // clip index per range
  MatchingParams params_;
  Inertializer inert_;
  std::vector<Transform> scratch_, scratch_prev_;
  std::vector<Transform> model_space_;
  int foot_[2]{}, knee_[2]{}, thigh_[2]{};

  int range_ = 0;
  float time_ = 0.0f;
  int entry_ = 0;
  bool started_ = false;
  float search_timer_ = 0.0f;
  TrajectoryGoal last_goal_{};
  TrajectoryState sim_{};
  Features query_{};
  SearchResult last_search_{};
  int searches_ = 0;
  int transitions_ = 0;
  FootLock lock_[2];
};

Result<std::unique_ptr<MotionMatching>> make_motion_matching(const CharacterModel& model,
                                                             const MatchDatabase& db,
                                                             const MatchingParams& params = {});

// What a host needs to run motion matching from one pack: the character model and its database
// (the first SKEL/CLIP/ROLE and the first MTCH section, or the named ones). Keep it alive (and in
// place: methods point into it) while characters use it.
struct MatchingAsset {
  CharacterModel model;
  MatchDatabase database;
  std::vector<int> clips;  // range -> clip
  static Result<std::unique_ptr<MatchingAsset>> from_pack(const Pack& pack,
                                                          std::string_view database_name = {});
  std::unique_ptr<MotionMatching> make_method(const MatchingParams& params = {}) const;
};

}  // namespace anima::matching
