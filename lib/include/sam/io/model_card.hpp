// The envelope every sam model file shares, read and written without LibTorch (sam/nn's model
// files and sam/nav's GLN both use it):
//   "SAM-MODEL <format_version>\n", the card length in bytes as a decimal line, the card (UTF-8
//   JSON), "\n", then the weights in the model type's own encoding.
// The card records the weights' length and FNV-1a 64-bit hash ("weights_bytes",
// "weights_fnv1a64"), which every reader checks: a truncated or damaged file is refused, not run.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace sam::io {

inline constexpr int model_format_version = 1;

// The header and card of a model file, up to the weights. Sets the card's "format" and
// "format_version"; throws std::invalid_argument when it has no string "model_type".
std::string model_file_header(nlohmann::json card);

// FNV-1a 64-bit hash of bytes as 16 lower-case hex digits. Any change of a single byte changes it.
std::string fnv1a64_hex(const std::string& bytes);

struct ModelEnvelope {
    nlohmann::json card;
    std::size_t weights_offset = 0;  // where the weights start in the file's bytes
};

// How deep a card (or a patch for one) may nest: deeper JSON is refused as it is read, since
// copying, merging and printing a JSON value recurse once per level and would run out of stack.
inline constexpr int max_card_depth = 64;

// JSON text with at most max_depth levels of nesting. Throws std::invalid_argument for deeper
// text and nlohmann::json::exception for text that is not JSON.
nlohmann::json parse_shallow_json(const std::string& text, int max_depth = max_card_depth);

// A card's string member, or "" when it is absent or of another JSON type (json::value would
// throw a type_error there, which names no file).
std::string card_string(const nlohmann::json& card, const char* key);

// Reads and checks the header and card. Throws FormatError naming the file when it is not a sam
// model file, is truncated, has another format version or (expected_type non-empty) another
// model type.
ModelEnvelope parse_model_envelope(const std::string& bytes, const std::string& name,
                                   const std::string& expected_type = {});

// Checks the weights after the envelope against the card's "weights_bytes" and "weights_fnv1a64"
// (every loader does the same). Throws FormatError naming the file when they are missing or differ.
void check_model_weights(const std::string& bytes, const ModelEnvelope& envelope, const std::string& name);

// The card's date (issue 13), YYYY-MM-DD: `given` when not empty, else the UTC day of
// SOURCE_DATE_EPOCH when that is set, else empty (the card then records "date": null). Never the
// clock, so the same training gives the same card bytes. Throws std::invalid_argument for a
// malformed date or SOURCE_DATE_EPOCH.
std::string model_card_date(const std::string& given);

// The card keys that say what a model is for and where it came from (issue 13); every card the
// trainers write has them, and describe_model_card prints them first.
struct ModelProvenance {
    std::string licence;
    std::string intended_use;
    std::string limitations;
    std::string date;            // YYYY-MM-DD or empty (recorded as null)
    nlohmann::json training_data;  // {"description", "sources", "maps", ...}
};
// Writes the five keys into card (date empty -> null).
void set_model_provenance(nlohmann::json& card, const ModelProvenance& provenance);

// A model's native scale (issue 15): the ground resolution of the maps it was trained on, which
// `sam-read --px-per-metre` resamples a map to. Recorded in the card as
//   "native_scale": {"px_per_metre": P, "range": [MIN, MAX], "maps": N, "how": TEXT}
// (P the median over the training maps, MIN..MAX their range; only px_per_metre is required).
struct NativeScale {
    double px_per_metre = 0;
    std::optional<double> min, max;  // the training maps' range, when recorded
    int maps = 0;                    // how many maps it was measured on (0 = not recorded)
    std::string how;                 // how it was measured
};
// The card's native scale, or nullopt when the card records none ("native_scale" absent or null).
// Throws std::invalid_argument when it is there but malformed: not an object, px_per_metre not a
// finite number > 0, a range that is not [MIN, MAX] with 0 < MIN <= P <= MAX.
std::optional<NativeScale> native_scale(const nlohmann::json& card);

// A human-readable summary of a card (sam-model info): type, provenance, training, validation,
// weights; one "key: value" line each, long values wrapped. `file` names the model in the output.
std::string describe_model_card(const nlohmann::json& card, const std::string& file);

// The file's bytes with its card merged with `patch` (RFC 7386 JSON merge patch) and the weights
// byte for byte as they were (checked first). Throws FormatError for a damaged file and
// std::invalid_argument when the patch is not an object or touches what the weights depend on
// (format, format_version, model_type, architecture, weights_*), or leaves a malformed
// native_scale.
std::string recard_model_file(const std::string& bytes, const std::string& name, const nlohmann::json& patch);

}  // namespace sam::io
