// libFuzzer target for the BVH parser: any bytes must parse or fail with an error value, never
// crash, hang or allocate without bound. Crashers go to tests/fuzz/regressions/bvh/.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "anima/bake/import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = anima::bake::parse_bvh(text, "fuzz.bvh");
  if (r.ok()) {
    // Touch the result so the optimizer keeps everything the parser built.
    volatile size_t sink = r->skeleton.joint_count() + r->clips.size();
    (void)sink;
  }
  return 0;
}
