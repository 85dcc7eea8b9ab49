// Planner scenario files (docs/planner.md, "Scenario files"): JSON, metres, y up. Shared by
// `anima-bake plan` and the game's climbing-gym mode; the runtime planner itself reads no files.
#pragma once

#include <string>
#include <string_view>

#include "anima/core/result.h"
#include "anima/planner/planner.h"

namespace anima::bake {

struct PlannerScenarioFile {
  planner::Scenario scenario;
  planner::Params params;  // defaults, overridden by the optional "params" object
};

inline constexpr size_t kMaxScenarioBytes = size_t(16) << 20;

// Parses a scenario. Errors are one line "SOURCE: PATH: what" (PATH a JSON path such as
// obstacles[2][1]); the scenario is then validated (anima::planner::validate), so a
// self-intersecting polygon, a start inside an obstacle or a goal the distance map cannot reach
// is an error here too. `params` starts from `defaults` before the file's "params" object.
Result<PlannerScenarioFile> parse_planner_scenario(std::string_view text, std::string_view source,
                                                   const planner::Params& defaults = {});
Result<PlannerScenarioFile> load_planner_scenario(const std::string& path,
                                                  const planner::Params& defaults = {});

}  // namespace anima::bake

#include <span>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/skeleton.h"

namespace anima::bake {

// One line of JSON: success, wall time, poses before and after smoothing, backtracks, random
// walks, mode transitions, time in posture correction and the rest of PlanStats.
std::string plan_stats_json(const planner::Scenario& s, const planner::Params& p,
                            const planner::PlanStats& stats);

// The plan on a humanoid skeleton (joint names of content/humanoid: Hips, Spine, ..., LeftUpperArm,
// RightLowerLeg): planar x -> world +Z, y -> +Y, limbs A -> Left, B -> Right; each bone points
// along its planar link, the feet stay level, and each frame is shifted so that the humanoid's
// root extremity (sole or hand) lies on the figure's. Frames at `rate` Hz are the samples of
// planner::sample_plan (linear: the thesis's playback; `spline`: the C1 spline playback, checked
// against `world`'s bitmap when given); the pin offset is a mean over the limbs weighted 1 while
// a limb holds and fading to 0 over 0.25 s around its grasp events, so they do not make the
// humanoid jump.
// No root track.
Result<Clip> plan_to_clip(const planner::Plan& plan, const planner::Params& params,
                          const Skeleton& skeleton, float speed, const std::string& name,
                          float rate = 30.0f, bool spline = false, const planner::Scenario* world = nullptr);

// Joint-space local transforms of one planner state (same mapping as plan_to_clip); `out` has
// skeleton.joint_count() entries. False when the skeleton lacks a humanoid joint.
bool plan_state_to_pose(const planner::PlanState& st, const planner::FigureModel& m,
                        const Skeleton& skeleton, std::span<Transform> out);

// A static triangle mesh placed beside the character in an exported glTF (export_gltf).
struct PlannerMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<uint32_t> indices;
};

// The obstacles extruded across the sagittal plane (x -> +Z, y -> +Y, X from -width/2 to
// +width/2), triangulated by ear clipping, and one small marker per grasp point.
PlannerMesh scenario_obstacle_mesh(const planner::Scenario& s, float width = 1.0f);
// Ear clipping of a simple polygon: triangles as vertex index triples, counter-clockwise.
std::vector<uint32_t> triangulate_polygon(const std::vector<glm::vec2>& poly);
PlannerMesh scenario_grasp_mesh(const std::vector<planner::GraspPoint>& grasps, float size = 0.04f);

}  // namespace anima::bake
