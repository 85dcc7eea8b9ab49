// The sketch files' common reader (recognizer.cpp): rows of `columns` numbers, the first a time
// that never decreases; one header line, '#' comments (handed to `comment`, whose non-empty
// return is the error), a blank line between strokes; at most kMaxSketchPoints rows. Calls
// row(values, first_of_stroke) per row; returns "" or a one-line error naming the line.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace anima::doodle {
std::string parse_rows(std::string_view text, int columns,
                       const std::function<void(const float*, bool)>& row,
                       const std::function<std::string(std::string_view)>& comment = {});
}  // namespace anima::doodle
