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

}  // namespace sam::io
