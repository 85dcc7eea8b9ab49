// Stands in for anima-bake: logs "<subcommand> <output name>" to <output folder>/runs.log and
// writes its -o output from its arguments and the content of the files it was given.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  std::string out;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "-o") out = argv[i + 1];
  }
  if (argc < 2 || out.empty()) {
    std::cerr << "fake-bake: expected a subcommand and -o OUT\n";
    return 2;
  }
  const std::filesystem::path o(out);
  std::filesystem::create_directories(o.parent_path());
  std::ofstream(o.parent_path() / "runs.log", std::ios::app)
      << argv[1] << " " << o.filename().string() << "\n";
  std::ofstream f(o, std::ios::binary);
  for (int i = 1; i < argc; ++i) f << argv[i] << ' ';
  f << '\n';
  for (int i = 1; i < argc; ++i) {
    if (argv[i] != out && std::filesystem::is_regular_file(argv[i])) {
      f << std::ifstream(argv[i], std::ios::binary).rdbuf();
    }
  }
  return 0;
}
