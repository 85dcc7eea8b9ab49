// Grasp-based motion planner after Kalisiak (1999): a planar 10-link figure walks, climbs, swings
// and crawls through a 2D world of polygons and grasp points (docs/planner.md).
//
// Conventions: metres, y up, the figure faces +x when `facing` is +1. The thesis's figure (3.2
// units tall) is scaled by Params::figure_scale so that it stands as tall as the default humanoid
// (1.75 m). Angles are radians in the API; the comfort heuristics use degrees as printed.
//
// plan() takes a Scenario (no file I/O here; bake/planner reads the JSON), is seeded and
// deterministic (one xorshift stream, no clocks except the time budget), and can run on a worker
// thread: it reports progress through a callback and stops when the cancel flag is set.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "anima/core/result.h"

namespace anima::planner {

// ---------------------------------------------------------------------------------------------
// The figure: 10 links, 9 joints, 12-D configuration.
// ---------------------------------------------------------------------------------------------

// Links (thesis numbering minus one): head, trunk, upper arm A, forearm A, upper arm B,
// forearm B, thigh A, shin A, thigh B, shin B.
enum Link : int { kHead, kTrunk, kUpperArmA, kForearmA, kUpperArmB, kForearmB, kThighA, kShinA,
                  kThighB, kShinB, kLinkCount };
// Joints (thesis joint k is index k-1): neck, shoulder A/B, elbow A/B, hip A/B, knee A/B.
enum Joint : int { kNeck, kShoulderA, kShoulderB, kElbowA, kElbowB, kHipA, kHipB, kKneeA, kKneeB,
                   kJointCount };
// Extremities, the only points that grasp.
enum Limb : int { kHandA, kHandB, kFootA, kFootB, kLimbCount };
// The figure's named points.
enum Point : int { kPelvis, kNeckPt, kHeadTop, kElbowAPt, kHandAPt, kElbowBPt, kHandBPt, kKneeAPt,
                   kFootAPt, kKneeBPt, kFootBPt, kPointCount };

inline constexpr int kDof = 12;
inline bool is_hand(int limb) { return limb == kHandA || limb == kHandB; }
inline int sibling(int limb) { return limb ^ 1; }

// Canonical configuration: q = (pelvis x, pelvis y, trunk angle, θ1..θ9). The trunk angle is the
// world direction of the hip->neck vector (π/2 upright); joint angles follow the thesis: each is
// the counter-clockwise rotation of link b from the extension of link a, mirrored when facing -x
// (the neck angle is the forward tilt of the head). The planner moves the root to a grasping
// extremity (Figure::root_frame / from_root_frame); this struct is what it stores.
struct Pose {
  std::array<float, kDof> q{};
  int facing = 1;  // +1 faces +x, -1 faces -x (mirror turn-around)
};

struct FigureModel {
  std::array<float, kLinkCount> length{};            // metres
  std::array<float, kLinkCount> mass{};              // fractions, sum 1
  std::array<float, kJointCount> min{}, max{};       // radians
  float scale = 1.0f;                                // metres per thesis unit
};

// The thesis figure (Table of Fig. 3.4/3.5) scaled by `scale` metres per unit; masses from
// Winter's anthropometric table (head 8.1 %, trunk 49.7 %, upper arm 2.8 %, forearm+hand 2.2 %,
// thigh 10 %, shin+foot 6.1 %), each at its link's midpoint.
FigureModel thesis_figure(float scale);

// All named points of a pose.
using Points = std::array<glm::vec2, kPointCount>;
Points figure_points(const FigureModel& m, const Pose& p);
glm::vec2 figure_com(const FigureModel& m, const Points& pts);
// Limb endpoints: base (shoulder or hip), middle (elbow or knee), tip (hand or foot).
int limb_tip(int limb);
int limb_middle(int limb);
int limb_base(int limb);

// A standing pose with the feet at `feet` (both on it), facing `facing`, arms hanging.
Pose standing_pose(const FigureModel& m, glm::vec2 feet, int facing);
// Hanging from both hands at `hands`, legs down.
Pose hanging_pose(const FigureModel& m, glm::vec2 hands, int facing);

// ---------------------------------------------------------------------------------------------
// Scenario
// ---------------------------------------------------------------------------------------------

enum class GraspType : uint8_t { kPendent, kLoad, kHybrid };
enum class Mode : uint8_t { kWalking, kClimbing, kSwinging, kCrawling };
const char* mode_name(Mode m);
const char* grasp_type_name(GraspType t);

struct GraspPoint {
  glm::vec2 at{0.0f};
  GraspType type = GraspType::kLoad;
};

// A grasp surface (beyond the thesis): a segment any point of which can be grasped, with the
// type rules of a point. Its normal (the free side) lies to the LEFT of from -> to: a floor runs
// left to right, a wall facing -x runs bottom to top, the underside of a bar right to left.
struct GraspSurface {
  glm::vec2 from{0.0f}, to{0.0f};
  GraspType type = GraspType::kLoad;
};

struct Scenario {
  std::string name;
  glm::vec4 bounds{0.0f};                         // xmin, ymin, xmax, ymax
  std::vector<std::vector<glm::vec2>> obstacles;  // simple polygons
  std::vector<GraspPoint> grasps;                 // empty (and no surfaces): generated along obstacle surfaces
  std::vector<GraspSurface> surfaces;             // grasp surfaces (beyond the thesis)
  bool edge_surfaces = false;                     // every obstacle edge is a surface (generate_surfaces)
  glm::vec2 start{0.0f};                          // where the feet stand (hands hang: swinging)
  int start_facing = 1;
  Mode start_mode = Mode::kWalking;                // climbing, crawling: key pose + nearest contacts
  glm::vec2 goal{0.0f};  // reached when the COM is within goal_radius
  float goal_radius = 0.15f;
  std::vector<glm::vec2> milestones;  // COM positions passed through in order before the goal
};

// Twice the signed area of a polygon (shoelace): positive when its vertices run counter-clockwise.
float signed_area2(const std::vector<glm::vec2>& poly);

struct Params;
// Checks a scenario without planning: bounds, polygons (>= 3 finite vertices, simple), start and
// goal inside the bounds, the start not inside an obstacle, the start pose collision-free, the
// goal reachable by the distance map from the start's centre of mass. The message names the
// problem in one line.
Result<void> validate(const Scenario& s, const Params& params);

// Grasps generated along every obstacle edge, spaced `spacing` apart, typed from the outward
// normal N and up u = (0, 1): load u·N > 1/√2, pendent u·N < -1/√2, hybrid otherwise. Points on
// edges that lie inside another obstacle or outside the bounds are dropped.
std::vector<GraspPoint> generate_grasps(const Scenario& s, float spacing);

// Grasp surfaces (beyond the thesis). The unit normal of a surface: its direction turned a
// quarter counter-clockwise (the free side is to the left of from -> to).
glm::vec2 surface_normal(const GraspSurface& g);
// The type a normal N gives, the rule of generate_grasps: load u·N > 1/√2, pendent u·N < -1/√2,
// hybrid otherwise (u = (0, 1)).
GraspType type_from_normal(glm::vec2 n);
// The continuous counterpart of generate_grasps: every obstacle edge as a surface typed by its
// outward normal, oriented so that normal is surface_normal, with the stretches whose free side
// lies inside another obstacle or outside the bounds cut away (probed every 2 cm).
std::vector<GraspSurface> generate_surfaces(const Scenario& s);
// The surfaces a plan of `s` uses: s.surfaces, then generate_surfaces(s) when s.edge_surfaces.
std::vector<GraspSurface> scenario_surfaces(const Scenario& s);
// The thesis's discrete counterpart of surfaces: on each, floor(length / spacing) points (at least
// one) of its type, centred in equal gaps as generate_grasps places them.
// The point of `g` nearest p, on the 1 cm grid that surface points lie on (from g.from along g):
// the rule by which a surface offers a limb the point nearest its tip, and takes a start contact.
glm::vec2 nearest_surface_point(const GraspSurface& g, glm::vec2 p);
std::vector<GraspPoint> surface_grasp_points(const std::vector<GraspSurface>& surfaces, float spacing);

// ---------------------------------------------------------------------------------------------
// Parameters (docs/planner.md: where each default comes from)
// ---------------------------------------------------------------------------------------------

struct Params {
  float figure_scale = 1.75f / 3.2f;  // metres per thesis unit: 3.2 units stand 1.75 m
  float cell = 0.07f;                 // bitmap cell (m), aspect ratio 1
  float step_cells = 2.0f;            // no point moves more than this many cells per Δq step
  int max_neighs = 12;                // best-of-N in the gradient step
  int max_walks = 6;                  // random walks tried at a local minimum
  int max_walk_len = 16;              // steps per random walk (and blind walk)
  int max_samples = 24;               // neighbours per discomfort-descent step
  int max_attempts = 2;               // walk + descent escapes in posture correction
  int max_len = 6;                    // length of those walks
  int max_correction_steps = 60;      // bound on one discomfort descent
  float comfort_threshold = 1.25f;    // posture correction stops below this D
  float min_limb_sep = 0.15f;         // m: a new grasp this far from the sibling's at least
  float min_hand_foot_sep = 0.3f;     // m
  int stall_iterations = 40;          // "hasn't advanced in a long while"
  float crawl_distance = 1.0f;        // m crawled before crawling -> walking may fire
  float stretched = 0.65f;            // crawling: hand-foot distance over max reach (4.3 units)
  float grasp_spacing = 0.2f;         // m, generated grasps
  int max_step_candidates = 3;        // grasp points tried tentatively per self-loop test
  int neighbour_retries = 12;         // grasp-aware neighbour draws before returning q_cur
  float step_clearance = 0.12f;       // m, arc height of a limb moving to a new grasp
  int max_iterations = 200000;        // outer loop bound (besides the time budget)
  double budget_seconds = 10.0;       // wall-clock budget; over it the plan fails
  bool budget_cpu = false;            // measure the budget in this process's CPU time (std::clock)
                                      // instead: for benchmarks on a loaded machine, one plan at a time
  bool canned = true;                 // canned sequences for walk->crawl, crawl->walk, climb->walk
  // Full-chain IK (beyond the thesis, off = the thesis's 2-link IK only): when no grasp point the
  // 2-link limb IK reaches passes a step's test, grasps within full_ik_margin beyond the limb's
  // reach are tried by damped-least-squares IK over the root-to-extremity chain, which moves the
  // pelvis and trunk and keeps the other grasps (the fix the thesis names for its Fig. 5.13).
  bool full_ik = false;
  float full_ik_margin = 0.6f;        // m beyond the 2-link reach from the limb's base
  int full_ik_iterations = 30;        // DLS iterations per attempt
  float full_ik_damping = 0.05f;      // DLS damping λ (m)
  // Grasp surfaces (beyond the thesis): a limb is offered, on each surface of a fitting type, the
  // point nearest its tip, the two ends of the stretch within its reach and points every
  // surface_spacing between them (positions rounded to 1 mm along the surface).
  float surface_spacing = 0.1f;       // m
  bool smooth = true;                 // whole-body then per-limb smoothing
  int smooth_max_tries = 4000;        // interpolation attempts per constant-grasp stretch
  uint32_t seed = 1;
};

// ---------------------------------------------------------------------------------------------
// The plan
// ---------------------------------------------------------------------------------------------

// One keyframe: the pose and the state the thesis stores with it (for backtracking).
struct PlanState {
  Pose pose;
  std::array<int16_t, kLimbCount> grasp{-1, -1, -1, -1};  // grasp point index per limb, -1 free
  int8_t root = kFootA;                                   // the grasping extremity at the root
  Mode mode = Mode::kWalking;
  bool from_walk = false;  // produced by a random walk (backtrack candidates)
};

// The seven comfort heuristics (§4.3, §5.2), each in [1, inf), 1 ideal, angles in degrees and
// lengths in thesis units as printed: head_up 1+|θneck|/180; comfy_limbs 1+Σ|θ-θrest|/720 over
// elbows (rest +20°) and knees (rest -20°); balance 1+(x_COM - mean grasping x)²; upright_spine
// 1+|∠(hip-neck)+90|/90; limb_counter_balance 1+(|θarmA+θlegA|+|θarmB+θlegB|)/90 (angles from
// vertical of hand->shoulder and foot->hip); hang_down 1+((l_arm-y_arm)+(l_leg-y_leg))/4;
// knees_down 1+(|y_footA-y_kneeA|+|y_footB-y_kneeB|)².
enum Heuristic : uint8_t {
  kHeadUp = 1,
  kComfyLimbs = 2,
  kBalance = 4,
  kUprightSpine = 8,
  kCounterBalance = 16,
  kHangDown = 32,
  kKneesDown = 64,
};
// Table 5.1 as read here: walking balance, upright_spine, limb_counter_balance, comfy_limbs,
// head_up; climbing head_up, hang_down; swinging balance, upright_spine, head_up, hang_down;
// crawling head_up, knees_down.
uint8_t mode_heuristics(Mode m);
// The product of the heuristics in `set` (the discomfort D).
float discomfort(const FigureModel& m, const PlanState& st, uint8_t set);

struct PlanStats {
  bool success = false;
  std::string failure;  // why, when !success ("time budget", "cancelled", "no progress")
  double wall_seconds = 0.0;
  double correction_seconds = 0.0;  // in posture correction
  int raw_poses = 0;
  int smoothed_poses = 0;
  int backtracks = 0;
  int random_walks = 0;
  int mode_transitions = 0;  // edges between different modes
  int regrasps = 0;          // self-loops taken
  int turnarounds = 0;
  int resteps = 0;
  int canned = 0;            // canned sequences played
  int reach_failures = 0;    // grasp searches that reached none of the grasps within the limb's
                             // reach + full_ik_margin (IK out of reach, limits or collision)
  int chain_reaches = 0;     // grasps taken through the full-chain IK (Params::full_ik)
  int surface_grasps = 0;    // grasps taken on a grasp surface
  int iterations = 0;
  long long evaluations = 0;  // distance-map / discomfort evaluations
  std::array<int, 4> mode_poses{};  // raw poses per mode
};

struct Plan {
  std::vector<PlanState> states;  // smoothed when Params::smooth
  std::vector<GraspPoint> grasps;  // the grasp points the indices refer to (the scenario's, then
                                   // the surface points the plan holds)
  std::vector<GraspSurface> surfaces;  // scenario_surfaces()
  PlanStats stats;
};

struct Progress {
  float fraction = 0.0f;  // 1 - P/P_start of the best pose so far, over all milestones
  int poses = 0;
  Mode mode = Mode::kWalking;
};

struct PlanControl {
  std::function<void(const Progress&)> progress;  // called about every 200 iterations
  const std::atomic<bool>* cancel = nullptr;      // set from another thread to stop
};

// Plans `s` (validate() first: an invalid scenario is an error result, not a failed plan). A
// plan that does not reach the goal within the budget is returned with stats.success false and
// the poses it made.
Result<Plan> plan(const Scenario& s, const Params& params, const PlanControl& control = {});

// ---------------------------------------------------------------------------------------------
// Playback (playback.cpp)
// ---------------------------------------------------------------------------------------------

// Playback timing: seconds from each state to the next at `speed` m/s of the fastest point.
std::vector<float> keyframe_times(const FigureModel& m, const std::vector<PlanState>& states,
                                  float speed);

// Playback samples at `rate` Hz over keyframe_times(speed), in canonical coordinates with every
// limb that holds the same grasp at both ends of a segment put back on it by the 2-link IK per
// sample (the sample's `grasp` lists those limbs; released or arriving limbs are free).
// - linear (the thesis): coordinates interpolated linearly, so velocity breaks at every key.
// - spline (beyond the thesis): a cubic Hermite through the keys with Catmull-Rom tangents over
//   the non-uniform key times, zero at the ends and around mirror turn-arounds; where a limb
//   takes or releases a grasp its joints' tangents are the held side's IK rates. Velocity is
//   continuous at every key, grasp events included (C1). Joints are clamped to their limits.
//   With `world`, spline samples are checked against its bitmap (cell size `cell`); a segment
//   where a sample collides or a held grasp's IK fails is played linearly instead
//   (*fallback_segments counts them).
std::vector<PlanState> sample_plan(const FigureModel& m, const Plan& plan, float speed, float rate,
                                   bool spline, const Scenario* world = nullptr, float cell = 0.07f,
                                   int* fallback_segments = nullptr);

struct PlaybackMetrics {
  float max_velocity_jump = 0.0f;  // m/s: largest |Δv| of any figure point between samples
  float mean_jerk = 0.0f;          // m/s³: third difference, averaged over points and samples
  float grasp_drift = 0.0f;        // m: largest distance of a held tip from its grasp point
  int collisions = 0;              // samples colliding with the world's bitmap (with `world`)
};
// Measures a sampled playback; triples across a mirror turn-around (facing change) are left out.
PlaybackMetrics playback_metrics(const FigureModel& m, const Plan& plan, const std::vector<PlanState>& samples,
                                 float rate, const Scenario* world = nullptr, float cell = 0.07f);
// playback_metrics(...).max_velocity_jump: the "velocity break" of a sampled playback.
float max_velocity_jump(const FigureModel& m, const std::vector<PlanState>& samples, float rate);

}  // namespace anima::planner
