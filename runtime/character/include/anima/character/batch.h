// Batch update of N characters through a caller-supplied parallel-for: Anima starts no threads.
//
//   anima::update_batch(characters, dt, tasks, status, parallel_for);
//
// `parallel_for(count, body)` must call `body(begin, end)` on disjoint ranges that cover
// [0, count) exactly once each, on any threads, and return when all calls have returned (a job
// system's parallel-for, an OpenMP loop, or a plain loop: `[](size_t n, auto&& body) { body(0, n); }`).
// Characters are independent (each owns its state, models are read-only), so the results are
// bit-identical for any thread count and any split. Each character's update is the same as
// Character::update(dt, tasks[i]); tasks holds one task per character, or one shared by all.
// With `output`, each character's matrices are also written into one contiguous array (row i at
// i * joints), in the engine's order when output.map is set, inside the same parallel loop.
// Nothing allocates.
#pragma once

#include <cstddef>
#include <span>

#include "anima/character/character.h"

namespace anima {

enum class MatrixOutput : uint8_t { kModel, kSkinning };

struct BatchOutput {
  MatrixOutput kind = MatrixOutput::kModel;
  const JointMap* map = nullptr;              // null: the skeleton's order
  std::span<const glm::mat4> inverse_bind;    // kSkinning: one per output joint
  std::span<glm::mat4> matrices;              // characters x output joints
};

// Updates characters[begin, end) (what one parallel-for body call does).
void update_range(std::span<Character> characters, float dt, std::span<const Task> tasks,
                  std::span<FrameStatus> status, const BatchOutput* output, size_t begin,
                  size_t end);
// Checks the spans once for the whole batch; an error here means nothing ran.
FrameStatus check_batch(std::span<Character> characters, std::span<const Task> tasks,
                        std::span<FrameStatus> status, const BatchOutput* output);

template <class ParallelFor>
FrameStatus update_batch(std::span<Character> characters, float dt, std::span<const Task> tasks,
                         std::span<FrameStatus> status, ParallelFor&& parallel_for,
                         const BatchOutput* output = nullptr) {
  if (const FrameStatus s = check_batch(characters, tasks, status, output); !s) return s;
  parallel_for(characters.size(), [&](size_t begin, size_t end) {
    update_range(characters, dt, tasks, status, output, begin, end);
  });
  for (const FrameStatus& s : status) {
    if (!s) return s;
  }
  return {};
}

}  // namespace anima
