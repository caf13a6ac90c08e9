// The destinations a user gives sam-read (--destinations): a SAM's destination nodes, or a
// plain list of pixel positions.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sam::io {

// Destinations from text named `name`: GraphML (its destination nodes) when `graphml` is set or
// the text starts with '<', else one "x y" or "x,y" pixel position per line ('#' comments,
// blank lines skipped; coordinates must be finite). Throws FormatError naming the line.
std::vector<cv::Point2d> parse_destinations(const std::string& text, const std::string& name, bool graphml = false);

// The same from a file ("-" = stdin); GraphML by the extension .graphml or the content.
// Throws IoError / FormatError naming the file and line.
std::vector<cv::Point2d> read_destinations(const std::string& path);

}  // namespace sam::io
