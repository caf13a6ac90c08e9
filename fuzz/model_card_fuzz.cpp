// The model-file envelope every sam model shares (lib/src/io/model_card.cpp): any bytes give
// an envelope or a FormatError, never another exception; an envelope's weights offset lies
// inside the file, and its card written again by model_file_header reads back the same.
#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/io/model_card.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // The first byte picks the expected model type, as the readers of each model pass it.
    static const char* const types[] = {"", "gln", "node", "edge"};
    if (size == 0) return 0;
    const std::string expected = types[data[0] % 4];
    const std::string bytes = sam::fuzz::as_string(data + 1, size - 1);
    sam::io::ModelEnvelope env;
    try {
        env = sam::io::parse_model_envelope(bytes, "fuzz.model", expected);
    } catch (const sam::FormatError&) {
        return 0;
    }
    if (env.weights_offset > bytes.size()) sam::fuzz::fail("weights offset beyond the end of the file");
    if (!env.card.contains("model_type") || !env.card["model_type"].is_string()) return 0;
    const std::string header = sam::io::model_file_header(env.card);
    sam::io::ModelEnvelope again;
    try {
        again = sam::io::parse_model_envelope(header, "written.model", expected);
    } catch (const sam::FormatError& e) {
        sam::fuzz::fail("model_file_header's output does not read back", e.what() + std::string("\n") + header);
    }
    if (again.card != env.card || again.weights_offset != header.size())
        sam::fuzz::fail("model card write -> read changes it", header);
    return 0;
}
