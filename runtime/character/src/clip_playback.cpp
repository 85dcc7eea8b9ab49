// Clip playback: one clip with its root motion (method.h). Looping clips wrap; others restart.
#include <algorithm>
#include <cmath>

#include "anima/character/frame.h"
#include "anima/character/method.h"

namespace anima {
namespace {

class ClipPlayback final : public MotionMethod {
 public:
  ClipPlayback(const CharacterModel& model, int clip, float start)
      : clip_(&model.clips()[clip >= 0 && size_t(clip) < model.clips().size() ? size_t(clip) : 0]),
        index_(clip >= 0 && size_t(clip) < model.clips().size() ? clip : 0),
        start_(std::isfinite(start) ? std::clamp(start, 0.0f, clip_->duration()) : 0.0f) {
    reset();
  }

  const char* name() const override { return "clip playback"; }
  void reset() override { time_ = start_; }

  bool advance(float dt, const Task&, const RootState&, std::span<Transform> local_pose,
               RootDelta& delta) override {
    const float d = clip_->duration();
    float next = time_ + dt;
    if (clip_->looping()) {
      delta = clip_root_delta(*clip_, time_, next);
      if (d > 0.0f && next >= d) next = std::fmod(next, d);
    } else {
      next = std::min(next, d);
      delta = clip_root_delta(*clip_, time_, next);
      if (next >= d) next = 0.0f;  // restart once finished
    }
    time_ = next;
    clip_sample(*clip_, time_, local_pose);
    return true;
  }

  MethodStatus status() const override {
    MethodStatus s;
    s.state = "play";
    s.clip = index_;
    s.clip_time = time_;
    return s;
  }

 private:
  const Clip* clip_;
  int index_;
  float start_;
  float time_ = 0.0f;
};

}  // namespace

std::unique_ptr<MotionMethod> make_clip_playback(const CharacterModel& model, int clip,
                                                 float start_time) {
  return std::make_unique<ClipPlayback>(model, clip, start_time);
}

}  // namespace anima
