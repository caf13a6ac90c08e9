// OSM input through read_osm (lib/src/osm/reader.cpp: libosmium's readers and our collector).
// read_osm takes a file name and picks the reader from it, so the bytes go to a scratch file
// with the target's suffix. Any bytes give roads or a FormatError; ways the collector keeps
// have a highway class, and the missing-reference count agrees with the locations.
#pragma once

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/osm/osm.hpp"

namespace sam::fuzz {

inline int fuzz_read_osm(const std::uint8_t* data, std::size_t size, const std::string& suffix) {
    // Byte 0 picks the options, as sam-annotate osm's flags would.
    if (size == 0) return 0;
    const std::string path = write_scratch("input" + suffix, as_string(data + 1, size - 1));
    osm::OsmReadOptions options;
    options.respect_oneway = data[0] & 1;
    options.named_features = data[0] & 2;
    if (data[0] & 4) options.highways = {"all"};
    osm::OsmData out;
    try {
        out = osm::read_osm(path, options);
    } catch (const FormatError&) {
        return 0;
    }
    std::size_t missing = 0;
    for (const auto& w : out.ways) {
        if (w.highway.empty()) fail("a kept way without a highway class");
        for (auto id : w.nodes) missing += out.locations.count(id) == 0;
    }
    if (missing != out.missing_node_refs) fail("missing_node_refs disagrees with the locations");
    return 0;
}

}  // namespace sam::fuzz
