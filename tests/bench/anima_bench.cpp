// anima-bench: runtime per-frame costs (docs/benchmarks.md, "Runtime: clip sampling and FK" and
// "Runtime: character and batch update").
//
//   anima-bench [--json] [--characters N] [--frames F] [--repeats R] [--rate HZ]
//               [--packs DIR] [--motiondata DIR] [--pack ROW=PATH]... [--only ROW,ROW,...]
//               [--policy NAME=PATH]... [--inducing M]
//               [--suite sample_fk|character_update|batch_update|constraints|latent_control]...
//
// Prints one table per group (TABLE by default, JSON with --json). Group "sample_fk": per
// character and per joint, clip_sample + fk_matrices of N characters stepped F frames at HZ, each
// character playing clip (i mod clips) from its own phase, median of R repetitions; the columns
// split the cost into sampling and FK, "old" is the pre-optimisation algorithm (slerp, 4x4
// products) timed alternately in the same run, and the last column is the worst rotation error
// of clip_sample against the exact slerp over that pack's clips. Rows (the default packs):
//   cmu31      31-joint CMU skeleton: <packs>/cmu_walk.anpk, else
//              <motiondata>/cmu/cmu_02_01_walk.bvh imported here (scale 0.056444, 30 Hz)
//   humanoid   <packs>/humanoid.anpk (anima-bake author humanoid -o ...)
//   CesiumMan  <packs>/CesiumMan.anpk, else <motiondata>/gltf/CesiumMan.glb imported here
//   Fox        <packs>/Fox.anpk, else <motiondata>/gltf/Fox.glb imported here
// --pack ROW=PATH takes the pack (or a .bvh/.glb/.gltf source) for that row, or adds a row. A row
// whose pack cannot be found or read stays in the table, marked absent with the reason.
// Defaults: <packs> = build/packs, <motiondata> = ANIMA_SHARED_DIR/motiondata (../shared).
//
// Group "character_update": Character updates per method (clip playback, clip selection) of N
// humanoids (<packs>/humanoid.anpk) with changing headings, speeds and strikes, on one thread.
// Group "batch_update": update_batch of 1, 100, 1000 and 10000 clip-selection humanoids on 1 and 2
// threads of a host worker pool (samples/embed/worker_pool.h), per character and per frame, with
// the speed-up of 2 threads over 1 measured in the same run.
// Group "constraints": runtime constraints (docs/constraints.md), one core, per call: the analytic
// two-bone IK job over 1024 varied leg poses and targets; the foot-skate cleanup and the
// constrained pose solve (hands on hips + both feet locked: four constraints) per frame on the
// humanoid (<packs>/humanoid.anpk) playing its walk; the whole ConstraintStage on the latent walk
// controller (<packs>/walk_policy.anpk). These rows time this thread's CPU time
// (CLOCK_THREAD_CPUTIME_ID), not wall time.
//
// Group "latent_control": one latent-controller step (docs/controllers.md) per character on one
// thread, for the local predictor with the pack's pose-variance expansion ("-expansion", the
// default; "expansion" column: its degree, 0 when the pack has none and the row is "-local"),
// with the branch and bound on the exact s² instead ("-local"; "-bound" with LocalOptions::kernel_bound, the same
// choices; and the unfaithful local-GP-only design before it), the sparse predictor (subset-GP pose variance over --inducing M rows, default 64: not faithful) and
// the exact predictor, of <packs>/walk_policy.anpk
// (row "walk-...") and of every --policy NAME=PATH pack (rows "NAME-..."; e.g. a model with 4x the
// frames), wall time and thread CPU time (the CPU time is what other processes on a loaded
// machine do not inflate), over characters with headings changing every 60 steps. --only takes
// these row names. Untimed, each non-exact row also reports how often the exact predictor picks
// the same action from the same state along the first 8 characters' rollouts.
//
// Adding rows: every measurement is a Row (group, name, text columns, numeric metrics) appended
// by a suite function called from main(); print_table() makes one table per group from whatever
// columns its rows carry, and print_json() writes them all.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <sys/utsname.h>

#include "anima/bake/import.h"
#include "anima/core/clip.h"
#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"
#include "anima/character/batch.h"
#include "anima/character/character.h"
#include "anima/constraints/constraint_stage.h"
#include "anima/constraints/foot_cleanup.h"
#include "anima/constraints/pose_solver.h"
#include "anima/constraints/two_bone_ik.h"
#include "anima/control/controller.h"
#include "anima/registry/registry.h"
#include "worker_pool.h"

using namespace anima;

namespace {

using Clock = std::chrono::steady_clock;

// ---- Results ---------------------------------------------------------------------------------

struct Metric {
  std::string key;   // column header
  std::string json;  // JSON key
  double value = 0;
  int decimals = 3;  // for the table; < 0: scientific
};

struct Row {
  std::string group;                                   // one table per group
  std::string name;                                    // first column
  std::vector<std::pair<std::string, std::string>> text;  // e.g. source, status
  std::vector<Metric> metrics;                         // empty when absent
  std::string status = "ok";                           // "ok" or "absent: <reason>"
};

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else out += c;
  }
  return out;
}

void print_table(const std::vector<Row>& rows) {
  std::vector<std::string> groups;
  for (const Row& r : rows) {
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  }
  for (const std::string& g : groups) {
    // Columns: name, the text columns, then the metrics, in first-seen order.
    std::vector<std::string> text_cols, metric_cols;
    std::vector<int> decimals;
    for (const Row& r : rows) {
      if (r.group != g) continue;
      for (const auto& [k, v] : r.text) {
        if (std::find(text_cols.begin(), text_cols.end(), k) == text_cols.end()) text_cols.push_back(k);
      }
      for (const Metric& m : r.metrics) {
        if (std::find(metric_cols.begin(), metric_cols.end(), m.key) == metric_cols.end()) {
          metric_cols.push_back(m.key);
          decimals.push_back(m.decimals);
        }
      }
    }
    std::vector<std::vector<std::string>> cells;
    std::vector<std::string> header = {"row"};
    header.insert(header.end(), text_cols.begin(), text_cols.end());
    header.insert(header.end(), metric_cols.begin(), metric_cols.end());
    std::vector<std::string> status;
    for (const Row& r : rows) {
      if (r.group != g) continue;
      std::vector<std::string> line = {r.name};
      for (const std::string& k : text_cols) {
        std::string v = "-";
        for (const auto& [tk, tv] : r.text) {
          if (tk == k) v = tv;
        }
        line.push_back(v);
      }
      for (size_t c = 0; c < metric_cols.size(); ++c) {
        std::string v = "-";
        for (const Metric& m : r.metrics) {
          if (m.key != metric_cols[c]) continue;
          char buf[64];
          if (decimals[c] < 0) std::snprintf(buf, sizeof buf, "%.1e", m.value);
          else std::snprintf(buf, sizeof buf, "%.*f", decimals[c], m.value);
          v = buf;
        }
        line.push_back(v);
      }
      cells.push_back(std::move(line));
      status.push_back(r.status);
    }
    std::vector<size_t> width(header.size());
    for (size_t c = 0; c < header.size(); ++c) {
      width[c] = header[c].size();
      for (const auto& line : cells) width[c] = std::max(width[c], line[c].size());
    }
    std::printf("\n[%s]\n", g.c_str());
    auto print_line = [&](const std::vector<std::string>& line, const std::string& tail) {
      for (size_t c = 0; c < line.size(); ++c) {
        // Names and text left-aligned, numbers right-aligned.
        const bool left = c <= text_cols.size();
        std::printf(left ? "%-*s  " : "%*s  ", static_cast<int>(width[c]), line[c].c_str());
      }
      std::printf("%s\n", tail.c_str());
    };
    print_line(header, "status");
    for (size_t i = 0; i < cells.size(); ++i) print_line(cells[i], status[i]);
  }
}

void print_json(const std::vector<Row>& rows, const std::vector<std::pair<std::string, std::string>>& meta) {
  std::printf("{\n  \"bench\": \"anima-bench\",\n");
  for (const auto& [k, v] : meta) std::printf("  \"%s\": \"%s\",\n", k.c_str(), json_escape(v).c_str());
  std::printf("  \"rows\": [");
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::printf("%s\n    {\"group\": \"%s\", \"name\": \"%s\", \"status\": \"%s\"", i ? "," : "",
                json_escape(r.group).c_str(), json_escape(r.name).c_str(),
                json_escape(r.status).c_str());
    for (const auto& [k, v] : r.text) {
      std::printf(", \"%s\": \"%s\"", json_escape(k).c_str(), json_escape(v).c_str());
    }
    for (const Metric& m : r.metrics) std::printf(", \"%s\": %.9g", json_escape(m.json).c_str(), m.value);
    std::printf("}");
  }
  std::printf("\n  ]\n}\n");
}

// ---- Inputs ----------------------------------------------------------------------------------

struct Options {
  bool json = false;
  int characters = 1000;
  int frames = 120;
  int repeats = 5;
  int inducing = 64;  // latent_control: LocalOptions::inducing_points of the -sparse rows
  double rate = 60.0;
  std::string packs_dir = "build/packs";
  std::string motiondata_dir;
  std::vector<std::pair<std::string, std::string>> packs;  // row -> path overrides / additions
  std::vector<std::string> only;
  std::vector<std::pair<std::string, std::string>> policies;  // latent_control: name -> policy pack
  std::vector<std::string> suites;  // empty: all
};

// A character's data: the skeleton and the clips it plays, from a pack or an imported source.
struct Subject {
  Skeleton skeleton;
  std::vector<Clip> clips;
};

struct Source {
  std::string row;
  std::vector<std::string> candidates;  // first one that exists is used
  float unit_scale = 1.0f;              // for a .bvh source
  float resample_rate = 0.0f;           // > 0: clip_resample after importing a source
  std::string hint;                     // how to make the pack, shown when it is absent
};

bool has_extension(const std::string& path, const char* ext) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

// Loads `path` (a pack, or a source file imported in memory); "" on success, else the reason.
std::string load(const Source& src, const std::string& path, Subject& out) {
  if (has_extension(path, ".anpk")) {
    auto bytes = read_file_bytes(path);
    if (!bytes) return bytes.error().message;
    auto pack = Pack::open(*bytes);
    if (!pack) return pack.error().message;
    auto skeleton = read_skeleton(*pack);
    if (!skeleton) return skeleton.error().message;
    auto clips = read_clip_set(*pack);
    if (!clips) return clips.error().message;
    out.skeleton = std::move(skeleton).value();
    out.clips = std::move(clips->clips);
  } else {
    bake::ImportOptions io;
    io.unit_scale = src.unit_scale;
    auto asset = bake::import_file(path, io);
    if (!asset) return asset.error().message;
    out.skeleton = std::move(asset->skeleton);
    out.clips = std::move(asset->clips);
    if (src.resample_rate > 0) {
      for (Clip& c : out.clips) c = clip_resample(c, src.resample_rate);
    }
  }
  if (out.clips.empty()) return path + ": no clips";
  for (const Clip& c : out.clips) {
    if (c.joint_count() != out.skeleton.joint_count()) {
      return path + ": clip '" + c.name() + "' does not match the skeleton";
    }
  }
  return {};
}

// ---- Suite: clip sampling + FK ---------------------------------------------------------------

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Worst angle between clip_sample's rotations and the exact slerp at ten phases per interval.
double worst_rotation_error(const std::vector<Clip>& clips) {
  double worst = 0;
  for (const Clip& clip : clips) {
    std::vector<Transform> out(clip.joint_count());
    for (int f = 0; f + 1 < clip.frame_count(); ++f) {
      for (int k = 0; k < 10; ++k) {
        const float time = static_cast<float>((f + 0.1 * k + 0.05) / clip.sample_rate());
        const double x = static_cast<double>(time) * clip.sample_rate();
        const int f0 = std::min(static_cast<int>(x), clip.frame_count() - 1);
        const int f1 = std::min(f0 + 1, clip.frame_count() - 1);
        const float w = static_cast<float>(std::clamp(x - f0, 0.0, 1.0));
        clip_sample(clip, time, out);
        for (int j = 0; j < clip.joint_count(); ++j) {
          const glm::quat e = quat_slerp(clip.frame(f0)[j].rotation, clip.frame(f1)[j].rotation, w);
          worst = std::max<double>(worst, quat_angle_between(out[j].rotation, e));
        }
      }
    }
  }
  return worst;
}

// The pre-optimisation algorithm (commit 0b05ca5's clip_sample and fk_matrices: double division
// per call, trigonometric slerp, full 4x4 products), compiled here so that every run also gives
// the old cost on the same machine at the same moment.
void reference_sample(const Clip& clip, float time, std::span<Transform> out) {
  const int n = clip.frame_count();
  int f0 = 0, f1 = 0;
  float w = 0.0f;
  if (n > 1 && std::isfinite(time)) {
    const double duration = clip.duration();
    double t = time;
    if (clip.looping()) {
      constexpr double kMaxCycles = 1 << 30;
      t -= std::clamp(std::floor(t / duration), -kMaxCycles, kMaxCycles) * duration;
    }
    t = std::clamp(t, 0.0, duration);
    const double x = t * clip.sample_rate();
    f0 = std::min(static_cast<int>(x), n - 1);
    f1 = std::min(f0 + 1, n - 1);
    w = static_cast<float>(std::clamp(x - f0, 0.0, 1.0));
  }
  const auto a = clip.frame(f0);
  const auto b = clip.frame(f1);
  for (size_t j = 0; j < out.size(); ++j) {
    out[j].translation = glm::mix(a[j].translation, b[j].translation, w);
    out[j].rotation = quat_slerp(a[j].rotation, b[j].rotation, w);
    out[j].scale = glm::mix(a[j].scale, b[j].scale, w);
  }
}

void reference_fk(const Skeleton& skeleton, std::span<const Transform> local,
                  std::span<glm::mat4> model) {
  const auto parents = skeleton.parents();
  for (size_t i = 0; i < parents.size(); ++i) {
    const glm::mat4 m = transform_to_mat4(local[i]);
    model[i] = parents[i] < 0 ? m : model[parents[i]] * m;
  }
}

// What the timed kernels do per character: sample, FK, both, or both the old way.
enum class Kernel { kSample, kFk, kBoth, kReference };

// Seconds per character per frame for one repetition.
double time_kernel(const Subject& ch, const Options& o, Kernel kernel, std::vector<float>& times,
                   std::vector<Transform>& local, std::vector<glm::mat4>& model) {
  const int n = o.characters;
  const size_t joints = static_cast<size_t>(ch.skeleton.joint_count());
  const float dt = static_cast<float>(1.0 / o.rate);
  const int clip_count = static_cast<int>(ch.clips.size());
  const auto t0 = Clock::now();
  for (int f = 0; f < o.frames; ++f) {
    for (int i = 0; i < n; ++i) {
      const Clip& clip = ch.clips[i % clip_count];
      float& t = times[i];
      t += dt;
      if (t > clip.duration()) t -= clip.duration();  // play on (non-looping clips restart)
      std::span<Transform> pose(local.data() + i * joints, joints);
      std::span<glm::mat4> mats(model.data() + i * joints, joints);
      if (kernel == Kernel::kReference) {
        reference_sample(clip, t, pose);
        reference_fk(ch.skeleton, pose, mats);
        continue;
      }
      if (kernel != Kernel::kFk) clip_sample(clip, t, pose);
      if (kernel != Kernel::kSample) fk_matrices(ch.skeleton, pose, mats);
    }
  }
  return std::chrono::duration<double>(Clock::now() - t0).count() / (double(o.frames) * n);
}

Row sample_fk_row(const std::string& name, const std::string& source, const Subject* ch,
                  const std::string& absent_reason, const Options& o) {
  Row row;
  row.group = "sample_fk";
  row.name = name;
  row.text.emplace_back("source", source);
  if (!ch) {
    row.status = "absent: " + absent_reason;
    return row;
  }
  const int n = o.characters;
  const size_t joints = static_cast<size_t>(ch->skeleton.joint_count());
  std::vector<float> times(n);
  for (int i = 0; i < n; ++i) {
    const Clip& clip = ch->clips[i % ch->clips.size()];
    times[i] = std::fmod(0.37f * i, std::max(clip.duration(), 1e-3f));
  }
  std::vector<Transform> local(n * joints);
  std::vector<glm::mat4> model(n * joints);
  // Warm-up (caches, page faults), then the kernels alternately within each repetition so that
  // machine noise hits them alike.
  time_kernel(*ch, o, Kernel::kBoth, times, local, model);
  std::vector<double> both, sample, fk, reference;
  for (int r = 0; r < o.repeats; ++r) {
    both.push_back(time_kernel(*ch, o, Kernel::kBoth, times, local, model));
    sample.push_back(time_kernel(*ch, o, Kernel::kSample, times, local, model));
    fk.push_back(time_kernel(*ch, o, Kernel::kFk, times, local, model));
    reference.push_back(time_kernel(*ch, o, Kernel::kReference, times, local, model));
  }
  const double us = 1e6 * median(both);
  const double ref_us = 1e6 * median(reference);
  row.metrics = {{"joints", "joints", double(joints), 0},
                 {"clips", "clips", double(ch->clips.size()), 0},
                 {"unit-scale clips", "unit_scale_clips",
                  double(std::count_if(ch->clips.begin(), ch->clips.end(),
                                       [](const Clip& c) { return c.unit_scale(); })), 0},
                 {"characters", "characters", double(n), 0},
                 {"frames", "frames", double(o.frames), 0},
                 {"repeats", "repeats", double(o.repeats), 0},
                 {"sample+fk us/char", "sample_fk_us_per_character", us, 3},
                 {"ns/joint", "sample_fk_ns_per_joint", 1e3 * us / joints, 1},
                 {"sample us/char", "sample_us_per_character", 1e6 * median(sample), 3},
                 {"fk us/char", "fk_us_per_character", 1e6 * median(fk), 3},
                 {"old us/char", "old_sample_fk_us_per_character", ref_us, 3},
                 {"new/old", "ratio_new_to_old", us / ref_us, 3},
                 {"max rot err rad", "max_rotation_error_rad", worst_rotation_error(ch->clips), -1}};
  return row;
}

void suite_sample_fk(const Options& o, std::vector<Row>& rows) {
  const std::string md = o.motiondata_dir;
  std::vector<Source> sources = {
      {"cmu31", {o.packs_dir + "/cmu_walk.anpk", md + "/cmu/cmu_02_01_walk.bvh"}, 0.056444f, 30.0f},
      {"humanoid", {o.packs_dir + "/humanoid.anpk"}, 1.0f, 0.0f,
       "anima-bake author humanoid -o " + o.packs_dir + "/humanoid.anpk"},
      {"CesiumMan", {o.packs_dir + "/CesiumMan.anpk", md + "/gltf/CesiumMan.glb"}},
      {"Fox", {o.packs_dir + "/Fox.anpk", md + "/gltf/Fox.glb"}},
  };
  for (const auto& [row, path] : o.packs) {
    auto it = std::find_if(sources.begin(), sources.end(), [&](const Source& s) { return s.row == row; });
    if (it == sources.end()) {
      sources.push_back({row, {path}});
    } else {
      it->candidates = {path};
    }
  }
  for (const Source& src : sources) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), src.row) == o.only.end()) continue;
    std::string path, reason;
    for (const std::string& c : src.candidates) {
      if (std::filesystem::exists(c)) {
        path = c;
        break;
      }
    }
    if (path.empty()) {
      reason = "not found (looked for";
      for (const std::string& c : src.candidates) reason += " " + c;
      reason += ")";
      if (!src.hint.empty()) reason += "; make it with: " + src.hint;
      rows.push_back(sample_fk_row(src.row, "-", nullptr, reason, o));
      continue;
    }
    Subject ch;
    reason = load(src, path, ch);
    const std::string source =
        has_extension(path, ".anpk") ? path : path + " (imported in memory)";
    rows.push_back(sample_fk_row(src.row, source, reason.empty() ? &ch : nullptr, reason, o));
  }
}


// ---- Suites: character update per method, batch update ---------------------------------------

// The humanoid's CharacterModel (its pack has the ROLE section clip selection needs).
Result<CharacterModel> humanoid_model(const Options& o) {
  const std::string path = o.packs_dir + "/humanoid.anpk";
  auto buffer = PackBuffer::read_file(path);
  if (!buffer) return buffer.error();
  auto pack = buffer->open(&default_section_registry());
  if (!pack) return make_error(path + ": " + pack.error().message);
  return CharacterModel::from_pack(*pack);
}

// Per-character inputs that change over time: headings sweep, speeds switch between standing,
// walking and running, every 4th character strikes now and then.
struct Inputs {
  std::vector<HeadingTask> heading;
  std::vector<StrikeTask> strike;
  std::vector<anima::Task> tasks;
  explicit Inputs(size_t n) : heading(n), strike(n), tasks(n) {
    for (size_t i = 0; i < n; ++i) tasks[i] = anima::Task(heading[i], strike[i]);
  }
  void at_frame(int f) {
    for (size_t i = 0; i < heading.size(); ++i) {
      const int phase = (f / 90 + int(i)) % 4;
      heading[i] = {std::sin(0.01f * float(f) + float(i)), phase == 0 ? 0.0f : phase == 3 ? 3.5f : 1.4f};
      strike[i].action = (i % 4 == 0 && f % 120 == 0) ? Action::kPunch : Action::kNone;
    }
  }
};

using MethodFactory = std::unique_ptr<MotionMethod> (*)(const CharacterModel&, size_t index);

std::vector<anima::Character> make_crowd(const CharacterModel& model, size_t n, MethodFactory make) {
  std::vector<anima::Character> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    out.emplace_back(model, make(model, i));
    out.back().set_root({2.0f * float(i % 100), 2.0f * float(i / 100)}, 0.0f);
  }
  return out;
}

std::unique_ptr<MotionMethod> playback(const CharacterModel& m, size_t i) {
  return make_clip_playback(m, int(i % m.clips().size()), 0.37f * float(i % 7));
}
std::unique_ptr<MotionMethod> selection(const CharacterModel& m, size_t) { return make_clip_selection(m); }

// Seconds per character per frame of update_batch over `pool` (median of the repeats).
double time_batch(std::vector<anima::Character>& crowd, Inputs& in, embed::WorkerPool& pool,
                  const Options& o, int frames) {
  std::vector<FrameStatus> status(crowd.size());
  const float dt = static_cast<float>(1.0 / o.rate);
  std::vector<double> per;
  int f = 0;
  for (int r = 0; r <= o.repeats; ++r) {  // repetition 0 warms up
    const auto t0 = Clock::now();
    for (int k = 0; k < frames; ++k, ++f) {
      in.at_frame(f);
      if (!update_batch(crowd, dt, in.tasks, status, pool).ok()) return -1.0;
    }
    if (r > 0) per.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / (double(frames) * crowd.size()));
  }
  return median(per);
}

Row absent_row(const char* group, const std::string& name, const std::string& why) {
  Row row;
  row.group = group;
  row.name = name;
  row.status = "absent: " + why;
  return row;
}

void suite_character_update(const Options& o, std::vector<Row>& rows) {
  auto model = humanoid_model(o);
  const std::pair<const char*, MethodFactory> methods[] = {{"clip playback", playback},
                                                           {"clip selection", selection}};
  for (const auto& [name, make] : methods) {
    if (!model) {
      rows.push_back(absent_row("character_update", name, model.error().message));
      continue;
    }
    const size_t n = static_cast<size_t>(o.characters);
    std::vector<anima::Character> crowd = make_crowd(*model, n, make);
    Inputs in(n);
    embed::WorkerPool pool(1);
    const double s = time_batch(crowd, in, pool, o, o.frames);
    Row row;
    row.group = "character_update";
    row.name = name;
    row.text.emplace_back("pack", o.packs_dir + "/humanoid.anpk");
    if (s < 0) {
      row.status = "absent: an update failed";
    } else {
      row.metrics = {{"joints", "joints", double(model->skeleton().joint_count()), 0},
                     {"characters", "characters", double(n), 0},
                     {"update us/char", "update_us_per_character", 1e6 * s, 3}};
    }
    rows.push_back(row);
  }
}

void suite_latent_control(const Options& o, std::vector<Row>& rows) {
  std::vector<std::pair<std::string, std::string>> packs = {{"walk", o.packs_dir + "/walk_policy.anpk"}};
  packs.insert(packs.end(), o.policies.begin(), o.policies.end());
  // Per pack: the runtime default (branch and bound on the exact pose variance), the design before
  // the branch and bound (a 48-row local GP decides the pose term alone: not faithful,
  // docs/controllers.md), and the exact predictor, side by side.
  control::LocalOptions previous;
  previous.pose_points = 48;
  previous.exact_pose_evaluations = 0;
  previous.pose_expansion = false;
  // "-local": the branch and bound on the exact s² (the pack's PoseExpansion ignored);
  // "-expansion": the runtime default, every candidate's s² from the pack's PoseExpansion.
  control::LocalOptions branch;
  branch.pose_expansion = false;
  struct Variant {
    const char* suffix;
    control::Predictor p;
    control::LocalOptions local;
  };
  // "-sparse": the subset-GP pose variance over o.inducing rows; "-bound": the branch and bound
  // with the kernel-metric lower bound on s² (control.h).
  control::LocalOptions sparse;
  sparse.inducing_points = o.inducing;
  control::LocalOptions bounded = branch;
  bounded.kernel_bound = true;
  const Variant variants[] = {{"-expansion", control::Predictor::kLocal, {}},
                              {"-local", control::Predictor::kLocal, branch},
                              {"-bound", control::Predictor::kLocal, bounded},
                              {"-sparse", control::Predictor::kSparse, sparse},
                              {"-localgp", control::Predictor::kLocal, previous},
                              {"-exact", control::Predictor::kExact, {}}};
  for (const auto& [pack_name, path] : packs) {
  auto buffer = PackBuffer::read_file(path);
  Result<Pack> pack = buffer ? buffer->open() : Result<Pack>(buffer.error());
  Result<control::PolicyDesc> desc = pack ? control::read_policy(*pack) : Result<control::PolicyDesc>(pack.error());
  Result<latent::LatentModel> model =
      desc ? latent::read_latent_model(*pack, desc->model) : Result<latent::LatentModel>(desc.error());
  Result<Skeleton> skeleton = model ? read_skeleton(*pack, model->desc().skeleton) : Result<Skeleton>(model.error());
  for (const Variant& v : variants) {
    const std::string name = pack_name + v.suffix;
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), name) == o.only.end()) continue;
    const control::Predictor p = v.p;
    Result<control::Policy> policy =
        skeleton ? control::Policy::create(*model, *desc, "policy", v.local) : Result<control::Policy>(skeleton.error());
    if (!policy) {
      rows.push_back(absent_row("latent_control", name, policy.error().message + " (anima-bake policy build/packs/walk.anpk -o " + path + ")"));
      continue;
    }
    const int n = p != control::Predictor::kExact ? std::max(1, std::min(o.characters, 200)) : 4;
    const int steps = std::max(60, o.frames);
    control::ControllerParams cp;
    cp.predictor = p;
    std::vector<std::unique_ptr<control::LatentController>> crowd;
    for (int i = 0; i < n; ++i) {
      cp.start_sample = (i * 37) % policy->sample_count();
      crowd.push_back(std::make_unique<control::LatentController>(*skeleton, *policy, cp));
    }
    std::vector<double> wall, cpu;
    double exact_evaluations = 0;
    for (int r = 0; r < o.repeats; ++r) {
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      const auto t0 = std::chrono::steady_clock::now();
      for (int s = 0; s < steps; ++s) {
        for (int i = 0; i < n; ++i) {
          const float theta = std::sin(0.7f * float(i) + float(s / 60)) * 3.0f;
          crowd[size_t(i)]->step(std::span<const float>(&theta, 1));
          if (r == 0) exact_evaluations += crowd[size_t(i)]->controller_status().exact_evaluations;
        }
      }
      const auto t1 = std::chrono::steady_clock::now();
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      const double per = double(n) * double(steps);
      wall.push_back(std::chrono::duration<double>(t1 - t0).count() / per);
      cpu.push_back((double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec)) / per);
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    // Faithfulness, untimed: along the first (up to) 8 characters' rollouts, how often the
    // exact predictor picks the same action from the same state, and the mean sparse rows |S|.
    double agree = 0;
    int states = 0;
    if (p != control::Predictor::kExact) {
      control::ControlWorkspace ews(*policy);
      control::ActionSet exact_actions;
      for (int i = 0; i < std::min(n, 8); ++i) {
        cp.start_sample = (i * 37) % policy->sample_count();
        control::LatentController run(*skeleton, *policy, cp);
        const int q = policy->latent_dim();
        for (int s = 0; s < steps; ++s) {
          const float theta = std::sin(0.7f * float(i) + float(s / 60)) * 3.0f;
          const control::ControllerStatus before = run.controller_status();
          run.step(std::span<const float>(&theta, 1));
          const std::span<const float> x(before.x, size_t(q)), xp(before.x_prev, size_t(q));
          control::build_actions(*policy, x, xp, control::Predictor::kExact, ews, exact_actions);
          const control::Choice c = control::choose_action(*policy, x, exact_actions, std::span<const float>(&theta, 1),
                                                           control::Predictor::kExact, ews);
          agree += c.action == run.controller_status().choice.action;
          ++states;
        }
      }
    }
    Row row;
    row.group = "latent_control";
    row.name = name;
    row.text.emplace_back("pack", path);
    row.metrics = {{"frames N", "frames", double(model->frame_count()), 0},
                   {"samples", "samples", double(policy->sample_count()), 0},
                   {"characters", "characters", double(n), 0},
                   {"step us (wall)", "step_us_wall", 1e6 * wall[wall.size() / 2], 2},
                   {"step us (cpu)", "step_us_cpu", 1e6 * cpu[cpu.size() / 2], 2},
                   {"exact s2 per step", "exact_pose_variances_per_step",
                    exact_evaluations / (double(n) * double(steps)), 2},
                   {"expansion", "pose_expansion_degree",
                    p == control::Predictor::kLocal && policy->pose_expansion_active()
                        ? double(policy->desc().pose_expansion.degree) : 0.0, 0},
                   {"agree w/ exact %", "exact_action_agreement_percent", states ? 100.0 * agree / states : 100.0, 1}};
    rows.push_back(row);
  }
  }
}

void suite_batch_update(const Options& o, std::vector<Row>& rows) {
  auto model = humanoid_model(o);
  for (const int n : {1, 100, 1000, 10000}) {
    double one = 0.0;
    for (const int threads : {1, 2}) {
      const std::string name = std::to_string(n) + "x" + std::to_string(threads) + "t";
      if (!model) {
        rows.push_back(absent_row("batch_update", name, model.error().message));
        continue;
      }
      std::vector<anima::Character> crowd = make_crowd(*model, size_t(n), selection);
      Inputs in(crowd.size());
      embed::WorkerPool pool(threads);
      // About the same total work per row: at least 1000 character updates per repetition.
      const int frames = std::max(o.frames, 1000 / n);
      const double s = time_batch(crowd, in, pool, o, frames);
      if (threads == 1) one = s;
      Row row;
      row.group = "batch_update";
      row.name = name;
      row.text.emplace_back("method", "clip selection");
      if (s < 0) {
        row.status = "absent: an update failed";
      } else {
        row.metrics = {{"characters", "characters", double(n), 0},
                       {"threads", "threads", double(threads), 0},
                       {"frames", "frames", double(frames), 0},
                       {"us/char", "us_per_character", 1e6 * s, 3},
                       {"ms/frame", "ms_per_frame", 1e3 * s * n, 3},
                       {"speed-up vs 1 thread", "speedup", threads == 1 || s <= 0 ? 1.0 : one / s, 2}};
      }
      rows.push_back(row);
    }
  }
}

// ---- Command line ----------------------------------------------------------------------------

int fail(const std::string& why) {
  std::fprintf(stderr, "anima-bench: %s (see the top of tests/bench/anima_bench.cpp)\n", why.c_str());
  return 2;
}

bool parse_int(const std::string& text, int lo, int hi, int& out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<int>(v);
  return true;
}

std::string machine_line() {
  std::string cpu = "unknown CPU";
  if (FILE* f = std::fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      if (std::string(line).rfind("model name", 0) == 0) {
        const char* colon = std::strchr(line, ':');
        if (colon) {
          cpu = colon + 2;
          if (!cpu.empty() && cpu.back() == '\n') cpu.pop_back();
        }
        break;
      }
    }
    std::fclose(f);
  }
  utsname u{};
  uname(&u);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads, " +
         u.sysname + " " + u.release;
}

// ---- Suite: runtime constraints -----------------------------------------------------------

// This thread's CPU time in seconds: the constraint rows time with it, so that other processes
// sharing the core (a loaded build machine) do not inflate them the way they inflate wall time.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void suite_constraints(const Options& o, std::vector<Row>& rows) {
  // Two-bone IK: 1024 leg poses (hip at the origin, thigh 0.45 m, shin 0.42 m, hip swung and knee
  // bent by varied angles) with targets at 0.2-0.85 m, solved and applied round-robin.
  constexpr int kCases = 1024;
  std::vector<constraints::TwoBoneIKInput> inputs(kCases);
  uint32_t seed = 12345;
  const auto uniform = [&seed] {  // [-1, 1), a fixed LCG so every run times the same inputs
    seed = seed * 1664525u + 1013904223u;
    return static_cast<float>(seed >> 8) / 8388608.0f - 1.0f;
  };
  for (auto& in : inputs) {
    const glm::quat hip = glm::angleAxis(0.8f * uniform(), glm::normalize(glm::vec3(uniform(), 0.3f, uniform())));
    const glm::quat knee = hip * glm::angleAxis(1.2f * (0.5f + 0.5f * uniform()), glm::vec3(1, 0, 0));
    in.start.rotation = hip;
    in.mid.rotation = knee;
    in.mid.translation = hip * glm::vec3(0.0f, -0.45f, 0.0f);
    in.end.translation = in.mid.translation + knee * glm::vec3(0.0f, -0.42f, 0.0f);
    const glm::vec3 dir = glm::normalize(glm::vec3(0.4f * uniform(), -1.0f, 0.4f * uniform()));
    in.target = (0.525f + 0.325f * uniform()) * dir;
    in.pole = {0.0f, 0.0f, 1.0f};
    in.soften = 0.97f;
  }
  std::vector<Transform> pose(3);
  const int calls = std::max(o.frames, 1) * 1000;
  std::vector<double> times;
  double checksum = 0.0;
  int reached = 0;
  for (int r = 0; r < o.repeats; ++r) {
    reached = 0;
    const double t0 = thread_seconds();
    for (int i = 0; i < calls; ++i) {
      const constraints::TwoBoneIKResult res = constraints::solve_two_bone_ik(inputs[i & (kCases - 1)]);
      constraints::apply_two_bone_ik(res, 1, 2, pose);
      reached += res.reached;
    }
    times.push_back((thread_seconds() - t0) / calls);
    checksum += pose[1].rotation.w + pose[2].rotation.x;
  }
  Row row;
  row.group = "constraints";
  row.name = "two-bone IK";
  row.text.emplace_back("what", "solve_two_bone_ik + apply, 1024 legs round-robin");
  row.metrics = {{"calls", "calls", double(calls), 0},
                 {"reached %", "reached_percent", 100.0 * reached / calls, 1},
                 {"ns/call", "ns_per_call", 1e9 * median(times), 1}};
  if (!std::isfinite(checksum)) row.status = "absent: a non-finite result";
  rows.push_back(row);

  // Per-frame constraint stages on the humanoid walk, 60 Hz, frames x characters... one character.
  auto model = humanoid_model(o);
  if (!model) {
    rows.push_back(absent_row("constraints", "foot cleanup", model.error().message));
    rows.push_back(absent_row("constraints", "pose solve, 4 constraints", model.error().message));
    return;
  }
  const Skeleton& skel = model->skeleton();
  const int walk = model->find_clip("walk");
  if (walk < 0) {
    rows.push_back(absent_row("constraints", "foot cleanup", "the humanoid pack has no walk"));
    return;
  }
  const Clip& clip = model->clips()[walk];
  const int frames = std::max(o.frames, 1) * 10;
  std::vector<std::vector<Transform>> poses(frames, std::vector<Transform>(skel.joint_count()));
  std::vector<RootState> roots(frames);
  for (int f = 0; f < frames; ++f) {
    const float t = f / 60.0f;
    clip_sample(clip, t, poses[f]);
    const RootSample r = clip_sample_root(clip, t);
    roots[f] = {r.position, r.yaw};
  }
  const auto time_stage = [&](const char* name, const char* what, auto&& step) {
    std::vector<double> per;
    std::vector<Transform> pose(skel.joint_count());
    double check = 0.0;
    for (int r = 0; r < o.repeats; ++r) {
      double spent = 0.0;
      for (int f = 0; f < frames; ++f) {
        std::copy(poses[f].begin(), poses[f].end(), pose.begin());
        const double t0 = thread_seconds();
        step(f, pose);
        spent += thread_seconds() - t0;
        check += pose[1].rotation.w;
      }
      per.push_back(spent / frames);
    }
    Row rr;
    rr.group = "constraints";
    rr.name = name;
    rr.text.emplace_back("what", what);
    rr.metrics = {{"calls", "calls", double(frames), 0},
                  {"joints", "joints", double(skel.joint_count()), 0},
                  {"ns/call", "ns_per_call", 1e9 * median(per), 1}};
    if (!std::isfinite(check)) rr.status = "absent: a non-finite result";
    rows.push_back(rr);
  };
  auto legs = constraints::FootCleanup::find_legs(skel);
  auto cleanup = constraints::FootCleanup::create(skel, legs ? *legs : std::vector<constraints::FootLeg>{});
  if (!cleanup) {
    rows.push_back(absent_row("constraints", "foot cleanup", cleanup.error().message));
  } else {
    const Task task;
    time_stage("foot cleanup", "FootCleanup::apply per frame (FK + 2 legs)", [&](int f, std::span<Transform> pose) {
      if (f == 0) cleanup->reset();
      (void)cleanup->apply(1.0f / 60.0f, task, roots[f], pose);
    });
  }
  auto solver = constraints::PoseSolver::create(skel);
  const int hips = skel.find("Hips"), lhand = skel.find("LeftHand"), rhand = skel.find("RightHand");
  const int lfoot = skel.find("LeftFoot"), rfoot = skel.find("RightFoot");
  if (!solver || hips < 0 || lhand < 0 || rhand < 0 || lfoot < 0 || rfoot < 0) {
    rows.push_back(absent_row("constraints", "pose solve, 4 constraints", "no humanoid joints"));
    return;
  }
  std::array<constraints::Constraint, 4> cs{};
  cs[0].kind = constraints::ConstraintKind::kPosition;
  cs[0].joint = lhand;
  cs[0].local = true;
  cs[1] = cs[0];
  cs[1].joint = rhand;
  cs[2].kind = constraints::ConstraintKind::kFootLock;
  cs[2].joint = lfoot;
  cs[3] = cs[2];
  cs[3].joint = rfoot;
  std::vector<Transform> model_pose(skel.joint_count());
  time_stage("pose solve, 4 constraints", "PoseSolver::solve, hands on hips + 2 foot locks, 6 GN iterations (+ adaptive)",
             [&](int f, std::span<Transform> pose) {
               fk_transforms(skel, poses[f], model_pose);
               cs[0].target = model_pose[hips].translation + glm::vec3(0.2f, 0.05f, 0.0f);
               cs[1].target = model_pose[hips].translation + glm::vec3(-0.2f, 0.05f, 0.0f);
               if (f % 30 == 0) solver->reset();  // a new pair of foot anchors twice a second
               (void)solver->solve(roots[f], pose, cs);
             });

  // The whole constraints stage on the latent walk controller's output (Character::update at
  // 60 Hz): the conditional mean (one latent_pose_covariance per 30 Hz step), the cleanup and
  // hands on hips. Only the stage's apply() is timed, through a forwarding PoseConstraint.
  const char* stage_name = "stage on the walk controller";
  const std::string policy_path = o.packs_dir + "/walk_policy.anpk";
  auto pbuffer = PackBuffer::read_file(policy_path);
  Result<Pack> ppack = pbuffer ? pbuffer->open() : Result<Pack>(pbuffer.error());
  Result<control::PolicyDesc> pdesc = ppack ? control::read_policy(*ppack) : Result<control::PolicyDesc>(ppack.error());
  Result<latent::LatentModel> pmodel =
      pdesc ? latent::read_latent_model(*ppack, pdesc->model) : Result<latent::LatentModel>(pdesc.error());
  Result<control::Policy> policy =
      pmodel ? control::Policy::create(*pmodel, *pdesc) : Result<control::Policy>(pmodel.error());
  auto stage = constraints::ConstraintStage::create(skel);
  if (!policy || !stage) {
    rows.push_back(absent_row("constraints", stage_name, !policy ? policy.error().message : stage.error().message));
    return;
  }
  struct Timed final : PoseConstraint {
    PoseConstraint* inner = nullptr;
    double spent = 0.0;
    const char* name() const override { return "timed"; }
    void reset() override { inner->reset(); }
    FrameStatus apply(float dt, const Task& task, const RootState& root, std::span<Transform> pose) override {
      const double t0 = thread_seconds();
      const FrameStatus st = inner->apply(dt, task, root, pose);
      spent += thread_seconds() - t0;
      return st;
    }
  } timed;
  timed.inner = &*stage;
  for (int side = 0; side < 2; ++side) {
    constraints::Constraint& c = stage->constraints()[size_t(side)];
    c.kind = constraints::ConstraintKind::kPosition;
    c.joint = side == 0 ? lhand : rhand;
    c.local = true;
    c.target = glm::vec3(side == 0 ? 0.2f : -0.2f, 1.0f, 0.03f);
  }
  stage->set_count(2);
  std::vector<double> per;
  double check = 0.0;
  for (int r = 0; r < o.repeats; ++r) {
    auto controller = control::make_latent_controller(skel, *policy);
    if (!controller || !stage->set_controller(controller->get())) {
      rows.push_back(absent_row("constraints", stage_name, "the policy does not fit the humanoid"));
      return;
    }
    Character character(*model, std::move(controller).value());
    character.set_constraint(&timed);
    timed.spent = 0.0;
    HeadingTask heading;
    for (int f = 0; f < frames; ++f) {
      heading.heading = std::floor(float(f) / 180.0f);  // a new heading every 3 s
      (void)character.update(1.0f / 60.0f, Task(heading));
      check += character.local_pose()[1].rotation.w;
    }
    per.push_back(timed.spent / frames);
  }
  Row rr;
  rr.group = "constraints";
  rr.name = stage_name;
  rr.text.emplace_back("what", "ConstraintStage::apply: conditional mean + foot cleanup + hands on hips, 60 Hz");
  rr.metrics = {{"calls", "calls", double(frames), 0},
                {"joints", "joints", double(skel.joint_count()), 0},
                {"ns/call", "ns_per_call", 1e9 * median(per), 1}};
  if (!std::isfinite(check)) rr.status = "absent: a non-finite result";
  rows.push_back(rr);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.motiondata_dir =
      (std::filesystem::path(ANIMA_BENCH_SHARED_DIR) / "motiondata").lexically_normal().string();
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--json") {
      o.json = true;
    } else if (arg == "--characters" || arg == "--frames" || arg == "--repeats" || arg == "--inducing") {
      if (!value(v)) return fail("missing value after " + arg);
      int* target = arg == "--characters" ? &o.characters : arg == "--frames" ? &o.frames
                    : arg == "--inducing" ? &o.inducing : &o.repeats;
      const int hi = arg == "--characters" ? 100000 : arg == "--frames" ? 100000 : arg == "--inducing" ? 4096 : 1000;
      if (!parse_int(v, 1, hi, *target)) {
        return fail("bad value '" + v + "' for " + arg + " (a whole number in [1, " + std::to_string(hi) + "])");
      }
    } else if (arg == "--rate") {
      if (!value(v)) return fail("missing value after " + arg);
      char* end = nullptr;
      o.rate = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(o.rate >= 1.0 && o.rate <= 1000.0)) {
        return fail("bad value '" + v + "' for --rate (Hz in [1, 1000])");
      }
    } else if (arg == "--packs") {
      if (!value(o.packs_dir)) return fail("missing value after " + arg);
    } else if (arg == "--motiondata") {
      if (!value(o.motiondata_dir)) return fail("missing value after " + arg);
    } else if (arg == "--pack") {
      if (!value(v)) return fail("missing value after " + arg);
      const size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) {
        return fail("bad value '" + v + "' for --pack (expected ROW=PATH)");
      }
      o.packs.emplace_back(v.substr(0, eq), v.substr(eq + 1));
    } else if (arg == "--policy") {
      if (!value(v)) return fail("missing value after " + arg);
      const size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) {
        return fail("bad value '" + v + "' for --policy (expected NAME=PATH)");
      }
      o.policies.emplace_back(v.substr(0, eq), v.substr(eq + 1));
    } else if (arg == "--only") {
      if (!value(v)) return fail("missing value after " + arg);
      size_t at = 0;
      while (at <= v.size()) {
        const size_t c = v.find(',', at);
        const std::string item = v.substr(at, c == std::string::npos ? std::string::npos : c - at);
        if (item.empty()) return fail("bad value '" + v + "' for --only (expected ROW,ROW,...)");
        o.only.push_back(item);
        if (c == std::string::npos) break;
        at = c + 1;
      }
    } else if (arg == "--suite") {
      if (!value(v)) return fail("missing value after " + arg);
      if (v != "sample_fk" && v != "character_update" && v != "batch_update" &&
          v != "constraints" && v != "latent_control") {
        return fail("bad value '" + v + "' for --suite (sample_fk, character_update, batch_update, "
                    "constraints or latent_control)");
      }
      o.suites.push_back(v);
    } else if (arg == "-h" || arg == "--help") {
      std::printf(
          "usage: anima-bench [--json] [--characters N] [--frames F] [--repeats R] [--rate HZ]\n"
          "                   [--packs DIR] [--motiondata DIR] [--pack ROW=PATH]... [--only ROW,...]\n"
          "                   [--policy NAME=PATH]... [--inducing M]\n"
          "                   [--suite sample_fk|character_update|batch_update|constraints|\n"
          "                            latent_control]...\n");
      return 0;
    } else {
      return fail("unknown option '" + arg + "'");
    }
  }

  std::vector<Row> rows;
  // Each suite pushes Rows of its own group, printed as its own table (and JSON rows).
  const auto wanted = [&](const char* suite) {
    return o.suites.empty() || std::find(o.suites.begin(), o.suites.end(), suite) != o.suites.end();
  };
  if (wanted("sample_fk")) suite_sample_fk(o, rows);
  if (wanted("character_update")) suite_character_update(o, rows);
  if (wanted("batch_update")) suite_batch_update(o, rows);
  if (wanted("constraints")) suite_constraints(o, rows);
  if (wanted("latent_control")) suite_latent_control(o, rows);

  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  const std::vector<std::pair<std::string, std::string>> meta = {
      {"date", date},
      {"machine", machine_line()},
      {"settings", std::to_string(o.characters) + " characters, " + std::to_string(o.frames) +
                       " frames at " + std::to_string(static_cast<int>(o.rate)) + " Hz, median of " +
                       std::to_string(o.repeats)}};
  if (o.json) {
    print_json(rows, meta);
  } else {
    std::printf("anima-bench  %s\n", date);
    for (const auto& [k, v] : meta) {
      if (k != "date") std::printf("%s: %s\n", k.c_str(), v.c_str());
    }
    print_table(rows);
  }
  bool any_ok = false;
  for (const Row& r : rows) any_ok = any_ok || r.status == "ok";
  return any_ok ? 0 : 1;
}
