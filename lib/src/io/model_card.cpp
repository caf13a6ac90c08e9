#include "sam/io/model_card.hpp"

#include <cstdint>
#include <stdexcept>

#include "sam/error.hpp"

namespace sam::io {

namespace {
const std::string magic = "SAM-MODEL ";
}

std::string fnv1a64_hex(const std::string& bytes) {
    std::uint64_t h = 14695981039346656037ULL;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    static const char* digits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, h >>= 4) s[static_cast<std::size_t>(i)] = digits[h & 0xF];
    return s;
}

std::string model_file_header(nlohmann::json card) {
    if (!card.contains("model_type") || !card["model_type"].is_string())
        throw std::invalid_argument("model card needs a model_type");
    card["format"] = "sam-model";
    card["format_version"] = model_format_version;
    const std::string text = card.dump(2);
    return magic + std::to_string(model_format_version) + "\n" + std::to_string(text.size()) + "\n" + text + "\n";
}

ModelEnvelope parse_model_envelope(const std::string& bytes, const std::string& name, const std::string& expected_type) {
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
    // The first test keeps the sum below from wrapping for a huge declared length.
    if (length > bytes.size() || eol2 + 1 + length + 1 > bytes.size()) throw FormatError(name, 3, "truncated model card");
    ModelEnvelope env;
    try {
        env.card = nlohmann::json::parse(bytes.substr(eol2 + 1, length));
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(name, 3, std::string("model card is not JSON: ") + e.what());
    }
    if (!env.card.is_object() || env.card.value("format", std::string()) != "sam-model" ||
        env.card.value("format_version", -1) != model_format_version)
        throw FormatError(name, 3, "model card lacks format 'sam-model' version " + std::to_string(model_format_version));
    const std::string type = env.card.value("model_type", std::string());
    if (!expected_type.empty() && type != expected_type)
        throw FormatError(name, 3, "model type is '" + type + "', expected '" + expected_type + "'");
    env.weights_offset = eol2 + 1 + length + 1;
    return env;
}

}  // namespace sam::io
