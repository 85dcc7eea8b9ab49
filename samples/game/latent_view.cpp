#include "latent_view.h"

#include "anima/control/policy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace game {

std::vector<std::unique_ptr<LatentView>> LatentView::open_all(const anima::Pack& pack,
                                                              const anima::CharacterModel& model,
                                                              std::string& error) {
  std::vector<std::unique_ptr<LatentView>> out;
  for (const anima::PackSection* s : pack.find_all(anima::latent::kSectionLatentModel)) {
    auto m = anima::latent::decode_latent_model(*s);
    if (!m) {
      error = m.error().message;
      return {};
    }
    if (m->desc().skeleton != model.name() || m->joint_count() != model.skeleton().joint_count() ||
        m->latent_dim() < 1 || m->frame_count() < 1) {
      continue;
    }
    std::unique_ptr<LatentView> v(new LatentView());
    v->name_ = s->name;
    v->model_ = std::move(m).value();
    v->ws_ = anima::latent::LatentWorkspace(v->model_);
    v->fingerprint_ = anima::control::latent_model_fingerprint(v->model_);
    const int n = v->model_.frame_count();
    const int q = v->model_.latent_dim();
    v->points_.resize(size_t(n));
    v->point_clips_.assign(size_t(n), 0);
    for (int f = 0; f < n; ++f) {
      const auto x = v->model_.latent_point(f);
      v->points_[size_t(f)] = glm::vec2(float(x[0]), q > 1 ? float(x[1]) : 0.0f);
    }
    const auto& clips = v->model_.desc().clips;
    for (size_t c = 0; c < clips.size(); ++c) {
      v->clip_names_.push_back(clips[c].name);
      for (int f = clips[c].start; f < clips[c].start + clips[c].count && f < n; ++f) {
        if (f >= 0) v->point_clips_[size_t(f)] = int(c);
      }
    }
    glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec2& p : v->points_) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec2 pad = (hi - lo) * 0.1f + glm::vec2(1e-3f);
    v->lo_ = lo - pad;
    v->hi_ = hi + pad;
    v->variance_.assign(size_t(kGrid * kGrid), std::numeric_limits<float>::quiet_NaN());
    v->x_.assign(size_t(q), 0.0f);
    char line[200];
    std::snprintf(line, sizeof line, "'%s' for %s: %d frames, %d-D latent space, %zu clips",
                  v->name_.c_str(), v->model_.desc().skeleton.c_str(), n, q,
                  v->clip_names_.size());
    v->description_ = line;
    out.push_back(std::move(v));
  }
  return out;
}

void LatentView::refine(int cells) {
  for (; cells > 0 && next_cell_ < kGrid * kGrid; --cells, ++next_cell_) {
    const int gx = next_cell_ % kGrid, gy = next_cell_ / kGrid;
    // Dimensions beyond the two plotted stay at 0, the centre of the (zero-mean) embedding.
    std::fill(x_.begin(), x_.end(), 0.0f);
    x_[0] = lo_.x + (hi_.x - lo_.x) * (gx + 0.5f) / kGrid;
    if (x_.size() > 1) x_[1] = lo_.y + (hi_.y - lo_.y) * (gy + 0.5f) / kGrid;
    variance_[size_t(next_cell_)] = float(anima::latent::latent_pose_variance(model_, x_, ws_));
  }
}

int LatentView::cells_per_frame() const {
  const double n = model_.frame_count();
  return std::clamp(int(4e6 / std::max(1.0, n * n)), 1, 16);
}

bool LatentView::locate(std::string_view clip, float time, glm::vec2& out) const {
  for (const auto& r : model_.desc().clips) {
    if (r.mirrored || r.name != clip || r.count <= 0) continue;
    const int f = std::clamp(int(std::lround(time * model_.desc().sample_rate)), 0, r.count - 1);
    out = points_[size_t(r.start + f)];
    return true;
  }
  return false;
}

}  // namespace game
