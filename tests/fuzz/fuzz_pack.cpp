// libFuzzer target for the pack reader: Pack::open, then every typed decoder, on raw and on
// re-sealed bytes (see tests/runtime/core/pack_exercise.h). Seed it with the golden packs
// (tests/golden/*.anpk.hex, decoded with `xxd -r -p`; docs/testing.md).
// Crashers go to tests/fuzz/regressions/pack/, replayed by
// tests/runtime/registry/fuzz_regressions_test.cpp.
#include <cstddef>
#include <cstdint>

#include "../runtime/core/pack_exercise.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  anima::test::exercise_pack_bytes(
      std::span<const std::byte>(reinterpret_cast<const std::byte*>(data), size));
  return 0;
}
