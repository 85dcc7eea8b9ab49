// Writes a one-section pack with the installed bake library.
#include <cstdio>

#include "anima/bake/pack_writer.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  anima::bake::PackWriter writer;
  if (auto ok = writer.add_section(anima::fourcc("TEST"), 1, "consumer", {std::byte{1}}); !ok) return 1;
  if (auto ok = writer.write_file(argv[1]); !ok) return std::fprintf(stderr, "%s\n", ok.error().message.c_str()), 1;
  return 0;
}
