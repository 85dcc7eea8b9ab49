// The climbing gym ("climbing_gym"): a side view of a planner course (content/planner/*.json:
// obstacles outlined, grasp points as coloured crosses: load green, pendent blue, hybrid orange),
// the grasp-based planner (runtime/planner, docs/planner.md) running on a worker thread with its
// progress in the HUD, then the character performing the plan. Click in the course to set a new
// goal for the centre of mass (planned from where the character stands); Q/E change the course,
// Space replans to the course's own goal. The character shows the humanoid when its skeleton has the
// humanoid's joint names, and always the planar figure as lines.
//
// The plan is seeded and deterministic; playback starts kThinkSeconds of game time after the
// request (or when the plan arrives, if later), so headless runs show the same frames whenever
// planning finishes within that time.
#include <imgui.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "anima/bake/planner_scenario.h"
#include "anima/core/pose.h"
#include "mode.h"
#include "world.h"

namespace game {
namespace {

namespace ap = anima::planner;

constexpr float kThinkSeconds = 0.5f;
// The course's plane lies at world X = kPlaneX, past the free-roam arena's props (radius 16 m
// about the origin), which the camera then has behind it.
constexpr float kPlaneX = 30.0f;
constexpr float kSpeed = 1.0f;  // m/s of the fastest point during playback
const char* const kCourses[] = {"climbing", "walking", "monkey_bars", "crawling", "complex",
                                "monkey_bars_surfaces"};  // grasp surfaces: one continuous bar

// A plan request running on its own thread.
struct Job {
  ap::Scenario scenario;
  ap::Params params;
  std::atomic<float> progress{0.0f};
  std::atomic<bool> cancel{false};
  std::atomic<bool> done{false};
  anima::Result<ap::Plan> result{anima::make_error("not run")};
  std::thread thread;

  void start() {
    thread = std::thread([this] {
      ap::PlanControl c;
      c.cancel = &cancel;
      c.progress = [this](const ap::Progress& p) { progress.store(p.fraction, std::memory_order_relaxed); };
      result = ap::plan(scenario, params, c);
      done.store(true, std::memory_order_release);
    });
  }
  ~Job() {
    cancel = true;
    if (thread.joinable()) thread.join();
  }
};

class ClimbingGymMode final : public GameMode {
 public:
  const char* name() const override { return "climbing_gym"; }
  const char* keys() const override { return "click goal  Q/E course  Space replan"; }

  void init(World& w) override {
    const char* env = std::getenv("ANIMA_PLANNER_SCENARIO");
    if (env && *env) {
      auto f = anima::bake::load_planner_scenario(env);
      if (f) courses_.push_back(std::move(*f));
      else load_error_ = f.error().message;
    }
    for (const char* c : kCourses) {
      auto f = anima::bake::load_planner_scenario(std::string(ANIMA_PLANNER_CONTENT) + "/" + c + ".json");
      if (f) courses_.push_back(std::move(*f));
      else if (load_error_.empty()) load_error_ = f.error().message;
    }
    const size_t joints = size_t(w.content().characters[size_t(w.hero().asset)].model->skeleton().joint_count());
    local_.resize(joints);
    model_.resize(joints);
  }

  void enter(World& w, const GameMode*) override {
    w.camera().yaw = 0.5f * kPi;  // look along +X: the course's plane (Z, Y) side on, +Z right
    w.camera().pitch = 0.05f;
    w.camera().distance = 6.5f;
    if (!courses_.empty() && !job_ && !plan_) request(w, courses_[size_t(course_)].scenario);
  }

  void leave(World&) override { job_.reset(); }

  void update(World& w, const InputState& in, float dt) override {
    if (courses_.empty()) return;
    const int n = int(courses_.size());
    if (in.pressed(Key::kE) || in.pressed(Key::kQ)) {
      course_ = (course_ + (in.pressed(Key::kE) ? 1 : n - 1)) % n;
      plan_.reset();
      request(w, courses_[size_t(course_)].scenario);
    }
    if (in.pressed(Key::kSpace)) {
      plan_.reset();
      request(w, courses_[size_t(course_)].scenario);
    }
    if (job_ && job_->done.load(std::memory_order_acquire) && w.time() >= play_at_) {
      job_->thread.join();
      if (job_->result) {
        plan_ = std::make_unique<ap::Plan>(std::move(*job_->result));
        times_ = ap::keyframe_times(figure_, plan_->states, kSpeed);
        pose_keys(w, plan_->states);
        status_.clear();
        if (!plan_->stats.success) status_ = "no plan: " + plan_->stats.failure;
        char b[160];
        std::snprintf(b, sizeof b, "%.0f ms, %d poses, %d backtracks", plan_->stats.wall_seconds * 1e3,
                      plan_->stats.smoothed_poses, plan_->stats.backtracks);
        stats_line_ = b;
      } else {
        status_ = job_->result.error().message;
      }
      job_.reset();
      play_time_ = 0.0f;
    }
    if (plan_ && !times_.empty()) play_time_ = std::min(play_time_ + dt, times_.back() + 1.0f);
  }

  CameraGoal camera(World& w) override {
    CameraGoal g;
    g.subject_height = 1.8f;
    g.focus = focus_;
    g.frame = !framed_;
    framed_ = true;
    (void)w;
    return g;
  }

  void build_frame(World& w, FrameBuilder& fb) override {
    if (courses_.empty()) return;
    const ap::Scenario& s = shown_;
    auto P = [](glm::vec2 p, float x = 0.0f) { return glm::vec3(kPlaneX + x, p.y, p.x); };
    const glm::vec4 wall(0.85f, 0.82f, 0.75f, 1.0f);
    for (const auto& poly : s.obstacles) {
      for (size_t i = 0; i < poly.size(); ++i) {
        const glm::vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        fb.line(P(a, 0.4f), P(b, 0.4f), wall);
        fb.line(P(a, -0.4f), P(b, -0.4f), wall);
        fb.line(P(a, 0.4f), P(a, -0.4f), wall);
      }
    }
    auto type_colour = [](ap::GraspType t) {
      return t == ap::GraspType::kLoad ? glm::vec4(0.2f, 0.9f, 0.2f, 1.0f)
             : t == ap::GraspType::kPendent ? glm::vec4(0.3f, 0.4f, 1.0f, 1.0f)
                                            : glm::vec4(1.0f, 0.6f, 0.1f, 1.0f);
    };
    const auto& grasps = plan_ ? plan_->grasps : grasps_shown_;
    for (const ap::GraspPoint& g : grasps) {
      const glm::vec4 c = type_colour(g.type);
      const float r = 0.04f;
      fb.line(P(g.at + glm::vec2(-r, -r), 0.42f), P(g.at + glm::vec2(r, r), 0.42f), c);
      fb.line(P(g.at + glm::vec2(-r, r), 0.42f), P(g.at + glm::vec2(r, -r), 0.42f), c);
    }
    for (const ap::GraspSurface& g : plan_ ? plan_->surfaces : ap::scenario_surfaces(s)) {  // grasp surfaces: lines
      const glm::vec4 c = type_colour(g.type);
      fb.line(P(g.from, 0.42f), P(g.to, 0.42f), c);
    }
    const glm::vec4 goal_c(1.0f, 0.2f, 1.0f, 1.0f);
    for (int i = 0; i < 16; ++i) {
      const float a0 = float(i) * kPi / 8, a1 = float(i + 1) * kPi / 8;
      fb.line(P(s.goal + s.goal_radius * glm::vec2(std::cos(a0), std::sin(a0)), 0.42f),
              P(s.goal + s.goal_radius * glm::vec2(std::cos(a1), std::sin(a1)), 0.42f), goal_c);
    }
    // The figure: the plan's pose now, or the start pose while planning.
    ap::PlanState st0, st1;
    float u = 0.0f;
    if (plan_ && !plan_->states.empty()) {
      size_t k = 0;
      while (k + 1 < times_.size() && times_[k + 1] < play_time_) ++k;
      const size_t k1 = std::min(k + 1, times_.size() - 1);
      st0 = plan_->states[k];
      st1 = plan_->states[k1];
      key0_ = k;
      key1_ = k1;
      const float span = times_[k1] - times_[k];
      u = span > 0 ? std::clamp((play_time_ - times_[k]) / span, 0.0f, 1.0f) : 0.0f;
    } else {
      st0.pose = s.start_mode == ap::Mode::kSwinging ? ap::hanging_pose(figure_, s.start, s.start_facing)
                                                     : ap::standing_pose(figure_, s.start, s.start_facing);
      st0.grasp = {-1, -1, -1, -1};
      st0.grasp[s.start_mode == ap::Mode::kSwinging ? ap::kHandA : ap::kFootA] = 0;
      st1 = st0;
    }
    const ap::Points p0 = ap::figure_points(figure_, st0.pose), p1 = ap::figure_points(figure_, st1.pose);
    ap::Points pts;
    for (int i = 0; i < ap::kPointCount; ++i) pts[size_t(i)] = glm::mix(p0[size_t(i)], p1[size_t(i)], u);
    const glm::vec4 fig(0.1f, 0.1f, 0.1f, 1.0f);
    const int links[10][2] = {{ap::kNeckPt, ap::kHeadTop}, {ap::kPelvis, ap::kNeckPt}, {ap::kNeckPt, ap::kElbowAPt},
                              {ap::kElbowAPt, ap::kHandAPt}, {ap::kNeckPt, ap::kElbowBPt}, {ap::kElbowBPt, ap::kHandBPt},
                              {ap::kPelvis, ap::kKneeAPt}, {ap::kKneeAPt, ap::kFootAPt}, {ap::kPelvis, ap::kKneeBPt},
                              {ap::kKneeBPt, ap::kFootBPt}};
    for (const auto& l : links) fb.line(P(pts[size_t(l[0])], -0.45f), P(pts[size_t(l[1])], -0.45f), fig);
    focus_ = glm::vec3(kPlaneX, std::max(1.0f, ap::figure_com(figure_, pts).y), ap::figure_com(figure_, pts).x);

    // The humanoid: keyframe poses made once per plan (pose_keys), blended here.
    const CharacterAsset& a = w.content().characters[size_t(w.hero().asset)];
    const anima::Skeleton& sk = a.model->skeleton();
    const size_t n = size_t(sk.joint_count());
    if (!humanoid_ || keys_.empty() || local_.size() != n) return;
    const size_t k0 = plan_ ? key0_ : 0, k1 = plan_ ? key1_ : 0;
    for (size_t j = 0; j < n; ++j) {
      const anima::Transform& x = keys_[k0 * n + j];
      const anima::Transform& y = keys_[k1 * n + j];
      local_[j].translation = glm::mix(x.translation, y.translation, u);
      local_[j].rotation = glm::normalize(glm::slerp(x.rotation, y.rotation, u));
      local_[j].scale = x.scale;
    }
    anima::fk_matrices(sk, local_, model_);
    fb.character(a, model_, glm::translate(glm::mat4(1.0f), glm::vec3(kPlaneX, 0.0f, 0.0f)), a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.8f, 0.8f, 0.85f));
  }

  void hud_status(World&) override {
    if (courses_.empty()) {
      ImGui::TextWrapped("no course: %s", load_error_.c_str());
      return;
    }
    ImGui::Text("course  %s", shown_.name.c_str());
    if (job_) {
      ImGui::Text("planning  %3.0f%%", 100.0f * job_->progress.load(std::memory_order_relaxed));
    } else if (plan_) {
      ImGui::Text("plan  %s", stats_line_.c_str());
      const size_t k = plan_->states.empty() ? 0 : std::min(plan_->states.size() - 1, frame_index());
      if (!plan_->states.empty()) ImGui::Text("mode  %s", ap::mode_name(plan_->states[k].mode));
    }
    if (!status_.empty()) ImGui::TextWrapped("%s", status_.c_str());
  }

  void hud_panels(World& w, HudContext&) override {
    // A click (press and release without dragging the camera) on the course sets the goal.
    ImGuiIO& io = ImGui::GetIO();
    if (courses_.empty() || io.WantCaptureMouse || !ImGui::IsMouseReleased(0)) return;
    if (io.MouseDragMaxDistanceSqr[0] > 25.0f) return;
    const SceneView& v = w.last_view();
    const glm::vec2 ndc(2.0f * io.MousePos.x / io.DisplaySize.x - 1.0f, 2.0f * io.MousePos.y / io.DisplaySize.y - 1.0f);
    const glm::mat4 inv = glm::inverse(v.proj * v.view);
    glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
    a /= a.w;
    b /= b.w;
    if (std::fabs(b.x - a.x) < 1e-6f) return;
    const float t = (kPlaneX - a.x) / (b.x - a.x);
    const glm::vec3 hit = glm::vec3(a) + t * (glm::vec3(b) - glm::vec3(a));
    ap::Scenario s = courses_[size_t(course_)].scenario;
    if (plan_ && plan_->stats.success && !plan_->states.empty()) {
      // From where the character stands now (the end of the last plan).
      const ap::PlanState& end = plan_->states.back();
      const int limb = end.mode == ap::Mode::kSwinging ? (end.grasp[ap::kHandA] >= 0 ? ap::kHandA : ap::kHandB)
                                                       : (end.grasp[ap::kFootA] >= 0 ? ap::kFootA : ap::kFootB);
      if (end.grasp[size_t(limb)] >= 0 && (end.mode == ap::Mode::kWalking || end.mode == ap::Mode::kSwinging)) {
        s.start = plan_->grasps[size_t(end.grasp[size_t(limb)])].at;
        s.start_mode = end.mode;
        s.start_facing = end.pose.facing;
      }
    }
    s.goal = {hit.z, hit.y};
    s.milestones.clear();
    if (auto r = ap::validate(s, courses_[size_t(course_)].params); !r) {
      status_ = r.error().message;
      return;
    }
    plan_.reset();
    request(w, s);
  }

 private:
  void request(World& w, const ap::Scenario& s) {
    job_.reset();
    shown_ = s;
    grasps_shown_ = s.grasps.empty() && ap::scenario_surfaces(s).empty() ? ap::generate_grasps(s, courses_[size_t(course_)].params.grasp_spacing) : s.grasps;
    auto job = std::make_unique<Job>();
    job->scenario = s;
    job->params = courses_[size_t(course_)].params;
    job->params.seed = w.options().seed;
    job->params.budget_seconds = 20.0;
    job->start();
    job_ = std::move(job);
    play_at_ = w.time() + kThinkSeconds;
    status_.clear();
    // The start pose for the humanoid while planning.
    ap::PlanState st;
    st.pose = s.start_mode == ap::Mode::kSwinging ? ap::hanging_pose(figure_, s.start, s.start_facing)
                                                  : ap::standing_pose(figure_, s.start, s.start_facing);
    st.grasp = {-1, -1, -1, -1};
    pose_keys(w, {st});
  }

  // Humanoid local transforms of every keyframe (allocates once per plan, not per frame).
  void pose_keys(World& w, const std::vector<ap::PlanState>& states) {
    const anima::Skeleton& sk = w.content().characters[size_t(w.hero().asset)].model->skeleton();
    const size_t n = size_t(sk.joint_count());
    keys_.assign(states.size() * n, anima::Transform{});
    humanoid_ = true;
    for (size_t i = 0; i < states.size() && humanoid_; ++i) {
      humanoid_ = anima::bake::plan_state_to_pose(states[i], figure_, sk, std::span<anima::Transform>(keys_.data() + i * n, n));
    }
  }

  size_t frame_index() const {
    size_t k = 0;
    while (k + 1 < times_.size() && times_[k + 1] < play_time_) ++k;
    return k;
  }

  std::vector<anima::bake::PlannerScenarioFile> courses_;
  std::string load_error_;
  int course_ = 0;
  ap::Scenario shown_;
  std::vector<ap::GraspPoint> grasps_shown_;
  ap::FigureModel figure_ = ap::thesis_figure(1.75f / 3.2f);
  std::unique_ptr<Job> job_;
  std::unique_ptr<ap::Plan> plan_;
  std::vector<float> times_;
  float play_time_ = 0.0f;
  float play_at_ = 0.0f;
  std::string status_, stats_line_;
  glm::vec3 focus_{0.0f, 1.0f, 0.0f};
  bool framed_ = false;
  std::vector<anima::Transform> local_, keys_;
  size_t key0_ = 0, key1_ = 0;
  bool humanoid_ = false;
  std::vector<glm::mat4> model_;
};

}  // namespace

std::unique_ptr<GameMode> make_climbing_gym_mode() { return std::make_unique<ClimbingGymMode>(); }

}  // namespace game
