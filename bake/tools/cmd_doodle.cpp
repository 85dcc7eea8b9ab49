// anima-bake doodle SKETCH.csv [-o OUT.glb] [--character humanoid|FILE.bvh|FILE.glb] [--scale S]
//                   [--rate HZ] [--plot OUT.png]
// anima-bake doodle SKETCH3D.csv --3d [-o OUT.glb] ...  a 3D sketch (t,x,y,z rays from "# eye")
// anima-bake doodle [SKETCH.csv] --character CHAR.csv [-o OUT.glb] [--plot OUT.png]
//                   a drawn character (seven link strokes + annotations) as the armature
// anima-bake doodle --evaluate N [--seed S] [--3d]  the labelled-corpus confusion matrix
// anima-bake doodle --write-glyphs DIR           one synthesized sketch file per motion
// anima-bake doodle --bench                      per-frame costs and live latency
//
// Recognizes a motion sketch (docs/doodles.md: "t,x,y" lines, metres, y up, ground at y = 0, a
// blank line between strokes) and prints one JSON line per recognized motion. With -o it performs
// the sketch on a character (the authored humanoid by default, or a BVH / glTF skeleton) in replay
// timing and writes the animation as glTF. Errors: one line "anima-bake doodle: <message>",
// exit 1, nothing written (outputs are written atomically).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/bake/preview.h"
#include "anima/bake/canvas.h"
#include "anima/content/humanoid.h"
#include "anima/core/pack.h"
#include "anima/doodle/character_sketch.h"
#include "anima/doodle/performer.h"
#include "anima/doodle/sketch3d.h"
#include "anima/doodle/sketch_synth.h"
#include "commands.h"

namespace anima::tools {
namespace {
using namespace anima::doodle;

struct DoodleArgs {
  std::string sketch;
  std::string output;
  std::string plot;
  std::string character = "humanoid";
  float scale = 1.0f;
  float rate = 30.0f;
  int evaluate = 0;
  uint64_t seed = 2;
  std::string glyphs;
  bool bench = false;
  bool three_d = false;
};

std::string json_line(const Gesture& g) {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "{\"motion\": \"%s\", \"backward\": %s, \"start\": [%.4f, %.4f], \"end\": [%.4f, %.4f], "
                "\"apex\": [%.4f, %.4f], \"t0\": %.4f, \"t1\": %.4f, \"t_apex\": %.4f, \"ascent\": %.4f, "
                "\"descent\": %.4f, \"height\": %.4f, \"apex_offset\": %.4f, \"apex_ratio\": %.3f, "
                "\"rotations\": %d, \"tokens\": \"%s\"}",
                motion_name(g.motion), g.backward ? "true" : "false", g.start.x, g.start.y, g.end.x,
                g.end.y, g.apex.x, g.apex.y, g.t0, g.t1, g.t_apex, g.ascent(), g.descent(), g.height,
                g.apex_offset, g.apex_ratio, g.rotations, g.tokens.data());
  return buf;
}

// In 3D: where the gesture starts and ends in the world, and its heading.
std::string json_line_3d(const Gesture& g, const Sketch3D& map) {
  const glm::vec3 a = map.world_at({g.start.x, 0.0f}), b = map.world_at({g.end.x, 0.0f});
  const glm::vec3 x = map.world_at(g.apex);
  glm::vec3 at;
  float yaw = 0.0f;
  map.place(0.5f * (g.start.x + g.end.x), at, yaw);
  std::string line = json_line(g);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                ", \"start3d\": [%.4f, %.4f, %.4f], \"end3d\": [%.4f, %.4f, %.4f], \"apex3d\": [%.4f, %.4f, "
                "%.4f], \"heading\": %.4f}",
                a.x, a.y, a.z, b.x, b.y, b.z, x.x, x.y, x.z, yaw);
  line.pop_back();
  return line + buf;
}

// Performs a finished sketch in replay timing; frames at `rate` Hz with the root track. In 3D
// (`map`) the root follows the gestures' ground path and turns to their headings.
Result<Clip> perform(const Skeleton& skeleton, const std::vector<SketchPoint>& points, float rate,
                     std::vector<Gesture>& gestures, const Sketch3D* map = nullptr) {
  DoodleParams params;
  params.replay = true;
  std::string err;
  auto perf = make_doodle_performer(skeleton, params, err);
  if (!perf) return Error{"the character: " + err};
  const int joints = skeleton.joint_count();
  std::vector<Transform> frames;
  std::vector<Transform> pose(static_cast<size_t>(joints));
  std::vector<RootSample> root;
  RootSample at;
  SketchTask task{points, true};
  const Task t(task);
  const float dt = 1.0f / rate;
  const int count = int(std::ceil((points.back().t + 1.0f) * rate)) + 1;
  if (count > Clip::kMaxFrames) return Error{"the sketch lasts too long for one clip"};
  RootDelta d;
  for (int f = 0; f < count; ++f) {
    perf->advance(f == 0 ? 0.0f : dt, t, {at.position, at.yaw}, pose, d);
    if (map) {
      glm::vec3 p;
      map->place(perf->sketch_x(), p, at.yaw);
      at.position = {p.x, p.z};
    } else {
      at.position += d.translation;  // yaw stays 0: world axes are the heading frame's
    }
    frames.insert(frames.end(), pose.begin(), pose.end());
    root.push_back(at);
  }
  gestures.assign(perf->recognizer().gestures().begin(), perf->recognizer().gestures().end());
  return Clip::create("doodle", rate, joints, std::move(frames), std::move(root));
}

Result<bake::Image> plot(const Recognizer& r, const RecognizerParams& p) {
  const auto pts = r.points();
  float x0 = pts[0].position.x, x1 = x0, y1 = p.h_walk;
  for (const SketchPoint& q : pts) {
    x0 = std::min(x0, q.position.x);
    x1 = std::max(x1, q.position.x);
    y1 = std::max(y1, q.position.y);
  }
  const float span = std::max(0.5f, std::max(x1 - x0, y1));
  const float scale = std::min(900.0f / span, 260.0f);
  const int w = int((x1 - x0) * scale) + 80, h = int((y1 + 0.15f) * scale) + 70;
  using namespace bake::preview;
  Canvas c(w, h, Rgb(0.98f, 0.98f, 0.96f));
  const Rect all{0, 0, w, h};
  auto px = [&](glm::vec2 q) { return glm::vec2(40.0f + (q.x - x0) * scale, float(h) - 40.0f - q.y * scale); };
  c.line(px({x0 - 0.1f, 0.0f}), px({x1 + 0.1f, 0.0f}), Rgb(0.3f), 2.0f, all);
  c.line(px({x0 - 0.1f, p.h_walk}), px({x1 + 0.1f, p.h_walk}), Rgb(0.75f, 0.75f, 0.9f), 1.0f, all);
  c.text(4, int(px({x0, p.h_walk}).y) - 10, "JUMP LINE", Rgb(0.5f, 0.5f, 0.7f), 1, all);
  const Rgb colours[] = {{0.85f, 0.3f, 0.2f}, {0.2f, 0.45f, 0.85f}, {0.2f, 0.65f, 0.3f},
                         {0.75f, 0.45f, 0.1f}, {0.55f, 0.25f, 0.7f}};
  for (size_t i = 1; i < pts.size(); ++i)
    c.line(px(pts[i - 1].position), px(pts[i].position), Rgb(0.7f), 2.0f, all);
  int k = 0;
  for (const Gesture& g : r.gestures()) {
    if (g.motion == Motion::kStand) {
      c.dot(px(g.start), 5.0f, Rgb(0.1f), all);
      continue;
    }
    const Rgb col = colours[k++ % 5];
    for (int i = g.first_point + 1; i <= g.last_point; ++i)
      c.line(px(pts[size_t(i - 1)].position), px(pts[size_t(i)].position), col, 3.0f, all);
    std::string label = motion_name(g.motion);
    if (g.backward) label += " <";
    const glm::vec2 at = px(g.apex);
    c.text(int(at.x) - Canvas::text_width(label, 1) / 2, std::max(2, int(at.y) - 14), label, col, 1, all);
    c.text(int(at.x) - 6, std::min(h - 12, int(px(g.start).y) + 8), g.tokens.data(), Rgb(0.4f), 1, all);
  }
  bake::Image img;
  img.width = c.width();
  img.height = c.height();
  img.rgb = c.rgb();
  return img;
}

// The drawn character of a sketch file (the first seven strokes are the links) and its strokes.
std::string load_character(const std::string& path, SketchedCharacter& out, std::vector<std::vector<glm::vec2>>& strokes) {
  auto bytes = read_file_bytes(path, size_t(64) << 20);
  if (!bytes) return bytes.error().message;
  SketchFile f;
  const std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  if (std::string e = parse_sketch(text, f); !e.empty()) return path + ": " + e;
  strokes.clear();
  for (size_t k = 0; k < f.stroke_starts.size(); ++k) {
    const size_t b = f.stroke_starts[k], e = k + 1 < f.stroke_starts.size() ? f.stroke_starts[k + 1] : f.points.size();
    strokes.emplace_back();
    for (size_t i = b; i < e; ++i) strokes.back().push_back(f.points[i].position);
  }
  if (std::string e = build_character(strokes, {}, out); !e.empty()) return path + ": " + e;
  return {};
}

// The character sketch with its boxes and joints (left) and the armature in the reference pose
// with the strokes re-expressed on its bones (right).
bake::Image plot_character(const SketchedCharacter& c, const std::vector<std::vector<glm::vec2>>& strokes) {
  using namespace bake::preview;
  glm::vec2 lo(1e9f), hi(-1e9f);
  for (const auto& s : strokes)
    for (const glm::vec2& q : s) lo = glm::min(lo, q), hi = glm::max(hi, q);
  std::vector<Transform> model(size_t(c.skeleton.joint_count()));
  fk_transforms(c.skeleton, c.skeleton.rest_pose(), model);
  for (const Transform& t : model) lo.y = std::min(lo.y, t.translation.y), hi.y = std::max(hi.y, t.translation.y);
  const float scale = 420.0f / std::max(0.3f, hi.y - lo.y);
  const float panel = (hi.x - lo.x) * scale + 60.0f;
  const int w = int(panel * 2.0f + 60.0f), h = int((hi.y - lo.y) * scale) + 80;
  Canvas cv(w, h, Rgb(0.98f, 0.98f, 0.96f));
  const Rect all{0, 0, w, h};
  auto px = [&](glm::vec2 q, float x0) { return glm::vec2(x0 + 30.0f + (q.x - lo.x) * scale, float(h) - 40.0f - (q.y - lo.y) * scale); };
  const Rgb ink(0.15f), box_c(0.3f, 0.55f, 0.9f), joint_c(0.85f, 0.25f, 0.2f), note_c(0.2f, 0.6f, 0.3f);
  for (size_t k = 0; k < strokes.size(); ++k)
    for (size_t i = 1; i < strokes[k].size(); ++i)
      cv.line(px(strokes[k][i - 1], 0.0f), px(strokes[k][i], 0.0f), k < 7 ? ink : note_c, 2.0f, all);
  for (int l = 0; l < kLinkCount; ++l) {
    const LinkBox& b = c.boxes[size_t(l)];
    const glm::vec2 v(-b.axis.y, b.axis.x);
    const glm::vec2 corners[4] = {b.centre - b.half.x * b.axis - b.half.y * v, b.centre + b.half.x * b.axis - b.half.y * v,
                                  b.centre + b.half.x * b.axis + b.half.y * v, b.centre - b.half.x * b.axis + b.half.y * v};
    for (int k = 0; k < 4; ++k) cv.line(px(corners[k], 0.0f), px(corners[(k + 1) % 4], 0.0f), box_c, 1.0f, all);
    cv.line(px(b.end(0), 0.0f), px(b.end(1), 0.0f), box_c, 1.0f, all);
    cv.text(int(px(b.centre, 0.0f).x) + 4, int(px(b.centre, 0.0f).y), link_name(Link(l)), box_c, 1, all);
  }
  for (int k = 0; k < 6; ++k) cv.dot(px(c.joints[size_t(k)], 0.0f), 4.0f, joint_c, all);
  cv.text(8, 8, "SKETCH, BOXES, JOINTS", ink, 1, all);
  // The armature, side view (+Z to the right), in the reference pose.
  const float x1 = panel + 30.0f;
  const float cx = 0.5f * (lo.x + hi.x);
  auto side = [&](const glm::vec3& m) { return px({cx + m.z, m.y}, x1); };
  for (const SketchedCharacter::Drawing& d : c.drawings) {
    if (!d.local.empty() && model[size_t(d.joint[0])].translation.x < -1e-4f) continue;  // right limbs hide
    for (size_t i = 1; i < d.local.size(); ++i) {
      const glm::vec3 a = model[size_t(d.joint[i - 1])].translation + d.local[i - 1];
      const glm::vec3 b = model[size_t(d.joint[i])].translation + d.local[i];
      cv.line(side(a), side(b), d.annotation ? note_c : Rgb(0.55f), 1.5f, all);
    }
  }
  for (int j = 1; j < c.skeleton.joint_count(); ++j) {
    const int p = c.skeleton.parents()[size_t(j)];
    cv.line(side(model[size_t(p)].translation), side(model[size_t(j)].translation), joint_c, 2.5f, all);
  }
  for (int j = 0; j < c.skeleton.joint_count(); ++j) cv.dot(side(model[size_t(j)].translation), 3.0f, Rgb(0.1f), all);
  cv.text(int(x1) + 8, 8, "ARMATURE, REFERENCE POSE", ink, 1, all);
  bake::Image img;
  img.width = cv.width();
  img.height = cv.height();
  img.rgb = cv.rgb();
  return img;
}

void run_evaluate(const DoodleArgs& a) {
  const Evaluation ev = a.three_d ? evaluate_corpus_3d(a.seed, a.evaluate, 9) : evaluate_corpus(a.seed, a.evaluate, 9);
  std::printf("corpus%s: seed %llu, %d sketches x 9 motions, %d gestures, %d spurious\n\n",
              a.three_d ? " (3D, drawn over a camera view)" : "", static_cast<unsigned long long>(a.seed),
              a.evaluate, ev.total, ev.extra);
  std::printf("| drawn \\ recognized | n | accuracy | confusions |\n|---|---|---|---|\n");
  int right = 0;
  for (int m = 0; m < kMotionCount; ++m) {
    int n = 0;
    for (int c : ev.counts[size_t(m)]) n += c;
    if (n == 0) continue;  // not in this corpus (3D: the paper's subset)
    right += ev.counts[size_t(m)][size_t(m)];
    std::string conf;
    for (int c = 0; c < kMotionCount + 2; ++c) {
      if (c == m || !ev.counts[size_t(m)][size_t(c)]) continue;
      conf += (conf.empty() ? "" : ", ") +
              std::string(c < kMotionCount ? motion_name(Motion(c)) : c == kMotionCount ? "unknown" : "missed") +
              " " + std::to_string(ev.counts[size_t(m)][size_t(c)]);
    }
    std::printf("| %s | %d | %.1f%% | %s |\n", motion_name(Motion(m)), n, 100.0 * ev.accuracy(m),
                conf.empty() ? "-" : conf.c_str());
  }
  std::printf("\nall: %.2f%%, worst motion %.1f%%\n", 100.0 * right / std::max(1, ev.total),
              100.0 * ev.min_accuracy());  // motions absent from the corpus count as 100%
}

void run_glyphs(const DoodleArgs& a) {
  // Writes a text file atomically; false (and the one-line error) when it cannot.
  auto save = [](const std::string& path, const std::string& text) {
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    if (auto r = bake::write_file_atomic(path, bytes); !r) {
      fail("doodle", r.error().message);
      return false;
    }
    return true;
  };
  std::error_code ec;
  std::filesystem::create_directories(a.glyphs, ec);
  for (int m = 0; m < kMotionCount; ++m) {
    SketchSynth s(uint64_t(1000 + m));
    DrawStyle style;
    style.tremor = 0.001f;
    style.noise = 0.0f;
    style.rate = 60.0f;
    style.end_slowing = 0.85f;
    s.set_style(style);
    // Each file draws the motion in context: after a step for a leap, from standing otherwise;
    // flips with one turn.
    s.add(Motion(m), false, 1);
    const std::vector<SketchPoint> pts = s.sample();
    std::string text = "# " + std::string(motion_name(Motion(m))) +
                       ": drawn by anima-bake doodle --write-glyphs (the sketch synthesizer)\nt,x,y\n";
    char line[96];
    for (const SketchPoint& p : pts) {
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f\n", p.t, p.position.x, p.position.y);
      text += line;
    }
    const std::string path = a.glyphs + "/" + motion_name(Motion(m)) + ".csv";
    if (!save(path, text)) return;
  }
  // And the paper's Fig. 1(b) line (step, leap, front flip, shuffle, hop) with more steps, for
  // the measurements in docs/doodles.md.
  SketchSynth s(77);
  s.set_style({});
  for (Motion m : {Motion::kWalk, Motion::kWalk, Motion::kLeap, Motion::kWalk, Motion::kFrontFlip,
                   Motion::kShuffleTwoFeet, Motion::kWalk, Motion::kHop, Motion::kTipToe,
                   Motion::kStompWalk, Motion::kStand, Motion::kJump, Motion::kBackFlip})
    s.add(m, false, 1);
  std::string text = "# step, leap, front flip, shuffle, hop and more: drawn by anima-bake doodle --write-glyphs\nt,x,y\n";
  char line[96];
  for (const SketchPoint& p : s.sample()) {
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f\n", p.t, p.position.x, p.position.y);
    text += line;
  }
  if (!save(a.glyphs + "/sequence.csv", text)) return;
  // A 3D sketch: the paper's 3D subset on vertical planes turning left and right, drawn from a
  // camera 9 m away, 35 degrees down; the file holds the world points the pen's rays pass through.
  {
    SketchSynth s3(78);
    s3.set_style({});
    for (Motion m : {Motion::kWalk, Motion::kWalk, Motion::kLeap, Motion::kWalk, Motion::kFrontFlip,
                     Motion::kWalk, Motion::kInPlaceStomp, Motion::kTipToe, Motion::kStand, Motion::kJump,
                     Motion::kStompWalk, Motion::kBackFlip, Motion::kWalk})
      s3.add(m, false, 1);
    std::vector<float> yaws;
    for (size_t k = 0; k < s3.labels().size(); ++k) yaws.push_back(1.5708f + (k % 2 ? 0.3f : -0.3f) + 0.1f * float(k % 3));
    const std::vector<glm::vec4> w = place_sketch(s3.sample(), s3.labels(), glm::vec3(-4.0f, 0.0f, 0.0f), yaws);
    text = "# 3D: walk, walk, leap, walk, front flip, walk, in-place stomp, tip-toe, stand, jump, stomp walk,\n"
           "# back flip, walk; drawn by anima-bake doodle --write-glyphs. Points the pen's rays pass through.\n"
           "# eye 2.0 5.6 -8.0\n# target 2.0 0.5 0.0\nt,x,y,z\n";
    for (const glm::vec4& p : w) {
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.4f\n", p.x, p.y, p.z, p.w);
      text += line;
    }
    if (!save(a.glyphs + "/sequence3d.csv", text)) return;
  }
  // Drawn characters: different proportions and stroke orders (docs/doodles.md shows them).
  struct DrawnCharacter {
    const char* file;
    float limbs, torso;
    std::array<Link, kLinkCount> order;
  };
  const DrawnCharacter characters[] = {
      {"character.csv", 1.0f, 1.0f,
       {Link::kHead, Link::kTorso, Link::kUpperArm, Link::kLowerArm, Link::kUpperLeg, Link::kLowerLeg, Link::kFoot}},
      {"character_long_legs.csv", 1.35f, 0.8f,
       {Link::kFoot, Link::kLowerLeg, Link::kUpperLeg, Link::kTorso, Link::kHead, Link::kLowerArm, Link::kUpperArm}},
      {"character_stocky.csv", 0.7f, 1.25f,
       {Link::kTorso, Link::kFoot, Link::kHead, Link::kUpperLeg, Link::kLowerArm, Link::kLowerLeg, Link::kUpperArm}},
  };
  for (const DrawnCharacter& dc : characters) {
    const auto strokes = draw_character(dc.order, dc.limbs, dc.torso, true, 11);
    text = "# a drawn character: seven link strokes in side view (any order), then annotations; drawn by\n"
           "# anima-bake doodle --write-glyphs. t,x,y in s and m, a blank line between strokes.\nt,x,y\n";
    float t = 0.0f;
    for (const auto& st : strokes) {
      for (const glm::vec2& q : st) {
        std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f\n", t, q.x, q.y);
        text += line;
        t += 1.0f / 60.0f;
      }
      text += "\n";
      t += 0.4f;
    }
    if (!save(a.glyphs + "/" + dc.file, text)) return;
  }
  std::printf("anima-bake doodle: wrote %d sketches, sequence.csv, sequence3d.csv and 3 characters to %s\n",
              kMotionCount, a.glyphs.c_str());
}

void run_bench() {
  using clock = std::chrono::steady_clock;
  // Recognition: the held-out corpus fed point by point.
  Recognizer rec;
  long points = 0;
  double rec_s = 0.0;
  std::vector<double> per_point, per_frame;
  for (int n = 0; n < 60; ++n) {
    SketchSynth s(uint64_t(5000 + n));
    s.set_style(s.random_style());
    s.add_random(9);
    const std::vector<SketchPoint> pts = s.sample();
    rec.reset();
    for (const SketchPoint& p : pts) {
      const auto t0 = clock::now();
      rec.add_point(p);
      const double dt = std::chrono::duration<double>(clock::now() - t0).count();
      rec_s += dt;
      per_point.push_back(dt);
    }
    rec.end_stroke();
    points += long(pts.size());
  }
  // Synthesis: the humanoid performing live at 60 Hz (recognition included), and the latency from
  // a gesture's landing sample to the frame its motion starts.
  const Skeleton sk = content::humanoid_skeleton();
  std::string err;
  double frame_s = 0.0;
  long frames = 0;
  double lat_sum = 0.0, lat_max = 0.0;
  int lat_n = 0, queued = 0;
  std::vector<Transform> pose(size_t(sk.joint_count()));
  for (int n = 0; n < 20; ++n) {
    auto perf = make_doodle_performer(sk, {}, err);
    SketchSynth s(uint64_t(7000 + n));
    s.set_style(s.random_style());
    s.add_random(9);
    const std::vector<SketchPoint> pts = s.sample();
    size_t fed = 0;
    RootDelta d;
    const float dt = 1.0f / 60.0f;
    float wall = 0.0f;
    for (; wall < pts.back().t + 8.0f; wall += dt) {
      while (fed < pts.size() && pts[fed].t <= wall + dt) ++fed;
      SketchTask task{std::span<const SketchPoint>(pts.data(), fed), fed == pts.size()};
      const auto t0 = clock::now();
      perf->advance(dt, Task(task), {}, pose, d);
      const double e = std::chrono::duration<double>(clock::now() - t0).count();
      frame_s += e;
      per_frame.push_back(e);
      ++frames;
    }
    const auto gs = perf->recognizer().gestures();
    for (size_t i = 0; i < gs.size(); ++i) {
      const float st = perf->started_at(int(i));
      if (st < 0.0f || gs[i].motion == Motion::kStand) continue;
      // The performer's clock runs with the drawing clock (both start at 0 here).
      const double lat = st - gs[i].recognized_at;
      if (lat > 1.5 / 60.0) {
        ++queued;  // waited for the previous motion to finish: the sketch ran ahead
        continue;
      }
      lat_sum += lat;
      lat_max = std::max(lat_max, lat);
      ++lat_n;
    }
  }
  auto p99 = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[size_t(0.99 * double(v.size() - 1))];
  };
  std::printf("recognition: %ld points, %.2f us per point (99th percentile %.1f us)\n", points,
              1e6 * rec_s / double(points), 1e6 * p99(per_point));
  std::printf("synthesis + recognition: %ld frames, %.2f us per frame (99th percentile %.1f us)\n", frames,
              1e6 * frame_s / double(frames), 1e6 * p99(per_frame));
  std::printf("latency, landing sample -> motion start (queue empty): %d gestures, mean %.1f ms, max %.1f ms "
              "(%d more waited in the queue behind a running motion)\n",
              lat_n, 1e3 * lat_sum / std::max(1, lat_n), 1e3 * lat_max, queued);
}

void run_doodle(const DoodleArgs& a) {
  if (a.evaluate > 0) return run_evaluate(a);
  if (!a.glyphs.empty()) return run_glyphs(a);
  if (a.bench) return run_bench();
  const bool drawn = a.character.size() > 4 && a.character.ends_with(".csv");
  SketchedCharacter drawn_character;
  std::vector<std::vector<glm::vec2>> character_strokes;
  if (drawn) {
    if (std::string e = load_character(a.character, drawn_character, character_strokes); !e.empty())
      return fail("doodle", e);
  }
  if (a.sketch.empty() && drawn) {
    // The character alone: its plot and its armature.
    if (!a.plot.empty()) {
      if (auto r = bake::write_png(a.plot, plot_character(drawn_character, character_strokes)); !r)
        return fail("doodle", r.error().message);
    }
    const Skeleton& sk = drawn_character.skeleton;
    std::printf("{\"character\": \"%s\", \"joints\": %d, \"annotations\": %zu", a.character.c_str(),
                sk.joint_count(), drawn_character.annotation_link.size());
    for (int l = 0; l < kLinkCount; ++l) std::printf(", \"%s\": %d", link_name(Link(l)), drawn_character.stroke_of[size_t(l)] + 1);
    std::printf("}\n");
    return;
  }
  if (a.sketch.empty()) return fail("doodle", "no sketch file (see anima-bake doodle --help)");
  if (!(a.rate >= 1.0f && a.rate <= 240.0f)) return fail("doodle", "--rate must be in [1, 240] Hz");
  auto bytes = read_file_bytes(a.sketch, size_t(64) << 20);
  if (!bytes) return fail("doodle", bytes.error().message);
  SketchFile sketch;
  const std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  std::unique_ptr<Sketch3D> map;
  if (a.three_d) {
    Sketch3DFile f;
    if (std::string e = parse_sketch3d(text, f); !e.empty()) return fail("doodle", a.sketch + ": " + e);
    Sketch3DParams mp;
    mp.max_points = f.rays.size();
    map = std::make_unique<Sketch3D>(mp);
    for (const PenRay& r : f.rays) map->add(r);
    map->end_stroke();
    sketch.points.assign(map->points().begin(), map->points().end());
    sketch.stroke_starts = {0};
    if (sketch.points.empty()) return fail("doodle", a.sketch + ": no gesture could be mapped onto the ground");
  } else if (std::string e = parse_sketch(text, sketch); !e.empty()) {
    return fail("doodle", a.sketch + ": " + e);
  }
  RecognizerParams rp;
  rp.max_points = int(kMaxSketchPoints);
  Recognizer rec(rp);
  recognize(sketch, rec);
  std::vector<Gesture> gestures(rec.gestures().begin(), rec.gestures().end());
  if (!a.output.empty()) {
    Skeleton skeleton;
    std::optional<SkinnedMesh> mesh;
    if (drawn) {
      skeleton = drawn_character.skeleton;
    } else if (a.character == "humanoid") {
      auto c = content::author_character("humanoid");
      if (!c) return fail("doodle", c.error().message);
      skeleton = c->skeleton;
      mesh = c->mesh;
    } else {
      auto asset = bake::import_file(a.character, a.scale);
      if (!asset) return fail("doodle", asset.error().message);
      skeleton = asset->skeleton;
      mesh = asset->mesh;
    }
    auto clip = perform(skeleton, sketch.points, a.rate, gestures, map.get());
    if (!clip) return fail("doodle", a.sketch + ": " + clip.error().message);
    if (auto r = bake::export_gltf(a.output, skeleton, {*clip}, mesh ? &*mesh : nullptr); !r)
      return fail("doodle", r.error().message);
  }
  if (!a.plot.empty()) {
    auto img = plot(rec, rp);
    if (!img) return fail("doodle", img.error().message);
    if (auto r = bake::write_png(a.plot, *img); !r) return fail("doodle", r.error().message);
  }
  for (const Gesture& g : gestures)
    std::printf("%s\n", (map ? json_line_3d(g, *map) : json_line(g)).c_str());
}

}  // namespace

void register_doodle(CLI::App& app) {
  auto a = std::make_shared<DoodleArgs>();
  auto* cmd = app.add_subcommand("doodle", "Recognize a motion sketch and perform it (docs/doodles.md)");
  cmd->add_option("sketch", a->sketch, "sketch file: t,x,y per line (s, m), blank line between strokes");
  cmd->add_option("-o,--output", a->output, "write the performed animation (.glb or .gltf)");
  cmd->add_option("--character", a->character,
                  "humanoid (default), a .bvh/.gltf/.glb skeleton, or a drawn character sketch (.csv: seven link "
                  "strokes, then annotations)");
  cmd->add_option("--scale", a->scale, "unit scale for --character files (CMU BVH: 0.056444)");
  cmd->add_option("--rate", a->rate, "frames per second of the written animation (1-240)");
  cmd->add_option("--plot", a->plot, "draw the sketch and the recognized gestures (PNG)");
  cmd->add_option("--evaluate", a->evaluate, "print the confusion matrix over N synthesized sketches");
  cmd->add_option("--seed", a->seed, "corpus seed for --evaluate (1 was used for tuning)");
  cmd->add_option("--write-glyphs", a->glyphs, "write one synthesized sketch per motion into DIR");
  cmd->add_flag("--bench", a->bench, "per-frame cost of recognition and synthesis, live latency");
  cmd->add_flag("--3d", a->three_d,
                "the sketch was drawn over a 3D view: t,x,y,z points its rays pass through, '# eye X Y Z' "
                "(with --evaluate: the 3D corpus)");
  cmd->callback([a] { run_doodle(*a); });
}

}  // namespace anima::tools
