// Foot-skate cleanup bake step (anima/bake/cleanup.h).
#include "anima/bake/cleanup.h"

#include <algorithm>

#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

namespace anima::bake {

Result<std::vector<std::byte>> bake_cleanup(std::span<const std::byte> bytes, std::string_view source,
                                            const CleanupOptions& options,
                                            std::vector<CleanupClipReport>* report) {
  const std::string src(source);
  auto pack = Pack::open(bytes);
  if (!pack) return make_error(src + ": " + pack.error().message);
  const PackSection* skel_section = pack->find(kSectionSkeleton);
  if (!skel_section) return make_error(src + ": no SKEL section (expected a character pack)");
  auto skeleton = decode_skeleton(*skel_section);
  if (!skeleton) return make_error(src + ": " + skeleton.error().message);
  auto legs = constraints::FootCleanup::find_legs(*skeleton);
  if (!legs) return make_error(src + ": skeleton '" + skel_section->name + "': " + legs.error().message);

  for (size_t i = 0; i < options.clips.size(); ++i) {
    if (std::find(options.clips.begin(), options.clips.begin() + i, options.clips[i]) !=
        options.clips.begin() + i) {
      return make_error(src + ": clip '" + options.clips[i] + "' asked for twice");
    }
  }
  std::vector<std::string> found;
  PackWriter writer;
  for (const PackSection& section : pack->sections()) {
    ClipSet set;
    if (section.tag == kSectionClipSet) {
      auto decoded = decode_clip_set(section);
      if (!decoded) return make_error(src + ": " + decoded.error().message);
      set = std::move(decoded).value();
    }
    if (section.tag != kSectionClipSet || set.skeleton != skel_section->name) {
      if (auto r = writer.add_section(section.tag, section.version, section.name,
                                      std::vector<std::byte>(section.data.begin(), section.data.end()));
          !r) {
        return r.error();
      }
      continue;
    }
    for (Clip& clip : set.clips) {
      const bool wanted = options.clips.empty() ||
                          std::find(options.clips.begin(), options.clips.end(), clip.name()) !=
                              options.clips.end();
      if (!wanted) continue;
      found.push_back(clip.name());
      constraints::ClipCleanupStats stats;
      auto cleaned = constraints::foot_cleanup_clip(*skeleton, clip, *legs, options.params,
                                                    options.estimate_ground, &stats);
      if (!cleaned) return make_error(src + ": " + cleaned.error().message);
      if (report) report->push_back({clip.name(), stats, clip.frame_count()});
      clip = std::move(cleaned).value();
    }
    if (auto r = writer.add_clip_set(set); !r) return r.error();
  }
  for (const std::string& name : options.clips) {
    if (std::find(found.begin(), found.end(), name) == found.end()) {
      return make_error(src + ": no clip '" + name + "' for skeleton '" + skel_section->name + "'");
    }
  }
  if (found.empty()) return make_error(src + ": no clips for skeleton '" + skel_section->name + "'");
  return writer.bytes();
}

Result<void> bake_cleanup_file(const std::string& input, const std::string& output,
                               const CleanupOptions& options,
                               std::vector<CleanupClipReport>* report) {
  auto bytes = read_file_bytes(input);
  if (!bytes) return make_error(input + ": " + bytes.error().message);
  auto out = bake_cleanup(*bytes, input, options, report);
  if (!out) return out.error();
  return write_file_atomic(output, *out);
}

}  // namespace anima::bake
