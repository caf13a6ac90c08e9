// sam-annotate osm --destinations (lib/src/osm/destinations.cpp): any bytes, read as the text of
// a "LON,LAT[,NAME]" file, give destinations or a FormatError; every destination given has
// finite coordinates inside [-180, 180] x [-90, 90] and a name without a line break.
#include <cmath>

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/osm/osm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<sam::osm::DestinationSpec> dests;
    try {
        dests = sam::osm::parse_destinations(sam::fuzz::as_string(data, size), "fuzz.txt");
    } catch (const sam::FormatError&) {
        return 0;
    }
    for (const auto& d : dests) {
        if (!std::isfinite(d.lon) || !std::isfinite(d.lat) || std::abs(d.lon) > 180 || std::abs(d.lat) > 90)
            sam::fuzz::fail("a destination outside the coordinate range", d.name);
        if (d.name.find('\n') != std::string::npos) sam::fuzz::fail("a destination name with a line break", d.name);
    }
    return 0;
}
