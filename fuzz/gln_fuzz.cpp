// The GLN weights file sam-nav loads (lib/src/nav/gln.cpp, through the model envelope): any
// bytes give a Gln or a FormatError. Mutated files nearly always fail the weights checksum, so
// an odd first byte makes the target mend the card first (weights_bytes and weights_fnv1a64
// set from the bytes after the card, as a writer would), which lets the fuzzer reach the
// weights table and the architecture checks. A Gln that loads scores a one-edge crop.
#include <vector>

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/io/model_card.hpp"
#include "sam/nav/gln.hpp"

namespace {

// The file with its card's size and checksum fields made to match its weights, or the file
// unchanged when its envelope does not parse.
std::string mend_checksum(const std::string& bytes) {
    sam::io::ModelEnvelope env;
    try {
        env = sam::io::parse_model_envelope(bytes, "fuzz.gln");
    } catch (const sam::FormatError&) {
        return bytes;
    }
    if (!env.card.contains("model_type") || !env.card["model_type"].is_string()) return bytes;
    const std::string weights = bytes.substr(env.weights_offset);
    env.card["weights_bytes"] = weights.size();
    env.card["weights_fnv1a64"] = sam::nav::fnv1a64_hex(weights);
    return sam::io::model_file_header(env.card) + weights;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    std::string bytes = sam::fuzz::as_string(data + 1, size - 1);
    if (data[0] & 1) bytes = mend_checksum(bytes);
    std::optional<sam::nav::Gln> gln;
    try {
        gln.emplace(sam::nav::Gln::parse(bytes, "fuzz.gln"));
    } catch (const sam::FormatError&) {
        return 0;
    }
    const auto& arch = gln->architecture();
    // Scoring cost grows with the architecture; the loader already read every weight, so a
    // huge one has been parsed in full and only its arithmetic is left out.
    const double work = double(arch.frames) * arch.columns * 64.0 + double(arch.hidden) * arch.hidden * 8.0 +
                        double(arch.feature) * arch.hidden * 8.0;
    if (work > 5e7) return 0;
    sam::nav::Crop crop;
    crop.nodes.resize(2);
    crop.edges.resize(1);
    crop.node_kind = {0, arch.node_kinds > 1 ? 1 : 0};
    crop.edge_src = {0};
    crop.edge_dst = {1};
    crop.edge_behaviour = {0};
    crop.edge_slot = {0};
    crop.centre = 0;
    std::vector<float> frames(static_cast<std::size_t>(arch.frames) * static_cast<std::size_t>(arch.columns), 1.0f);
    const auto scores = gln->score(frames, crop);
    if (scores.edge_logits.size() != 1 || scores.near_logits.size() != (arch.proximity ? 1u : 0u))
        sam::fuzz::fail("GLN scores have the wrong size");
    return 0;
}
