// Motion doodles (Thorne, Burke, van de Panne 2004, §4.1-4.2): incremental recognition of a
// cursive motion sketch. Points arrive while the sketch is drawn; each finished gesture becomes a
// Gesture (motion type plus the parameters synthesis needs) the moment the pen returns to the
// ground, so synthesis can start it on the next frame (docs/doodles.md).
//
// Pipeline per point (all in the sketch plane: x along the ground, y up, ground at y = 0):
//   ground band   the pen below `ground` is on the ground; leaving / entering the band cuts the
//                 sketch into ground pieces and airborne runs (a gesture is one airborne run, or
//                 one horizontal ground line for shuffles and skates);
//   vertical      inside a run, a cut where the vertical direction changes (confirmed after
//                 `hysteresis` metres of reversal), so every piece rises or falls;
//   pauses        the pen still (within pause_radius for pause_time) cuts too; on the ground for
//                 stand_time it is a Stand gesture;
//   corners       each closed piece is searched for corners in the manner of Chetverikov and
//                 Szabo (IPAN99: triangles of sides in [dmin, dmax] with opening angle <= alpha);
//                 a corner where the pen moved faster than corner_speed * the sketch's maximum
//                 speed so far is rejected, and so is one between two curved sub-pieces;
//   tokens        straight when arc/chord < straight_ratio and the sagitta < max(straight_sagitta
//                 * chord, straight_jitter); straight within axis_angle of horizontal -> h, of vertical -> g, other
//                 straights rising -> e, falling -> f; curved monotone in x -> c, curved with an
//                 x reversal (part of a loop) -> o. Colinear neighbouring straights are merged.
//                 A near-horizontal straight piece that starts or ends a run (it joins the
//                 ground) is the flat half of a low arc: c.
//   grammar       one regular expression per gesture (gesture_table()), compiled to a DFA at
//                 construction, advanced token by token while the run is drawn;
//   rules         h_walk, d_maxstep, apex ratio, feet together, apex clearance (motion_for()).
//
// Costs: O(1) amortized per point plus O(piece length * window) when a piece closes; nothing
// allocates after construction (points beyond max_points are dropped and counted in
// dropped_points(); gestures beyond max_gestures likewise). Deterministic.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "anima/character/task.h"

namespace anima::doodle {

enum class Token : uint8_t { kH, kG, kE, kF, kC, kO };
inline constexpr int kTokenCount = 6;
inline constexpr std::string_view kTokenChars = "hgefco";

enum class Motion : uint8_t {
  kWalk,
  kTipToe,
  kStompWalk,
  kStiffLeg,
  kInPlaceStomp,
  kJump,
  kLeap,
  kFrontFlip,
  kBackFlip,
  kShuffleOneFoot,
  kShuffleTwoFeet,
  kSkate,
  kHop,
  kMoonwalk,
  kFrontLayout,
  kFlipTwist,
  kButterfly,
  kHandspring,
  kStand,    // pen still on the ground (not one of the 18)
  kUnknown,  // a run no gesture's expression accepts
};
inline constexpr int kMotionCount = 18;  // the paper's motions, kWalk .. kHandspring
const char* motion_name(Motion m);
bool motion_from_name(std::string_view name, Motion& out);
// Motions that may be drawn right to left (travelling backwards).
bool motion_has_backward(Motion m);
// Motions that end with both feet together (a following jump arc is then a jump, not a leap).
bool motion_ends_feet_together(Motion m);

// The gesture classes: one regular expression over kTokenChars each.
struct GestureClass {
  const char* name;
  const char* regex;
};
std::span<const GestureClass> gesture_table();

// A deterministic finite automaton over the six tokens, built from a regular expression
// (concatenation, |, *, +, ?, parentheses, [classes]). Construction allocates; step() does not.
class Dfa {
 public:
  static constexpr int kDead = -1;
  // False (and an empty automaton) on a syntax error or a character outside kTokenChars.
  bool compile(std::string_view regex);
  int start() const { return 0; }
  int step(int state, Token t) const {
    return state < 0 ? kDead : table_[size_t(state) * kTokenCount + size_t(t)];
  }
  bool accepting(int state) const { return state >= 0 && accept_[size_t(state)] != 0; }
  int state_count() const { return int(accept_.size()); }
  bool matches(std::string_view tokens) const;  // whole string, for tests

 private:
  std::vector<int> table_;
  std::vector<uint8_t> accept_;
};

struct Segment {
  Token token = Token::kH;
  int first = 0, last = 0;  // point indices
};

struct Gesture {
  Motion motion = Motion::kUnknown;
  bool backward = false;         // drawn right to left
  glm::vec2 start{0.0f}, end{0.0f}, apex{0.0f};
  float t0 = 0.0f, t1 = 0.0f, t_apex = 0.0f;
  float height = 0.0f;           // apex height above the ground line, m
  float apex_offset = 0.0f;      // raised for ground clearance (jumps, leaps, flips), m
  float apex_ratio = 0.5f;       // (x_apex - x_start) / (x_end - x_start)
  int rotations = 0;             // flips: whole turns (>= 1)
  int first_point = 0, last_point = 0;
  float recognized_at = 0.0f;    // time of the point that completed the gesture
  std::array<char, 16> tokens{}; // the run's token string (truncated), NUL-terminated
  float duration() const { return t1 - t0; }
  float ascent() const { return t_apex - t0; }
  float descent() const { return t1 - t_apex; }
};

struct RecognizerParams {
  float ground = 0.025f;           // m: pen below this height is on the ground
  float hysteresis = 0.012f;       // m of reversal that confirms a vertical direction change
  float corner_dmin = 0.02f;       // m, IPAN triangle sides
  float corner_dmax = 0.06f;       // m
  float corner_alpha = 2.62f;      // rad (150 deg): widest opening angle that is a corner
  float corner_speed = 0.35f;      // reject corners faster than this fraction of the max speed
  float split_angle = 1.22f;       // rad (70 deg): a curved piece of two straights meeting
                                   // at more than this is split there (sparse samples)
  float straight_ratio = 1.2f;     // arc length / chord below this ...
  float straight_sagitta = 0.035f; // ... and max distance from the chord below this * chord
  float straight_jitter = 0.006f;  // m: or below this (hand jitter on short lines)
  float axis_angle = 0.5236f;      // rad (30 deg) to the horizontal / vertical for h / g
  float colinear_angle = 0.26f;    // rad (15 deg): neighbouring straights merge below this
  float reversal = 0.02f;          // m of backtracking in x that makes a curved piece a loop piece
  float pause_radius = 0.012f;     // m (hand tremor at rest stays inside)
  float pause_time = 0.12f;        // s: the pen still this long cuts the sketch
  float stand_time = 0.5f;         // s: still this long on the ground -> Stand (the paper's 0.5 s)
  float min_segment = 0.02f;       // m: shorter pieces carry no token
  float cap_length = 0.09f;        // m: a level bit between a vertical cut and a corner, shorter
                                   // than this, is the cap of a flat extreme (no token)
  float min_ground_line = 0.12f;   // m: a ground piece at least this long is a shuffle or skate
  float h_walk = 0.35f;            // m: the jump line
  float leg_length = 0.93f;        // m: the character's hip height (d_maxstep and clearance)
  float max_step_factor = 1.15f;   // d_maxstep = max_step_factor * leg_length
  float apex_band = 0.01f;         // m: the apex is the middle of the top stretch within this
  float apex_tiptoe = 0.35f;       // apex ratio below: tip-toe
  float apex_stomp = 0.65f;        // apex ratio above: stomp
  float jump_clearance = 0.12f;    // m: a jump's COM apex at least leg_length + this
  float flip_clearance = 0.45f;    // m: the same for flips and the gymnastic motions
  int max_points = 1 << 16;        // points kept; later ones are dropped (dropped_points())
  int max_gestures = 4096;
  float max_step() const { return max_step_factor * leg_length; }
};

class Recognizer {
 public:
  explicit Recognizer(const RecognizerParams& params = {});
  void reset();

  // Feeds one pen sample. Times must not decrease (a sample earlier than the last is dropped
  // and counted); non-finite samples are dropped.
  void add_point(const SketchPoint& p);
  // The pen is lifted: the current stroke ends (its last gesture completes).
  void end_stroke();
  // Feeds the points of `task` not seen yet (the task's span grows as the sketch is drawn) and
  // ends the stroke once when task.complete.
  void update(const SketchTask& task);

  std::span<const Gesture> gestures() const { return {gestures_.data(), gesture_count_}; }
  std::span<const SketchPoint> points() const { return {points_.data(), point_count_}; }
  std::span<const Segment> segments() const { return {segments_.data(), segment_count_}; }
  // Gesture classes whose DFA is still alive for the run being drawn (bit i: gesture_table()[i]).
  uint32_t live_classes() const;
  bool airborne() const { return in_air_; }
  int dropped_points() const { return dropped_; }
  const RecognizerParams& params() const { return p_; }

 private:
  void cut_air(int end, bool final_piece = false);
  void close_ground(int end);
  void finish_run(int end);
  void emit_token(Token t, int first, int last);
  void emit(const Gesture& g);
  Motion identify(int cls, Gesture& g);
  float winding(const Gesture& g) const;

  RecognizerParams p_;
  std::vector<Dfa> dfas_;
  std::vector<SketchPoint> points_;
  std::vector<Gesture> gestures_;
  std::vector<Segment> segments_;
  std::vector<int> split_;     // scratch: corner indices of one piece
  std::vector<int> dfa_state_;
  size_t point_count_ = 0, gesture_count_ = 0, segment_count_ = 0;
  size_t task_seen_ = 0;
  bool task_done_ = false;
  int dropped_ = 0;
  // stream state
  bool stroke_open_ = false;
  bool in_air_ = false;
  int piece_start_ = 0;
  int dir_ = 0, ext_ = 0;
  int anchor_ = 0;
  int stand_anchor_ = 0;
  glm::vec2 anchor_pos_{0.0f};  // mean of the points since stand_anchor_
  int anchor_n_ = 0;
  bool paused_ = false, stood_ = false;
  float max_speed_ = 0.0f;
  int run_start_ = 0;
  size_t run_first_segment_ = 0;
  bool feet_together_ = true;
};

// Reads a sketch file (docs/doodles.md): "t,x,y" per line, an optional header line, '#'
// comments, a blank line between strokes. Returns an empty string on success, else a one-line
// error naming the line. At most kMaxSketchPoints points.
inline constexpr size_t kMaxSketchPoints = 200000;
struct SketchFile {
  std::vector<SketchPoint> points;
  std::vector<uint32_t> stroke_starts;  // index of each stroke's first point
};
std::string parse_sketch(std::string_view text, SketchFile& out);

// Runs a recognizer over a whole sketch file (strokes ended where the file says).
void recognize(const SketchFile& sketch, Recognizer& r);

}  // namespace anima::doodle
