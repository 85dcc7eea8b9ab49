// Eqs. 1, 2, 4 and the dynamic program of Eqs. 6-8 with beam pruning; the constrained full-rate
// refinement (Section 4.4). docs/segments.md describes the choices made where the paper is silent.
#include "anima/segments/interpret.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace anima::segments {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

float GroundTransform::yaw() const { return std::atan2(s, c); }

float align_ground(const float* x, const float* a, int count, GroundTransform* out) {
  double px = 0, pz = 0, qx = 0, qz = 0, sp = 0, sq = 0, ca = 0, cb = 0, y = 0;
  for (int i = 0; i < count; ++i) {
    const float* p = x + 3 * i;
    const float* q = a + 3 * i;
    px += p[0];
    pz += p[2];
    qx += q[0];
    qz += q[2];
    sp += double(p[0]) * p[0] + double(p[2]) * p[2];
    sq += double(q[0]) * q[0] + double(q[2]) * q[2];
    ca += double(p[0]) * q[0] + double(p[2]) * q[2];
    cb += double(p[0]) * q[2] - double(p[2]) * q[0];
    const double dy = double(p[1]) - q[1];
    y += dy * dy;
  }
  const double n = count > 0 ? count : 1;
  px /= n, pz /= n, qx /= n, qz /= n;
  const double A = ca - n * (px * qx + pz * qz);
  const double B = cb - n * (px * qz - pz * qx);
  const double r = std::sqrt(A * A + B * B);
  const double ground = (sp - n * (px * px + pz * pz)) + (sq - n * (qx * qx + qz * qz)) - 2.0 * r;
  if (out) {
    const double c = r > 1e-12 ? A / r : 1.0, s = r > 1e-12 ? B / r : 0.0;
    out->c = float(c);
    out->s = float(s);
    out->tx = float(px - (c * qx + s * qz));
    out->tz = float(pz - (-s * qx + c * qz));
  }
  return float(std::max(0.0, ground) + y);
}

float continuity(const float* tail, const float* head, int count) {
  float d = 0.0f;
  for (int i = 0; i < 3 * count; ++i) d += (tail[i] - head[i]) * (tail[i] - head[i]);
  return d;
}

void resample_cloud(const float* in, int in_frames, int points, int out_frames, float* out) {
  const int w = points * 3;
  for (int j = 0; j < out_frames; ++j) {
    const double u = out_frames > 1 ? double(j) * (in_frames - 1) / (out_frames - 1) : 0.0;
    const int f = std::min(int(u), std::max(0, in_frames - 2));
    const float t = in_frames > 1 ? float(u - f) : 0.0f;
    const float* a = in + size_t(f) * w;
    const float* b = in + size_t(std::min(f + 1, in_frames - 1)) * w;
    for (int k = 0; k < w; ++k) out[size_t(j) * w + k] = a[k] + (b[k] - a[k]) * t;
  }
}

Result<Interpreter> Interpreter::create(const SegmentDatabase& db, float rate, float stretch) {
  if (auto ok = check_segment_database(db); !ok) return ok.error();
  if (!(rate > 0.0f && rate <= db.sample_rate * 1.0001f)) {
    return make_error("segments: the solve rate must lie in (0, database rate " +
                      std::to_string(db.sample_rate) + " Hz]");
  }
  if (!(stretch >= 0.0f && stretch < 10.0f)) return make_error("segments: stretch limit out of [0, 10) s");
  Interpreter in;
  in.rate_ = rate;
  in.cp_ = db.control_points;
  in.tp_ = db.target_points;
  const float f = rate / db.sample_rate;
  struct P { int d, s; };
  std::vector<P> pairs;
  for (size_t s = 0; s < db.segments.size(); ++s) {
    const double native = (db.segments[s].frames - 1) * double(f);
    const int lo = std::max(1, int(std::lround(native - stretch * rate)));
    const int hi = std::max(lo, int(std::lround(native + stretch * rate)));
    for (int d = lo; d <= hi; ++d) pairs.push_back({d, int(s)});
  }
  std::sort(pairs.begin(), pairs.end(), [](P a, P b) { return a.d != b.d ? a.d < b.d : a.s < b.s; });
  in.min_d_ = pairs.front().d;
  in.max_d_ = pairs.back().d;
  in.group_.assign(size_t(in.max_d_ - in.min_d_ + 2), 0);
  const int w = in.cp_ * 3;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto [d, s] = pairs[i];
    const Segment& g = db.segments[size_t(s)];
    in.pair_segment_.push_back(s);
    in.pair_duration_.push_back(d);
    in.control_offset_.push_back(int(in.control_.size()));
    in.control_.resize(in.control_.size() + size_t(d + 1) * w);
    float* c = in.control_.data() + in.control_offset_.back();
    resample_cloud(g.control.data(), int(g.frames), in.cp_, d + 1, c);
    in.group_[size_t(d - in.min_d_ + 1)] = int(i + 1);
  }
  for (size_t i = 1; i < in.group_.size(); ++i) in.group_[i] = std::max(in.group_[i], in.group_[i - 1]);
  const int tw = in.tp_ * 3;
  for (const Segment& g : db.segments) {
    in.ends_.insert(in.ends_.end(), g.target.begin(), g.target.begin() + tw);
    in.ends_.insert(in.ends_.end(), g.target.end() - tw, g.target.end());
  }
  return in;
}

int Interpreter::group_begin(int d) const {
  if (d <= min_d_) return 0;
  if (d > max_d_) return pair_count();
  return group_[size_t(d - min_d_)];
}

int Interpreter::find_pair(int segment, int duration) const {
  const int b = group_begin(duration), e = group_begin(duration + 1);
  const auto it = std::lower_bound(pair_segment_.begin() + b, pair_segment_.begin() + e, segment);
  return it != pair_segment_.begin() + e && *it == segment ? int(it - pair_segment_.begin()) : -1;
}

float Interpreter::window(int p, const float* input, int start, GroundTransform* m) const {
  const int d = pair_duration_[size_t(p)];
  return align_ground(input + size_t(start) * cp_ * 3, control_.data() + control_offset_[size_t(p)],
                      (d + 1) * cp_, m);
}

const float* Interpreter::head(int p) const {
  return ends_.data() + size_t(pair_segment_[size_t(p)]) * 2 * tp_ * 3;
}
const float* Interpreter::tail(int p) const { return head(p) + tp_ * 3; }

namespace {

Result<void> check_input(const Interpreter& in, std::span<const float> input, int frames) {
  if (frames < 2 || input.size() != size_t(frames) * in.control_points() * 3) {
    return make_error("segments: the input needs at least 2 frames of " +
                      std::to_string(in.control_points()) + " control points");
  }
  for (float v : input) {
    if (!std::isfinite(v)) return make_error("segments: the input holds a non-finite value");
  }
  return {};
}

void transform_points(const GroundTransform& m, const float* in, int count, float* out) {
  for (int i = 0; i < count; ++i) {
    const glm::vec3 p = m.apply({in[3 * i], in[3 * i + 1], in[3 * i + 2]});
    out[3 * i] = p.x, out[3 * i + 1] = p.y, out[3 * i + 2] = p.z;
  }
}

// best[p] = min over live i of c[i] + sum_k A[k][i] B[k][p] (first i on ties), p < np. The
// width is a template parameter for the common four-point target (12 floats), so that the p loop
// vectorizes with the k sum unrolled; kK = 0 takes the width at run time.
template <int kK>
void min_plus(const float* A, const float* c, const float* B, int P, int nl, int np, float* __restrict best,
              int32_t* __restrict arg, float* __restrict acc, int width = kK) {
  const int K = kK > 0 ? kK : width;
  for (int i = 0; i < nl; ++i) {
    const float ci = c[i];
    for (int p = 0; p < np; ++p) acc[p] = ci;
    for (int k = 0; k < K; ++k) {
      const float a = A[size_t(k) * P + i];
      const float* __restrict b = B + size_t(k) * P;
      for (int p = 0; p < np; ++p) acc[p] += a * b[p];
    }
    for (int p = 0; p < np; ++p) {
      // Branch-free so that it vectorizes: mask all ones where v is strictly better.
      const float v = acc[p], o = best[p];
      const int32_t m = -int32_t(v < o);
      best[p] = std::min(o, v);
      arg[p] = (arg[p] & ~m) | (i & m);
    }
  }
}

}  // namespace

Result<Interpretation> interpret(const Interpreter& in, std::span<const float> input, int frames,
                                 const SolveOptions& o) {
  if (auto ok = check_input(in, input, frames); !ok) return ok.error();
  const int T = frames - 1, P = in.pair_count(), K = in.target_points() * 3;
  const size_t cells = size_t(T + 1) * P;
  // Q and backpointers over (end time, pair); back is only read where Q is finite.
  std::vector<float> Q(cells, kInf);
  std::unique_ptr<int32_t[]> back(new int32_t[cells]);
  // Placed tails by end time, in a ring of max_duration + 1 rows: the row of end time t is
  // written by windows starting before t and read when t is expanded (Section 4 impl. note:
  // D, M and the placed head / tail depend only on (pair, start), so each is computed once).
  const int ring = in.max_duration() + 1;
  const size_t Pn = static_cast<size_t>(P);
  std::unique_ptr<float[]> tails(new float[size_t(ring) * Pn * K]);
  std::vector<float> A(K * Pn), c(Pn), B(K * Pn), bb(Pn), best(Pn), acc(Pn), Dt(Pn);
  std::vector<int32_t> arg(Pn), live(Pn);
  Interpretation r;
  r.rate = in.rate();
  const float kw = o.continuity_weight;
  const int cp = in.control_points();
  // Expansion at time t (Eq. 8), arranged as a min-plus product: for every pair p starting at t,
  // min over live cells r of Q_r + k |tail_r - head_p|^2 = Q_r + k|a_r|^2 - 2k a_r.b_p + k|b_p|^2,
  // with a and b taken relative to the input's centre at t (so the expansion loses no precision).
  // The loop over p runs innermost and vectorizes; r ascending with a strict < keeps the first
  // of equal candidates, as the paper's forward pushes in order of t then r would. t = 0 is the
  // base case (Eq. 7).
  for (int t = 0; t + in.min_duration() <= T; ++t) {
    const float* row = &Q[size_t(t) * P];
    float lowest = t == 0 ? 0.0f : kInf;
    for (int p = 0; p < P && t > 0; ++p) lowest = std::min(lowest, row[p]);
    if (!(lowest < kInf)) continue;  // nothing ends here: no window starting here is needed
    const float limit = o.beam_width > 0.0f ? lowest + o.beam_width : kInf;
    float ref[3] = {0.0f, 0.0f, 0.0f};
    for (int k = 0; k < cp; ++k) {
      ref[0] += input[size_t((t * cp + k) * 3)] / float(cp);
      ref[2] += input[size_t((t * cp + k) * 3 + 2)] / float(cp);
    }
    const int np = in.group_begin(T - t + 1);  // pairs that fit before the end
    // Windows starting at t: D, the placed head (into B, centred) and tail (into the ring).
    for (int p = 0; p < np; ++p) {
      GroundTransform m;
      Dt[size_t(p)] = in.window(p, input.data(), t, &m);
      float h[3 * kMaxPoints];
      transform_points(m, in.head(p), in.target_points(), h);
      float b2 = 0.0f;
      for (int k = 0; k < K; ++k) {
        const float v = h[k] - ref[k % 3];
        B[size_t(k) * P + p] = v;
        b2 += v * v;
      }
      bb[size_t(p)] = kw * b2;
      best[size_t(p)] = kInf;
      arg[size_t(p)] = 0;
      const int end = t + in.pair_duration(p);
      transform_points(m, in.tail(p), in.target_points(), &tails[(size_t(end % ring) * P + p) * K]);
    }
    if (t == 0) {
      for (int p = 0; p < np; ++p) {
        const size_t at = size_t(in.pair_duration(p)) * P + p;
        Q[at] = Dt[size_t(p)];
        back[at] = -1;
      }
      continue;
    }
    int nl = 0;
    for (int rp = 0; rp < P; ++rp) {
      const float q = row[rp];
      if (!(q < kInf) || !(q <= limit)) continue;
      const float* tl = &tails[(size_t(t % ring) * P + rp) * K];
      float aa = 0.0f;
      for (int k = 0; k < K; ++k) {
        const float v = tl[k] - ref[k % 3];
        A[size_t(k) * P + nl] = -2.0f * kw * v;
        aa += v * v;
      }
      c[size_t(nl)] = q + kw * aa;
      live[size_t(nl++)] = rp;
    }
    r.expanded += uint64_t(nl);
    r.evaluations += uint64_t(nl) * uint64_t(np);
    if (K == 12) {
      min_plus<12>(A.data(), c.data(), B.data(), P, nl, np, best.data(), arg.data(), acc.data());
    } else {
      min_plus<0>(A.data(), c.data(), B.data(), P, nl, np, best.data(), arg.data(), acc.data(), K);
    }
    for (int p = 0; p < np; ++p) {
      const float z = best[size_t(p)] + bb[size_t(p)] + Dt[size_t(p)];
      const size_t at = size_t(t + in.pair_duration(p)) * P + p;
      if (z < Q[at]) {
        Q[at] = z;
        back[at] = int32_t(size_t(t) * P + live[size_t(arg[size_t(p)])]);
      }
    }
  }
  int last = -1;
  for (int p = 0; p < P; ++p) {
    if (Q[size_t(T) * P + p] < kInf && (last < 0 || Q[size_t(T) * P + p] < Q[size_t(T) * P + last])) last = p;
  }
  for (float q : Q) r.cells += q < kInf;
  if (last < 0) {
    return make_error("segments: no legal sequence of segments covers the " + std::to_string(frames) +
                      "-frame input (segments last " + std::to_string(in.min_duration()) + " to " +
                      std::to_string(in.max_duration()) + " frames at " +
                      std::to_string(in.rate()) + " Hz)");
  }
  r.score = Q[size_t(T) * P + last];
  for (int32_t cell = int32_t(size_t(T) * P + last); cell >= 0; cell = back[size_t(cell)]) {
    const int t = cell / P, p = cell % P;
    Placement pl;
    pl.segment = in.pair_segment(p);
    pl.end = t;
    pl.start = t - in.pair_duration(p);
    pl.distance = in.window(p, input.data(), pl.start, &pl.transform);
    r.segments.push_back(pl);
  }
  std::reverse(r.segments.begin(), r.segments.end());
  return r;
}

Result<Interpretation> refine(const Interpreter& full, const Interpretation& coarse,
                              std::span<const float> input, int frames, const SolveOptions& o) {
  if (auto ok = check_input(full, input, frames); !ok) return ok.error();
  if (coarse.segments.empty()) return make_error("segments: nothing to refine");
  const int T = frames - 1, L = int(coarse.segments.size()), K = full.target_points() * 3;
  const double scale = double(T) / coarse.segments.back().end;
  const int radius = std::max(1, int(std::ceil(scale)));
  const int W = 2 * radius + 1;
  // Candidate boundary frames: cand[i * W + a]; boundary 0 and L are fixed.
  std::vector<int> cand(size_t(L + 1) * W, -1);
  for (int i = 0; i <= L; ++i) {
    if (i == 0 || i == L) {
      cand[size_t(i) * W] = i == 0 ? 0 : T;
      continue;
    }
    const int c = int(std::lround(coarse.segments[size_t(i - 1)].end * scale));
    for (int a = 0; a < W; ++a) {
      const int e = c - radius + a;
      if (e >= 1 && e <= T - 1) cand[size_t(i) * W + a] = e;
    }
  }
  // V[i][a][b]: best score of segments 1..i with boundary i-1 at cand a and boundary i at cand b.
  const size_t layer = size_t(W) * W;
  std::vector<float> V(size_t(L + 1) * layer, kInf), tl(size_t(L + 1) * layer * K);
  std::vector<int> from(size_t(L + 1) * layer, -1), pair(size_t(L + 1) * layer, -1);
  std::vector<GroundTransform> M(size_t(L + 1) * layer);
  for (int i = 1; i <= L; ++i) {
    const int s = coarse.segments[size_t(i - 1)].segment;
    for (int a = 0; a < W; ++a) {
      const int u = cand[size_t(i - 1) * W + a];
      if (u < 0) continue;
      for (int b = 0; b < W; ++b) {
        const int v = cand[size_t(i) * W + b];
        if (v <= u) continue;
        const int p = full.find_pair(s, v - u);
        if (p < 0) continue;
        const size_t at = size_t(i) * layer + size_t(a) * W + b;
        GroundTransform m;
        const float d = full.window(p, input.data(), u, &m);
        float h[3 * kMaxPoints];
        transform_points(m, full.head(p), full.target_points(), h);
        transform_points(m, full.tail(p), full.target_points(), &tl[at * K]);
        M[at] = m;
        pair[at] = p;
        if (i == 1) {
          V[at] = d;
          continue;
        }
        for (int z = 0; z < W; ++z) {
          const size_t prev = size_t(i - 1) * layer + size_t(z) * W + a;
          if (!(V[prev] < kInf)) continue;
          const float score =
              V[prev] + d + o.continuity_weight * continuity(&tl[prev * K], h, full.target_points());
          if (score < V[at]) {
            V[at] = score;
            from[at] = z;
          }
        }
      }
    }
  }
  int best_a = -1;
  for (int a = 0; a < W; ++a) {
    const size_t at = size_t(L) * layer + size_t(a) * W;
    if (V[at] < kInf && (best_a < 0 || V[at] < V[size_t(L) * layer + size_t(best_a) * W])) best_a = a;
  }
  if (best_a < 0) return make_error("segments: the refinement found no legal full-rate durations");
  Interpretation r;
  r.rate = full.rate();
  r.score = V[size_t(L) * layer + size_t(best_a) * W];
  r.segments.resize(size_t(L));
  for (int i = L, a = best_a, b = 0; i >= 1; --i) {
    const size_t at = size_t(i) * layer + size_t(a) * W + b;
    Placement& pl = r.segments[size_t(i - 1)];
    pl.segment = full.pair_segment(pair[at]);
    pl.start = cand[size_t(i - 1) * W + a];
    pl.end = cand[size_t(i) * W + b];
    pl.transform = M[at];
    pl.distance = full.window(pair[at], input.data(), pl.start, nullptr);
    b = a;
    a = from[at];
  }
  return r;
}

Result<Interpretation> interpret_multirate(const Interpreter& coarse, const Interpreter& full,
                                           std::span<const float> input, int frames,
                                           const SolveOptions& o) {
  if (auto ok = check_input(full, input, frames); !ok) return ok.error();
  const int cf = std::max(2, int(std::lround((frames - 1) * double(coarse.rate()) / full.rate())) + 1);
  std::vector<float> low(size_t(cf) * coarse.control_points() * 3);
  resample_cloud(input.data(), frames, full.control_points(), cf, low.data());
  auto c = interpret(coarse, low, cf, o);
  if (!c) return c.error();
  auto r = refine(full, *c, input, frames, o);
  if (!r) return r.error();
  r->expanded = c->expanded;
  r->evaluations = c->evaluations;
  r->cells = c->cells;
  return r;
}

void control_from_path(std::span<const float> points, float separation, std::span<float> out) {
  const int n = int(points.size() / 2);
  float fx = 0.0f, fz = 1.0f;
  // The first direction the path takes, so a path that starts at rest faces where it goes.
  for (int i = 1; i < n; ++i) {
    const float dx = points[size_t(2 * i)] - points[0], dz = points[size_t(2 * i + 1)] - points[1];
    const float l = std::sqrt(dx * dx + dz * dz);
    if (l > 1e-4f) {
      fx = dx / l, fz = dz / l;
      break;
    }
  }
  for (int i = 0; i < n && size_t(6 * i + 5) < out.size(); ++i) {
    const int a = std::max(0, i - 1), b = std::min(n - 1, i + 1);
    const float dx = points[size_t(2 * b)] - points[size_t(2 * a)];
    const float dz = points[size_t(2 * b + 1)] - points[size_t(2 * a + 1)];
    const float l = std::sqrt(dx * dx + dz * dz);
    if (l > 1e-5f) fx = dx / l, fz = dz / l;
    const float lx = fz * 0.5f * separation, lz = -fx * 0.5f * separation;
    const float x = points[size_t(2 * i)], z = points[size_t(2 * i + 1)];
    float* o = &out[size_t(6 * i)];
    o[0] = x + lx, o[1] = 0.0f, o[2] = z + lz;
    o[3] = x - lx, o[4] = 0.0f, o[5] = z - lz;
  }
}

}  // namespace anima::segments
