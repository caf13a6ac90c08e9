#include "sam/nn/model_file.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::nn {

namespace {
const std::string magic = "SAM-MODEL ";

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
    if (!card.contains("model_type") || !card["model_type"].is_string())
        throw std::invalid_argument("model card needs a model_type");
    card["format"] = "sam-model";
    card["format_version"] = model_format_version;
    const std::string text = card.dump(2);
    std::string out = magic + std::to_string(model_format_version) + "\n" + std::to_string(text.size()) + "\n";
    out += text;
    out += "\n";
    out += serialize_weights(module);
    return out;
}

void write_model_file(const std::string& path, nlohmann::json card, torch::nn::Module& module, bool overwrite) {
    io::write_all(path, serialize_model(std::move(card), module), overwrite);
}

ModelFile parse_model_file(const std::string& bytes, const std::string& name, const std::string& expected_type) {
    if (bytes.compare(0, magic.size(), magic) != 0)
        throw FormatError(name, 1, "not a sam model file (no 'SAM-MODEL' header)");
    const auto eol1 = bytes.find('\n');
    const auto eol2 = eol1 == std::string::npos ? eol1 : bytes.find('\n', eol1 + 1);
    if (eol2 == std::string::npos) throw FormatError(name, 1, "truncated model file header");
    int version = 0;
    std::size_t length = 0;
    try {
        version = std::stoi(bytes.substr(magic.size(), eol1 - magic.size()));
        length = std::stoull(bytes.substr(eol1 + 1, eol2 - eol1 - 1));
    } catch (const std::exception&) {
        throw FormatError(name, 1, "malformed model file header");
    }
    if (version != model_format_version)
        throw FormatError(name, 1, "model file format version " + std::to_string(version) +
                                       ", this build reads version " + std::to_string(model_format_version));
    if (eol2 + 1 + length + 1 > bytes.size()) throw FormatError(name, 3, "truncated model card");
    ModelFile file;
    file.name = name;
    try {
        file.card = nlohmann::json::parse(bytes.substr(eol2 + 1, length));
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(name, 3, std::string("model card is not JSON: ") + e.what());
    }
    if (!file.card.is_object() || file.card.value("format", std::string()) != "sam-model" ||
        file.card.value("format_version", -1) != model_format_version)
        throw FormatError(name, 3, "model card lacks format 'sam-model' version " + std::to_string(model_format_version));
    const std::string type = file.card.value("model_type", std::string());
    if (!expected_type.empty() && type != expected_type)
        throw FormatError(name, 3, "model type is '" + type + "', expected '" + expected_type + "'");
    file.weights = bytes.substr(eol2 + 1 + length + 1);
    if (file.weights.empty()) throw FormatError(name, 0, "model file has no weights");
    return file;
}

ModelFile read_model_file(const std::string& path, const std::string& expected_type) {
    return parse_model_file(io::read_all(path), io::display_name(path), expected_type);
}

void load_weights(torch::nn::Module& module, const ModelFile& file) {
    deserialize_weights(module, file.weights, file.name);
}

}  // namespace sam::nn
