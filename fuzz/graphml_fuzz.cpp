// GraphML (lib/src/io/graphml.cpp, and xml.cpp's escaping through the writer): any bytes give a
// Sam or a FormatError; a Sam that parsed validates without crashing and round-trips: written,
// read back and written again it is byte-identical (the promise in sam/io/graphml.hpp).
#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    sam::Sam sam;
    try {
        sam = sam::io::parse_graphml(sam::fuzz::as_string(data, size), "fuzz.graphml");
    } catch (const sam::FormatError&) {
        return 0;
    }
    (void)sam::validate(sam).to_text();
    const std::string once = sam::io::to_graphml(sam);
    sam::Sam again;
    try {
        again = sam::io::parse_graphml(once, "written.graphml");
    } catch (const sam::FormatError& e) {
        sam::fuzz::fail("the writer's GraphML does not read back", e.what() + std::string("\n") + once);
    }
    const std::string twice = sam::io::to_graphml(again);
    if (once != twice) sam::fuzz::fail("GraphML write -> read -> write is not byte-identical", once + "\n----\n" + twice);
    return 0;
}
