// Clip set bake (anima/bake/clip_set.h).
#include "anima/bake/clip_set.h"

#include <algorithm>

#include "anima/bake/pack_writer.h"
#include "anima/core/clip.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

namespace anima::bake {

Result<std::vector<std::byte>> bake_clip_set(std::span<const std::byte> bytes,
                                             std::string_view source,
                                             const ClipSetOptions& options) {
  const std::string src(source);
  if (options.name.empty()) return make_error(src + ": clip set needs a name");
  auto pack = Pack::open(bytes);
  if (!pack) return make_error(src + ": " + pack.error().message);
  const PackSection* skel_section = pack->find(kSectionSkeleton);
  if (!skel_section) return make_error(src + ": no SKEL section (expected a character pack)");
  auto skeleton = decode_skeleton(*skel_section);
  if (!skeleton) return make_error(src + ": " + skeleton.error().message);

  std::vector<Clip> available;
  for (const PackSection* section : pack->find_all(kSectionClipSet)) {
    auto set = decode_clip_set(*section);
    if (!set) return make_error(src + ": " + set.error().message);
    if (set->skeleton != skel_section->name) continue;
    for (Clip& c : set->clips) available.push_back(std::move(c));
  }
  auto find = [&](std::string_view name) -> const Clip* {
    for (const Clip& c : available) {
      if (c.name() == name) return &c;
    }
    return nullptr;
  };

  std::vector<Clip> chosen;
  if (options.clips.empty()) {
    chosen = available;
  } else {
    for (const std::string& name : options.clips) {
      const Clip* c = find(name);
      if (!c) {
        std::string have;
        for (const Clip& a : available) have += (have.empty() ? "" : ", ") + a.name();
        return make_error(src + ": no clip '" + name + "' for skeleton '" + skel_section->name +
                          "' (has " + (have.empty() ? "none" : have) + ")");
      }
      if (std::any_of(chosen.begin(), chosen.end(),
                      [&](const Clip& k) { return k.name() == name; })) {
        return make_error(src + ": clip '" + name + "' asked for twice");
      }
      chosen.push_back(*c);
    }
  }
  if (chosen.empty())
    return make_error(src + ": no clips for skeleton '" + skel_section->name + "'");
  if (options.rate > 0.0f) {
    for (Clip& c : chosen) c = clip_resample(c, options.rate);
  }
  if (options.mirror) {
    const size_t n = chosen.size();
    for (size_t i = 0; i < n; ++i) {
      std::string name = chosen[i].name() + "_mirror";
      if (std::any_of(chosen.begin(), chosen.end(),
                      [&](const Clip& k) { return k.name() == name; })) {
        return make_error(src + ": mirrored clip name '" + name + "' is already taken");
      }
      chosen.push_back(clip_mirror(chosen[i], *skeleton, std::move(name)));
    }
  }

  PackWriter writer;
  if (auto r = writer.add_skeleton(skel_section->name, *skeleton); !r) return r.error();
  ClipSet set;
  set.name = options.name;
  set.skeleton = skel_section->name;
  set.clips = std::move(chosen);
  if (auto r = writer.add_clip_set(set); !r) return r.error();
  return writer.bytes();
}

Result<void> bake_clip_set_file(const std::string& input, const std::string& output,
                                const ClipSetOptions& options) {
  auto bytes = read_file_bytes(input);
  if (!bytes) return make_error(input + ": " + bytes.error().message);
  auto out = bake_clip_set(*bytes, input, options);
  if (!out) return out.error();
  return write_file_atomic(output, *out);
}

}  // namespace anima::bake
