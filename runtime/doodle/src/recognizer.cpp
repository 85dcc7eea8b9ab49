// Incremental sketch recognition (recognizer.h).
#include "anima/doodle/recognizer.h"
#include "sketch_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <functional>

namespace anima::doodle {
namespace {

constexpr float kPi = 3.14159265358979f;

struct MotionInfo {
  const char* name;
  bool backward;
  bool feet_together;
};
constexpr MotionInfo kMotions[] = {
    {"walk", true, false},           {"tiptoe_walk", true, false},
    {"stomp_walk", true, false},     {"stiff_leg_walk", true, false},
    {"in_place_stomp", false, true}, {"jump", true, true},
    {"leap", true, false},           {"front_flip", true, true},
    {"back_flip", true, true},       {"one_foot_shuffle", true, false},
    {"two_foot_shuffle", true, true}, {"skate", true, true},
    {"hop", true, false},            {"moonwalk", true, false},
    {"front_layout", true, true},    {"flip_with_twist", true, true},
    {"butterfly", true, true},       {"front_handspring", true, true},
    {"stand", false, true},          {"unknown", false, false},
};

// Gesture classes (docs/doodles.md draws each). Flips are any run with a loop piece; the other
// classes are fixed token strings between two ground contacts.
constexpr GestureClass kClasses[] = {
    {"arc", "cc"},                  // walk, tip-toe, stomp walk, jump, leap (rules)
    {"straight_arc", "ef"},         // stiff-leg walk
    {"vertical_line", "gg"},        // in-place stomp
    {"loop", "[hgefc]*o[hgefco]*"}, // front flip, back flip: any run with a loop piece
    {"box", "ghg"},                 // one-foot shuffle
    {"arc_drop", "cg"},             // hop on one leg
    {"rise_arc", "gc"},             // moonwalk
    {"trapezoid", "ehf"},           // front layout
    {"double_peak", "efef"},        // flip with twist
    {"double_arc", "cccc"},         // butterfly
    {"ramp_drop", "eg"},            // front handspring
};
enum Class { kArc, kStraightArc, kVertical, kLoop, kBox, kArcDrop, kRiseArc, kTrapezoid,
             kDoublePeak, kDoubleArc, kRampDrop };

int token_index(char c) {
  const size_t i = kTokenChars.find(c);
  return i == std::string_view::npos ? -1 : int(i);
}

// ---- regular expression -> NFA (Thompson) -> DFA (subset construction) ----
struct Nfa {
  struct State {
    int symbol = -1;  // -1: epsilon moves only
    int out = -1, out2 = -1;
    uint8_t symbols = 0;  // bit set when symbol == -2 (a class)
  };
  std::vector<State> s;
  int add(int symbol = -1) {
    s.push_back({symbol, -1, -1, 0});
    return int(s.size()) - 1;
  }
};
struct Frag {
  int start, end;  // end: an epsilon state whose out is unset
};

class Parser {
 public:
  Parser(std::string_view re, Nfa& n) : re_(re), n_(n) {}
  bool parse(Frag& f) {
    if (!alt(f)) return false;
    return pos_ == re_.size();
  }

 private:
  bool alt(Frag& f) {
    if (!concat(f)) return false;
    while (pos_ < re_.size() && re_[pos_] == '|') {
      ++pos_;
      Frag g;
      if (!concat(g)) return false;
      const int s = n_.add(), e = n_.add();
      n_.s[size_t(s)].out = f.start;
      n_.s[size_t(s)].out2 = g.start;
      n_.s[size_t(f.end)].out = e;
      n_.s[size_t(g.end)].out = e;
      f = {s, e};
    }
    return true;
  }
  bool concat(Frag& f) {
    const int s = n_.add();
    f = {s, s};
    while (pos_ < re_.size() && re_[pos_] != '|' && re_[pos_] != ')') {
      Frag g;
      if (!repeat(g)) return false;
      n_.s[size_t(f.end)].out = g.start;
      f.end = g.end;
    }
    return true;
  }
  bool repeat(Frag& f) {
    if (!atom(f)) return false;
    while (pos_ < re_.size() && (re_[pos_] == '*' || re_[pos_] == '+' || re_[pos_] == '?')) {
      const char op = re_[pos_++];
      const int s = n_.add(), e = n_.add();
      n_.s[size_t(s)].out = f.start;
      n_.s[size_t(s)].out2 = op == '+' ? -1 : e;
      n_.s[size_t(f.end)].out = e;
      if (op != '?') n_.s[size_t(f.end)].out2 = f.start;
      f = {s, e};
    }
    return true;
  }
  bool atom(Frag& f) {
    if (pos_ >= re_.size()) return false;
    const char c = re_[pos_];
    if (c == '(') {
      ++pos_;
      if (!alt(f) || pos_ >= re_.size() || re_[pos_] != ')') return false;
      ++pos_;
      return true;
    }
    uint8_t set = 0;
    if (c == '[') {
      ++pos_;
      while (pos_ < re_.size() && re_[pos_] != ']') {
        const int t = token_index(re_[pos_++]);
        if (t < 0) return false;
        set |= uint8_t(1u << t);
      }
      if (pos_ >= re_.size() || set == 0) return false;
      ++pos_;
    } else {
      const int t = token_index(c);
      if (t < 0) return false;
      set = uint8_t(1u << t);
      ++pos_;
    }
    const int s = n_.add(-2), e = n_.add();
    n_.s[size_t(s)].symbols = set;
    n_.s[size_t(s)].out = e;
    f = {s, e};
    return true;
  }
  std::string_view re_;
  Nfa& n_;
  size_t pos_ = 0;
};

void closure(const Nfa& n, std::vector<uint8_t>& set) {
  std::vector<int> stack;
  for (size_t i = 0; i < set.size(); ++i)
    if (set[i]) stack.push_back(int(i));
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const Nfa::State& st = n.s[size_t(i)];
    if (st.symbol != -1) continue;
    for (int o : {st.out, st.out2}) {
      if (o >= 0 && !set[size_t(o)]) {
        set[size_t(o)] = 1;
        stack.push_back(o);
      }
    }
  }
}

float cross2(glm::vec2 a, glm::vec2 b) { return a.x * b.y - a.y * b.x; }

}  // namespace

const char* motion_name(Motion m) { return kMotions[size_t(m)].name; }
bool motion_from_name(std::string_view name, Motion& out) {
  for (size_t i = 0; i < std::size(kMotions); ++i) {
    if (name == kMotions[i].name) {
      out = Motion(i);
      return true;
    }
  }
  return false;
}
bool motion_has_backward(Motion m) { return kMotions[size_t(m)].backward; }
bool motion_ends_feet_together(Motion m) { return kMotions[size_t(m)].feet_together; }
std::span<const GestureClass> gesture_table() { return kClasses; }

bool Dfa::compile(std::string_view regex) {
  table_.clear();
  accept_.clear();
  Nfa n;
  Frag f{};
  Parser parser(regex, n);
  if (!parser.parse(f)) return false;
  const int accept_state = f.end;
  std::vector<std::vector<uint8_t>> sets;
  std::vector<uint8_t> s0(n.s.size(), 0);
  s0[size_t(f.start)] = 1;
  closure(n, s0);
  sets.push_back(s0);
  for (size_t d = 0; d < sets.size(); ++d) {
    accept_.push_back(sets[d][size_t(accept_state)]);
    for (int t = 0; t < kTokenCount; ++t) {
      std::vector<uint8_t> next(n.s.size(), 0);
      bool any = false;
      for (size_t i = 0; i < n.s.size(); ++i) {
        const Nfa::State& st = n.s[i];
        if (sets[d][i] && st.symbol == -2 && (st.symbols >> t) & 1u) {
          next[size_t(st.out)] = 1;
          any = true;
        }
      }
      int target = kDead;
      if (any) {
        closure(n, next);
        for (size_t k = 0; k < sets.size(); ++k)
          if (sets[k] == next) target = int(k);
        if (target == kDead) {
          sets.push_back(next);
          target = int(sets.size()) - 1;
        }
      }
      table_.push_back(target);
    }
  }
  return true;
}

bool Dfa::matches(std::string_view tokens) const {
  if (accept_.empty()) return false;
  int s = start();
  for (char c : tokens) {
    const int t = token_index(c);
    if (t < 0) return false;
    s = step(s, Token(t));
  }
  return accepting(s);
}

Recognizer::Recognizer(const RecognizerParams& params) : p_(params) {
  p_.max_points = std::max(p_.max_points, 16);
  p_.max_gestures = std::max(p_.max_gestures, 1);
  for (const GestureClass& c : kClasses) {
    Dfa d;
    d.compile(c.regex);  // the table is fixed; tests check every entry compiles
    dfas_.push_back(std::move(d));
  }
  points_.resize(size_t(p_.max_points));
  gestures_.resize(size_t(p_.max_gestures));
  segments_.resize(size_t(p_.max_points));
  split_.reserve(size_t(p_.max_points));
  dfa_state_.resize(dfas_.size(), 0);
  reset();
}

void Recognizer::reset() {
  point_count_ = gesture_count_ = segment_count_ = 0;
  task_seen_ = 0;
  task_done_ = false;
  dropped_ = 0;
  stroke_open_ = in_air_ = false;
  piece_start_ = dir_ = ext_ = anchor_ = stand_anchor_ = 0;
  anchor_pos_ = glm::vec2(0.0f);
  anchor_n_ = 0;
  paused_ = stood_ = false;
  max_speed_ = 0.0f;
  run_start_ = 0;
  run_first_segment_ = 0;
  feet_together_ = true;
}

uint32_t Recognizer::live_classes() const {
  if (!in_air_) return 0;
  uint32_t m = 0;
  for (size_t i = 0; i < dfas_.size(); ++i)
    if (dfa_state_[i] != Dfa::kDead) m |= 1u << i;
  return m;
}

void Recognizer::update(const SketchTask& task) {
  if (task.points.size() < task_seen_) {  // a new sketch
    reset();
  }
  for (size_t i = task_seen_; i < task.points.size(); ++i) add_point(task.points[i]);
  task_seen_ = task.points.size();
  if (task.complete && !task_done_) {
    end_stroke();
    task_done_ = true;
  } else if (!task.complete) {
    task_done_ = false;
  }
}

void Recognizer::add_point(const SketchPoint& q) {
  if (!std::isfinite(q.t) || !std::isfinite(q.position.x) || !std::isfinite(q.position.y)) {
    ++dropped_;
    return;
  }
  if (point_count_ > 0 && q.t < points_[point_count_ - 1].t) {
    ++dropped_;
    return;
  }
  if (point_count_ >= points_.size()) {
    ++dropped_;
    return;
  }
  const int i = int(point_count_);
  points_[point_count_++] = q;
  const float y = q.position.y;
  if (!stroke_open_) {
    stroke_open_ = true;
    piece_start_ = anchor_ = stand_anchor_ = i;
    anchor_pos_ = q.position;
    anchor_n_ = 1;
    paused_ = stood_ = false;
    in_air_ = y >= p_.ground;
    dir_ = 0;
    ext_ = i;
    if (in_air_) {
      run_start_ = i;
      run_first_segment_ = segment_count_;
      std::fill(dfa_state_.begin(), dfa_state_.end(), 0);
    }
    return;
  }
  const SketchPoint& prev = points_[size_t(i - 1)];
  const float dt = q.t - prev.t;
  if (dt > 1e-6f) max_speed_ = std::max(max_speed_, glm::length(q.position - prev.position) / dt);

  // Pauses: the pen within pause_radius of the anchor for pause_time cuts the sketch.
  const SketchPoint& a = points_[size_t(anchor_)];
  if (glm::length(q.position - a.position) > p_.pause_radius) {
    anchor_ = i;
    paused_ = false;
  } else if (!paused_ && q.t - a.t >= p_.pause_time) {
    paused_ = true;
    if (in_air_) {
      cut_air(anchor_);
    } else {
      close_ground(anchor_);
    }
  }
  // Standing: on the ground within pause_radius of the mean of the points since the stand anchor
  // for stand_time (the mean, not the first point: that one is often still moving as the pen
  // comes to rest, and a resting pen creeps).
  if (glm::length(q.position - anchor_pos_) > p_.pause_radius) {
    stand_anchor_ = i;
    anchor_pos_ = q.position;
    anchor_n_ = 1;
    stood_ = false;
  } else {
    ++anchor_n_;
    anchor_pos_ += (q.position - anchor_pos_) / float(anchor_n_);
    const SketchPoint& sa = points_[size_t(stand_anchor_)];
    if (!in_air_ && !stood_ && q.t - sa.t >= p_.stand_time) {
      stood_ = true;
      Gesture g;
      g.motion = Motion::kStand;
      g.start = g.end = g.apex = anchor_pos_;
      g.t0 = sa.t;
      g.t1 = g.t_apex = q.t;
      g.first_point = stand_anchor_;
      g.last_point = i;
      g.recognized_at = q.t;
      emit(g);
      feet_together_ = true;
    }
  }

  // Ground band.
  if (in_air_ && y < p_.ground) {
    cut_air(i, true);
    finish_run(i);
    in_air_ = false;
    piece_start_ = i;
    return;
  }
  if (!in_air_) {
    if (y >= p_.ground) {
      close_ground(i - 1);
      in_air_ = true;
      run_start_ = i - 1;
      run_first_segment_ = segment_count_;
      std::fill(dfa_state_.begin(), dfa_state_.end(), 0);
      piece_start_ = i - 1;
      dir_ = 1;
      ext_ = i;
    }
    return;
  }
  // Vertical direction changes inside a run.
  const float ye = points_[size_t(ext_)].position.y;
  if (dir_ >= 0 && y >= ye) {
    ext_ = i;
    dir_ = 1;
  } else if (dir_ <= 0 && y <= ye) {
    ext_ = i;
    dir_ = -1;
  } else if (std::fabs(y - ye) > p_.hysteresis) {
    cut_air(ext_);
    dir_ = -dir_;
    ext_ = i;
  }
}

void Recognizer::end_stroke() {
  if (!stroke_open_) return;
  const int last = int(point_count_) - 1;
  if (in_air_) {
    cut_air(last, true);
    finish_run(last);
  } else {
    close_ground(last);
  }
  stroke_open_ = false;
  in_air_ = false;
}

// Closes the airborne piece [piece_start_, end]: corners, straight or curved, tokens.
void Recognizer::cut_air(int end, bool final_piece) {
  const int s = piece_start_;
  piece_start_ = end;
  if (end - s < 1) return;
  const auto P = [&](int k) { return points_[size_t(k)].position; };
  // Corners (IPAN99): for each point the sharpest admissible triangle.
  split_.clear();
  split_.push_back(s);
  {
    int best = -1;
    float best_sharp = 0.0f;
    for (int k = s + 1; k < end; ++k) {
      float alpha_min = kPi;
      // Triangles may reach past the piece's ends (into the run before it and the points after
      // the cut), so that a corner next to a vertical cut is still seen.
      // With sparse samples (a slow device, a fast pen) a side may have no point within
      // [dmin, dmax]: the first point beyond dmax then stands in.
      bool seen_m = false;
      for (int m = k - 1; m >= std::max(0, run_start_); --m) {
        const float dm = glm::length(P(m) - P(k));
        if (dm < p_.corner_dmin) continue;
        if (dm > p_.corner_dmax && seen_m) break;
        seen_m = true;
        bool seen_n = false;
        for (int n = k + 1; n < int(point_count_); ++n) {
          const float dn = glm::length(P(n) - P(k));
          if (dn < p_.corner_dmin) continue;
          if (dn > p_.corner_dmax && seen_n) break;
          seen_n = true;
          const glm::vec2 u = (P(m) - P(k)) / dm, v = (P(n) - P(k)) / dn;
          const float alpha = std::acos(std::clamp(glm::dot(u, v), -1.0f, 1.0f));
          alpha_min = std::min(alpha_min, alpha);
        }
      }
      const bool corner = alpha_min <= p_.corner_alpha;
      float speed = 0.0f;
      {
        const int k0 = std::max(s, k - 1), k1 = std::min(end, k + 1);
        const float dt = points_[size_t(k1)].t - points_[size_t(k0)].t;
        speed = dt > 1e-6f ? glm::length(P(k1) - P(k0)) / dt : 0.0f;
      }
      const bool slow = speed <= p_.corner_speed * max_speed_;
      if (corner && slow) {
        const float sharp = kPi - alpha_min;
        if (best >= 0 && glm::length(P(k) - P(best)) <= p_.corner_dmax) {
          if (sharp > best_sharp) best = k, best_sharp = sharp;  // non-maximum suppression
        } else {
          if (best >= 0) split_.push_back(best);
          best = k;
          best_sharp = sharp;
        }
      }
    }
    if (best >= 0) split_.push_back(best);
  }
  split_.push_back(end);

  // Classify the sub-pieces; a corner between two curved sub-pieces is dropped.
  auto straight = [&](int a, int b) {
    const glm::vec2 A = P(a), B = P(b);
    const float chord = glm::length(B - A);
    if (chord < 1e-6f) return false;
    float arc = 0.0f, sag = 0.0f;
    const glm::vec2 d = (B - A) / chord;
    for (int k = a + 1; k <= b; ++k) {
      arc += glm::length(P(k) - P(k - 1));
      sag = std::max(sag, std::fabs(cross2(d, P(k) - A)));
    }
    return arc / chord < p_.straight_ratio &&
           sag < std::max(p_.straight_sagitta * chord, p_.straight_jitter);
  };
  size_t w = 1;
  for (size_t k = 1; k + 1 < split_.size(); ++k) {
    const int a = split_[w - 1], c = split_[k], b = split_[k + 1];
    if (!straight(a, c) && !straight(c, b)) continue;  // both curved: no corner
    split_[w++] = c;
  }
  split_[w++] = split_.back();
  split_.resize(w);
  // Sparse samples (a slow device, a fast pen) leave too few points for the triangle search at a
  // sharp corner, and the piece across it reads as curved. Such a piece is split at its point
  // farthest from the chord when both halves are straight and meet at more than split_angle
  // (a polyline corner; a sampled arc's halves are not both straight or meet at less).
  for (size_t k = 0; k + 1 < split_.size() && split_.size() < split_.capacity(); ++k) {
    const int a = split_[k], b = split_[k + 1];
    if (b - a < 2 || straight(a, b)) continue;
    const glm::vec2 A = P(a), d = glm::normalize(P(b) - A);
    int far = a + 1;
    for (int m = a + 1; m < b; ++m)
      if (std::fabs(cross2(d, P(m) - A)) > std::fabs(cross2(d, P(far) - A))) far = m;
    const glm::vec2 u = P(far) - A, v = P(b) - P(far);
    if (glm::length(u) < 1e-6f || glm::length(v) < 1e-6f || !straight(a, far) || !straight(far, b)) continue;
    const float turn = std::acos(std::clamp(glm::dot(glm::normalize(u), glm::normalize(v)), -1.0f, 1.0f));
    if (turn > p_.split_angle) split_.insert(split_.begin() + std::ptrdiff_t(k + 1), far);
  }

  for (size_t k = 0; k + 1 < split_.size(); ++k) {
    const int a = split_[k], b = split_[k + 1];
    const glm::vec2 A = P(a), B = P(b);
    const glm::vec2 d = B - A;
    const float chord = glm::length(d);
    if (chord < p_.min_segment) continue;
    // The cap of an extreme: the bit between a vertical cut and the first (or last) corner of the
    // piece, level within the hysteresis (or shorter than 0.4 cap_length), carries no token.
    // A whole piece is such a cap too when a pause, not a corner, cut it off, unless it joins
    // the ground (the top of a very low arc).
    const bool first_of_run = segment_count_ == run_first_segment_ && k == 0;
    const bool end_piece = split_.size() > 2 ? (k == 0 || k + 2 == split_.size())
                                             : !first_of_run && !final_piece;
    if (end_piece && chord < p_.cap_length &&
        (std::fabs(d.y) < p_.hysteresis || chord < 0.4f * p_.cap_length))
      continue;
    Token t;
    if (straight(a, b)) {
      const float ang = std::atan2(std::fabs(d.y), std::fabs(d.x));  // 0 horizontal
      if (ang < p_.axis_angle) {
        // A run's first and last pieces join the ground (horizontal lines on the ground are
        // ground pieces), so a near-horizontal straight one there is the flat half of a low arc.
        const bool joins_ground = first_of_run ||
                                  (final_piece && k + 2 == split_.size());
        t = joins_ground ? Token::kC : Token::kH;
      } else if (ang > kPi * 0.5f - p_.axis_angle) {
        t = Token::kG;
      } else {
        t = d.y > 0.0f ? Token::kE : Token::kF;
      }
    } else {
      float xmin = A.x, xmax = A.x;
      for (int m = a; m <= b; ++m) xmin = std::min(xmin, P(m).x), xmax = std::max(xmax, P(m).x);
      const float back = (xmax - xmin) - std::fabs(d.x);
      t = back > p_.reversal ? Token::kO : Token::kC;
    }
    emit_token(t, a, b);
  }
}

void Recognizer::emit_token(Token t, int first, int last) {
  // Merges with the previous piece of the run:
  //  - colinear neighbouring straights;
  //  - neighbouring pieces that go the same way vertically where one is curved and the other
  //    curved too or a straight stub shorter than cap_length (a pause or a corner, not a vertical
  //    turn, cut them apart: a steep start or end of an arc near the ground, a hesitation).
  if (segment_count_ > run_first_segment_) {
    Segment& prev = segments_[segment_count_ - 1];
    const auto P = [&](int k) { return points_[size_t(k)].position; };
    const auto stub = [&](Token tok, int a, int b) {
      return tok != Token::kC && tok != Token::kO && glm::length(P(b) - P(a)) < p_.cap_length;
    };
    const float dy0 = P(prev.last).y - P(prev.first).y, dy1 = P(last).y - P(first).y;
    const bool c0 = prev.token == Token::kC, c1 = t == Token::kC;
    if (dy0 * dy1 > 0.0f && ((c0 && c1) || (c0 && stub(t, first, last)) || (c1 && stub(prev.token, prev.first, prev.last)))) {
      prev.last = last;
      if (!c0) {  // the stub became part of a curve: the run's tokens changed, step them again
        prev.token = Token::kC;
        std::fill(dfa_state_.begin(), dfa_state_.end(), 0);
        for (size_t k = run_first_segment_; k < segment_count_; ++k)
          for (size_t i = 0; i < dfas_.size(); ++i) dfa_state_[i] = dfas_[i].step(dfa_state_[i], segments_[k].token);
      }
      return;
    }
    if (prev.token == t && t != Token::kC && t != Token::kO) {
      const glm::vec2 d0 = P(prev.last) - P(prev.first), d1 = P(last) - P(first);
      const float ang = std::atan2(std::fabs(cross2(d0, d1)), glm::dot(d0, d1));
      if (ang < p_.colinear_angle) {
        prev.last = last;
        return;
      }
    }
  }
  if (segment_count_ >= segments_.size()) return;
  segments_[segment_count_++] = {t, first, last};
  for (size_t i = 0; i < dfas_.size(); ++i) dfa_state_[i] = dfas_[i].step(dfa_state_[i], t);
}

void Recognizer::close_ground(int end) {
  const int s = piece_start_;
  piece_start_ = end;
  if (end <= s) return;
  const SketchPoint& A = points_[size_t(s)];
  const SketchPoint& B = points_[size_t(end)];
  const float len = std::fabs(B.position.x - A.position.x);
  if (len < p_.min_ground_line) return;
  if (segment_count_ < segments_.size()) segments_[segment_count_++] = {Token::kH, s, end};
  Gesture g;
  g.motion = len < p_.max_step() ? Motion::kShuffleTwoFeet : Motion::kSkate;
  g.backward = B.position.x < A.position.x;
  g.start = A.position;
  g.end = B.position;
  g.apex = A.position;
  g.t0 = A.t;
  g.t1 = B.t;
  g.t_apex = A.t;
  g.first_point = s;
  g.last_point = end;
  g.recognized_at = points_[point_count_ - 1].t;
  g.tokens[0] = 'h';
  emit(g);
  feet_together_ = true;
}

void Recognizer::finish_run(int end) {
  const int s = run_start_;
  Gesture g;
  g.first_point = s;
  g.last_point = end;
  const SketchPoint& A = points_[size_t(s)];
  const SketchPoint& B = points_[size_t(end)];
  g.start = A.position;
  g.end = B.position;
  g.t0 = A.t;
  g.t1 = B.t;
  g.recognized_at = points_[point_count_ - 1].t;
  int apex = s;
  for (int k = s; k <= end; ++k)
    if (points_[size_t(k)].position.y > points_[size_t(apex)].position.y) apex = k;
  // The apex: the middle of the stretch around the highest point that stays within apex_band of
  // it (the single highest point wanders along a flat top with the hand's tremor).
  int lo = apex, hi = apex;
  const float top = points_[size_t(apex)].position.y;
  while (lo > s && points_[size_t(lo - 1)].position.y >= top - p_.apex_band) --lo;
  while (hi < end && points_[size_t(hi + 1)].position.y >= top - p_.apex_band) ++hi;
  g.apex = {0.5f * (points_[size_t(lo)].position.x + points_[size_t(hi)].position.x), top};
  g.t_apex = 0.5f * (points_[size_t(lo)].t + points_[size_t(hi)].t);
  g.height = top;
  const float dx = g.end.x - g.start.x;
  g.backward = dx < 0.0f;
  g.apex_ratio = std::fabs(dx) > 1e-4f ? (g.apex.x - g.start.x) / dx : 0.5f;
  size_t n = 0;
  for (size_t k = run_first_segment_; k < segment_count_ && n + 1 < g.tokens.size(); ++k)
    g.tokens[n++] = kTokenChars[size_t(segments_[k].token)];
  g.tokens[n] = 0;
  int cls = -1;
  if (segment_count_ > run_first_segment_) {
    for (size_t i = 0; i < dfas_.size(); ++i) {
      if (dfas_[i].accepting(dfa_state_[i])) {
        cls = int(i);
        break;
      }
    }
  }
  if (cls < 0 && std::fabs(dx) < p_.min_segment && g.height < p_.ground + p_.min_segment) return;
  g.motion = cls < 0 ? Motion::kUnknown : identify(cls, g);
  emit(g);
  if (g.motion != Motion::kUnknown) feet_together_ = motion_ends_feet_together(g.motion);
}

// The pen's total turning over the gesture, mirrored to rightward travel, in turns: a plain arc
// turns by about -1/2 .. 0, each clockwise loop adds -1 (a front flip), each counter-clockwise
// one +1 (a back flip). Returned shifted by +1/4, so that rounding counts the loops.
float Recognizer::winding(const Gesture& g) const {
  const float travel = g.end.x >= g.start.x ? 1.0f : -1.0f;
  float turn = 0.0f;
  glm::vec2 prev_dir{0.0f};
  glm::vec2 acc{0.0f};
  for (int k = g.first_point + 1; k <= g.last_point; ++k) {
    acc += points_[size_t(k)].position - points_[size_t(k - 1)].position;
    if (glm::length(acc) < 0.005f) continue;
    const glm::vec2 d = glm::normalize(acc);
    acc = glm::vec2(0.0f);
    if (prev_dir != glm::vec2(0.0f)) {
      float a = std::atan2(cross2(prev_dir, d), glm::dot(prev_dir, d));
      // A cusp (the pen reverses, e.g. straight down then straight up) has no turning sense of its
      // own: take the way round that passes through the direction of travel (a V, not a loop).
      if (std::fabs(a) > 2.6f) {
        const float half = 0.5f * a;
        const float mx = prev_dir.x * std::cos(half) - prev_dir.y * std::sin(half);
        if (mx * travel < 0.0f) a -= std::copysign(2.0f * kPi, a);
      }
      turn += a;
    }
    prev_dir = d;
  }
  return (turn * travel + 0.5f * kPi) / (2.0f * kPi);
}

Motion Recognizer::identify(int cls, Gesture& g) {
  const float len = std::fabs(g.end.x - g.start.x);
  auto clearance = [&](float c) { g.apex_offset = std::max(0.0f, p_.leg_length + c - g.height); };
  auto flip = [&](float loops) {
    const int k = int(std::lround(loops));
    g.rotations = std::max(1, std::abs(k));
    clearance(p_.flip_clearance);
    return (k < 0 || (k == 0 && loops < 0.0f)) ? Motion::kFrontFlip : Motion::kBackFlip;
  };
  // A curved run that winds a whole turn is a loop even where the loop's backtracking is too small
  // for an `o` piece (a flat loop drawn fast: its pieces stay monotone in x).
  auto winds = [&](float loops) { return std::abs(std::lround(loops)) >= 1; };
  switch (Class(cls)) {
    case kArc: {
      if (const float w = winding(g); winds(w)) return flip(w);
      if (g.height > p_.h_walk || len > p_.max_step()) {
        clearance(p_.jump_clearance);
        return feet_together_ ? Motion::kJump : Motion::kLeap;
      }
      if (g.apex_ratio < p_.apex_tiptoe) return Motion::kTipToe;
      if (g.apex_ratio > p_.apex_stomp) return Motion::kStompWalk;
      return Motion::kWalk;
    }
    case kStraightArc: return Motion::kStiffLeg;
    case kVertical: g.backward = false; return Motion::kInPlaceStomp;
    case kLoop: return flip(winding(g));
    case kBox: return Motion::kShuffleOneFoot;
    case kArcDrop: return Motion::kHop;
    case kRiseArc: return Motion::kMoonwalk;
    case kTrapezoid: clearance(p_.flip_clearance); g.rotations = 1; return Motion::kFrontLayout;
    case kDoublePeak: clearance(p_.flip_clearance); g.rotations = 1; return Motion::kFlipTwist;
    case kDoubleArc:
      if (const float w = winding(g); winds(w)) return flip(w);
      clearance(p_.jump_clearance);
      return Motion::kButterfly;
    case kRampDrop: g.rotations = 1; return Motion::kHandspring;
  }
  return Motion::kUnknown;
}

void Recognizer::emit(const Gesture& g) {
  if (gesture_count_ < gestures_.size()) gestures_[gesture_count_++] = g;
}

std::string parse_rows(std::string_view text, int columns,
                       const std::function<void(const float*, bool)>& row,
                       const std::function<std::string(std::string_view)>& comment) {
  bool new_stroke = true, header = false;
  size_t line_no = 0, pos = 0, count = 0;
  float last_t = -INFINITY;
  const std::string shape = columns == 3 ? "'t,x,y'" : "'t,x,y,z'";
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string line(text.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
      line.pop_back();
    size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos) {
      new_stroke = true;
      if (eol == text.size()) break;
      continue;
    }
    if (line[b] == '#') {
      if (comment) {
        if (std::string e = comment(std::string_view(line).substr(b + 1)); !e.empty())
          return "line " + std::to_string(line_no) + ": " + e;
      }
      continue;
    }
    float v[4];
    const char* c = line.c_str() + b;
    bool ok = true;
    for (int k = 0; k < columns && ok; ++k) {
      char* e = nullptr;
      v[k] = std::strtof(c, &e);
      if (e == c) ok = false;
      c = e;
      while (*c == ' ' || *c == '\t') ++c;
      if (k + 1 < columns) {
        if (*c != ',') ok = false;
        ++c;
      }
    }
    if (ok && *c != 0) ok = false;
    if (!ok) {
      if (count == 0 && !header) {  // one header line before the first point
        header = true;
        continue;
      }
      return "line " + std::to_string(line_no) + ": expected " + shape + " (" +
             std::to_string(columns) + " numbers)";
    }
    for (int k = 0; k < columns; ++k)
      if (!std::isfinite(v[k])) return "line " + std::to_string(line_no) + ": a value is not finite";
    if (v[0] < last_t)
      return "line " + std::to_string(line_no) + ": time goes backwards (" + std::to_string(v[0]) +
             " after " + std::to_string(last_t) + ")";
    if (count >= kMaxSketchPoints)
      return "line " + std::to_string(line_no) + ": more than " +
             std::to_string(kMaxSketchPoints) + " points (the cap)";
    last_t = v[0];
    row(v, new_stroke);
    new_stroke = false;
    ++count;
    if (eol == text.size()) break;
  }
  if (count == 0) return "no points";
  return {};
}

std::string parse_sketch(std::string_view text, SketchFile& out) {
  out.points.clear();
  out.stroke_starts.clear();
  return parse_rows(text, 3, [&](const float* v, bool new_stroke) {
    if (new_stroke) out.stroke_starts.push_back(uint32_t(out.points.size()));
    out.points.push_back({v[0], {v[1], v[2]}});
  });
}

void recognize(const SketchFile& sketch, Recognizer& r) {
  size_t stroke = 0;
  for (size_t i = 0; i < sketch.points.size(); ++i) {
    if (stroke < sketch.stroke_starts.size() && sketch.stroke_starts[stroke] == i) {
      if (i > 0) r.end_stroke();
      ++stroke;
    }
    r.add_point(sketch.points[i]);
  }
  r.end_stroke();
}

}  // namespace anima::doodle
