#include "anima/character/batch.h"

namespace anima {
namespace {

size_t output_joints(const Character& c, const BatchOutput& out) {
  return out.map ? static_cast<size_t>(out.map->engine_joint_count())
                 : static_cast<size_t>(c.model().skeleton().joint_count());
}

}  // namespace

FrameStatus check_batch(std::span<Character> characters, std::span<const Task> tasks,
                        std::span<FrameStatus> status, const BatchOutput* output) {
  constexpr const char* kStage = "batch";
  if (tasks.size() != 1 && tasks.size() != characters.size()) {
    return {FrameError::kSpanSize, kStage, "tasks must hold one task, or one per character"};
  }
  if (status.size() != characters.size()) {
    return {FrameError::kSpanSize, kStage, "status must hold one entry per character"};
  }
  if (output && !characters.empty()) {
    const size_t joints = output_joints(characters.front(), *output);
    for (const Character& c : characters) {
      if (output_joints(c, *output) != joints ||
          (output->map && output->map->skeleton_joint_count() != c.model().skeleton().joint_count())) {
        return {FrameError::kSpanSize, kStage, "batch output needs characters of one joint count"};
      }
    }
    if (output->matrices.size() != joints * characters.size()) {
      return {FrameError::kSpanSize, kStage, "output matrices must hold characters x joints"};
    }
    if (output->kind == MatrixOutput::kSkinning && output->inverse_bind.size() != joints) {
      return {FrameError::kSpanSize, kStage, "skinning output needs one inverse bind per joint"};
    }
  }
  return {};
}

void update_range(std::span<Character> characters, float dt, std::span<const Task> tasks,
                  std::span<FrameStatus> status, const BatchOutput* output, size_t begin,
                  size_t end) {
  for (size_t i = begin; i < end && i < characters.size(); ++i) {
    Character& c = characters[i];
    FrameStatus s = c.update(dt, tasks.size() == 1 ? tasks[0] : tasks[i]);
    if (s && output) {
      const size_t joints = output_joints(c, *output);
      const std::span<glm::mat4> row = output->matrices.subspan(i * joints, joints);
      if (output->kind == MatrixOutput::kModel) {
        s = output->map ? c.model_matrices_to(*output->map, row)
                        : (std::copy(c.model_matrices().begin(), c.model_matrices().end(), row.begin()),
                           FrameStatus{});
      } else {
        s = output->map ? c.skinning_matrices_to(*output->map, output->inverse_bind, row)
                        : c.skinning_matrices(output->inverse_bind, row);
      }
    }
    status[i] = s;
  }
}

}  // namespace anima
