#include "sam/nn/model_file.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/model_card.hpp"

namespace sam::nn {

namespace {

std::map<std::string, std::vector<int64_t>> shapes(torch::nn::Module& module) {
    std::map<std::string, std::vector<int64_t>> out;
    for (const auto& p : module.named_parameters(true)) out[p.key()] = p.value().sizes().vec();
    for (const auto& b : module.named_buffers(true)) out[b.key()] = b.value().sizes().vec();
    return out;
}
}  // namespace

std::string serialize_weights(torch::nn::Module& module) {
    torch::serialize::OutputArchive archive;
    module.save(archive);
    std::ostringstream out;
    archive.save_to(out);
    return out.str();
}

void deserialize_weights(torch::nn::Module& module, const std::string& bytes, const std::string& name) {
    const auto before = shapes(module);
    try {
        std::istringstream in(bytes);
        torch::serialize::InputArchive archive;
        archive.load_from(in);
        module.load(archive);
    } catch (const c10::Error& e) {
        throw FormatError(name, 0, std::string("weights do not fit the model: ") + e.what_without_backtrace());
    }
    // LibTorch's load replaces tensors whatever their shape: check that nothing changed.
    const auto after = shapes(module);
    for (const auto& [key, shape] : before) {
        auto it = after.find(key);
        if (it == after.end() || it->second != shape)
            throw FormatError(name, 0, "weights do not fit the model: tensor '" + key + "' has another shape");
    }
}

std::string serialize_model(nlohmann::json card, torch::nn::Module& module) {
    std::string weights = serialize_weights(module);
    // What parse_model_file checks: a damaged or cut weights section is refused, not run.
    card["weights_bytes"] = weights.size();
    card["weights_fnv1a64"] = io::fnv1a64_hex(weights);
    return io::model_file_header(std::move(card)) + weights;
}

void write_model_file(const std::string& path, nlohmann::json card, torch::nn::Module& module, bool overwrite) {
    io::write_all(path, serialize_model(std::move(card), module), overwrite);
}

ModelFile parse_model_file(const std::string& bytes, const std::string& name, const std::string& expected_type) {
    auto env = io::parse_model_envelope(bytes, name, expected_type);
    ModelFile file;
    file.name = name;
    file.card = std::move(env.card);
    file.weights = bytes.substr(env.weights_offset);
    if (file.weights.empty()) throw FormatError(name, 0, "model file has no weights");
    const auto& card = file.card;
    if (!card.contains("weights_bytes") || !card["weights_bytes"].is_number_unsigned() || !card.contains("weights_fnv1a64") ||
        !card["weights_fnv1a64"].is_string())
        throw FormatError(name, 3, "model card lacks 'weights_bytes' or 'weights_fnv1a64' (the integrity check of its weights)");
    const auto want = card["weights_bytes"].get<std::uint64_t>();
    if (file.weights.size() < want)
        throw FormatError(name, 0, "truncated weights (" + std::to_string(file.weights.size()) + " of " + std::to_string(want) + " bytes)");
    if (file.weights.size() > want)
        throw FormatError(name, 0, "weights section has " + std::to_string(file.weights.size() - want) + " bytes more than the card says");
    if (io::fnv1a64_hex(file.weights) != card["weights_fnv1a64"].get<std::string>())
        throw FormatError(name, 0, "weights checksum mismatch (the file is damaged)");
    return file;
}

ModelFile read_model_file(const std::string& path, const std::string& expected_type) {
    return parse_model_file(io::read_all(path), io::display_name(path), expected_type);
}

void load_weights(torch::nn::Module& module, const ModelFile& file) {
    deserialize_weights(module, file.weights, file.name);
}

}  // namespace sam::nn
