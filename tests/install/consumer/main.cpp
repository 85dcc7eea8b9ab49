// Loads the pack the installed anima-bake baked and walks a character for two seconds.
#include <cstdio>

#include "anima/character/character.h"
#include "anima/core/pack.h"

int main() {
  auto bytes = anima::read_file_bytes(CONSUMER_PACK);
  if (!bytes) return std::fprintf(stderr, "%s\n", bytes.error().message.c_str()), 1;
  auto pack = anima::Pack::open(*bytes);
  if (!pack) return std::fprintf(stderr, "%s\n", pack.error().message.c_str()), 1;
  auto model = anima::CharacterModel::from_pack(*pack);
  if (!model) return std::fprintf(stderr, "%s\n", model.error().message.c_str()), 1;
  const int walk = model->find_clip("walk");
  if (walk < 0) return std::fprintf(stderr, "no walk clip\n"), 1;
  anima::Character c(*model, anima::make_clip_playback(*model, walk));
  for (int i = 0; i < 120; ++i) {
    const anima::FrameStatus s = c.update(1.0f / 60.0f, anima::Task());
    if (!s) return std::fprintf(stderr, "%s: %s\n", s.stage, s.what), 1;
  }
  std::printf("consumer: %d joints, walked %.2f m\n", model->skeleton().joint_count(),
              static_cast<double>(c.position().y));
  return c.position().y > 1.0f ? 0 : 1;
}
