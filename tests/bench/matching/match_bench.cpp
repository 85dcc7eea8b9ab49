// anima-match-bench: motion matching against dataset size (docs/matching.md, "Costs").
//
//   anima-match-bench [--pack build/packs/humanoid.anpk] [--motiondata DIR] [--characters N]
//                     [--frames F] [--sets default,10s,30s,60s]
//
// Datasets: "default" = the humanoid pack's idle, walk* and run* role clips; "10s" / "30s" / "60s"
// = real CMU locomotion (../shared/motiondata/cmu: walks, runs, turns and the navigate take, in a
// fixed order, T-pose frame 0 dropped, resampled to 30 Hz, root motion extracted, cut to the
// total), all on the first take's skeleton. For each: the database (entries, bytes), then N
// characters, each a motion-matching method, stepped F frames at 30 Hz with a random heading and
// speed change every 1-3 s. Columns:
//   search us      one search with the bounding boxes / brute force: median over the queries the
//                  rollout actually issued, each timed 20 times in a row (warm caches)
//   frame us       advance() on frames without a search (median), and with one (median)
//   char bytes     memory per character (method state and buffers); db bytes per database in
//                  memory; MTCH bytes the section's payload in a pack
//   same           the two modes returned the same entry for every query (yes / NO)
// "default" takes the clips of the pack's MTCH section when it has one (anima-bake build's
// walk_matching.anpk: the walk model's clips), else its idle, walk* and run* roles.
//
// --policy P (repeatable): the latent controller of pack P (PLCY + LATM + SKEL, anima-bake
// policy) in the same loop: frames N of its model, advance() per frame (median; one latent step
// each at 30 Hz), bytes per character (the controller object plus every heap byte allocated while
// making it, counted by this program's operator new) and the LATM + PLCY payload bytes.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <new>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "anima/bake/import.h"
#include "anima/bake/matching/database.h"
#include "anima/bake/pack_writer.h"
#include "anima/control/controller.h"
#include "anima/control/policy.h"
#include "anima/latent/model.h"
#include "anima/character/frame.h"
#include "anima/matching/motion_matching.h"
#include "anima/registry/registry.h"

using namespace anima;
using namespace anima::matching;
using Clock = std::chrono::steady_clock;

// Heap bytes requested while g_count_bytes is set (the latent controller's per-character memory).
static std::atomic<bool> g_count_bytes{false};
static std::atomic<size_t> g_bytes{0};
void* operator new(size_t n) {
  if (g_count_bytes.load(std::memory_order_relaxed)) g_bytes += n;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace {

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "anima-match-bench: %s\n", m.c_str());
  std::exit(1);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Dataset {
  std::string name;
  CharacterModel model;
  std::vector<Clip> clips;  // indexed
};

Dataset default_set(const std::string& path) {
  auto buf = PackBuffer::read_file(path);
  if (!buf)
    die(buf.error().message + " (bake it: anima-bake author humanoid -o " + path +
        " with roles, or anima-bake build)");
  auto pack = buf->open(&default_section_registry());
  if (!pack) die(pack.error().message);
  auto model = CharacterModel::from_pack(*pack);
  if (!model) die(model.error().message);
  Dataset d{"default", std::move(*model), {}};
  if (const PackSection* mtch = pack->find(kSectionMatchDatabase)) {
    auto db = read_match_database(*mtch);
    if (!db) die(path + ": " + db.error().message);
    for (int r = 0; r < db->range_count(); ++r) {
      const int i = d.model.find_clip(db->range(r).clip);
      if (i < 0) die(path + ": no clip " + db->range(r).clip);
      d.clips.push_back(d.model.clips()[static_cast<size_t>(i)]);
    }
    return d;
  }
  for (int r = 0; r < static_cast<int>(ClipRole::kCount); ++r) {
    const std::string role = role_name(static_cast<ClipRole>(r));
    const int i = d.model.clip_for(static_cast<ClipRole>(r));
    if (i >= 0 && (role == "idle" || role.rfind("walk", 0) == 0 || role.rfind("run", 0) == 0)) {
      d.clips.push_back(d.model.clips()[static_cast<size_t>(i)]);
    }
  }
  if (d.clips.empty()) die(path + ": no idle/walk/run roles");
  return d;
}

Dataset cmu_set(const std::string& dir, const std::string& name, double seconds) {
  static const char* takes[] = {"cmu_09_12_navigate_walk_fwd_back_sideways.bvh",
                                "cmu_02_01_walk.bvh",
                                "cmu_02_03_run_jog.bvh",
                                "cmu_07_01_walk.bvh",
                                "cmu_07_04_slow_walk.bvh",
                                "cmu_09_01_run.bvh",
                                "cmu_09_05_run.bvh",
                                "cmu_06_10_dribble_90deg_left_turns.bvh",
                                "cmu_01_01_forward_jumps_turn_around.bvh"};
  Skeleton skel;
  std::vector<Clip> clips;
  double total = 0.0;
  for (const char* t : takes) {
    if (total >= seconds - 0.05) break;
    bake::ImportOptions io;
    io.unit_scale = 0.056444f;
    auto asset = bake::import_file(dir + "/cmu/" + t, io);
    if (!asset) die(asset.error().message);
    if (clips.empty()) skel = asset->skeleton;
    if (asset->skeleton.joint_count() != skel.joint_count()) continue;
    const Clip& c = asset->clips.at(0);
    const size_t j = static_cast<size_t>(c.joint_count());
    // Frame 0 (the T-pose) dropped, and the rest cut to a whole number of 30 Hz frames so that
    // every take resamples to exactly 30 Hz.
    const int step = std::max(1, static_cast<int>(std::lround(c.sample_rate() / 30.0f)));
    const int keep = 1 + ((c.frame_count() - 2) / step) * step;
    std::vector<Transform> frames(
        c.frames().begin() + static_cast<long>(j),
        c.frames().begin() + static_cast<long>(j * static_cast<size_t>(1 + keep)));
    auto dropped = Clip::create(std::string(t).substr(0, std::string(t).size() - 4),
                                c.sample_rate(), c.joint_count(), std::move(frames));
    if (!dropped) die(dropped.error().message);
    Clip r = clip_extract_root_motion(clip_resample(*dropped, 30.0f));
    const double left = seconds - total;
    if (r.duration() > left) {
      const int keep = static_cast<int>(std::lround(left * 30.0)) + 1;
      std::vector<Transform> f(r.frames().begin(),
                               r.frames().begin() + static_cast<long>(keep * j));
      std::vector<RootSample> root(r.root_track().begin(), r.root_track().begin() + keep);
      auto cut = Clip::create(r.name(), 30.0f, r.joint_count(), std::move(f), std::move(root));
      if (!cut) die(cut.error().message);
      r = std::move(*cut);
    }
    total += r.duration();
    clips.push_back(std::move(r));
  }
  auto model = CharacterModel::create("cmu", skel, clips);
  if (!model) die(model.error().message);
  return {name, std::move(*model), clips};
}

void bench(const Dataset& d, int characters, int frames) {
  auto desc = bake::matching::build_match_database(d.model.skeleton(), d.model.name(),
                                                   d.model.name(), d.clips);
  if (!desc) die(desc.error().message);
  bake::PackWriter one, none;
  if (auto r = bake::matching::add_match_database(one, "db", *desc); !r) die(r.error().message);
  const size_t section_bytes = one.bytes().size() - none.bytes().size();
  auto db = MatchDatabase::create(std::move(*desc));
  if (!db) die(db.error().message);
  auto clips = bind_database(d.model, *db);
  if (!clips) die(clips.error().message);
  std::vector<std::unique_ptr<MotionMatching>> methods;
  std::vector<RootState> roots(static_cast<size_t>(characters));
  std::vector<HeadingTask> tasks(static_cast<size_t>(characters), HeadingTask{0.0f, 1.3f});
  std::vector<float> next_change(static_cast<size_t>(characters), 0.0f);
  for (int c = 0; c < characters; ++c)
    methods.push_back(std::make_unique<MotionMatching>(d.model, *db, *clips, MatchingParams{}));
  std::vector<Transform> pose(static_cast<size_t>(d.model.skeleton().joint_count()));
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> heading(-3.14159f, 3.14159f), gap(1.0f, 3.0f),
      speed(0.0f, 4.0f);
  std::vector<double> plain_us, search_frame_us;
  std::vector<Features> queries;
  const float dt = 1.0f / 30.0f;
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < characters; ++c) {
      const size_t i = static_cast<size_t>(c);
      if (f * dt >= next_change[i]) {
        tasks[i] = {heading(rng), speed(rng)};
        next_change[i] = f * dt + gap(rng);
      }
      const Task task(tasks[i]);
      RootDelta delta;
      const int before = methods[i]->searches();
      const auto t0 = Clock::now();
      methods[i]->advance(dt, task, roots[i], pose, delta);
      const auto t1 = Clock::now();
      const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
      if (methods[i]->searches() != before) {
        search_frame_us.push_back(us);
        if (queries.size() < 4000) queries.push_back(methods[i]->last_query());
      } else {
        plain_us.push_back(us);
      }
      float s = 0.0f;
      (void)stage_integrate_root(delta, dt, roots[i], s);
    }
  }
  std::vector<double> acc_us, brute_us;
  bool same = true;
  for (const Features& q : queries) {
    SearchResult a{}, b{};
    auto t0 = Clock::now();
    for (int k = 0; k < 20; ++k) a = db->search(q, SearchMode::kAccelerated);
    auto t1 = Clock::now();
    for (int k = 0; k < 20; ++k) b = db->search(q, SearchMode::kBruteForce);
    auto t2 = Clock::now();
    acc_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 20);
    brute_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count() / 20);
    same = same && a.entry == b.entry && a.cost == b.cost;
  }
  std::printf("| %-7s | %6d | %6.1f s | %8.2f | %8.2f | %6.2f | %6.2f | %6zu | %9zu | %9zu | %4s |\n",
              d.name.c_str(), db->entry_count(), db->entry_count() / 30.0, median(acc_us),
              median(brute_us), median(plain_us), median(search_frame_us),
              methods[0]->memory_bytes(), db->memory_bytes(), section_bytes, same ? "yes" : "NO");
}

void bench_latent(const std::string& path, int characters, int frames) {
  auto buf = PackBuffer::read_file(path);
  if (!buf) die(buf.error().message);
  auto pack = buf->open();
  if (!pack) die(path + ": " + pack.error().message);
  auto desc = control::read_policy(*pack);
  if (!desc) die(path + ": " + desc.error().message);
  auto model = latent::read_latent_model(*pack, desc->model);
  if (!model) die(path + ": " + model.error().message);
  auto skel = read_skeleton(*pack, model->desc().skeleton);
  if (!skel) die(path + ": " + skel.error().message);
  const size_t payload = pack->find(control::kSectionPolicy)->data.size() +
                         pack->find(latent::kSectionLatentModel, desc->model)->data.size();
  auto policy = control::Policy::create(*model, std::move(*desc), "policy");
  if (!policy) die(path + ": " + policy.error().message);
  std::vector<std::unique_ptr<control::LatentController>> cs;
  size_t char_bytes = 0;
  for (int c = 0; c < characters; ++c) {
    control::ControllerParams p;
    p.start_sample = c % policy->sample_count();
    g_bytes = 0;
    g_count_bytes = true;
    auto made = control::make_latent_controller(*skel, *policy, p);
    g_count_bytes = false;
    if (!made) die(path + ": " + made.error().message);
    if (c == 0) char_bytes = g_bytes;  // includes sizeof(LatentController)
    cs.push_back(std::move(*made));
  }
  std::vector<RootState> roots(static_cast<size_t>(characters));
  std::vector<HeadingTask> tasks(static_cast<size_t>(characters), HeadingTask{0.0f, 1.3f});
  std::vector<float> next_change(static_cast<size_t>(characters), 0.0f);
  std::vector<Transform> pose(static_cast<size_t>(skel->joint_count()));
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> heading(-3.14159f, 3.14159f), gap(1.0f, 3.0f);
  std::vector<double> us;
  const float dt = 1.0f / 30.0f;
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < characters; ++c) {
      const size_t i = static_cast<size_t>(c);
      if (f * dt >= next_change[i]) {
        tasks[i].heading = heading(rng);
        next_change[i] = f * dt + gap(rng);
      }
      RootDelta delta;
      const auto t0 = Clock::now();
      if (!cs[i]->advance(dt, Task(tasks[i]), roots[i], pose, delta)) die("controller failed");
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      float s = 0.0f;
      (void)stage_integrate_root(delta, dt, roots[i], s);
    }
  }
  std::printf("| %s | %d | %.1f s | %.2f | %zu | %zu |\n", path.c_str(), model->frame_count(),
              model->frame_count() / double(model->desc().sample_rate), median(us), char_bytes,
              payload);
}

}  // namespace

int main(int argc, char** argv) {
  std::string pack = "build/packs/humanoid.anpk";
  std::string motion = std::string(ANIMA_BENCH_SHARED_DIR) + "/motiondata";
  std::string sets = "default,10s,30s,60s";
  int characters = 100, frames = 300;
  std::vector<std::string> policies;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) die("missing value for " + a);
      return argv[++i];
    };
    if (a == "--pack")
      pack = value();
    else if (a == "--motiondata")
      motion = value();
    else if (a == "--characters")
      characters = std::max(1, std::atoi(value().c_str()));
    else if (a == "--frames")
      frames = std::max(10, std::atoi(value().c_str()));
    else if (a == "--sets")
      sets = value();
    else if (a == "--policy")
      policies.push_back(value());
    else
      die("unknown argument " + a + " (see the source header)");
  }
  std::printf("motion matching, %d characters x %d frames at 30 Hz, one thread\n\n", characters,
              frames);
  std::printf(
      "| data    | entries | seconds  | search us (boxes) | search us (brute) | frame us (no "
      "search) | frame us (search) | char bytes | db bytes | MTCH bytes | same |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  size_t from = 0;
  while (from <= sets.size()) {
    const size_t comma = std::min(sets.find(',', from), sets.size());
    const std::string s = sets.substr(from, comma - from);
    from = comma + 1;
    if (s.empty()) continue;
    if (s == "default")
      bench(default_set(pack), characters, frames);
    else if (s == "10s")
      bench(cmu_set(motion, s, 10.0), characters, frames);
    else if (s == "30s")
      bench(cmu_set(motion, s, 30.0), characters, frames);
    else if (s == "60s")
      bench(cmu_set(motion, s, 60.0), characters, frames);
    else
      die("unknown set " + s + " (default, 10s, 30s, 60s)");
  }
  if (!policies.empty()) {
    std::printf("\nlatent controller, %d characters x %d frames at 30 Hz, one thread\n\n",
                characters, frames);
    std::printf("| policy pack | frames N | seconds | frame us (one step) | char bytes | LATM+PLCY bytes |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const std::string& p : policies) bench_latent(p, characters, frames);
  }
  return 0;
}
