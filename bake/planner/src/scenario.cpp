// The scenario reader: strict JSON (unknown keys, wrong types and out-of-range numbers are
// errors naming the JSON path), then planner::validate.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "anima/bake/planner_scenario.h"

namespace anima::bake {
namespace {

using Json = nlohmann::json;

struct Bad {
  std::string message;
};

[[noreturn]] void bad(const std::string& path, const std::string& what) { throw Bad{path + ": " + what}; }

void only_keys(const Json& j, const std::string& path, std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known |= it.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      bad(path + "." + it.key(), "unknown key (known: " + list + ")");
    }
  }
}

const Json& need(const Json& j, const std::string& path, const char* key) {
  if (!j.is_object()) bad(path, "expected an object");
  auto it = j.find(key);
  if (it == j.end()) bad(path, std::string("missing \"") + key + "\"");
  return *it;
}

float number(const Json& j, const std::string& path) {
  if (!j.is_number()) bad(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v) || std::fabs(v) > 1e6) bad(path, "expected a finite number of magnitude <= 1e6");
  return float(v);
}

glm::vec2 point(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2) bad(path, "expected [x, y]");
  return {number(j[0], path + "[0]"), number(j[1], path + "[1]")};
}

std::string text(const Json& j, const std::string& path) {
  if (!j.is_string()) bad(path, "expected a string");
  return j.get<std::string>();
}

void read_params(const Json& j, planner::Params& p) {
  const std::string path = "params";
  if (!j.is_object()) bad(path, "expected an object");
  auto f = [&](const char* k, float& v, float lo, float hi) {
    if (auto it = j.find(k); it != j.end()) {
      v = number(*it, path + "." + k);
      if (!(v >= lo && v <= hi)) bad(path + "." + k, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  };
  auto i = [&](const char* k, int& v, int lo, int hi) {
    if (auto it = j.find(k); it != j.end()) {
      if (!it->is_number_integer()) bad(path + "." + k, "expected an integer");
      const long long x = it->get<long long>();
      if (x < lo || x > hi) bad(path + "." + k, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      v = int(x);
    }
  };
  only_keys(j, path, {"cell", "step_cells", "max_neighs", "max_walks", "max_walk_len", "max_samples",
                      "max_attempts", "max_len", "max_correction_steps", "comfort_threshold",
                      "min_limb_sep", "min_hand_foot_sep", "stall_iterations", "crawl_distance",
                      "stretched", "grasp_spacing", "max_step_candidates", "step_clearance",
                      "canned", "full_ik", "full_ik_margin", "full_ik_iterations", "full_ik_damping",
                      "surface_spacing"});
  f("cell", p.cell, 0.01f, 1.0f);
  f("step_cells", p.step_cells, 0.25f, 8.0f);
  i("max_neighs", p.max_neighs, 1, 1000);
  i("max_walks", p.max_walks, 1, 1000);
  i("max_walk_len", p.max_walk_len, 1, 1000);
  i("max_samples", p.max_samples, 1, 1000);
  i("max_attempts", p.max_attempts, 0, 100);
  i("max_len", p.max_len, 1, 1000);
  i("max_correction_steps", p.max_correction_steps, 0, 10000);
  f("comfort_threshold", p.comfort_threshold, 1.0f, 100.0f);
  f("min_limb_sep", p.min_limb_sep, 0.0f, 5.0f);
  f("min_hand_foot_sep", p.min_hand_foot_sep, 0.0f, 5.0f);
  i("stall_iterations", p.stall_iterations, 1, 100000);
  f("crawl_distance", p.crawl_distance, 0.0f, 100.0f);
  f("stretched", p.stretched, 0.1f, 1.0f);
  f("grasp_spacing", p.grasp_spacing, 0.02f, 10.0f);
  i("max_step_candidates", p.max_step_candidates, 1, 100);
  f("step_clearance", p.step_clearance, 0.0f, 1.0f);
  auto flag = [&](const char* k, bool& v) {
    if (auto it = j.find(k); it != j.end()) {
      if (!it->is_boolean()) bad(path + "." + k, "expected true or false");
      v = it->get<bool>();
    }
  };
  flag("canned", p.canned);
  flag("full_ik", p.full_ik);
  f("full_ik_margin", p.full_ik_margin, 0.0f, 5.0f);
  i("full_ik_iterations", p.full_ik_iterations, 1, 1000);
  f("full_ik_damping", p.full_ik_damping, 0.0001f, 10.0f);
  f("surface_spacing", p.surface_spacing, 0.01f, 10.0f);
}

planner::GraspType grasp_type(const Json& j, const std::string& path) {
  const std::string t = text(j, path);
  if (t == "pendent") return planner::GraspType::kPendent;
  if (t == "load") return planner::GraspType::kLoad;
  if (t == "hybrid") return planner::GraspType::kHybrid;
  bad(path, "unknown grasp type '" + t + "' (pendent, load or hybrid)");
}

// Grasp surfaces (beyond the thesis): {"from": [x, y], "to": [x, y], "type": ...}; without a type,
// the type its normal (left of from -> to) gives.
void read_surfaces(const Json& j, planner::Scenario& s) {
  if (!j.is_array()) bad("grasp_surfaces", "expected an array");
  if (j.size() > 10000) bad("grasp_surfaces", "more than 10000 grasp surfaces");
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string p = "grasp_surfaces[" + std::to_string(i) + "]";
    if (!j[i].is_object()) bad(p, "expected {\"from\": [x, y], \"to\": [x, y], \"type\": ...}");
    only_keys(j[i], p, {"from", "to", "type"});
    planner::GraspSurface g;
    g.from = point(need(j[i], p, "from"), p + ".from");
    g.to = point(need(j[i], p, "to"), p + ".to");
    if (glm::length(g.to - g.from) < 0.01f) bad(p, "zero length (from and to closer than 1 cm)");
    auto t = j[i].find("type");
    g.type = t != j[i].end() ? grasp_type(*t, p + ".type") : planner::type_from_normal(planner::surface_normal(g));
    s.surfaces.push_back(g);
  }
}

PlannerScenarioFile read(const Json& root, const planner::Params& defaults) {
  PlannerScenarioFile out;
  out.params = defaults;
  planner::Scenario& s = out.scenario;
  if (!root.is_object()) bad("$", "expected an object");
  only_keys(root, "$", {"anima_planner_scenario", "name", "comment", "bounds", "obstacles", "grasps",
                        "grasp_surfaces", "start", "goal", "milestones", "params"});
  const Json& ver = need(root, "$", "anima_planner_scenario");
  if (!ver.is_number_integer() || ver.get<long long>() != 1) {
    bad("anima_planner_scenario", "unknown version " + ver.dump() + " (this build reads version 1)");
  }
  if (auto it = root.find("name"); it != root.end()) s.name = text(*it, "name");
  const Json& b = need(root, "$", "bounds");
  if (!b.is_array() || b.size() != 4) bad("bounds", "expected [xmin, ymin, xmax, ymax]");
  s.bounds = {number(b[0], "bounds[0]"), number(b[1], "bounds[1]"), number(b[2], "bounds[2]"), number(b[3], "bounds[3]")};
  const Json& obs = need(root, "$", "obstacles");
  if (!obs.is_array()) bad("obstacles", "expected an array of polygons");
  if (obs.size() > 10000) bad("obstacles", "more than 10000 polygons");
  for (size_t i = 0; i < obs.size(); ++i) {
    const std::string p = "obstacles[" + std::to_string(i) + "]";
    if (!obs[i].is_array()) bad(p, "expected a polygon: an array of [x, y]");
    if (obs[i].size() > 4096) bad(p, "more than 4096 vertices");
    std::vector<glm::vec2> poly;
    for (size_t k = 0; k < obs[i].size(); ++k) poly.push_back(point(obs[i][k], p + "[" + std::to_string(k) + "]"));
    s.obstacles.push_back(std::move(poly));
  }
  if (auto it = root.find("grasps"); it != root.end() && it->is_string()) {
    if (it->get<std::string>() != "surfaces") bad("grasps", "expected an array of grasp points or \"surfaces\"");
    s.edge_surfaces = true;
  } else if (it != root.end()) {
    if (!it->is_array()) bad("grasps", "expected an array of grasp points or \"surfaces\"");
    if (it->size() > 100000) bad("grasps", "more than 100000 grasp points");
    for (size_t i = 0; i < it->size(); ++i) {
      const std::string p = "grasps[" + std::to_string(i) + "]";
      const Json& g = (*it)[i];
      if (!g.is_object()) bad(p, "expected {\"at\": [x, y], \"type\": ...}");
      only_keys(g, p, {"at", "type"});
      planner::GraspPoint gp;
      gp.at = point(need(g, p, "at"), p + ".at");
      gp.type = grasp_type(need(g, p, "type"), p + ".type");
      s.grasps.push_back(gp);
    }
  }
  if (auto it = root.find("grasp_surfaces"); it != root.end()) read_surfaces(*it, s);
  const Json& st = need(root, "$", "start");
  if (!st.is_object()) bad("start", "expected an object");
  only_keys(st, "start", {"position", "facing", "mode"});
  s.start = point(need(st, "start", "position"), "start.position");
  if (auto it = st.find("facing"); it != st.end()) {
    const std::string f = text(*it, "start.facing");
    if (f == "right") s.start_facing = 1;
    else if (f == "left") s.start_facing = -1;
    else bad("start.facing", "expected \"left\" or \"right\"");
  }
  if (auto it = st.find("mode"); it != st.end()) {
    const std::string m = text(*it, "start.mode");
    if (m == "walking") s.start_mode = planner::Mode::kWalking;
    else if (m == "swinging") s.start_mode = planner::Mode::kSwinging;
    else if (m == "climbing") s.start_mode = planner::Mode::kClimbing;
    else if (m == "crawling") s.start_mode = planner::Mode::kCrawling;
    else bad("start.mode", "expected \"walking\", \"climbing\", \"swinging\" or \"crawling\"");
  }
  const Json& g = need(root, "$", "goal");
  if (!g.is_object()) bad("goal", "expected an object");
  only_keys(g, "goal", {"position", "radius"});
  s.goal = point(need(g, "goal", "position"), "goal.position");
  if (auto it = g.find("radius"); it != g.end()) {
    s.goal_radius = number(*it, "goal.radius");
    if (!(s.goal_radius > 0.0f)) bad("goal.radius", "must be positive");
  }
  if (auto it = root.find("milestones"); it != root.end()) {
    if (!it->is_array()) bad("milestones", "expected an array of [x, y]");
    if (it->size() > 1000) bad("milestones", "more than 1000 milestones");
    for (size_t i = 0; i < it->size(); ++i) s.milestones.push_back(point((*it)[i], "milestones[" + std::to_string(i) + "]"));
  }
  if (auto it = root.find("params"); it != root.end()) read_params(*it, out.params);
  return out;
}

}  // namespace

Result<PlannerScenarioFile> parse_planner_scenario(std::string_view text, std::string_view source,
                                                   const planner::Params& defaults) {
  const std::string src(source);
  if (text.size() > kMaxScenarioBytes) return make_error(src + ": larger than 16 MiB");
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {
    std::string what = e.what();
    if (auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    return make_error(src + ": not valid JSON: " + what);
  }
  PlannerScenarioFile out;
  try {
    out = read(root, defaults);
  } catch (const Bad& b) {
    return make_error(src + ": " + b.message);
  } catch (const Json::exception& e) {
    return make_error(src + ": " + e.what());
  }
  if (auto r = planner::validate(out.scenario, out.params); !r) return make_error(src + ": " + r.error().message);
  return out;
}

Result<PlannerScenarioFile> load_planner_scenario(const std::string& path, const planner::Params& defaults) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return make_error(path + ": cannot open");
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  if (size < 0) return make_error(path + ": cannot read");
  if (size_t(size) > kMaxScenarioBytes) return make_error(path + ": larger than 16 MiB");
  f.seekg(0);
  std::string text(size_t(size), '\0');
  f.read(text.data(), size);
  if (!f) return make_error(path + ": cannot read");
  return parse_planner_scenario(text, path, defaults);
}

}  // namespace anima::bake
