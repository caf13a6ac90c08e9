// sam-read --destinations (lib/src/io/destinations.cpp): any bytes, read as a text list of "x y"
// positions (first byte even) or as GraphML (odd), give points or a FormatError; every point
// given is finite (the text form refuses nan and inf; the GraphML form is parse_graphml's,
// which refuses non-finite positions too).
#include <cmath>

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/io/destinations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const bool graphml = data[0] % 2 == 1;
    std::vector<cv::Point2d> points;
    try {
        points = sam::io::parse_destinations(sam::fuzz::as_string(data + 1, size - 1), "fuzz.txt", graphml);
    } catch (const sam::FormatError&) {
        return 0;
    }
    for (const auto& p : points)
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) sam::fuzz::fail("a destination with a non-finite position", "");
    return 0;
}
