// The one model-file format of every sam network: a JSON card (architecture, data, metrics,
// provenance) followed by the weights.
//
// Layout: the line "SAM-MODEL <format_version>\n", the card length in bytes as a decimal
// line, the card (UTF-8 JSON), a "\n", then the weights as a LibTorch archive (every named
// parameter and buffer, raw tensors, so save -> load is bit-exact).
//
// Card fields every writer sets: "format" = "sam-model", "format_version", "model_type"
// ("node", "edge", ...), "architecture" (object, read by the model's own factory). The rest
// (patch size, input scale, grid step, threshold, training data, seed, metrics, training time)
// is the model type's business.
#pragma once

#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "sam/io/model_card.hpp"

namespace sam::nn {

inline constexpr int model_format_version = io::model_format_version;  // sam/io/model_card.hpp

struct ModelFile {
    nlohmann::json card;
    std::string weights;  // LibTorch archive bytes
    std::string name;     // file name, for messages
};

// The card's "format", "format_version" are set here; "model_type" must be set by the caller
// (std::invalid_argument otherwise). Writes atomically; an existing file is replaced only
// with overwrite.
void write_model_file(const std::string& path, nlohmann::json card, torch::nn::Module& module,
                      bool overwrite = true);
std::string serialize_model(nlohmann::json card, torch::nn::Module& module);

// Reads and checks the header and card. Throws IoError when unreadable, FormatError (naming
// the file) when it is not a sam model file, has another format version, or (expected_type
// non-empty) another model type.
ModelFile read_model_file(const std::string& path, const std::string& expected_type = {});
ModelFile parse_model_file(const std::string& bytes, const std::string& name,
                           const std::string& expected_type = {});

// Loads weights into a module built from the card. Throws FormatError when a parameter or
// buffer is missing or has another shape.
void load_weights(torch::nn::Module& module, const ModelFile& file);

// Weights alone (for checkpoints): archive bytes and back.
std::string serialize_weights(torch::nn::Module& module);
void deserialize_weights(torch::nn::Module& module, const std::string& bytes, const std::string& name);

}  // namespace sam::nn
