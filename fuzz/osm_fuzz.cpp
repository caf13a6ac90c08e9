// OSM XML (.osm) through read_osm; see osm_common.hpp.
#include "osm_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return sam::fuzz::fuzz_read_osm(data, size, ".osm");
}
