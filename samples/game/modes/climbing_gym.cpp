// The climbing gym ("climbing_gym"): a side view of a planner course (content/planner/*.json:
// obstacles outlined, grasp points as coloured crosses: load green, pendent blue, hybrid orange),
// the grasp-based planner (runtime/planner, docs/planner.md) running on a worker thread with its
// progress in the HUD, then the character performing the plan. Click in the course to set a new
// goal for the centre of mass (planned from where the character stands); Q/E change the course
// (`--scenario FILE.json` first, then content/planner/*.json and content/planner/heldout/*.json),
// Space replans to the course's own goal. The plan plays with the C1 spline playback
// (planner::sample_plan, checked against the course's bitmap) or, X or the HUD's checkbox, the
// thesis's linear playback; Z or the checkbox switches the full-chain IK option and replans. The
// character shows the humanoid when its skeleton has the humanoid's joint names (bake::plan_to_clip
// of the same playback), and always the planar figure as lines.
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
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "anima/bake/planner_scenario.h"
#include "anima/core/clip.h"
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
constexpr float kRate = 60.0f;  // playback samples per second (blended between in between frames)
const char* const kCourses[] = {"climbing", "walking", "monkey_bars", "crawling", "complex",
                                "monkey_bars_surfaces"};  // grasp surfaces: one continuous bar

// Both playbacks of one plan: the figure's samples, the humanoid's clip (when the skeleton has the
// humanoid's joints) and the largest velocity jump.
struct Playback {
  std::vector<ap::PlanState> samples;
  std::unique_ptr<anima::Clip> clip;
  float max_jump = 0.0f;
  int fallbacks = 0;
};

// A plan request running on its own thread: planning, then both playbacks sampled.
struct Job {
  ap::Scenario scenario;
  ap::Params params;
  const anima::Skeleton* skeleton = nullptr;
  std::atomic<float> progress{0.0f};
  std::atomic<bool> cancel{false};
  std::atomic<bool> done{false};
  anima::Result<ap::Plan> result{anima::make_error("not run")};
  Playback playback[2];  // linear (the thesis), spline
  std::thread thread;

  void start() {
    thread = std::thread([this] {
      ap::PlanControl c;
      c.cancel = &cancel;
      c.progress = [this](const ap::Progress& p) { progress.store(p.fraction, std::memory_order_relaxed); };
      result = ap::plan(scenario, params, c);
      if (result && !result->states.empty() && !cancel.load()) {
        const ap::FigureModel m = ap::thesis_figure(params.figure_scale);
        for (int i = 0; i < 2; ++i) {
          Playback& p = playback[i];
          p.samples = ap::sample_plan(m, *result, kSpeed, kRate, i == 1, &scenario, params.cell, &p.fallbacks);
          p.max_jump = ap::max_velocity_jump(m, p.samples, kRate);
          if (skeleton) {
            auto clip = anima::bake::plan_to_clip(*result, params, *skeleton, kSpeed, "gym", kRate, i == 1, &scenario);
            if (clip && clip->frame_count() == int(p.samples.size())) p.clip = std::make_unique<anima::Clip>(std::move(*clip));
          }
        }
      }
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
  const char* keys() const override { return "click goal  Q/E course  Space replan  X spline/linear  Z full-chain IK"; }

  void init(World& w) override {
    // --scenario (or $ANIMA_PLANNER_SCENARIO) first, then the five demonstrations, the other
    // shipped courses and the held-out variants, each in name order.
    std::vector<std::string> files;
    const char* env = std::getenv("ANIMA_PLANNER_SCENARIO");
    if (!w.options().scenario.empty()) files.push_back(w.options().scenario);
    else if (env && *env) files.push_back(env);
    const std::string dir = ANIMA_PLANNER_CONTENT;
    for (const char* c : kCourses) files.push_back(dir + "/" + c + ".json");
    for (const std::string& sub : {dir, dir + "/heldout"}) {
      std::vector<std::string> more;
      std::error_code ec;
      for (const auto& e : std::filesystem::directory_iterator(sub, ec)) {
        if (e.path().extension() == ".json") more.push_back(e.path().string());
      }
      std::sort(more.begin(), more.end());
      auto same = [](const std::string& a, const std::string& b) {
        std::error_code e1;
        return std::filesystem::equivalent(a, b, e1);
      };
      for (const std::string& f : more) {
        if (std::none_of(files.begin(), files.end(), [&](const std::string& g) { return same(f, g); })) files.push_back(f);
      }
    }
    for (const std::string& file : files) {
      auto f = anima::bake::load_planner_scenario(file);
      if (f) {
        courses_.push_back(std::move(*f));
        const std::string rel = file.rfind(dir + "/", 0) == 0 ? file.substr(dir.size() + 1) : file;
        course_files_.push_back(rel);
      } else if (load_error_.empty()) {
        load_error_ = f.error().message;
      }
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
    if (in.pressed(Key::kX)) spline_ = !spline_;
    if (in.pressed(Key::kZ)) {
      full_ik_ = !full_ik_;
      plan_.reset();
      request(w, shown_);
    }
    if (job_ && job_->done.load(std::memory_order_acquire) && w.time() >= play_at_) {
      job_->thread.join();
      if (job_->result) {
        plan_ = std::make_unique<ap::Plan>(std::move(*job_->result));
        for (int i = 0; i < 2; ++i) playback_[i] = std::move(job_->playback[i]);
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
    const Playback& pb = playback_[spline_ ? 1 : 0];
    if (plan_ && !pb.samples.empty()) play_time_ = std::min(play_time_ + dt, float(pb.samples.size() - 1) / kRate + 1.0f);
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
    // The figure: the playback's samples now (blended between the two around the time), or the
    // start pose while planning.
    ap::PlanState st0, st1;
    float u = 0.0f;
    const Playback& pb = playback_[spline_ ? 1 : 0];
    size_t f0 = 0, f1 = 0;
    if (plan_ && !pb.samples.empty()) {
      const float at = std::clamp(play_time_ * kRate, 0.0f, float(pb.samples.size() - 1));
      f0 = size_t(at);
      f1 = std::min(f0 + 1, pb.samples.size() - 1);
      u = at - float(f0);
      st0 = pb.samples[f0];
      st1 = pb.samples[f1];
    } else {
      st0.pose = s.start_mode == ap::Mode::kSwinging ? ap::hanging_pose(figure_, s.start, s.start_facing)
                                                     : ap::standing_pose(figure_, s.start, s.start_facing);
      st0.grasp = {-1, -1, -1, -1};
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

    // The humanoid: the playback's clip (made on the worker thread), blended here; the start pose
    // while planning.
    const CharacterAsset& a = w.content().characters[size_t(w.hero().asset)];
    const anima::Skeleton& sk = a.model->skeleton();
    const size_t n = size_t(sk.joint_count());
    if (local_.size() != n) return;
    std::span<const anima::Transform> x, y;
    if (plan_ && pb.clip) {
      x = pb.clip->frame(int(f0));
      y = pb.clip->frame(int(f1));
    } else if (!plan_ && start_ok_) {
      x = y = start_pose_;
    } else {
      return;
    }
    for (size_t j = 0; j < n; ++j) {
      local_[j].translation = glm::mix(x[j].translation, y[j].translation, u);
      local_[j].rotation = glm::normalize(glm::slerp(x[j].rotation, y[j].rotation, u));
      local_[j].scale = x[j].scale;
    }
    anima::fk_matrices(sk, local_, model_);
    fb.character(a, model_, glm::translate(glm::mat4(1.0f), glm::vec3(kPlaneX, 0.0f, 0.0f)), a.has_vertex_colors ? glm::vec3(1.0f) : glm::vec3(0.8f, 0.8f, 0.85f));
  }

  void hud_status(World& w) override {
    if (courses_.empty()) {
      ImGui::TextWrapped("no course: %s", load_error_.c_str());
      return;
    }
    ImGui::Text("course  %d/%d %s (%s)", course_ + 1, int(courses_.size()), course_files_[size_t(course_)].c_str(),
                shown_.name.c_str());
    if (job_) {
      ImGui::Text("planning  %3.0f%%", 100.0f * job_->progress.load(std::memory_order_relaxed));
    } else if (plan_) {
      ImGui::Text("plan  %s", stats_line_.c_str());
      const Playback& pb = playback_[spline_ ? 1 : 0];
      if (!pb.samples.empty()) {
        const size_t f = std::min(pb.samples.size() - 1, size_t(std::max(0.0f, play_time_ * kRate)));
        ImGui::Text("mode  %s", ap::mode_name(pb.samples[f].mode));
      }
      ImGui::Text("largest velocity jump  %s %.2f m/s (%s %.2f m/s)", spline_ ? "spline" : "linear", pb.max_jump,
                  spline_ ? "linear" : "spline", playback_[spline_ ? 0 : 1].max_jump);
    }
    ImGui::Checkbox("spline playback (X)", &spline_);
    if (ImGui::Checkbox("full-chain IK (Z)", &full_ik_)) {
      plan_.reset();
      request(w, shown_);
    }
    ImGui::Text("playback  %s   full-chain IK  %s", spline_ ? "spline" : "linear", full_ik_ ? "on" : "off");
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
    const anima::Skeleton& sk = w.content().characters[size_t(w.hero().asset)].model->skeleton();
    auto job = std::make_unique<Job>();
    job->scenario = s;
    job->params = courses_[size_t(course_)].params;
    job->params.seed = w.options().seed;
    job->params.budget_seconds = 20.0;
    job->params.full_ik = full_ik_;
    job->skeleton = &sk;
    job->start();
    job_ = std::move(job);
    play_at_ = w.time() + kThinkSeconds;
    status_.clear();
    // The start pose for the humanoid while planning.
    ap::PlanState st;
    st.pose = s.start_mode == ap::Mode::kSwinging ? ap::hanging_pose(figure_, s.start, s.start_facing)
                                                  : ap::standing_pose(figure_, s.start, s.start_facing);
    st.grasp = {-1, -1, -1, -1};
    start_pose_.resize(size_t(sk.joint_count()));
    start_ok_ = anima::bake::plan_state_to_pose(st, figure_, sk, start_pose_);
  }

  std::vector<anima::bake::PlannerScenarioFile> courses_;
  std::vector<std::string> course_files_;  // relative to content/planner where they lie there
  std::string load_error_;
  int course_ = 0;
  ap::Scenario shown_;
  std::vector<ap::GraspPoint> grasps_shown_;
  ap::FigureModel figure_ = ap::thesis_figure(1.75f / 3.2f);
  std::unique_ptr<Job> job_;
  std::unique_ptr<ap::Plan> plan_;
  Playback playback_[2];  // linear, spline
  bool spline_ = true, full_ik_ = false;
  float play_time_ = 0.0f;
  float play_at_ = 0.0f;
  std::string status_, stats_line_;
  glm::vec3 focus_{0.0f, 1.0f, 0.0f};
  bool framed_ = false;
  std::vector<anima::Transform> local_, start_pose_;
  bool start_ok_ = false;
  std::vector<glm::mat4> model_;
};

}  // namespace

std::unique_ptr<GameMode> make_climbing_gym_mode() { return std::make_unique<ClimbingGymMode>(); }

}  // namespace game
