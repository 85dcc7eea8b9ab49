// import_file: picks the importer by extension, and the file helpers the importers share.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "anima/bake/import.h"
#include "import_util.h"

namespace anima::bake {

Result<std::string> read_text_file(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return make_error(path + ": is a folder, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return make_error(path + ": cannot open: " + std::strerror(errno));
  std::string out;
  char buffer[1 << 16];
  for (;;) {
    const size_t n = std::fread(buffer, 1, sizeof buffer, f);
    if (n == 0) break;
    if (out.size() + n > max_bytes) {
      std::fclose(f);
      return make_error(path + ": file is larger than the limit of " + std::to_string(max_bytes) +
                        " bytes");
    }
    out.append(buffer, n);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return make_error(path + ": read error");
  return out;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return ext;
}

Result<ImportedAsset> import_file(const std::string& path, const ImportOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    BvhOptions o;
    o.unit_scale = options.unit_scale;
    return import_bvh(path, o);
  }
  if (ext == ".gltf" || ext == ".glb") {
    GltfOptions o;
    o.unit_scale = options.unit_scale;
    o.sample_rate = options.gltf_sample_rate;
    o.keep_uniform_rate = options.gltf_keep_uniform_rate;
    return import_gltf(path, o);
  }
  return make_error(path + ": unknown file type '" + ext + "' (expected .bvh, .gltf or .glb)");
}

Result<ImportedAsset> import_file(const std::string& path, float unit_scale) {
  ImportOptions options;
  options.unit_scale = unit_scale;
  return import_file(path, options);
}

}  // namespace anima::bake
