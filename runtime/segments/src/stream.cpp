// Streaming fixed-lag interpretation (stream.h).
#include "anima/segments/stream.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace anima::segments {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

void place(const GroundTransform& m, const float* in, int count, float* out) {
  for (int i = 0; i < count; ++i) {
    const glm::vec3 p = m.apply({in[3 * i], in[3 * i + 1], in[3 * i + 2]});
    out[3 * i] = p.x, out[3 * i + 1] = p.y, out[3 * i + 2] = p.z;
  }
}
}  // namespace

Result<StreamingInterpreter> StreamingInterpreter::create(const Interpreter& in, const StreamOptions& o) {
  if (o.max_live < 1 || o.max_live > 1 << 16 || o.lag < 0 || o.lag > 1 << 16 || o.queue < 1 ||
      o.queue > 1 << 20) {
    return make_error("segments: stream options out of range (max_live >= 1, lag >= 0, queue >= 1)");
  }
  StreamingInterpreter s;
  s.in_ = &in;
  s.o_ = o;
  s.P_ = in.pair_count();
  s.K_ = in.target_points() * 3;
  s.cp_ = in.control_points();
  s.lag_ = o.lag > 0 ? o.lag : 2 * in.max_duration();
  s.rows_ = s.lag_ + 2 * in.max_duration() + 2;
  const size_t cells = size_t(s.rows_) * s.P_;
  s.cells_.resize(cells);
  s.tails_.resize(cells * s.K_);
  s.m_.resize(cells);
  s.d_.resize(cells);
  s.live_.resize(size_t(s.rows_) * o.max_live);
  s.live_count_.resize(size_t(s.rows_));
  s.input_.resize(size_t(s.rows_) * s.cp_ * 3);
  s.window_.resize(size_t(in.max_duration() + 1) * s.cp_ * 3);
  s.order_.resize(size_t(s.P_));
  s.frontier_tail_.resize(size_t(s.K_));
  s.queue_.resize(size_t(o.queue));
  s.reset();
  return s;
}

void StreamingInterpreter::reset() {
  frames_ = 0;
  frontier_time_ = 0;
  frontier_pair_ = -1;
  queue_head_ = queue_size_ = 0;
  evaluations_ = dropped_ = 0;
  std::fill(live_count_.begin(), live_count_.end(), 0);
}

void StreamingInterpreter::root_of(int t, int p, int& rt, int& rp) const {
  rt = t, rp = p;
  for (;;) {
    const Cell& c = cells_[row(rt) * P_ + size_t(rp)];
    if (c.back_pair < 0 || c.back_time <= frontier_time_) return;
    rt = c.back_time, rp = c.back_pair;
  }
}

void StreamingInterpreter::build_live(int t) {
  const Cell* c = &cells_[row(t) * P_];
  float lowest = kInf;
  int n = 0;
  for (int p = 0; p < P_; ++p) lowest = std::min(lowest, c[p].q);
  const float limit = o_.solve.beam_width > 0.0f ? lowest + o_.solve.beam_width : kInf;
  for (int p = 0; p < P_; ++p) {
    if (c[p].q < kInf && c[p].q <= limit) order_[size_t(n++)] = p;
  }
  const int keep = std::min(n, o_.max_live);
  // Lowest scores first; ties by pair index (a total order, so the result is deterministic).
  std::partial_sort(order_.begin(), order_.begin() + keep, order_.begin() + n, [c](int32_t a, int32_t b) {
    return c[a].q != c[b].q ? c[a].q < c[b].q : a < b;
  });
  std::copy_n(order_.begin(), keep, live_.begin() + std::ptrdiff_t(row(t) * o_.max_live));
  live_count_[row(t)] = keep;
}

void StreamingInterpreter::commit(int t, int p) {
  const size_t at = row(t) * P_ + size_t(p);
  Placement pl;
  pl.segment = in_->pair_segment(p);
  pl.end = t;
  pl.start = t - in_->pair_duration(p);
  pl.transform = m_[at];
  pl.distance = d_[at];
  if (queue_size_ == queue_.size()) {
    queue_head_ = (queue_head_ + 1) % queue_.size();
    --queue_size_;
    ++dropped_;
  }
  queue_[(queue_head_ + queue_size_++) % queue_.size()] = pl;
  std::copy_n(&tails_[at * K_], K_, frontier_tail_.begin());
  frontier_time_ = t;
  frontier_pair_ = p;
}

// Keeps in the live lists of rows after the frontier only cells whose path runs through it.
void StreamingInterpreter::filter_live(int upto) {
  for (int u = frontier_time_ + 1; u <= upto; ++u) {
    int32_t* l = &live_[row(u) * o_.max_live];
    int n = 0;
    for (int i = 0; i < live_count_[row(u)]; ++i) {
      int t = u, p = l[i];
      // Walk back to the frontier's time; the cell survives when it lands on the frontier.
      bool ok = false;
      for (;;) {
        const Cell& c = cells_[row(t) * P_ + size_t(p)];
        if (c.back_time == frontier_time_) {
          // back_pair -1: it was extended from the frontier itself after the frontier moved there.
          ok = c.back_pair < 0 || c.back_pair == frontier_pair_;
          break;
        }
        if (c.back_time < frontier_time_ || c.back_pair < 0) break;
        t = c.back_time, p = c.back_pair;
      }
      if (ok) l[n++] = l[i];
    }
    live_count_[row(u)] = n;
  }
}

int StreamingInterpreter::push(std::span<const float> frame) {
  const int w = cp_ * 3;
  if (frame.size() != size_t(w)) return -1;
  for (float v : frame) {
    if (!std::isfinite(v)) return -1;
  }
  const int t = frames_++;
  std::copy(frame.begin(), frame.end(), input_.begin() + std::ptrdiff_t(row(t) * w));
  Cell* out = &cells_[row(t) * P_];
  for (int p = 0; p < P_; ++p) out[p] = {kInf, -1, -1};
  live_count_[row(t)] = 0;
  const int maxd = in_->max_duration();
  // The last maxd + 1 frames in time order (older than frame 0: never read).
  for (int j = 0; j <= maxd; ++j) {
    const int f = t - maxd + j;
    if (f >= 0) std::copy_n(&input_[row(f) * w], w, &window_[size_t(j) * w]);
  }
  const float kw = o_.solve.continuity_weight;
  const int span = t - frontier_time_;
  for (int p = 0, e = in_->group_begin(std::min(span, maxd) + 1); p < e; ++p) {
    const int d = in_->pair_duration(p), u = t - d;
    const size_t at = row(t) * P_ + size_t(p);
    float head[3 * kMaxPoints];
    GroundTransform m;
    const float dist = in_->window(p, &window_[size_t(maxd - d) * w], 0, &m);
    place(m, in_->head(p), in_->target_points(), head);
    Cell best{kInf, -1, -1};
    if (u == frontier_time_) {
      const float c = frontier_pair_ < 0 ? 0.0f : kw * continuity(frontier_tail_.data(), head, in_->target_points());
      best = {dist + c, u, -1};
      ++evaluations_;
    } else {
      const int32_t* l = &live_[row(u) * o_.max_live];
      const Cell* prev = &cells_[row(u) * P_];
      const int n = live_count_[row(u)];
      evaluations_ += uint64_t(n);
      for (int i = 0; i < n; ++i) {
        const int r = l[i];
        const float z = prev[r].q + dist + kw * continuity(&tails_[(row(u) * P_ + size_t(r)) * K_], head, in_->target_points());
        if (z < best.q) best = {z, u, r};
      }
    }
    if (best.q < kInf) {
      out[p] = best;
      m_[at] = m;
      d_[at] = dist;
      place(m, in_->tail(p), in_->target_points(), &tails_[at * K_]);
    }
  }
  build_live(t);
  // Commit while every hypothesis that can still be extended descends from one first segment, or
  // the best path's first segment ended `lag` frames ago.
  int committed = 0;
  for (;;) {
    int rt = -1, rp = -1, best_t = -1, best_p = -1;
    bool merged = true, any = false;
    for (int u = std::max(frontier_time_ + 1, t - maxd + 1); u <= t && merged; ++u) {
      const int32_t* l = &live_[row(u) * o_.max_live];
      for (int i = 0; i < live_count_[row(u)]; ++i) {
        int a, b;
        root_of(u, l[i], a, b);
        if (!any) rt = a, rp = b, any = true;
        else if (a != rt || b != rp) { merged = false; break; }
      }
    }
    if (!any) break;
    if (live_count_[row(t)] > 0) root_of(t, live_[row(t) * o_.max_live], best_t, best_p);
    if (merged && rt < t) {
      commit(rt, rp);
    } else if (best_t >= 0 && best_t <= t - lag_) {
      commit(best_t, best_p);
      filter_live(t);
    } else {
      break;
    }
    ++committed;
  }
  return committed;
}

int StreamingInterpreter::finish() {
  int t = frames_ - 1;
  while (t > frontier_time_ && live_count_[row(t)] == 0) --t;
  if (t <= frontier_time_) return 0;
  // The best cell of that row, then its path back to the frontier, committed oldest first.
  int path_t[256], path_p[256], n = 0;
  for (int u = t, p = live_[row(t) * o_.max_live]; u > frontier_time_ && n < 256;) {
    path_t[n] = u, path_p[n++] = p;
    const Cell& c = cells_[row(u) * P_ + size_t(p)];
    u = c.back_time, p = c.back_pair;
    if (p < 0) break;
  }
  for (int i = n - 1; i >= 0; --i) commit(path_t[i], path_p[i]);
  return n;
}

bool StreamingInterpreter::pop(Placement& out) {
  if (queue_size_ == 0) return false;
  out = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % queue_.size();
  --queue_size_;
  return true;
}

}  // namespace anima::segments
