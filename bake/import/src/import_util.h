// Helpers shared by the importers and the exporter (internal to libanima_bake).
#pragma once

#include <string>

#include "anima/core/result.h"

namespace anima::bake {

// Reads a whole file, refusing files over max_bytes before reading them. Errors name the path.
Result<std::string> read_text_file(const std::string& path, size_t max_bytes);
// Lower-case extension with the dot (".bvh"), or "" when there is none.
std::string lower_extension(const std::string& path);

}  // namespace anima::bake
