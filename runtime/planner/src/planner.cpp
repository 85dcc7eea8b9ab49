// The planner core (Kalisiak 1999, Fig. 4.15): FSM effects, best-of-N stochastic descent on the
// distance map at the centre of mass, random walks, backtracking to random-walk poses with the
// state restored, blind walks; grasp-aware neighbours; the seven comfort heuristics and posture
// correction; the locomotion FSM; restepping, turn-around, milestones; the two smoothing passes.
#include <chrono>
#include <cmath>
#include <ctime>
#include <unordered_map>
#include <cstdio>

#include "figure_internal.h"

namespace anima::planner {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kWalking: return "walking";
    case Mode::kClimbing: return "climbing";
    case Mode::kSwinging: return "swinging";
    case Mode::kCrawling: return "crawling";
  }
  return "?";
}

const char* grasp_type_name(GraspType t) {
  switch (t) {
    case GraspType::kPendent: return "pendent";
    case GraspType::kLoad: return "load";
    case GraspType::kHybrid: return "hybrid";
  }
  return "?";
}

namespace {

constexpr float kMaxReachUnits = 4.3f;  // thesis: largest hand-foot distance

using Clock = std::chrono::steady_clock;

enum TypeMask : uint8_t { kPend = 1, kLoadM = 2, kHyb = 4 };
uint8_t mask_of(GraspType t) {
  return t == GraspType::kPendent ? kPend : (t == GraspType::kLoad ? kLoadM : kHyb);
}

struct Rng {
  uint64_t s;
  explicit Rng(uint32_t seed) : s(0x9E3779B97F4A7C15ull ^ (uint64_t(seed) * 0xD1B54A32D192ED03ull)) {
    if (!s) s = 1;
    for (int i = 0; i < 4; ++i) next();
  }
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  int below(int n) { return int((next() >> 33) % uint64_t(n)); }
  int tri() { return below(3) - 1; }  // -1, 0, +1 with probability 1/3 each
};

float angle_diff(float a, float b) { return wrap_angle(a - b); }

class Planner {
 public:
  Planner(const Scenario& s, const Params& p, const PlanControl& c)
      : sc_(s), P_(p), ctl_(c), m_(thesis_figure(p.figure_scale)), rng_(p.seed) {}

  Result<Plan> run();

  // Shared with validate().
  Result<PlanState> setup();

 private:
  // --- evaluation -----------------------------------------------------------------------------
  bool collides(const PlanState& st, const Points& pts) const;
  // Start modes climbing and crawling: `limb` takes the nearest grasp point of `types` it reaches.
  bool start_contact(PlanState& st, int limb, uint8_t types);
  float potential(const Points& pts) const { return w_.potential(figure_com(m_, pts)); }
  float discomfort(const PlanState& st, uint8_t set) const { return planner::discomfort(m_, st, set); }
  void compute_steps(int root);
  bool neighbour(const PlanState& cur, PlanState& out);
  bool reach(const PlanState& st, int limb, int g, Pose& out, bool chain = false) const;
  float grasp_dist(int g) const { return gdist_[size_t(g)]; }
  glm::vec2 gpos(int g) const { return grasps_[size_t(g)].at; }
  void set_root(PlanState& st, Mode m) const;
  bool goal_reached(const PlanState& st) const;
  bool out_of_time();

  // --- FSM ------------------------------------------------------------------------------------
  struct Cand {
    int g;
    Pose pose;
    bool chain = false;  // reached through the full-chain IK: the body moves too
  };
  template <class Filter>
  std::vector<Cand> candidates(const PlanState& st, int limb, uint8_t types, Filter f);
  // Grasp surfaces (beyond the thesis): the indices of the points the surfaces of `types` offer
  // `limb` within `radius` of its base (surface_offers), interned into grasps_, not held by a limb.
  void surface_grasps(const PlanState& st, int limb, uint8_t types, float radius, std::vector<int>& out);
  int intern(int surface, int key);
  // Drops the interned surface points no state of path_ holds (renumbering the rest).
  void compact_surface_grasps();
  // Grasps of `types` for limb `free` nearer the goal than its sibling `held`'s grasp and more
  // than min_limb_sep from it: the next step of a gait.
  std::vector<Cand> step_candidates(const PlanState& st, int free, int held, uint8_t types);
  // Steps `free` to the first of `cands` after which (made comfortable for `mode`) the COM lies
  // between points pa and pb in x, then releases `held`; false when none balances.
  bool balanced_step(std::vector<PlanState>& seg, const PlanState& st, const std::vector<Cand>& cands,
                     int free, int held, Mode mode, int pa, int pb);
  void attach(std::vector<PlanState>& seg, PlanState& st, int limb, const Cand& c);
  // The stall transitions between walking and swinging: the first of limbs a, b with a candidate
  // of `types` grasps it and becomes the root, limbs ra, rb let go, the figure enters `mode`.
  bool stall_switch(std::vector<PlanState>& seg, const PlanState& st, int a, int b, uint8_t types,
                    int ra, int rb, Mode mode);
  void detach(PlanState& st, int limb, Mode m) const;
  void get_comfy(std::vector<PlanState>& seg, PlanState& st, uint8_t set);
  void discomf_descent(std::vector<PlanState>& seg, PlanState& st, uint8_t set, float& d);
  bool consult_fsm(std::vector<PlanState>& seg);
  bool walking_edges(std::vector<PlanState>& seg, PlanState st);
  bool climbing_edges(std::vector<PlanState>& seg, PlanState st);
  bool swinging_edges(std::vector<PlanState>& seg, PlanState st);
  bool crawling_edges(std::vector<PlanState>& seg, PlanState st);
  bool stalled() const { return since_best_ >= P_.stall_iterations; }
  bool settled(const PlanState& st) const;
  int grasping(const PlanState& st, int limb) const { return st.grasp[size_t(limb)]; }
  bool low_ceiling_ahead(const PlanState& st, const Points& pts) const;
  // --- canned sequences -----------------------------------------------------------------------
  struct Key {  // one key pose of a canned sequence (see "canned sequences" below)
    float px, py, lean, neck, shoulder, elbow, hip, knee;
    uint8_t release = 0, soft = 0;  // bits 1 << Limb
  };
  bool key_pose(const PlanState& st, const Key& k, glm::vec2 anchor, float shift, PlanState& out) const;
  bool blend(const PlanState& a, const PlanState& b, std::vector<PlanState>& out) const;
  bool play(std::vector<PlanState>& seg, PlanState& st, const Key* keys, int n, glm::vec2 anchor);
  bool canned_crouch(std::vector<PlanState>& seg, PlanState st);
  bool hand_down_ahead(std::vector<PlanState>& seg, PlanState& t, float from_x);
  bool canned_stand(std::vector<PlanState>& seg, PlanState st);
  bool canned_mantle(std::vector<PlanState>& seg, PlanState st, int top_foot);
  bool room_to_stand(const Points& pts) const;

  // --- search ---------------------------------------------------------------------------------
  bool solve_to(glm::vec2 goal);
  bool turn_around();
  void restep();
  std::vector<PlanState> random_walk(const PlanState& from, int len, float stop_below, bool blind);
  void backtrack();
  void append(const std::vector<PlanState>& seg);
  void append(const PlanState& st);

  // --- smoothing ------------------------------------------------------------------------------
  bool interpolate(const PlanState& a, const PlanState& b, int max_steps,
                   std::vector<PlanState>& out);
  void smooth_whole_body();
  void smooth_limbs();

  const Scenario& sc_;
  Params P_;
  const PlanControl& ctl_;
  FigureModel m_;
  WorldMap w_;
  Rng rng_;
  std::vector<GraspPoint> grasps_;
  std::vector<float> gdist_;
  size_t point_count_ = 0;  // grasps_[0, point_count_): the scenario's points; after: interned surface points
  std::vector<GraspSurface> surfaces_;
  std::unordered_map<uint64_t, int> interned_;  // (surface << 32 | key) -> grasp index
  std::vector<int> keys_, offered_;            // scratch
  std::array<float, kDof> step_{};
  int step_root_ = -2;
  std::array<std::array<float, kPointCount>, kPointCount> tree_dist_{};
  std::vector<PlanState> path_;
  size_t problem_start_ = 0;  // backtracking never goes before this pose (milestones)
  glm::vec2 goal_{0.0f};
  float best_p_ = 0;
  int since_best_ = 0;
  int last_turn_ = -1000000;
  float crawl_start_x_ = 0;
  Clock::time_point t0_;
  std::clock_t c0_ = 0;
  double correction_s_ = 0;
  mutable int reach_failures_ = 0;  // counted in candidates() (const)
  bool stop_ = false;
  std::string stop_reason_;
  PlanStats stats_;
  float progress_base_ = 0, progress_span_ = 1;
};

// ---------------------------------------------------------------------------------------------

Result<PlanState> Planner::setup() {
  if (auto r = validate_geometry(sc_); !r) return r.error();
  if (!(P_.cell > 0.005f) || !(P_.cell < 2.0f)) return make_error("params: cell must be in (0.005, 2) m");
  if (!(P_.figure_scale > 0.01f) || !(P_.figure_scale < 10.0f))
    return make_error("params: figure_scale must be in (0.01, 10)");
  if ((sc_.bounds.z - sc_.bounds.x) * (sc_.bounds.w - sc_.bounds.y) / (P_.cell * P_.cell) > 2e7f)
    return make_error("params: the bitmap would exceed 20 million cells");
  w_.build(sc_, P_.cell);
  if (!(P_.surface_spacing >= 0.01f) || !(P_.surface_spacing <= 10.0f))
    return make_error("params: surface_spacing must be in [0.01, 10] m");
  surfaces_ = scenario_surfaces(sc_);
  grasps_ = sc_.grasps.empty() && surfaces_.empty() ? generate_grasps(sc_, P_.grasp_spacing) : sc_.grasps;
  gdist_.assign(grasps_.size(), 0.0f);
  // Tree distances between the figure's points (upper bounds on how far a joint moves a point).
  for (auto& row : tree_dist_) row.fill(1e9f);
  for (int i = 0; i < kPointCount; ++i) tree_dist_[size_t(i)][size_t(i)] = 0;
  for (int l = 0; l < kLinkCount; ++l) {
    const auto e = link_points()[size_t(l)];
    tree_dist_[size_t(e[0])][size_t(e[1])] = tree_dist_[size_t(e[1])][size_t(e[0])] = m_.length[size_t(l)];
  }
  for (int k = 0; k < kPointCount; ++k)
    for (int i = 0; i < kPointCount; ++i)
      for (int j = 0; j < kPointCount; ++j)
        tree_dist_[size_t(i)][size_t(j)] = std::min(tree_dist_[size_t(i)][size_t(j)],
                                                    tree_dist_[size_t(i)][size_t(k)] + tree_dist_[size_t(k)][size_t(j)]);

  PlanState st;
  st.mode = sc_.start_mode;
  const bool hang = st.mode == Mode::kSwinging;
  st.pose = hang ? hanging_pose(m_, sc_.start, sc_.start_facing) : standing_pose(m_, sc_.start, sc_.start_facing);
  // The start contact: the nearest fitting grasp point within 1.5 cells, else one added there.
  int best = -1;
  float bd = 1.5f * P_.cell;
  for (size_t g = 0; g < grasps_.size(); ++g) {
    const uint8_t t = mask_of(grasps_[g].type);
    if (!(t & (hang ? (kPend | kHyb) : (kLoadM | kHyb)))) continue;
    const float d = glm::length(grasps_[g].at - sc_.start);
    if (d <= bd) bd = d, best = int(g);
  }
  point_count_ = grasps_.size();
  for (size_t k = 0; k < surfaces_.size(); ++k) {  // or the nearest fitting surface point
    const GraspSurface& g = surfaces_[k];
    if (!(mask_of(g.type) & (hang ? (kPend | kHyb) : (kLoadM | kHyb)))) continue;
    const int key = nearest_key(g, sc_.start);
    const glm::vec2 p = surface_point(g, key);
    if (glm::length(p - sc_.start) <= bd) bd = glm::length(p - sc_.start), best = intern(int(k), key);
  }
  if (best < 0) {
    grasps_.push_back({sc_.start, hang ? GraspType::kPendent : GraspType::kLoad});
    gdist_.push_back(0.0f);
    best = int(grasps_.size()) - 1;
    point_count_ = grasps_.size();  // nothing interned yet
  }
  const int limb = hang ? kHandA : kFootA;
  st.grasp[size_t(limb)] = int16_t(best);
  st.root = int8_t(limb);
  {
    RootFrame rf = root_frame(m_, st.pose, limb);
    rf.point = gpos(best);
    from_root_frame(m_, st.pose, limb, rf);
  }
  if (st.mode == Mode::kClimbing || st.mode == Mode::kCrawling) {
    // Start key poses (thesis units, degrees, as the canned keys): climbing stands back from the
    // wall with a hand reaching up; crawling kneels with the trunk forward. The other contacts
    // are the grasp points nearest each limb's tip that 2-link IK reaches without collision.
    static const Key climb{-0.7f, 1.30f, -5, 0, 350, 20, 20, -30};
    static const Key crawl{0.4f, 0.72f, 80, 0, 305, 30, 0, 0};
    const bool climbing = st.mode == Mode::kClimbing;
    PlanState k;
    if (!key_pose(st, climbing ? climb : crawl, gpos(best), 0.0f, k)) {
      return make_error(std::string("the start pose (") + mode_name(st.mode) + ") collides with an obstacle");
    }
    st = k;
    const int more[2][2] = {{kHandA, -1}, {kHandA, kFootB}};
    for (int l : more[climbing ? 0 : 1]) {
      if (l < 0) break;
      if (!start_contact(st, l, is_hand(l) ? (climbing ? kPend | kHyb | kLoadM : kLoadM) : kLoadM)) {
        if (l == kFootB && start_contact(st, kHandB, kLoadM)) continue;
        return make_error(std::string("start mode '") + mode_name(st.mode) + "': no grasp point within reach of " +
                          (is_hand(l) ? "a hand" : "the other foot"));
      }
    }
  }
  const Points pts = figure_points(m_, st.pose);
  if (collides(st, pts)) {
    return make_error(std::string("the start pose (") + (hang ? "hanging" : "standing") +
                      ") collides with an obstacle");
  }
  const glm::vec2 com = figure_com(m_, pts);
  std::vector<glm::vec2> goals = sc_.milestones;
  goals.push_back(sc_.goal);
  glm::vec2 from = com;
  for (size_t i = 0; i < goals.size(); ++i) {
    if (!w_.build_distance(goals[i])) {
      return make_error(i + 1 == goals.size() ? "goal lies in an occupied cell"
                                              : "milestone " + std::to_string(i) + " lies in an occupied cell");
    }
    if (w_.potential(from) >= WorldMap::kFar) {
      return make_error(i + 1 == goals.size()
                            ? "goal unreachable by the distance map from the start"
                            : "milestone " + std::to_string(i) + " unreachable by the distance map");
    }
    from = goals[i];
  }
  return st;
}

bool Planner::start_contact(PlanState& st, int limb, uint8_t types) {
  const glm::vec2 tip = figure_points(m_, st.pose)[size_t(limb_tip(limb))];
  std::vector<std::pair<float, int>> order;
  for (size_t g = 0; g < point_count_; ++g) {
    bool taken = false;
    for (int l = 0; l < kLimbCount; ++l) taken |= st.grasp[size_t(l)] == int(g);
    if (!taken && (mask_of(grasps_[g].type) & types)) order.push_back({glm::length(grasps_[g].at - tip), int(g)});
  }
  surface_grasps(st, limb, types, m_.length[size_t(proximal_link(limb))] + m_.length[size_t(distal_link(limb))],
                 offered_);
  for (int g : offered_) order.push_back({glm::length(gpos(g) - tip), g});
  std::sort(order.begin(), order.end());
  for (const auto& [d, g] : order) {
    Pose p;
    if (reach(st, limb, g, p)) {
      st.pose = p;
      st.grasp[size_t(limb)] = int16_t(g);
      return true;
    }
  }
  return false;
}

bool Planner::collides(const PlanState& st, const Points& pts) const {
  glm::vec2 held[kLimbCount];
  int n_held = 0;
  for (int l = 0; l < kLimbCount; ++l) {
    if (st.grasp[size_t(l)] >= 0) held[n_held++] = gpos(st.grasp[size_t(l)]);
  }
  return figure_collides(w_, pts, held, n_held);
}

void Planner::compute_steps(int root) {
  if (root == step_root_) return;
  step_root_ = root;
  const float delta = P_.step_cells * w_.cell();
  const int rp = root < 0 ? int(kPelvis) : limb_tip(root);
  step_[0] = step_[1] = delta;
  float far = 0;
  for (int i = 0; i < kPointCount; ++i) far = std::max(far, tree_dist_[size_t(rp)][size_t(i)]);
  step_[2] = delta / far;
  // Joint j at point J between link a and link b: b's side is the distal part (head, or the limb
  // from that joint on). The moved side is b's unless the root lies on it.
  struct J {
    int point;
    std::vector<int> bside;  // points of b's side
  };
  const J joints[kJointCount] = {
      {kNeckPt, {kHeadTop}},
      {kNeckPt, {kElbowAPt, kHandAPt}},
      {kNeckPt, {kElbowBPt, kHandBPt}},
      {kElbowAPt, {kHandAPt}},
      {kElbowBPt, {kHandBPt}},
      {kPelvis, {kKneeAPt, kFootAPt}},
      {kPelvis, {kKneeBPt, kFootBPt}},
      {kKneeAPt, {kFootAPt}},
      {kKneeBPt, {kFootBPt}},
  };
  for (int j = 0; j < kJointCount; ++j) {
    const J& jt = joints[j];
    const bool root_on_b = std::find(jt.bside.begin(), jt.bside.end(), rp) != jt.bside.end();
    float reach = 0;
    for (int i = 0; i < kPointCount; ++i) {
      const bool on_b = std::find(jt.bside.begin(), jt.bside.end(), i) != jt.bside.end();
      if (on_b != root_on_b) reach = std::max(reach, tree_dist_[size_t(jt.point)][size_t(i)]);
    }
    step_[size_t(3 + j)] = reach > 0 ? delta / reach : 0.0f;
  }
}

bool Planner::neighbour(const PlanState& cur, PlanState& out) {
  compute_steps(cur.root);
  const RootFrame rf = root_frame(m_, cur.pose, cur.root);
  for (int t = 0; t < P_.neighbour_retries; ++t) {
    out = cur;
    out.from_walk = false;
    Pose& p = out.pose;
    for (int j = 0; j < kJointCount; ++j) {
      const int d = rng_.tri();
      if (d) p.q[size_t(3 + j)] = std::clamp(p.q[size_t(3 + j)] + float(d) * step_[size_t(3 + j)],
                                              m_.min[size_t(j)], m_.max[size_t(j)]);
    }
    RootFrame r2 = rf;
    r2.angle = wrap_angle(r2.angle + float(rng_.tri()) * step_[2]);
    if (cur.root < 0) {  // no grasp: the pelvis translates too
      r2.point.x += float(rng_.tri()) * step_[0];
      r2.point.y += float(rng_.tri()) * step_[1];
    }
    from_root_frame(m_, p, cur.root, r2);
    bool ok = true;
    for (int l = 0; l < kLimbCount && ok; ++l) {
      const int g = cur.grasp[size_t(l)];
      if (g < 0 || l == cur.root) continue;
      ok = solve_limb_ik(m_, p, l, gpos(g));
    }
    ++stats_.evaluations;
    if (!ok) continue;
    if (collides(out, figure_points(m_, p))) continue;
    return true;
  }
  out = cur;
  return false;
}

bool Planner::reach(const PlanState& st, int limb, int g, Pose& out, bool chain) const {
  out = st.pose;
  if (chain) {
    std::array<glm::vec2, kLimbCount> at{};
    for (int l = 0; l < kLimbCount; ++l) at[size_t(l)] = st.grasp[size_t(l)] >= 0 ? gpos(st.grasp[size_t(l)]) : glm::vec2(0.0f);
    if (!solve_chain_ik(m_, out, st.root, limb, gpos(g), st.grasp, at.data(), P_.full_ik_iterations,
                        P_.full_ik_damping)) {
      return false;
    }
  } else if (!solve_limb_ik(m_, out, limb, gpos(g))) {
    return false;
  }
  PlanState t = st;
  t.pose = out;
  t.grasp[size_t(limb)] = int16_t(g);
  return !collides(t, figure_points(m_, out));
}

void Planner::set_root(PlanState& st, Mode m) const {
  if (st.root >= 0 && st.grasp[size_t(st.root)] >= 0) return;
  const int feet_first[4] = {kFootA, kFootB, kHandA, kHandB};
  const int hands_first[4] = {kHandA, kHandB, kFootA, kFootB};
  const int* order = m == Mode::kSwinging ? hands_first : feet_first;
  for (int i = 0; i < 4; ++i) {
    if (st.grasp[size_t(order[i])] >= 0) {
      st.root = int8_t(order[i]);
      return;
    }
  }
  st.root = -1;
}

bool Planner::goal_reached(const PlanState& st) const {
  const glm::vec2 c = figure_com(m_, figure_points(m_, st.pose));
  return glm::length(c - goal_) <= (goal_ == sc_.goal ? sc_.goal_radius : std::max(sc_.goal_radius, 0.15f));
}

bool Planner::out_of_time() {
  if (stop_) return true;
  if (ctl_.cancel && ctl_.cancel->load(std::memory_order_relaxed)) {
    stop_ = true, stop_reason_ = "cancelled";
  } else if ((P_.budget_cpu ? double(std::clock() - c0_) / CLOCKS_PER_SEC
                             : std::chrono::duration<double>(Clock::now() - t0_).count()) > P_.budget_seconds) {
    stop_ = true, stop_reason_ = "time budget";
  }
  return stop_;
}

// --- posture correction ---------------------------------------------------------------------

void Planner::discomf_descent(std::vector<PlanState>& seg, PlanState& st, uint8_t set, float& d) {
  PlanState n;
  for (int step = 0; step < P_.max_correction_steps && d >= P_.comfort_threshold; ++step) {
    bool improved = false;
    for (int k = 0; k < P_.max_samples; ++k) {
      if (!neighbour(st, n)) continue;
      const float dn = discomfort(n, set);
      if (dn < d) {
        st = n, d = dn, improved = true;
        seg.push_back(st);
        break;
      }
    }
    if (!improved) break;
  }
}

void Planner::get_comfy(std::vector<PlanState>& seg, PlanState& st, uint8_t set) {
  const Clock::time_point t = Clock::now();
  float d = discomfort(st, set);
  discomf_descent(seg, st, set, d);
  for (int round = 0; round < 4 && d >= P_.comfort_threshold; ++round) {
    bool better = false;
    for (int a = 0; a < P_.max_attempts && !better; ++a) {
      std::vector<PlanState> trial;
      PlanState cur = st, n;
      for (int i = 0; i < P_.max_len; ++i) {
        if (neighbour(cur, n)) cur = n, trial.push_back(cur);
      }
      float dt = discomfort(cur, set);
      discomf_descent(trial, cur, set, dt);
      if (dt < d) {
        seg.insert(seg.end(), trial.begin(), trial.end());
        st = cur, d = dt, better = true;
      }
    }
    if (!better) break;
  }
  correction_s_ += std::chrono::duration<double>(Clock::now() - t).count();
}

// --- FSM helpers ----------------------------------------------------------------------------

template <class Filter>
std::vector<Planner::Cand> Planner::candidates(const PlanState& st, int limb, uint8_t types,
                                               Filter f) {
  std::vector<Cand> out;
  const Points pts = figure_points(m_, st.pose);
  const glm::vec2 base = pts[size_t(limb_base(limb))];
  const float r = m_.length[size_t(proximal_link(limb))] + m_.length[size_t(distal_link(limb))];
  // Within the 2-link reach (the thesis) and, for the full-chain IK, up to full_ik_margin beyond.
  std::vector<std::pair<float, int>> order, beyond;
  for (size_t g = 0; g < point_count_; ++g) {
    if (!(mask_of(grasps_[g].type) & types)) continue;
    const float d = glm::length(grasps_[g].at - base);
    if (d > r + P_.full_ik_margin) continue;
    bool taken = false;
    for (int l = 0; l < kLimbCount; ++l) taken |= st.grasp[size_t(l)] == int(g);
    if (taken || !f(int(g))) continue;
    (d <= r ? order : beyond).push_back({gdist_[g], int(g)});
  }
  if (!surfaces_.empty()) {
    surface_grasps(st, limb, types, r + P_.full_ik_margin, offered_);
    for (int g : offered_) {
      if (f(g)) (glm::length(gpos(g) - base) <= r ? order : beyond).push_back({gdist_[size_t(g)], g});
    }
  }
  std::sort(order.begin(), order.end());
  for (const auto& [dist, g] : order) {
    Cand c{g, {}};
    if (reach(st, limb, g, c.pose)) out.push_back(c);
    if (int(out.size()) >= P_.max_step_candidates) break;
  }
  if (out.empty() && P_.full_ik && st.root >= 0 && st.root != limb) {
    // Full-chain IK: the pelvis and trunk move, nearest the goal first.
    order.insert(order.end(), beyond.begin(), beyond.end());
    std::sort(order.begin(), order.end());
    for (const auto& [dist, g] : order) {
      Cand c{g, {}, true};
      if (reach(st, limb, g, c.pose, true)) out.push_back(c);
      if (int(out.size()) >= P_.max_step_candidates) break;
    }
  }
  // A reach failure: grasps lay near (within the margin) but none could be reached.
  if (out.empty() && !(order.empty() && beyond.empty())) ++reach_failures_;
  return out;
}

std::vector<Planner::Cand> Planner::step_candidates(const PlanState& st, int free, int held,
                                                   uint8_t types) {
  const glm::vec2 at = gpos(st.grasp[size_t(held)]);
  const float d = grasp_dist(st.grasp[size_t(held)]);
  return candidates(st, free, types, [&](int g) {
    return grasp_dist(g) < d && glm::length(gpos(g) - at) > P_.min_limb_sep;
  });
}

void Planner::surface_grasps(const PlanState& st, int limb, uint8_t types, float radius, std::vector<int>& out) {
  out.clear();
  const Points pts = figure_points(m_, st.pose);
  const glm::vec2 base = pts[size_t(limb_base(limb))], tip = pts[size_t(limb_tip(limb))];
  for (size_t k = 0; k < surfaces_.size(); ++k) {
    if (!(mask_of(surfaces_[k].type) & types)) continue;
    // Shrunk by 1 mm so that the interval's ends stay within the 2-link IK's reach.
    surface_offers(surfaces_[k], base, radius - 0.001f, tip, P_.surface_spacing, keys_);
    for (int key : keys_) {
      const int g = intern(int(k), key);
      bool taken = g < 0;
      for (int l = 0; l < kLimbCount; ++l) taken |= st.grasp[size_t(l)] == g;
      if (!taken) out.push_back(g);
    }
  }
}

int Planner::intern(int surface, int key) {
  const uint64_t id = uint64_t(uint32_t(surface)) << 32 | uint32_t(key);
  if (auto it = interned_.find(id); it != interned_.end()) return it->second;
  if (grasps_.size() >= size_t(INT16_MAX)) return -1;  // PlanState stores int16_t indices
  const glm::vec2 p = surface_point(surfaces_[size_t(surface)], key);
  grasps_.push_back({p, surfaces_[size_t(surface)].type});
  gdist_.push_back(w_.cell_distance(p));
  interned_.emplace(id, int(grasps_.size()) - 1);
  return int(grasps_.size()) - 1;
}

void Planner::compact_surface_grasps() {
  if (grasps_.size() == point_count_) return;
  std::vector<int> remap(grasps_.size(), -1);
  for (size_t g = 0; g < point_count_; ++g) remap[g] = int(g);
  std::vector<GraspPoint> kept(grasps_.begin(), grasps_.begin() + std::ptrdiff_t(point_count_));
  for (PlanState& st : path_) {
    for (int16_t& g : st.grasp) {
      if (g < 0) continue;
      if (remap[size_t(g)] < 0) {
        remap[size_t(g)] = int(kept.size());
        kept.push_back(grasps_[size_t(g)]);
      }
      g = int16_t(remap[size_t(g)]);
    }
  }
  grasps_ = std::move(kept);
}

bool Planner::balanced_step(std::vector<PlanState>& seg, const PlanState& st,
                            const std::vector<Cand>& cands, int free, int held, Mode mode, int pa,
                            int pb) {
  for (const Cand& c : cands) {
    std::vector<PlanState> trial;
    PlanState t = st;
    attach(trial, t, free, c);
    get_comfy(trial, t, mode_heuristics(mode));
    const Points tp = figure_points(m_, t.pose);
    const float cx = figure_com(m_, tp).x;
    if (cx >= std::min(tp[size_t(pa)].x, tp[size_t(pb)].x) && cx <= std::max(tp[size_t(pa)].x, tp[size_t(pb)].x)) {
      detach(t, held, mode);
      trial.push_back(t);
      seg = std::move(trial);
      ++stats_.regrasps;
      return true;
    }
  }
  return false;
}

// The limb travels to its new grasp along an arc (IK per frame, the rest of the body still), then
// holds it.
void Planner::attach(std::vector<PlanState>& seg, PlanState& st, int limb, const Cand& c) {
  const glm::vec2 from = figure_points(m_, st.pose)[size_t(limb_tip(limb))];
  const glm::vec2 to = gpos(c.g);
  const float lift = grasps_[size_t(c.g)].type == GraspType::kPendent ? -P_.step_clearance : P_.step_clearance;
  const int n = std::max(1, int(std::ceil(glm::length(to - from) / (P_.step_cells * w_.cell()))));
  for (int i = 1; i < n; ++i) {
    const float t = float(i) / float(n);
    PlanState mid = st;
    mid.from_walk = false;
    const glm::vec2 target = from + (to - from) * t + glm::vec2(0.0f, lift * 4 * t * (1 - t));
    if (c.chain) {  // the body moves too: root-frame blend towards the chain IK's pose
      const RootFrame ra = root_frame(m_, st.pose, st.root), rb = root_frame(m_, c.pose, st.root);
      for (int j = 0; j < kJointCount; ++j) {
        mid.pose.q[size_t(3 + j)] = st.pose.q[size_t(3 + j)] + (c.pose.q[size_t(3 + j)] - st.pose.q[size_t(3 + j)]) * t;
      }
      from_root_frame(m_, mid.pose, st.root, {ra.point, wrap_angle(ra.angle + angle_diff(rb.angle, ra.angle) * t)});
      bool held = true;
      for (int l = 0; l < kLimbCount && held; ++l) {
        const int g = st.grasp[size_t(l)];
        if (g >= 0 && l != st.root) held = solve_limb_ik(m_, mid.pose, l, gpos(g));
      }
      if (!held) continue;
    }
    if (!solve_limb_ik(m_, mid.pose, limb, target)) {
      for (int k : {base_joint(limb), middle_joint(limb)}) {
        mid.pose.q[size_t(3 + k)] = st.pose.q[size_t(3 + k)] + (c.pose.q[size_t(3 + k)] - st.pose.q[size_t(3 + k)]) * t;
      }
    }
    if (!collides(mid, figure_points(m_, mid.pose))) seg.push_back(mid);
  }
  stats_.chain_reaches += c.chain;
  st.pose = c.pose;
  st.grasp[size_t(limb)] = int16_t(c.g);
  st.from_walk = false;
  stats_.surface_grasps += size_t(c.g) >= point_count_;
  seg.push_back(st);
}

bool Planner::stall_switch(std::vector<PlanState>& seg, const PlanState& st, int a, int b,
                           uint8_t types, int ra, int rb, Mode mode) {
  for (int limb : {a, b}) {
    auto cands = candidates(st, limb, types, [&](int) { return true; });
    if (cands.empty()) continue;
    PlanState t = st;
    attach(seg, t, limb, cands.front());
    t.grasp[size_t(ra)] = t.grasp[size_t(rb)] = -1;
    t.root = int8_t(limb);
    t.mode = mode;
    seg.push_back(t);
    return true;
  }
  return false;
}

void Planner::detach(PlanState& st, int limb, Mode m) const {
  st.grasp[size_t(limb)] = -1;
  st.mode = m;
  set_root(st, m);
}

bool Planner::low_ceiling_ahead(const PlanState& st, const Points& pts) const {
  // Occupied cells ahead between crawl height and standing height over the feet.
  const float s = float(st.pose.facing);
  float foot_y = std::min(pts[kFootAPt].y, pts[kFootBPt].y);
  const float h = (m_.length[kThighA] + m_.length[kShinA] + m_.length[kTrunk] + m_.length[kHead]);
  const float x0 = figure_com(m_, pts).x;
  const float c = w_.cell();
  // A column is under a low ceiling when it is free from the ground up to crawling height and
  // blocked somewhere between there and standing height (a wall ahead is not a ceiling).
  for (float dx = 0; dx <= 0.5f * h; dx += c) {
    const float x = x0 + s * dx;
    bool open_below = true;
    for (float y = foot_y + c; y < foot_y + 0.55f * h && open_below; y += c) open_below = !w_.occupied({x, y});
    if (!open_below) continue;
    for (float y = foot_y + 0.55f * h; y <= foot_y + 1.02f * h; y += c) {
      if (w_.occupied({x, y})) return true;
    }
  }
  return false;
}

bool Planner::room_to_stand(const Points& pts) const {
  const float h = (m_.length[kThighA] + m_.length[kShinA] + m_.length[kTrunk] + m_.length[kHead]);
  const float x0 = std::min(pts[kFootAPt].x, pts[kFootBPt].x) - 0.1f * h;
  const float x1 = std::max(pts[kFootAPt].x, pts[kFootBPt].x) + 0.1f * h;
  const float y0 = std::min(pts[kFootAPt].y, pts[kFootBPt].y) + w_.cell();
  for (float x = x0; x <= x1; x += w_.cell()) {
    for (float y = y0; y <= y0 + 1.05f * h; y += w_.cell()) {
      if (w_.occupied({x, y})) return false;
    }
  }
  return true;
}

// --- canned sequences (§5.4.4) ----------------------------------------------------------------
//
// A canned sequence is a short list of key poses for one transition, written once by hand (the
// thesis's "pregenerated sequences", here attached to FSM edges instead of a place in the
// world): each key gives the pelvis relative to an anchor (a foot grasp), the trunk's forward lean,
// the neck and the joints of the free limbs, in thesis units and degrees with x forward (mirrored
// when facing -x). Grasped limbs stay on their grasps by 2-link IK; limbs in `release` let go
// before the key, limbs in `soft` let go only where IK cannot keep them. The keys are joined by
// the smoothing pass's interpolation (IK kept, collisions checked); where a key or an in-between
// pose collides the whole sequence is retried shifted by -0.25, +0.25, -0.5 units, then the FSM
// falls back to the thesis's effect. Params::canned switches them off.

constexpr uint8_t kBothHands = (1 << kHandA) | (1 << kHandB);

bool Planner::key_pose(const PlanState& st, const Key& k, glm::vec2 anchor, float shift, PlanState& out) const {
  constexpr float kD = 3.14159265358979f / 180.0f;
  out = st;
  out.from_walk = false;
  for (int l = 0; l < kLimbCount; ++l) if (k.release & (1 << l)) out.grasp[size_t(l)] = -1;
  Pose& p = out.pose;
  const float s = float(p.facing), u = m_.scale;
  p.q[0] = anchor.x + s * (k.px + shift) * u;
  p.q[1] = anchor.y + k.py * u;
  p.q[2] = 3.14159265358979f / 2 - s * k.lean * kD;
  p.q[3 + kNeck] = std::clamp(k.neck * kD, m_.min[kNeck], m_.max[kNeck]);
  for (int l = 0; l < kLimbCount; ++l) {
    const int jb = base_joint(l), jm = middle_joint(l);
    if (out.grasp[size_t(l)] >= 0 && solve_limb_ik(m_, p, l, gpos(out.grasp[size_t(l)]))) continue;
    if (out.grasp[size_t(l)] >= 0) {
      if (!(k.soft & (1 << l))) return false;
      out.grasp[size_t(l)] = -1;
    }
    p.q[size_t(3 + jb)] = std::clamp((is_hand(l) ? k.shoulder : k.hip) * kD, m_.min[size_t(jb)], m_.max[size_t(jb)]);
    p.q[size_t(3 + jm)] = std::clamp((is_hand(l) ? k.elbow : k.knee) * kD, m_.min[size_t(jm)], m_.max[size_t(jm)]);
  }
  out.root = -1;
  set_root(out, out.mode);
  if (out.root < 0) return false;
  return !collides(out, figure_points(m_, p));
}

// Canonical-space blend for canned keys: pelvis position, trunk angle and joints linear, then
// every limb `b` holds put back on its grasp by IK (limbs `b` lets go of are free on the way, and
// may touch the grasp they leave).
// Steps of at most `step_cells` cells of the fastest point; false where IK fails or a pose collides.
bool Planner::blend(const PlanState& a, const PlanState& b, std::vector<PlanState>& out) const {
  out.clear();
  const Points pa = figure_points(m_, a.pose), pb = figure_points(m_, b.pose);
  float far = 0;
  for (int k = 0; k < kPointCount; ++k) far = std::max(far, glm::length(pb[size_t(k)] - pa[size_t(k)]));
  const int n = std::min(400, std::max(1, int(std::ceil(far / (P_.step_cells * w_.cell())))));
  for (int i = 1; i < n; ++i) {
    const float t = float(i) / float(n);
    PlanState s = b;
    for (int d = 0; d < kDof; ++d) s.pose.q[size_t(d)] = a.pose.q[size_t(d)] + (b.pose.q[size_t(d)] - a.pose.q[size_t(d)]) * t;
    s.pose.q[2] = wrap_angle(a.pose.q[2] + angle_diff(b.pose.q[2], a.pose.q[2]) * t);
    for (int l = 0; l < kLimbCount; ++l) {
      const int g = b.grasp[size_t(l)];
      if (g >= 0 && !solve_limb_ik(m_, s.pose, l, gpos(g))) return false;
    }
    PlanState contact = s;  // a limb letting go may still touch the grasp it leaves
    for (int l = 0; l < kLimbCount; ++l) if (contact.grasp[size_t(l)] < 0) contact.grasp[size_t(l)] = a.grasp[size_t(l)];
    if (collides(contact, figure_points(m_, s.pose))) return false;
    out.push_back(s);
  }
  return true;
}

bool Planner::play(std::vector<PlanState>& seg, PlanState& st, const Key* keys, int n, glm::vec2 anchor) {
  std::vector<PlanState> trial, lin;
  for (float shift : {0.0f, -0.25f, 0.25f, -0.5f}) {
    trial.clear();
    PlanState cur = st, next;
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      ok = key_pose(cur, keys[i], anchor, shift, next);
      if (!ok) break;
      ok = blend(cur, next, lin);
      if (!ok) {
        // Via the key's pelvis height first (squat or rise before the trunk turns).
        PlanState mid = cur;
        mid.pose.q[1] = next.pose.q[1];
        mid.grasp = next.grasp;
        mid.root = next.root;
        std::vector<PlanState> second;
        ok = blend(cur, mid, lin) && blend(mid, next, second);
        if (ok) {
          lin.push_back(mid);
          lin.insert(lin.end(), second.begin(), second.end());
        }
      }
      trial.insert(trial.end(), lin.begin(), lin.end());
      trial.push_back(next);
      cur = next;
    }
    if (ok) {
      seg.insert(seg.end(), trial.begin(), trial.end());
      st = cur;
      ++stats_.canned;
      return true;
    }
  }
  return false;
}

// walking -> crawling: from standing on both feet, squat and pitch the trunk forward under the
// ceiling, then a hand takes a load point ahead of the feet.
bool Planner::canned_crouch(std::vector<PlanState>& seg, PlanState t) {
  // A squat with the trunk upright, then the trunk pitched forward low (fits a ceiling 2 units
  // up); where the squat does not fit (the head already under the ceiling), straight to the
  // second key.
  static const Key keys[] = {
      {-0.3f, 0.95f, 25, 10, 220, 20, 0, 0},
      {0.4f, 0.72f, 80, 0, 305, 30, 0, 0},
  };
  // Anchored at the front foot (the one nearer the goal): the pelvis ends just ahead of it, both
  // knees folded under the trunk.
  const int front = grasp_dist(t.grasp[kFootA]) <= grasp_dist(t.grasp[kFootB]) ? kFootA : kFootB;
  const glm::vec2 anchor = gpos(t.grasp[size_t(front)]);
  std::vector<PlanState> trial;
  if (!play(trial, t, keys, 2, anchor) && !play(trial, t, keys + 1, 1, anchor)) return false;
  if (!hand_down_ahead(trial, t, anchor.x)) return false;
  seg.insert(seg.end(), trial.begin(), trial.end());
  return true;
}

// The end of walking -> crawling: a hand takes a load point at least 0.2 m ahead of `from_x`;
// three contacts, crawling.
bool Planner::hand_down_ahead(std::vector<PlanState>& seg, PlanState& t, float from_x) {
  const float s = float(t.pose.facing);
  auto ahead = [&](int g) { return s * (gpos(g).x - from_x) > 0.2f; };
  for (int h : {kHandA, kHandB}) {
    auto hc = candidates(t, h, kLoadM, ahead);
    if (hc.empty()) continue;
    attach(seg, t, h, hc.front());
    t.mode = Mode::kCrawling;
    set_root(t, Mode::kCrawling);
    seg.push_back(t);
    crawl_start_x_ = figure_com(m_, figure_points(m_, t.pose)).x;
    return true;
  }
  return false;
}

// crawling -> walking: both feet down, the hands let go, the trunk rises to standing; the foot
// further from the goal then lets go.
bool Planner::canned_stand(std::vector<PlanState>& seg, PlanState t) {
  static const Key keys[] = {
      {0.1f, 0.95f, 60, 10, 230, 20, 0, 0, kBothHands},
      {0.0f, 1.30f, 30, 5, 200, 15, 0, 0},
      {0.0f, 1.50f, 0, 0, 180, 15, 0, 0},
  };
  t.mode = Mode::kWalking;
  const glm::vec2 anchor = 0.5f * (gpos(t.grasp[kFootA]) + gpos(t.grasp[kFootB]));
  std::vector<PlanState> trial;
  if (!play(trial, t, keys, 3, anchor)) return false;
  detach(t, grasp_dist(t.grasp[kFootA]) > grasp_dist(t.grasp[kFootB]) ? kFootA : kFootB, Mode::kWalking);
  trial.push_back(t);
  seg.insert(seg.end(), trial.begin(), trial.end());
  return true;
}

// climbing -> walking ("mantling"): one foot is on the top, the hand on the edge; the lower foot
// lets go and tucks, the pelvis comes up over the top foot, the hands let go (as soon as IK can
// no longer keep them), the figure stands on the top foot.
bool Planner::canned_mantle(std::vector<PlanState>& seg, PlanState t, int top_foot) {
  const uint8_t low = uint8_t(1 << sibling(top_foot));
  const Key keys[] = {
      {-0.45f, 0.85f, 55, 20, 240, 30, 70, -100, low, kBothHands},
      {-0.15f, 1.20f, 35, 10, 210, 20, 40, -70, 0, kBothHands},
      {0.0f, 1.50f, 5, 0, 180, 15, 5, -10, kBothHands},
  };
  t.mode = Mode::kWalking;
  std::vector<PlanState> trial;
  if (!play(trial, t, keys, 3, gpos(t.grasp[size_t(top_foot)]))) return false;
  seg.insert(seg.end(), trial.begin(), trial.end());
  return true;
}

// --- the locomotion FSM (§4.7, §5.3) ---------------------------------------------------------

bool Planner::consult_fsm(std::vector<PlanState>& seg) {
  const PlanState st = path_.back();
  switch (st.mode) {
    case Mode::kWalking: return walking_edges(seg, st);
    case Mode::kClimbing: return climbing_edges(seg, st);
    case Mode::kSwinging: return swinging_edges(seg, st);
    case Mode::kCrawling: return crawling_edges(seg, st);
  }
  return false;
}

// Walking: self-loop, walking -> climbing, walking -> crawling, walking -> swinging.
bool Planner::walking_edges(std::vector<PlanState>& seg, PlanState st) {
  const Points pts = figure_points(m_, st.pose);
  int gf = -1;
  for (int l : {kFootA, kFootB}) {
    if (st.grasp[size_t(l)] >= 0) gf = l;
  }
  if (gf < 0) return false;
  const int ff = sibling(gf);
  bool step_failed = false;
  if (st.grasp[size_t(ff)] < 0) {
    const auto cands = step_candidates(st, ff, gf, kLoadM);
    if (balanced_step(seg, st, cands, ff, gf, Mode::kWalking, kFootAPt, kFootBPt)) return true;
    step_failed = !cands.empty();
  }
  // walking -> climbing: a hybrid hold above the head within a free hand's reach.
  for (int h : {kHandA, kHandB}) {
    if (st.grasp[size_t(h)] >= 0) continue;
    auto cands = candidates(st, h, kHyb, [&](int g) { return gpos(g).y > pts[kHeadTop].y; });
    if (cands.empty()) continue;
    PlanState t = st;
    attach(seg, t, h, cands.front());
    t.mode = Mode::kClimbing;
    if (t.grasp[kFootA] >= 0 && t.grasp[kFootB] >= 0) {
      detach(t, grasp_dist(t.grasp[kFootA]) > grasp_dist(t.grasp[kFootB]) ? kFootA : kFootB, Mode::kClimbing);
    }
    set_root(t, Mode::kClimbing);
    seg.push_back(t);
    return true;
  }
  // walking -> crawling: the step's COM test failed, or no step is possible, under a low ceiling.
  if ((step_failed || stalled()) && low_ceiling_ahead(st, pts)) {
    PlanState t = st;
    std::vector<PlanState> trial;
    if (t.grasp[size_t(ff)] < 0) {
      auto fc = candidates(t, ff, kLoadM, [&](int) { return true; });
      if (fc.empty()) return false;
      attach(trial, t, ff, fc.front());
    }
    if (P_.canned && canned_crouch(trial, t)) {
      seg = std::move(trial);
      return true;
    }
    // Brownian motion (here: a descent on the hand-to-ground distance, grasp-aware) until a hand
    // can reach a load point ahead of the feet.
    const float s = float(t.pose.facing);
    const float feet_x = 0.5f * (gpos(t.grasp[kFootA]).x + gpos(t.grasp[kFootB]).x);
    PlanState n;
    for (int it = 0; it < 300; ++it) {
      if (hand_down_ahead(trial, t, feet_x)) {
        seg = std::move(trial);
        return true;
      }
      auto hand_gap = [&](const PlanState& x) {
        const Points p = figure_points(m_, x.pose);
        return p[kHandAPt].y - std::min(p[kFootAPt].y, p[kFootBPt].y) + 0.3f * std::fabs(p[kHandAPt].x - (feet_x + s * 0.6f));
      };
      const float cur = hand_gap(t);
      for (int k = 0; k < P_.max_samples; ++k) {
        if (neighbour(t, n) && hand_gap(n) < cur) {
          t = n;
          trial.push_back(t);
          break;
        }
      }
      if (out_of_time()) return false;
    }
    return false;
  }
  // walking -> swinging: no progress for a long while and a pendent point within a hand's reach.
  return stalled() && stall_switch(seg, st, kHandA, kHandB, kPend, kFootA, kFootB, Mode::kSwinging);
}

// Climbing: climbing -> walking, self-loop, climbing -> swinging. One hand and one foot grasp.
bool Planner::climbing_edges(std::vector<PlanState>& seg, PlanState st) {
  int gh = -1, gf = -1;
  for (int l : {kHandA, kHandB}) if (st.grasp[size_t(l)] >= 0) gh = l;
  for (int l : {kFootA, kFootB}) if (st.grasp[size_t(l)] >= 0) gf = l;
  if (gh < 0 || gf < 0) return false;
  const int fh = sibling(gh), ff = sibling(gf);
  const glm::vec2 vh = gpos(st.grasp[size_t(gh)]), vf = gpos(st.grasp[size_t(gf)]);
  const float dh = grasp_dist(st.grasp[size_t(gh)]), df = grasp_dist(st.grasp[size_t(gf)]);
  // climbing -> walking: a load point is held, and the free foot reaches a load point at the
  // height of the holding hand that is nearer the goal than the holding foot.
  const bool holds_load = grasps_[size_t(st.grasp[size_t(gh)])].type == GraspType::kLoad ||
                          grasps_[size_t(st.grasp[size_t(gf)])].type == GraspType::kLoad;
  if (holds_load) {
    auto cands = candidates(st, ff, kLoadM, [&](int g) {
      return grasp_dist(g) < df && std::fabs(gpos(g).y - vh.y) < 0.25f;
    });
    if (!cands.empty()) {
      PlanState t = st;
      attach(seg, t, ff, cands.front());
      if (P_.canned && canned_mantle(seg, t, ff)) return true;
      t.grasp[kHandA] = t.grasp[kHandB] = -1;
      t.mode = Mode::kWalking;
      t.root = int8_t(ff);
      get_comfy(seg, t, mode_heuristics(Mode::kWalking));
      detach(t, grasp_dist(t.grasp[kFootA]) > grasp_dist(t.grasp[kFootB]) ? kFootA : kFootB, Mode::kWalking);
      seg.push_back(t);
      return true;
    }
  }
  // Self-loop: the free hand (else the free foot) grasps higher; its sibling lets go.
  {
    auto hc = candidates(st, fh, kPend | kHyb | kLoadM, [&](int g) {
      return grasp_dist(g) < dh && glm::length(gpos(g) - vh) > P_.min_limb_sep &&
             glm::length(gpos(g) - vf) > P_.min_hand_foot_sep;
    });
    if (!hc.empty()) {
      PlanState t = st;
      attach(seg, t, fh, hc.front());
      detach(t, gh, Mode::kClimbing);
      seg.push_back(t);
      ++stats_.regrasps;
      return true;
    }
    auto fc = candidates(st, ff, kHyb | kLoadM, [&](int g) {
      return grasp_dist(g) < df && glm::length(gpos(g) - vf) > P_.min_limb_sep &&
             glm::length(gpos(g) - vh) > P_.min_hand_foot_sep;
    });
    if (!fc.empty()) {
      PlanState t = st;
      attach(seg, t, ff, fc.front());
      detach(t, gf, Mode::kClimbing);
      seg.push_back(t);
      ++stats_.regrasps;
      return true;
    }
  }
  // climbing -> swinging.
  {
    auto pc = candidates(st, fh, kPend, [&](int g) { return grasp_dist(g) < dh; });
    if (!pc.empty()) {
      PlanState t = st;
      attach(seg, t, fh, pc.front());
      t.grasp[kFootA] = t.grasp[kFootB] = -1;
      t.mode = Mode::kSwinging;
      t.root = int8_t(fh);
      get_comfy(seg, t, mode_heuristics(Mode::kSwinging));
      detach(t, gh, Mode::kSwinging);
      seg.push_back(t);
      return true;
    }
  }
  return false;
}

// Swinging: self-loop, swinging -> climbing, swinging -> walking.
bool Planner::swinging_edges(std::vector<PlanState>& seg, PlanState st) {
  int gh = -1;
  for (int l : {kHandA, kHandB}) if (st.grasp[size_t(l)] >= 0) gh = l;
  if (gh < 0) return false;
  const int fh = sibling(gh);
  const glm::vec2 vh = gpos(st.grasp[size_t(gh)]);
  const float dh = grasp_dist(st.grasp[size_t(gh)]);
  const Points pts = figure_points(m_, st.pose);
  if (st.grasp[size_t(fh)] < 0) {
    if (balanced_step(seg, st, step_candidates(st, fh, gh, kPend | kHyb), fh, gh, Mode::kSwinging,
                      kHandAPt, kHandBPt)) {
      return true;
    }
  }
  // swinging -> climbing: a hold for the free hand and a hybrid foothold between hip and head.
  if (st.grasp[size_t(fh)] < 0) {
    auto hc = candidates(st, fh, kPend | kHyb, [&](int g) {
      return glm::length(gpos(g) - vh) > P_.min_limb_sep && grasp_dist(g) < dh;
    });
    for (const Cand& h : hc) {
      for (int f : {kFootA, kFootB}) {
        PlanState t = st;
        t.pose = h.pose;
        t.grasp[size_t(fh)] = int16_t(h.g);
        auto fc = candidates(t, f, kHyb, [&](int g) {
          return pts[kPelvis].y > gpos(g).y && pts[kPelvis].y < pts[kHeadTop].y &&
                 glm::length(gpos(g) - gpos(h.g)) > P_.min_hand_foot_sep;
        });
        if (fc.empty()) continue;
        t = st;
        attach(seg, t, fh, h);
        attach(seg, t, f, fc.front());
        t.mode = Mode::kClimbing;
        get_comfy(seg, t, mode_heuristics(Mode::kClimbing));
        detach(t, gh, Mode::kClimbing);
        seg.push_back(t);
        return true;
      }
    }
  }
  // swinging -> walking: no progress for a long while, a load point under a free foot.
  return stalled() && stall_switch(seg, st, kFootA, kFootB, kLoadM, kHandA, kHandB, Mode::kWalking);
}

// Crawling: crawling -> walking, self-loop. Three limbs grasp at all times.
bool Planner::crawling_edges(std::vector<PlanState>& seg, PlanState st) {
  const Points pts = figure_points(m_, st.pose);
  const float com_x = figure_com(m_, pts).x;
  const bool feet = st.grasp[kFootA] >= 0 && st.grasp[kFootB] >= 0;
  if (feet && std::fabs(com_x - crawl_start_x_) >= P_.crawl_distance && room_to_stand(pts)) {
    if (P_.canned && canned_stand(seg, st)) return true;
    PlanState t = st;
    t.grasp[kHandA] = t.grasp[kHandB] = -1;
    t.mode = Mode::kWalking;
    set_root(t, Mode::kWalking);
    get_comfy(seg, t, mode_heuristics(Mode::kWalking));
    detach(t, grasp_dist(t.grasp[kFootA]) > grasp_dist(t.grasp[kFootB]) ? kFootA : kFootB, Mode::kWalking);
    seg.push_back(t);
    return true;
  }
  int fl = -1;
  for (int l = 0; l < kLimbCount; ++l) if (st.grasp[size_t(l)] < 0) fl = l;
  if (fl < 0) return false;
  const int gl = sibling(fl);
  if (st.grasp[size_t(gl)] < 0) return false;
  const auto cands = step_candidates(st, fl, gl, kLoadM);
  if (cands.empty()) return false;
  PlanState t = st;
  attach(seg, t, fl, cands.front());
  get_comfy(seg, t, mode_heuristics(Mode::kCrawling));
  const Points tp = figure_points(m_, t.pose);
  float spread = 0;
  for (int h : {kHandAPt, kHandBPt})
    for (int f : {kFootAPt, kFootBPt}) spread = std::max(spread, glm::length(tp[size_t(h)] - tp[size_t(f)]));
  const bool stretched = spread > P_.stretched * kMaxReachUnits * m_.scale;
  // Stretched out: the foot furthest from the goal lets go, else the hand furthest from it.
  const int a = stretched ? kFootA : kHandA, b = sibling(a);
  int release = t.grasp[size_t(a)] < 0 ? b : a;
  if (t.grasp[size_t(a)] >= 0 && t.grasp[size_t(b)] >= 0)
    release = grasp_dist(t.grasp[size_t(a)]) >= grasp_dist(t.grasp[size_t(b)]) ? a : b;
  detach(t, release, Mode::kCrawling);
  seg.push_back(t);
  ++stats_.regrasps;
  return true;
}

// --- search ---------------------------------------------------------------------------------

void Planner::append(const PlanState& st) {
  path_.push_back(st);
  ++stats_.mode_poses[size_t(st.mode)];
}

void Planner::append(const std::vector<PlanState>& seg) {
  for (const PlanState& s : seg) append(s);
}

std::vector<PlanState> Planner::random_walk(const PlanState& from, int len, float stop_below, bool blind) {
  std::vector<PlanState> out;
  PlanState cur = from, n;
  for (int i = 0; i < len; ++i) {
    if (!neighbour(cur, n)) continue;
    cur = n;
    cur.from_walk = true;
    out.push_back(cur);
    if (!blind && potential(figure_points(m_, cur.pose)) < stop_below) break;
  }
  return out;
}

// A pose the FSM can go on from: the contacts its mode keeps between edges (walking one foot,
// climbing one hand and one foot, swinging one hand, crawling three limbs). Poses inside an
// edge's effect (a foot on its way down, both feet down during a step's posture correction) are
// not: a backtrack to one, and the walks from it, would leave the FSM without an edge to take.
bool Planner::settled(const PlanState& st) const {
  int hands = 0, feet = 0;
  for (int l = 0; l < kLimbCount; ++l) (is_hand(l) ? hands : feet) += st.grasp[size_t(l)] >= 0;
  switch (st.mode) {
    case Mode::kWalking: return hands == 0 && feet == 1;
    case Mode::kClimbing: return hands == 1 && feet == 1;
    case Mode::kSwinging: return hands == 1 && feet == 0;
    case Mode::kCrawling: return hands + feet == 3;
  }
  return false;
}

void Planner::backtrack() {
  ++stats_.backtracks;
  std::vector<size_t> walked, any;
  for (size_t i = problem_start_; i < path_.size(); ++i) {
    if (!settled(path_[i]) && i != problem_start_) continue;
    (path_[i].from_walk ? walked : any).push_back(i);
  }
  size_t at;
  if (!walked.empty()) {
    at = walked[size_t(rng_.below(int(walked.size())))];
  } else {
    at = any[size_t(rng_.below(int(any.size())))];
  }
  for (size_t i = at + 1; i < path_.size(); ++i) --stats_.mode_poses[size_t(path_[i].mode)];
  path_.resize(at + 1);  // mode, grasps, root and facing come back with the pose
  append(random_walk(path_.back(), P_.max_walk_len, 0, true));
  if (path_.back().mode == Mode::kCrawling && path_.size() > problem_start_) {
    // crawl_start_x_ belongs to the crawl we returned into; keep the earliest crawling pose's x.
    size_t i = path_.size() - 1;
    while (i > problem_start_ && path_[i - 1].mode == Mode::kCrawling) --i;
    crawl_start_x_ = figure_com(m_, figure_points(m_, path_[i].pose)).x;
  }
  // since_best_ and best_p_ keep counting: "no progress in a long while" spans backtracks.
}

bool Planner::turn_around() {
  const PlanState& st = path_.back();
  if (st.mode != Mode::kWalking && st.mode != Mode::kSwinging) return false;
  int held = 0;
  for (int l = 0; l < kLimbCount; ++l) held += st.grasp[size_t(l)] >= 0;
  if (held != 1 || st.root < 0) return false;
  const Points pts = figure_points(m_, st.pose);
  const glm::vec2 c = figure_com(m_, pts);
  const float s = float(st.pose.facing), d = 3 * w_.cell();
  const glm::vec2 fwd = c + glm::vec2(s * d, 0), back = c - glm::vec2(s * d, 0);
  // Only in the open (both probes free) and not again soon after the last turn.
  if (w_.occupied(fwd) || w_.occupied(back) || stats_.iterations - last_turn_ < P_.stall_iterations) return false;
  const float ahead = w_.potential(fwd), behind = w_.potential(back);
  if (!(behind < ahead - 1.5f)) return false;
  last_turn_ = stats_.iterations;
  PlanState t = st;
  mirror_pose(m_, t.pose, pts[size_t(limb_tip(st.root))]);
  t.from_walk = false;
  if (collides(t, figure_points(m_, t.pose))) return false;
  append(t);
  ++stats_.turnarounds;
  return true;
}

// Restepping (§5.4.2): at the goal, the free foot joins the stance foot on the load point
// nearest below the goal (simple case), or, when the stance foot is elsewhere, the free foot
// takes that point and the stance foot steps beside it (wrong-footed case); then a walking
// posture correction.
void Planner::restep() {
  PlanState st = path_.back();
  if (st.mode != Mode::kWalking) return;
  int gf = -1;
  for (int l : {kFootA, kFootB}) if (st.grasp[size_t(l)] >= 0) gf = l;
  if (gf < 0 || st.grasp[size_t(sibling(gf))] >= 0) return;
  const int ff = sibling(gf);
  auto near_goal = [&](int g) { return std::fabs(gpos(g).x - goal_.x) < 0.35f; };
  std::vector<PlanState> seg;
  auto cands = candidates(st, ff, kLoadM, near_goal);
  if (cands.empty()) return;
  PlanState t = st;
  attach(seg, t, ff, cands.front());
  if (!near_goal(st.grasp[size_t(gf)])) {  // wrong-footed
    detach(t, gf, Mode::kWalking);
    auto again = candidates(t, gf, kLoadM, near_goal);
    if (!again.empty()) attach(seg, t, gf, again.front());
  }
  get_comfy(seg, t, mode_heuristics(Mode::kWalking));
  seg.push_back(t);
  if (!goal_reached(t)) return;  // the restep must not leave the goal
  append(seg);
  ++stats_.resteps;
}

bool Planner::solve_to(glm::vec2 goal) {
  goal_ = goal;
  w_.build_distance(goal);
  gdist_.resize(grasps_.size());
  for (size_t g = 0; g < grasps_.size(); ++g) gdist_[g] = w_.cell_distance(grasps_[g].at);
  problem_start_ = path_.size() - 1;
  best_p_ = potential(figure_points(m_, path_.back().pose));
  const float p_start = std::max(best_p_, 1.0f);
  since_best_ = 0;
  PlanState n, best;
  for (int it = 0; it < P_.max_iterations; ++it) {
    ++stats_.iterations;
    if (goal_reached(path_.back())) return true;
    if (out_of_time()) return false;
    if (ctl_.progress && (stats_.iterations % 200) == 0) {
      Progress pr;
      pr.fraction = progress_base_ + progress_span_ * std::clamp(1 - best_p_ / p_start, 0.0f, 1.0f);
      pr.poses = int(path_.size());
      pr.mode = path_.back().mode;
      ctl_.progress(pr);
    }
    const PlanState cur = path_.back();
    const float p_cur = potential(figure_points(m_, cur.pose));
    if (p_cur < best_p_ - 0.5f) best_p_ = p_cur, since_best_ = 0;
    else ++since_best_;

    if (turn_around()) continue;
    std::vector<PlanState> seg;
    if (consult_fsm(seg)) {
      append(seg);
      if (path_.back().mode != cur.mode) since_best_ = 0;  // a new mode starts its own "while"
      continue;
    }
    // Best of N.
    float p_best = p_cur;
    bool found = false;
    for (int k = 0; k < P_.max_neighs; ++k) {
      if (!neighbour(cur, n)) continue;
      const float p = potential(figure_points(m_, n.pose));
      if (p < p_best) p_best = p, best = n, found = true;
    }
    if (found) {
      append(best);
      continue;
    }
    // Local minimum: random walks, else backtrack.
    bool ok = false;
    for (int k = 0; k < P_.max_walks && !ok; ++k) {
      ++stats_.random_walks;
      std::vector<PlanState> walk = random_walk(cur, P_.max_walk_len, p_cur, false);
      if (!walk.empty() && potential(figure_points(m_, walk.back().pose)) < p_cur) {
        append(walk);
        ok = true;
      }
    }
    if (!ok) backtrack();
  }
  stop_ = true;
  stop_reason_ = "iteration limit";
  return false;
}

// --- smoothing ------------------------------------------------------------------------------

bool Planner::interpolate(const PlanState& a, const PlanState& b, int max_steps,
                          std::vector<PlanState>& out) {
  out.clear();
  const int root = a.root;
  compute_steps(root);
  const RootFrame ra = root_frame(m_, a.pose, root), rb = root_frame(m_, b.pose, root);
  std::array<float, kDof> delta{};
  delta[0] = rb.point.x - ra.point.x;
  delta[1] = rb.point.y - ra.point.y;
  delta[2] = angle_diff(rb.angle, ra.angle);
  for (int j = 0; j < kJointCount; ++j) delta[size_t(3 + j)] = b.pose.q[size_t(3 + j)] - a.pose.q[size_t(3 + j)];
  float steps = 1;
  for (int d = 0; d < kDof; ++d) {
    if (step_[size_t(d)] > 0) steps = std::max(steps, std::fabs(delta[size_t(d)]) / step_[size_t(d)]);
  }
  const int n = int(std::ceil(steps - 1e-4f));
  if (n >= max_steps) return false;
  for (int i = 1; i < n; ++i) {
    const float t = float(i) / float(n);
    PlanState s = a;
    s.from_walk = false;
    for (int j = 0; j < kJointCount; ++j) s.pose.q[size_t(3 + j)] = a.pose.q[size_t(3 + j)] + delta[size_t(3 + j)] * t;
    RootFrame r = ra;
    r.point += glm::vec2(delta[0], delta[1]) * t;
    r.angle = wrap_angle(ra.angle + delta[2] * t);
    from_root_frame(m_, s.pose, root, r);
    for (int l = 0; l < kLimbCount; ++l) {
      const int g = a.grasp[size_t(l)];
      if (g < 0 || l == root) continue;
      if (!solve_limb_ik(m_, s.pose, l, gpos(g))) return false;
    }
    if (collides(s, figure_points(m_, s.pose))) return false;
    out.push_back(s);
  }
  return true;
}

// Whole-body shortcuts (§4.5): longest window first, only within stretches of constant grasps,
// mode and facing; a window is replaced when its interpolation is valid and has fewer poses.
void Planner::smooth_whole_body() {
  std::vector<PlanState> result;
  size_t i = 0;
  std::vector<PlanState> lin;
  while (i < path_.size()) {
    size_t j = i;
    while (j + 1 < path_.size() && path_[j + 1].grasp == path_[i].grasp && path_[j + 1].mode == path_[i].mode &&
           path_[j + 1].pose.facing == path_[i].pose.facing && path_[j + 1].root == path_[i].root)
      ++j;
    std::vector<PlanState> s(path_.begin() + long(i), path_.begin() + long(j) + 1);
    int tries = 0;
    for (size_t len = s.size() - 1; len >= 2 && tries < P_.smooth_max_tries; --len) {
      if (len > s.size() - 1) len = s.size() - 1;
      if (len < 2) break;
      for (size_t start = 0; start + len < s.size() && tries < P_.smooth_max_tries; ++start) {
        ++tries;
        if (!interpolate(s[start], s[start + len], int(len), lin)) continue;
        std::vector<PlanState> next(s.begin(), s.begin() + long(start) + 1);
        next.insert(next.end(), lin.begin(), lin.end());
        next.insert(next.end(), s.begin() + long(start + len), s.end());
        s = std::move(next);
        if (len > s.size() - 1) break;
      }
    }
    result.insert(result.end(), s.begin(), s.end());
    i = j + 1;
  }
  path_ = std::move(result);
}

// Per-limb smoothing (§4.6): between a limb's key poses (where it takes or lets go of a grasp;
// for walking arms also where the supporting foot changes) its two joints are interpolated
// linearly while it is free, the rest of the body unchanged; refused where a pose would collide.
void Planner::smooth_limbs() {
  const size_t n = path_.size();
  if (n < 3) return;
  for (int l = 0; l < kLimbCount; ++l) {
    std::vector<size_t> keys{0};
    for (size_t i = 1; i < n; ++i) {
      bool key = path_[i].grasp[size_t(l)] != path_[i - 1].grasp[size_t(l)] || path_[i].mode != path_[i - 1].mode ||
                 path_[i].pose.facing != path_[i - 1].pose.facing;
      if (is_hand(l) && path_[i].mode == Mode::kWalking &&
          (path_[i].grasp[kFootA] != path_[i - 1].grasp[kFootA] || path_[i].grasp[kFootB] != path_[i - 1].grasp[kFootB]))
        key = true;
      if (key) keys.push_back(i);
    }
    keys.push_back(n - 1);
    const int jb = base_joint(l), jm = middle_joint(l);
    for (size_t k = 0; k + 1 < keys.size(); ++k) {
      const size_t a = keys[k], b = keys[k + 1];
      if (b <= a + 1) continue;
      bool free = true;
      for (size_t i = a + 1; i < b && free; ++i) free = path_[i].grasp[size_t(l)] < 0 && path_[i].root != l;
      if (!free) continue;
      std::vector<PlanState> trial(path_.begin() + long(a) + 1, path_.begin() + long(b));
      bool ok = true;
      for (size_t i = a + 1; i < b && ok; ++i) {
        const float t = float(i - a) / float(b - a);
        PlanState& s = trial[i - a - 1];
        for (int j : {jb, jm}) s.pose.q[size_t(3 + j)] = path_[a].pose.q[size_t(3 + j)] +
                                                         (path_[b].pose.q[size_t(3 + j)] - path_[a].pose.q[size_t(3 + j)]) * t;
        // Shoulders and hips interpolate in their limit window; the other joints stay put.
        ok = !collides(s, figure_points(m_, s.pose));
      }
      if (ok) std::copy(trial.begin(), trial.end(), path_.begin() + long(a) + 1);
    }
  }
}

Result<Plan> Planner::run() {
  t0_ = Clock::now();
  c0_ = std::clock();
  auto start = setup();
  if (!start) return start.error();
  path_.clear();
  append(*start);
  crawl_start_x_ = figure_com(m_, figure_points(m_, start->pose)).x;  // a crawling start crawls from here
  std::vector<glm::vec2> goals = sc_.milestones;
  goals.push_back(sc_.goal);
  bool ok = true;
  for (size_t i = 0; i < goals.size() && ok; ++i) {
    progress_base_ = float(i) / float(goals.size());
    progress_span_ = 1.0f / float(goals.size());
    ok = solve_to(goals[i]);
  }
  if (ok) restep();
  stats_.raw_poses = int(path_.size());
  for (size_t i = 1; i < path_.size(); ++i) stats_.mode_transitions += path_[i].mode != path_[i - 1].mode;
  if (P_.smooth && ok) {
    smooth_whole_body();
    smooth_limbs();
  }
  stats_.smoothed_poses = int(path_.size());
  stats_.success = ok;
  if (!ok) stats_.failure = stop_reason_.empty() ? "no progress" : stop_reason_;
  stats_.correction_seconds = correction_s_;
  stats_.reach_failures = reach_failures_;
  stats_.wall_seconds = std::chrono::duration<double>(Clock::now() - t0_).count();
  if (ctl_.progress) {
    Progress pr;
    pr.fraction = ok ? 1.0f : progress_base_;
    pr.poses = int(path_.size());
    pr.mode = path_.back().mode;
    ctl_.progress(pr);
  }
  compact_surface_grasps();
  Plan plan;
  plan.states = std::move(path_);
  plan.grasps = grasps_;
  plan.surfaces = surfaces_;
  plan.stats = stats_;
  return plan;
}

}  // namespace

uint8_t mode_heuristics(Mode m) {
  switch (m) {
    case Mode::kWalking: return kBalance | kUprightSpine | kCounterBalance | kComfyLimbs | kHeadUp;
    case Mode::kClimbing: return kHeadUp | kHangDown;
    case Mode::kSwinging: return kBalance | kUprightSpine | kHeadUp | kHangDown;
    case Mode::kCrawling: return kHeadUp | kKneesDown;
  }
  return 0;
}

float discomfort(const FigureModel& m_, const PlanState& st, uint8_t set) {
  constexpr float kRad2Deg = 180.0f / 3.14159265358979f;
  const Points pts = figure_points(m_, st.pose);
  const auto& q = st.pose.q;
  const float u = 1.0f / m_.scale;  // metres to thesis units
  float d = 1;
  if (set & kHeadUp) d *= 1 + std::fabs(q[3 + kNeck] * kRad2Deg) / 180;
  if (set & kComfyLimbs) {
    d *= 1 + (std::fabs(q[3 + kElbowA] * kRad2Deg - 20) + std::fabs(q[3 + kElbowB] * kRad2Deg - 20) +
              std::fabs(q[3 + kKneeA] * kRad2Deg + 20) + std::fabs(q[3 + kKneeB] * kRad2Deg + 20)) / 720;
  }
  if (set & kBalance) {
    float sx = 0;
    int n = 0;
    for (int l = 0; l < kLimbCount; ++l) {
      if (st.grasp[size_t(l)] >= 0) sx += pts[size_t(limb_tip(l))].x, ++n;
    }
    if (n) {
      const float off = (figure_com(m_, pts).x - sx / float(n)) * u;
      d *= 1 + off * off;
    }
  }
  if (set & kUprightSpine) {
    const glm::vec2 v = pts[kPelvis] - pts[kNeckPt];
    d *= 1 + std::fabs(wrap_angle(std::atan2(v.y, v.x) + 3.14159265358979f / 2)) * kRad2Deg / 90;
  }
  if (set & kCounterBalance) {
    const float s = float(st.pose.facing);
    auto from_vertical = [&](glm::vec2 lo, glm::vec2 hi) {
      const glm::vec2 v = hi - lo;
      return s * std::atan2(v.x, v.y) * kRad2Deg;
    };
    const float arm_a = from_vertical(pts[kHandAPt], pts[kNeckPt]);
    const float arm_b = from_vertical(pts[kHandBPt], pts[kNeckPt]);
    const float leg_a = from_vertical(pts[kFootAPt], pts[kPelvis]);
    const float leg_b = from_vertical(pts[kFootBPt], pts[kPelvis]);
    d *= 1 + (std::fabs(arm_a + leg_a) + std::fabs(arm_b + leg_b)) / 90;
  }
  if (set & kHangDown) {
    const float l_arm = (m_.length[kUpperArmA] + m_.length[kForearmA]) * u;
    const float l_leg = (m_.length[kThighA] + m_.length[kShinA]) * u;
    float hand_y = -1e9f;
    for (int l : {kHandA, kHandB}) {
      if (st.grasp[size_t(l)] >= 0) hand_y = std::max(hand_y, pts[size_t(limb_tip(l))].y);
    }
    const float y_arm = hand_y > -1e8f ? (hand_y - pts[kNeckPt].y) * u : l_arm;
    const float y_leg = (pts[kPelvis].y - 0.5f * (pts[kFootAPt].y + pts[kFootBPt].y)) * u;
    d *= 1 + (std::max(0.0f, l_arm - y_arm) + std::max(0.0f, l_leg - y_leg)) / 4;
  }
  if (set & kKneesDown) {
    const float k = (std::fabs(pts[kFootAPt].y - pts[kKneeAPt].y) + std::fabs(pts[kFootBPt].y - pts[kKneeBPt].y)) * u;
    d *= 1 + k * k;
  }
  return d;
}

Result<void> validate(const Scenario& s, const Params& params) {
  PlanControl none;
  Planner p(s, params, none);
  auto r = p.setup();
  if (!r) return r.error();
  return {};
}

Result<Plan> plan(const Scenario& s, const Params& params, const PlanControl& control) {
  Planner p(s, params, control);
  return p.run();
}

}  // namespace anima::planner
