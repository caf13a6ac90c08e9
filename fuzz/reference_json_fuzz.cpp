// Reference annotation JSON (lib/src/io/reference_json.cpp): any bytes give a Sam or a
// FormatError; a Sam that parsed validates without crashing, and what to_reference_json writes
// for it (or its typed refusal) reads back with the same nodes and edges.
#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/reference_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    sam::io::ReferenceImportOptions options;
    options.image_width = 640;
    options.image_height = 480;
    options.image = "fuzz.png";
    options.map_type = "sketch";
    sam::Sam sam;
    try {
        sam = sam::io::parse_reference_json(sam::fuzz::as_string(data, size), options, "fuzz_graph.json");
    } catch (const sam::FormatError&) {
        return 0;
    }
    (void)sam::validate(sam).to_text();
    std::string text;
    try {
        text = sam::io::to_reference_json(sam);
    } catch (const sam::Error&) {
        return 0;  // a graph the reference format cannot hold, refused with a message
    }
    sam::Sam again;
    try {
        again = sam::io::parse_reference_json(text, options, "written_graph.json");
    } catch (const sam::FormatError& e) {
        sam::fuzz::fail("the reference JSON writer's output does not read back", e.what() + std::string("\n") + text);
    }
    if (again.num_nodes() != sam.num_nodes() || again.num_edges() != sam.num_edges())
        sam::fuzz::fail("reference JSON write -> read changes the graph's size", text);
    return 0;
}
