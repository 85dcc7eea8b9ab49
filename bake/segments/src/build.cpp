// Segment database builds: clouds, cuts, clustering (docs/segments.md, "Building a database").
#include "anima/bake/segments/build.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "anima/core/pose.h"
#include "anima/segments/interpret.h"

namespace anima::bake::segments {

namespace {

int find_any(const Skeleton& s, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (int j = s.find(n); j >= 0) return j;
  }
  return -1;
}

}  // namespace

Result<EffectorJoints> find_effector_joints(const Skeleton& s) {
  EffectorJoints e;
  e.left_hip = find_any(s, {"LeftUpLeg", "lThigh", "LeftUpperLeg", "LeftHip", "mixamorig:LeftUpLeg"});
  e.right_hip = find_any(s, {"RightUpLeg", "rThigh", "RightUpperLeg", "RightHip", "mixamorig:RightUpLeg"});
  e.left_hand = find_any(s, {"LeftHand", "lHand", "mixamorig:LeftHand"});
  e.right_hand = find_any(s, {"RightHand", "rHand", "mixamorig:RightHand"});
  e.left_foot = find_any(s, {"LeftFoot", "lFoot", "mixamorig:LeftFoot"});
  e.right_foot = find_any(s, {"RightFoot", "rFoot", "mixamorig:RightFoot"});
  if (e.left_hip < 0 || e.right_hip < 0 || e.left_hand < 0 || e.right_hand < 0 ||
      e.left_foot < 0 || e.right_foot < 0) {
    return make_error("segments: the skeleton lacks hip, hand or foot joints (looked for "
                      "LeftUpLeg / lThigh / LeftUpperLeg, LeftHand / lHand, LeftFoot / lFoot and "
                      "their Right / r counterparts)");
  }
  return e;
}

std::vector<float> joint_track(const Skeleton& skeleton, const Clip& clip, std::span<const int> joints) {
  const int J = skeleton.joint_count(), n = clip.frame_count();
  std::vector<float> out(size_t(n) * joints.size() * 3);
  std::vector<Transform> model(static_cast<size_t>(J));
  for (int f = 0; f < n; ++f) {
    std::span<const Transform> local = clip.frame(f);
    fk_transforms(skeleton, local, model);
    Transform place;
    if (clip.has_root_motion()) {
      const RootSample r = clip.root_track()[size_t(f)];
      place.translation = {r.position.x, 0.0f, r.position.y};
      place.rotation = quat_from_yaw(r.yaw);
    }
    for (size_t k = 0; k < joints.size(); ++k) {
      const glm::vec3 p = transform_point(place, model[size_t(joints[k])].translation);
      float* o = &out[(size_t(f) * joints.size() + k) * 3];
      o[0] = p.x, o[1] = p.y, o[2] = p.z;
    }
  }
  return out;
}

std::vector<float> hips_control(std::span<const float> hips, float separation) {
  std::vector<float> out(hips.size());
  for (size_t f = 0; f + 6 <= hips.size(); f += 6) {
    const float mx = 0.5f * (hips[f] + hips[f + 3]), mz = 0.5f * (hips[f + 2] + hips[f + 5]);
    float dx = hips[f] - hips[f + 3], dz = hips[f + 2] - hips[f + 5];
    const float l = std::sqrt(dx * dx + dz * dz);
    if (l > 1e-6f) dx /= l, dz /= l;
    else dx = 1.0f, dz = 0.0f;
    const float h = 0.5f * separation;
    out[f] = mx + dx * h, out[f + 1] = 0.0f, out[f + 2] = mz + dz * h;
    out[f + 3] = mx - dx * h, out[f + 4] = 0.0f, out[f + 5] = mz - dz * h;
  }
  return out;
}

std::vector<uint8_t> foot_contacts(std::span<const float> feet, float rate, const ContactOptions& o) {
  const int n = int(feet.size() / 6);
  std::vector<uint8_t> out(size_t(n), 0);
  for (int k = 0; k < 2; ++k) {
    float low = std::numeric_limits<float>::infinity();
    for (int f = 0; f < n; ++f) low = std::min(low, feet[size_t(6 * f + 3 * k + 1)]);
    std::vector<uint8_t> c(size_t(n), 0);
    for (int f = 0; f < n; ++f) {
      const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
      const float* p = &feet[size_t(6 * a + 3 * k)];
      const float* q = &feet[size_t(6 * b + 3 * k)];
      const float v = b > a ? std::hypot(q[0] - p[0], q[2] - p[2]) * rate / float(b - a) : 0.0f;
      c[size_t(f)] = feet[size_t(6 * f + 3 * k + 1)] < low + o.height && v < o.speed;
    }
    for (int f = 0; f < n;) {  // drop short runs
      int e = f;
      while (e < n && c[size_t(e)] == c[size_t(f)]) ++e;
      if (c[size_t(f)] && e - f < o.min_frames) std::fill(c.begin() + f, c.begin() + e, 0);
      f = e;
    }
    for (int f = 0; f < n; ++f) out[size_t(f)] |= c[size_t(f)] ? uint8_t(1 << k) : 0;
  }
  return out;
}

std::vector<int> footplant_cuts(std::span<const uint8_t> contacts) {
  std::vector<int> cuts;
  for (size_t f = 1; f < contacts.size(); ++f) {
    const uint8_t begun = contacts[f] & ~contacts[f - 1] & (as::kLeftFootContact | as::kRightFootContact);
    if (begun) cuts.push_back(int(f));
  }
  return cuts;
}

std::vector<int> beat_cuts(float bpm, float offset, int frames, float rate) {
  std::vector<int> cuts;
  if (!(bpm > 0.0f)) return cuts;
  const double step = 2.0 * 60.0 / bpm;
  double t = offset;
  while (t > step) t -= step;
  for (; t * rate <= frames - 1; t += step) {
    if (t >= 0.0) cuts.push_back(int(std::lround(t * rate)));
  }
  return cuts;
}

Tempo detect_tempo(std::span<const float> feet, int points, float rate) {
  const int n = int(feet.size() / size_t(3 * points));
  std::vector<double> v(size_t(std::max(0, n - 1)), 0.0);
  for (int f = 0; f + 1 < n; ++f) {
    for (int k = 0; k < points; ++k) {
      const float* a = &feet[size_t((f * points + k) * 3)];
      const float* b = &feet[size_t(((f + 1) * points + k) * 3)];
      v[size_t(f)] += std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                (b[2] - a[2]) * (b[2] - a[2])) * rate;
    }
  }
  const double mean = v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  for (double& x : v) x -= mean;
  const int lo = int(rate * 1.0f), hi = std::min(int(rate * 3.0f), int(v.size()) / 2);
  std::vector<double> ac(size_t(std::max(hi + 1, 1)), 0.0);
  double best = -1e30;
  for (int lag = lo; lag <= hi; ++lag) {
    double s = 0.0;
    for (size_t f = 0; f + size_t(lag) < v.size(); ++f) s += v[f] * v[f + size_t(lag)];
    ac[size_t(lag)] = s / double(v.size() - size_t(lag));
    best = std::max(best, ac[size_t(lag)]);
  }
  // The shortest lag at a local maximum within 85% of the best: the four-beat period, not a
  // multiple of it.
  int period = lo;
  for (int lag = lo + 1; lag < hi; ++lag) {
    if (ac[size_t(lag)] >= ac[size_t(lag - 1)] && ac[size_t(lag)] >= ac[size_t(lag + 1)] &&
        ac[size_t(lag)] >= 0.85 * best) {
      period = lag;
      break;
    }
  }
  Tempo t;
  t.bpm = float(4.0 * 60.0 * rate / period);
  // Beat phase: the offset (within one beat) where the summed foot speed is lowest on the beats.
  const double beat = period / 4.0;
  double low = 1e30;
  for (int o = 0; o < int(std::ceil(beat)); ++o) {
    double s = 0.0;
    int c = 0;
    for (double f = o; f < double(v.size()); f += beat, ++c) s += v[size_t(f)];
    if (c && s / c < low) low = s / c, t.offset = float(o / rate);
  }
  return t;
}

std::vector<int> complete_linkage(std::span<const float> dist, int n, float threshold, int target_count) {
  std::vector<float> d(dist.begin(), dist.end());
  std::vector<int> of(static_cast<size_t>(n));
  std::iota(of.begin(), of.end(), 0);
  std::vector<bool> alive(size_t(n), true);
  int count = n;
  while (count > std::max(1, target_count)) {
    int bi = -1, bj = -1;
    float bd = std::numeric_limits<float>::infinity();
    for (int i = 0; i < n; ++i) {
      if (!alive[size_t(i)]) continue;
      for (int j = i + 1; j < n; ++j) {
        if (alive[size_t(j)] && d[size_t(i) * n + j] < bd) bd = d[size_t(i) * n + j], bi = i, bj = j;
      }
    }
    if (bi < 0) break;
    if (bd > threshold && target_count <= 0) break;
    // Merge bj into bi; complete linkage keeps the larger distance.
    for (int k = 0; k < n; ++k) {
      const float m = std::max(d[size_t(bi) * n + k], d[size_t(bj) * n + k]);
      d[size_t(bi) * n + k] = d[size_t(k) * n + bi] = m;
    }
    alive[size_t(bj)] = false;
    for (int& c : of) {
      if (c == bj) c = bi;
    }
    --count;
  }
  // Renumber by first member.
  std::vector<int> id(size_t(n), -1), out(static_cast<size_t>(n));
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (id[size_t(of[size_t(i)])] < 0) id[size_t(of[size_t(i)])] = next++;
    out[size_t(i)] = id[size_t(of[size_t(i)])];
  }
  return out;
}

std::vector<float> root_headings(const Clip& clip) {
  std::vector<float> h(size_t(clip.frame_count()));
  float prev = 0.0f;
  for (int f = 0; f < clip.frame_count(); ++f) {
    float y = quat_heading(clip.frame(f)[0].rotation);
    if (f > 0) {
      while (y - prev > float(M_PI)) y -= 2.0f * float(M_PI);
      while (y - prev < -float(M_PI)) y += 2.0f * float(M_PI);
    }
    h[size_t(f)] = prev = y;
  }
  return h;
}

uint32_t dance_step_kind(std::span<const float> fh, std::span<const float> lh,
                         std::span<const float> heading, float open_distance) {
  uint32_t kind = 0;
  const float turn = heading.back() - heading.front();
  if (turn > float(M_PI) / 2) kind = 1;
  if (turn < -float(M_PI) / 2) kind = 2;
  double dsum = 0.0;
  const size_t n = fh.size() / 3;
  for (size_t f = 0; f < n; ++f) dsum += std::hypot(fh[3 * f] - lh[3 * f], fh[3 * f + 2] - lh[3 * f + 2]);
  if (n && dsum / double(n) > open_distance) kind += 3;
  return kind;
}

std::vector<float> walk_control(const Skeleton& skeleton, const Clip& clip, float separation) {
  auto e = find_effector_joints(skeleton);
  if (!e) return {};
  const int hips[2] = {e->left_hip, e->right_hip};
  return hips_control(joint_track(skeleton, clip, hips), separation);
}

std::vector<float> leader_control(const Skeleton& skeleton, const Clip& clip) {
  auto e = find_effector_joints(skeleton);
  if (!e) return {};
  return joint_track(skeleton, clip, e->effectors());
}

Clip prepare_clip(const Clip& clip, float rate, int trim) {
  const int j = clip.joint_count();
  trim = std::clamp(trim, 0, clip.frame_count() - 2);
  std::vector<Transform> f(clip.frames().begin() + size_t(trim) * j, clip.frames().end());
  Clip c = std::move(Clip::create(clip.name(), clip.sample_rate(), j, std::move(f)).value());
  // clip_resample keeps the duration, so its rate is only near `rate`; the database wants the
  // rate exact (the difference is under one frame over the clip).
  Clip r = clip_make_sign_continuous(clip_resample(c, rate));
  std::vector<Transform> keys(r.frames().begin(), r.frames().end());
  return std::move(Clip::create(r.name(), rate, j, std::move(keys)).value());
}

namespace {

// One raw instance before clustering.
struct Instance {
  int clip, start, frames;
  uint32_t label;
  std::vector<float> control, target;
  std::vector<uint8_t> annotations;
};

template <class T>
std::vector<T> slice(const std::vector<T>& v, int start, int frames, int width) {
  return std::vector<T>(v.begin() + size_t(start) * width, v.begin() + size_t(start + frames) * width);
}

// Eq. 1 between two instances over control and target together, both stretched to the longer
// one's length, divided by that frame count (symmetric).
float instance_distance(const Instance& a, const Instance& b, int cp, int tp) {
  const int m = std::max(a.frames, b.frames), w = (cp + tp) * 3;
  std::vector<float> x(size_t(m) * w), y(size_t(m) * w), t(size_t(m) * std::max(cp, tp) * 3);
  auto fill = [&](const Instance& s, std::vector<float>& out) {
    as::resample_cloud(s.control.data(), s.frames, cp, m, t.data());
    for (int f = 0; f < m; ++f) std::copy_n(&t[size_t(f) * cp * 3], cp * 3, &out[size_t(f) * w]);
    as::resample_cloud(s.target.data(), s.frames, tp, m, t.data());
    for (int f = 0; f < m; ++f) std::copy_n(&t[size_t(f) * tp * 3], tp * 3, &out[size_t(f) * w + cp * 3]);
  };
  fill(a, x);
  fill(b, y);
  return as::align_ground(x.data(), y.data(), m * (cp + tp), nullptr) / float(m);
}

Result<BuiltDatabase> finish(std::vector<Instance> raw, ClipSet clips, const std::string& name,
                             as::ControlKind kind, int cp, int tp, const BuildOptions& o,
                             std::vector<std::string> notes) {
  if (raw.empty()) return make_error("segments: the examples gave no segments");
  const int n = int(raw.size());
  std::vector<float> dist(size_t(n) * n, 0.0f);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      dist[size_t(i) * n + j] = dist[size_t(j) * n + i] = instance_distance(raw[size_t(i)], raw[size_t(j)], cp, tp);
    }
  }
  const bool cluster = o.cluster_threshold > 0.0f || o.max_segments > 0;
  std::vector<int> of = cluster ? complete_linkage(dist, n, o.cluster_threshold, o.max_segments)
                                : [&] { std::vector<int> v(static_cast<size_t>(n)); std::iota(v.begin(), v.end(), 0); return v; }();
  const int k = *std::max_element(of.begin(), of.end()) + 1;
  BuiltDatabase b;
  b.db.kind = kind;
  b.db.clip_set = name;
  b.db.sample_rate = o.rate;
  b.db.control_points = cp;
  b.db.target_points = tp;
  b.db.hip_separation = kind == as::ControlKind::kWalkHips ? o.hip_separation : 0.0f;
  b.db.cluster_threshold = o.cluster_threshold;
  b.db.raw_instances = uint32_t(n);
  for (int c = 0; c < k; ++c) {
    // The representative: the member whose farthest fellow member is nearest (the paper keeps a
    // random one; this is deterministic).
    int rep = -1, members = 0;
    float rep_d = std::numeric_limits<float>::infinity();
    for (int i = 0; i < n; ++i) {
      if (of[size_t(i)] != c) continue;
      ++members;
      float far = 0.0f;
      for (int j = 0; j < n; ++j) {
        if (of[size_t(j)] == c) far = std::max(far, dist[size_t(i) * n + j]);
      }
      if (far < rep_d) rep_d = far, rep = i;
    }
    Instance& r = raw[size_t(rep)];
    as::Segment s;
    s.clip = uint32_t(r.clip);
    s.start = uint32_t(r.start);
    s.frames = uint32_t(r.frames);
    s.members = uint32_t(members);
    s.label = r.label;
    s.control = std::move(r.control);
    s.target = std::move(r.target);
    s.annotations = std::move(r.annotations);
    b.db.segments.push_back(std::move(s));
  }
  b.cluster_of = std::move(of);
  b.clips = std::move(clips);
  b.clips.name = name;
  b.clips.skeleton = name;
  b.notes = std::move(notes);
  if (auto ok = as::check_segment_database(b.db); !ok) return ok.error();
  return b;
}

// Cuts to instances: consecutive cut pairs whose span lies within the duration limits.
template <class Fn>
void cut_instances(const std::vector<int>& cuts, const BuildOptions& o, Fn&& add) {
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const int a = cuts[i], b = cuts[i + 1];
    const float sec = float(b - a) / o.rate;
    if (sec >= o.min_seconds && sec <= o.max_seconds) add(a, b - a + 1);
  }
}

}  // namespace

Result<BuiltDatabase> build_walk_database(const Skeleton& skeleton, std::vector<WalkExample> examples,
                                          const std::string& name, const BuildOptions& o) {
  auto e = find_effector_joints(skeleton);
  if (!e) return e.error();
  if (examples.empty()) return make_error("segments: no walk examples");
  if (o.mirror) {
    const size_t n = examples.size();
    for (size_t i = 0; i < n; ++i) {
      WalkExample m;
      m.clip = clip_mirror(examples[i].clip, skeleton, examples[i].clip.name() + "_mirror");
      m.cuts = examples[i].cuts;
      examples.push_back(std::move(m));
    }
  }
  ClipSet clips;
  std::vector<Instance> raw;
  std::vector<std::string> notes;
  const int hips[2] = {e->left_hip, e->right_hip};
  const int feet[2] = {e->left_foot, e->right_foot};
  for (size_t c = 0; c < examples.size(); ++c) {
    const Clip& clip = examples[c].clip;
    if (std::abs(clip.sample_rate() - o.rate) > 1e-3f * o.rate) {
      return make_error("segments: clip '" + clip.name() + "' is not at the database rate");
    }
    const auto control = hips_control(joint_track(skeleton, clip, hips), o.hip_separation);
    const auto target = joint_track(skeleton, clip, e->effectors());
    const auto contacts = foot_contacts(joint_track(skeleton, clip, feet), o.rate, o.contacts);
    const std::vector<int> cuts = examples[c].cuts.empty() ? footplant_cuts(contacts) : examples[c].cuts;
    for (int cut : cuts) {
      if (cut < 0 || cut >= clip.frame_count()) {
        return make_error("segments: cut frame " + std::to_string(cut) + " lies outside clip '" +
                          clip.name() + "' (" + std::to_string(clip.frame_count()) + " frames)");
      }
    }
    const size_t before = raw.size();
    cut_instances(cuts, o, [&](int start, int frames) {
      Instance in{int(c), start, frames, 0, slice(control, start, frames, 6),
                  slice(target, start, frames, 12), slice(contacts, start, frames, 1)};
      const uint8_t a = contacts[size_t(start)];
      in.label = (a & as::kLeftFootContact) && !(contacts[size_t(std::max(0, start - 1))] & as::kLeftFootContact) ? 1 : 2;
      raw.push_back(std::move(in));
    });
    notes.push_back(clip.name() + ": " + std::to_string(cuts.size()) +
                    (examples[c].cuts.empty() ? " footplants, " : " cuts, ") +
                    std::to_string(raw.size() - before) + " segments");
    clips.clips.push_back(clip);
  }
  return finish(std::move(raw), std::move(clips), name, as::ControlKind::kWalkHips, 2, 4, o, std::move(notes));
}

Result<BuiltDatabase> build_dance_database(const Skeleton& leader, const Skeleton& follower,
                                           std::vector<DanceExample> examples,
                                           const std::string& name, const BuildOptions& o) {
  auto el = find_effector_joints(leader);
  if (!el) return el.error();
  auto ef = find_effector_joints(follower);
  if (!ef) return ef.error();
  if (examples.empty()) return make_error("segments: no dance examples");
  if (o.mirror) {
    const size_t n = examples.size();
    for (size_t i = 0; i < n; ++i) {
      DanceExample m;
      m.leader = clip_mirror(examples[i].leader, leader, examples[i].leader.name() + "_mirror");
      m.follower = clip_mirror(examples[i].follower, follower, examples[i].follower.name() + "_mirror");
      m.tempo = examples[i].tempo;
      examples.push_back(std::move(m));
    }
  }
  ClipSet clips;
  std::vector<Instance> raw;
  std::vector<std::string> notes;
  for (size_t c = 0; c < examples.size(); ++c) {
    DanceExample& x = examples[c];
    if (x.leader.frame_count() != x.follower.frame_count()) {
      return make_error("segments: leader '" + x.leader.name() + "' and follower '" +
                        x.follower.name() + "' differ in frame count");
    }
    for (const Clip* clip : {&x.leader, &x.follower}) {
      if (std::abs(clip->sample_rate() - o.rate) > 1e-3f * o.rate) {
        return make_error("segments: clip '" + clip->name() + "' is not at the database rate");
      }
    }
    const auto control = joint_track(leader, x.leader, el->effectors());
    const auto target = joint_track(follower, x.follower, ef->effectors());
    const int lf[2] = {el->left_foot, el->right_foot}, ff[2] = {ef->left_foot, ef->right_foot};
    const int lh[2] = {el->left_hand, el->right_hand}, fhd[2] = {ef->left_hand, ef->right_hand};
    const auto contacts = foot_contacts(joint_track(follower, x.follower, ff), o.rate, o.contacts);
    const auto lhands = joint_track(leader, x.leader, lh), fhands = joint_track(follower, x.follower, fhd);
    const int lroot[1] = {0}, froot[1] = {0};
    const auto lhip = joint_track(leader, x.leader, lroot), fhip = joint_track(follower, x.follower, froot);
    const auto heading = root_headings(x.follower);
    const int n = x.follower.frame_count();
    std::vector<uint8_t> ann(contacts);
    for (int f = 0; f < n; ++f) {
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const float* p = &lhands[size_t(6 * f + 3 * a)];
          const float* q = &fhands[size_t(6 * f + 3 * b)];
          if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < o.handhold_distance) ann[size_t(f)] |= as::kHandhold;
        }
      }
    }
    Tempo tempo = x.tempo;
    if (!(tempo.bpm > 0.0f)) {
      std::vector<float> feet;  // both dancers' feet, 4 points per frame
      const auto a = joint_track(leader, x.leader, lf), b = joint_track(follower, x.follower, ff);
      for (int f = 0; f < n; ++f) {
        feet.insert(feet.end(), a.begin() + 6 * f, a.begin() + 6 * f + 6);
        feet.insert(feet.end(), b.begin() + 6 * f, b.begin() + 6 * f + 6);
      }
      tempo = detect_tempo(feet, 4, o.rate);
    }
    const auto cuts = beat_cuts(tempo.bpm, tempo.offset, n, o.rate);
    const size_t before = raw.size();
    cut_instances(cuts, o, [&](int start, int frames) {
      Instance in{int(c), start, frames, 0, slice(control, start, frames, 12),
                  slice(target, start, frames, 12), slice(ann, start, frames, 1)};
      in.label = dance_step_kind(slice(fhip, start, frames, 3), slice(lhip, start, frames, 3),
                                 slice(heading, start, frames, 1));
      raw.push_back(std::move(in));
    });
    char line[160];
    std::snprintf(line, sizeof line, "%s: %.1f bpm%s, first beat at %.2f s, %zu two-beat segments",
                  x.follower.name().c_str(), double(tempo.bpm), x.tempo.bpm > 0.0f ? "" : " (detected)",
                  double(tempo.offset), raw.size() - before);
    notes.push_back(line);
    clips.clips.push_back(x.follower);
  }
  return finish(std::move(raw), std::move(clips), name, as::ControlKind::kLeaderEffectors, 4, 4, o,
                std::move(notes));
}

}  // namespace anima::bake::segments

namespace anima::bake::segments {

Clip bake_root_motion(const Clip& clip, float seconds) {
  const int J = clip.joint_count();
  const int n = std::max(2, int(std::lround(seconds * clip.sample_rate())) + 1);
  std::vector<Transform> frames(size_t(n) * J);
  for (int f = 0; f < n; ++f) {
    const float t = float(f) / clip.sample_rate();
    std::span<Transform> pose(frames.data() + size_t(f) * J, size_t(J));
    clip_sample(clip, t, pose);
    if (clip.has_root_motion()) {
      const RootSample r = clip_sample_root(clip, t);
      Transform h;
      h.translation = {r.position.x, 0.0f, r.position.y};
      h.rotation = quat_from_yaw(r.yaw);
      pose[0] = transform_mul(h, pose[0]);
    }
  }
  return std::move(Clip::create(clip.name(), clip.sample_rate(), J, std::move(frames)).value());
}

Result<BuiltDatabase> default_walk_database(const Skeleton& humanoid, std::span<const Clip> clips,
                                            const BuildOptions& options, float seconds) {
  std::vector<WalkExample> ex;
  for (const Clip& c : clips) {
    if (c.name().rfind("walk", 0) != 0) continue;
    ex.push_back({prepare_clip(bake_root_motion(c, seconds), options.rate), {}});
  }
  if (ex.empty()) return make_error("segments: the default character has no walk clips");
  return build_walk_database(humanoid, std::move(ex), "humanoid_walk", options);
}

}  // namespace anima::bake::segments
