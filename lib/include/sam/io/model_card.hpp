// The envelope every sam model file shares, read and written without LibTorch (sam/nn's model
// files and sam/nav's GLN both use it):
//   "SAM-MODEL <format_version>\n", the card length in bytes as a decimal line, the card (UTF-8
//   JSON), "\n", then the weights in the model type's own encoding.
// The card records the weights' length and FNV-1a 64-bit hash ("weights_bytes",
// "weights_fnv1a64"), which every reader checks: a truncated or damaged file is refused, not run.
#pragma once

#include <cstddef>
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

// A human-readable summary of a card (sam-model info): type, provenance, training, validation,
// weights; one "key: value" line each, long values wrapped. `file` names the model in the output.
std::string describe_model_card(const nlohmann::json& card, const std::string& file);

// The file's bytes with its card merged with `patch` (RFC 7386 JSON merge patch) and the weights
// byte for byte as they were (checked first). Throws FormatError for a damaged file and
// std::invalid_argument when the patch is not an object or touches what the weights depend on
// (format, format_version, model_type, architecture, weights_*).
std::string recard_model_file(const std::string& bytes, const std::string& name, const nlohmann::json& patch);

}  // namespace sam::io
