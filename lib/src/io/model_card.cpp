#include "sam/io/model_card.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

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

nlohmann::json parse_shallow_json(const std::string& text, int max_depth) {
    return nlohmann::json::parse(text, [max_depth](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
        if (depth > max_depth)
            throw std::invalid_argument("JSON nested deeper than " + std::to_string(max_depth) + " levels");
        return true;
    });
}

std::string card_string(const nlohmann::json& card, const char* key) {
    if (!card.is_object()) return {};
    const auto it = card.find(key);
    return it != card.end() && it->is_string() ? it->get<std::string>() : std::string();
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
        env.card = parse_shallow_json(bytes.substr(eol2 + 1, length));
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(name, 3, std::string("model card is not JSON: ") + e.what());
    } catch (const std::invalid_argument& e) {
        throw FormatError(name, 3, std::string("model card: ") + e.what());
    }
    // Members of another JSON type read as absent (card_string; fuzz).
    const auto version_it = env.card.is_object() ? env.card.find("format_version") : env.card.end();
    if (!env.card.is_object() || card_string(env.card, "format") != "sam-model" || version_it == env.card.end() ||
        !version_it->is_number_integer() || version_it->get<long long>() != model_format_version)
        throw FormatError(name, 3, "model card lacks format 'sam-model' version " + std::to_string(model_format_version));
    const std::string type = card_string(env.card, "model_type");
    if (!expected_type.empty() && type != expected_type)
        throw FormatError(name, 3, "model type is '" + type + "', expected '" + expected_type + "'");
    env.weights_offset = eol2 + 1 + length + 1;
    return env;
}

void check_model_weights(const std::string& bytes, const ModelEnvelope& envelope, const std::string& name) {
    const auto& card = envelope.card;
    if (!card.contains("weights_bytes") || !card["weights_bytes"].is_number_unsigned() || !card.contains("weights_fnv1a64") ||
        !card["weights_fnv1a64"].is_string())
        throw FormatError(name, 3, "model card lacks 'weights_bytes' or 'weights_fnv1a64' (the integrity check of its weights)");
    const std::size_t have = bytes.size() - envelope.weights_offset;
    const auto want = card["weights_bytes"].get<std::uint64_t>();
    if (have < want) throw FormatError(name, 0, "truncated weights (" + std::to_string(have) + " of " + std::to_string(want) + " bytes)");
    if (have > want)
        throw FormatError(name, 0, "weights section has " + std::to_string(have - want) + " bytes more than the card says");
    if (fnv1a64_hex(bytes.substr(envelope.weights_offset)) != card["weights_fnv1a64"].get<std::string>())
        throw FormatError(name, 0, "weights checksum mismatch (the file is damaged)");
}

namespace {

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

bool valid_date(const std::string& d) {
    if (d.size() != 10 || d[4] != '-' || d[7] != '-') return false;
    for (std::size_t i : {0, 1, 2, 3, 5, 6, 8, 9})
        if (d[i] < '0' || d[i] > '9') return false;
    const int y = std::stoi(d.substr(0, 4)), m = std::stoi(d.substr(5, 2)), day = std::stoi(d.substr(8, 2));
    static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (m < 1 || m > 12 || day < 1) return false;
    return day <= days[m - 1] + (m == 2 && leap(y) ? 1 : 0);
}

}  // namespace

std::string model_card_date(const std::string& given) {
    if (!given.empty()) {
        if (!valid_date(given)) throw std::invalid_argument("date '" + given + "' is not a YYYY-MM-DD date");
        return given;
    }
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (epoch == nullptr || *epoch == '\0') return {};
    const std::string text = epoch;
    if (text.find_first_not_of("0123456789") != std::string::npos || text.size() > 12)
        throw std::invalid_argument("SOURCE_DATE_EPOCH '" + text + "' is not a number of seconds since 1970");
    const std::time_t t = static_cast<std::time_t>(std::stoll(text));
    std::tm tm{};
    if (gmtime_r(&t, &tm) == nullptr) throw std::invalid_argument("SOURCE_DATE_EPOCH '" + text + "' is out of range");
    char out[16];
    std::strftime(out, sizeof out, "%Y-%m-%d", &tm);
    return out;
}

void set_model_provenance(nlohmann::json& card, const ModelProvenance& p) {
    card["licence"] = p.licence;
    card["intended_use"] = p.intended_use;
    card["limitations"] = p.limitations;
    card["date"] = p.date.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.date);
    card["training_data"] = p.training_data.is_null() ? nlohmann::json::object() : p.training_data;
}

namespace {

std::string text_of(const nlohmann::json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_null()) return "not recorded";
    if (v.is_number_float()) {
        std::ostringstream os;
        os << std::setprecision(4) << v.get<double>();
        return os.str();
    }
    if (v.is_array()) {
        std::string out;
        for (const auto& e : v) out += (out.empty() ? "" : ", ") + text_of(e);
        return out;
    }
    return v.dump();
}

// "key:" padded to a column, then value wrapped at 100 columns, continuation lines indented.
void line(std::ostringstream& os, const std::string& key, const std::string& value) {
    const std::size_t column = 16, width = 100;
    std::string head = key + ":";
    head.resize(std::max(column, head.size() + 1), ' ');
    std::string current = head;
    std::istringstream words(value);
    std::string word;
    bool first = true;
    while (words >> word) {
        if (!first && current.size() + 1 + word.size() > width) {
            os << current << '\n';
            current = std::string(column, ' ') + word;
        } else {
            current += (first ? "" : " ") + word;
        }
        first = false;
    }
    os << current << '\n';
}

std::string fixed(const nlohmann::json& v) {
    if (!v.is_number()) return "?";
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << v.get<double>();
    return os.str();
}

std::string validation_summary(const nlohmann::json& card) {
    const auto& v = card.value("validation", nlohmann::json());
    std::string maps;
    if (v.contains("maps") && v["maps"].is_array()) {
        const auto n = v["maps"].size();
        maps = " on " + std::to_string(n) + (n == 1 ? " map" : " maps");
        if (n > 0 && n <= 6) maps += " (" + text_of(v["maps"]) + ")";
        else if (n > 6) maps += " (" + text_of(v["maps"].front()) + " ... " + text_of(v["maps"].back()) + ")";
    }
    if (v.contains("precision") && v.contains("recall"))
        return "(A) nodes precision " + fixed(v["precision"]) + " recall " + fixed(v["recall"]) + maps;
    if (v.contains("B") && v.contains("C"))
        return "(B) edges precision " + fixed(v["B"].value("precision", nlohmann::json())) + " recall " +
               fixed(v["B"].value("recall", nlohmann::json())) + ", (C) edges + behaviours precision " +
               fixed(v["C"].value("precision", nlohmann::json())) + " recall " + fixed(v["C"].value("recall", nlohmann::json())) + maps;
    const auto& m = card.value("metrics", nlohmann::json());
    if (m.contains("val_edge_accuracy")) {
        std::string s = "edge accuracy " + fixed(m["val_edge_accuracy"]);
        if (m.contains("val_near_accuracy") && m["val_near_accuracy"].is_number()) s += ", near accuracy " + fixed(m["val_near_accuracy"]);
        const auto& vd = card.value("validation_data", nlohmann::json());
        if (vd.contains("worlds")) s += " on worlds " + text_of(vd["worlds"]);
        return s;
    }
    return "none recorded";
}

std::string training_summary(const nlohmann::json& t) {
    if (!t.is_object()) return "not recorded";
    std::vector<std::string> parts;
    if (t.contains("seed")) parts.push_back("seed " + text_of(t["seed"]));
    for (const char* k : {"pretrain_steps", "finetune_steps", "epochs", "steps"})
        if (t.contains(k) && t[k].is_number()) parts.push_back(std::string(k) + " " + text_of(t[k]));
    if (t.contains("scales") && t["scales"].is_array()) {
        std::string s;
        for (const auto& sc : t["scales"])
            s += (s.empty() ? "" : ", ") + text_of(sc.value("window", nlohmann::json())) + " px: " + text_of(sc.value("steps", nlohmann::json())) + " steps";
        parts.push_back("windows " + s);
    }
    if (t.contains("seconds") && t["seconds"].is_number()) {
        std::ostringstream os;
        os << std::fixed << std::setprecision(0) << t["seconds"].get<double>() << " s";
        parts.push_back(os.str());
    }
    if (t.contains("threads")) parts.push_back(text_of(t["threads"]) + " thread(s)");
    std::string out;
    for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
    return out.empty() ? "recorded (see --json)" : out;
}

}  // namespace

std::optional<NativeScale> native_scale(const nlohmann::json& card) {
    if (!card.is_object() || !card.contains("native_scale") || card["native_scale"].is_null()) return std::nullopt;
    const auto& j = card["native_scale"];
    if (!j.is_object()) throw std::invalid_argument("native_scale must be an object {\"px_per_metre\": P, ...}");
    auto positive = [](const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0; };
    if (!j.contains("px_per_metre") || !positive(j["px_per_metre"]))
        throw std::invalid_argument("native_scale.px_per_metre must be a finite number above 0");
    NativeScale n;
    n.px_per_metre = j["px_per_metre"].get<double>();
    if (j.contains("range") && !j["range"].is_null()) {
        const auto& r = j["range"];
        if (!r.is_array() || r.size() != 2 || !positive(r[0]) || !positive(r[1]) || r[0].get<double>() > n.px_per_metre ||
            r[1].get<double>() < n.px_per_metre)
            throw std::invalid_argument("native_scale.range must be [MIN, MAX] with 0 < MIN <= px_per_metre <= MAX");
        n.min = r[0].get<double>();
        n.max = r[1].get<double>();
    }
    if (j.contains("maps") && !j["maps"].is_null()) {
        if (!j["maps"].is_number_integer() || j["maps"].get<long long>() < 0 || j["maps"].get<long long>() > 1000000000)
            throw std::invalid_argument("native_scale.maps must be a count");
        n.maps = j["maps"].get<int>();
    }
    if (j.contains("how") && !j["how"].is_null()) {
        if (!j["how"].is_string()) throw std::invalid_argument("native_scale.how must be a string");
        n.how = j["how"].get<std::string>();
    }
    return n;
}

std::string describe_model_card(const nlohmann::json& card, const std::string& file) {
    std::ostringstream os;
    line(os, "model", file);
    std::string type = card.value("model_type", std::string("?"));
    std::string map_type = card.value("map_type", std::string());
    if (map_type.empty() && card.contains("params") && card["params"].is_object()) map_type = card["params"].value("map_type", std::string());
    if (!map_type.empty()) type += ", " + map_type + " maps";
    if (card.contains("variant")) type += ", variant " + text_of(card["variant"]);
    line(os, "type", type);
    auto field = [&](const char* key, const char* label) {
        line(os, label, card.contains(key) ? text_of(card[key]) : std::string("not recorded"));
    };
    field("date", "date");
    field("licence", "licence");
    field("intended_use", "intended use");
    field("limitations", "limitations");
    const auto& data = card.value("training_data", nlohmann::json());
    if (data.is_object() && !data.empty()) {
        if (data.contains("description")) line(os, "training data", text_of(data["description"]));
        else if (data.contains("worlds")) line(os, "training data", text_of(data["worlds"]));
        else line(os, "training data", data.dump());
        if (data.contains("sources")) line(os, "  sources", text_of(data["sources"]));
        if (data.contains("validation")) line(os, "  validation", text_of(data["validation"]));
    } else {
        line(os, "training data", "not recorded");
    }
    line(os, "training", training_summary(card.value("training", nlohmann::json())));
    line(os, "validation", validation_summary(card));
    try {
        if (const auto n = native_scale(card)) {
            std::ostringstream v;
            v << n->px_per_metre << " px/m";
            if (n->min) v << " (training maps " << *n->min << "-" << *n->max << ")";
            if (n->maps > 0) v << ", over " << n->maps << " maps";
            if (!n->how.empty()) v << "; " << n->how;
            line(os, "native scale", v.str());
        } else {
            line(os, "native scale", "not recorded (sam-read --px-per-metre needs it; --scale works without)");
        }
    } catch (const std::invalid_argument& e) {
        line(os, "native scale", std::string("malformed: ") + e.what());
    }
    if (card.contains("weights_bytes"))
        line(os, "weights", text_of(card["weights_bytes"]) + " bytes, FNV-1a 64 " + card.value("weights_fnv1a64", std::string("?")));
    if (card.contains("tool")) line(os, "made by", text_of(card["tool"]));
    std::string rest;
    for (const auto& [k, v] : card.items()) {
        static const std::vector<std::string> shown = {"model_type", "map_type", "variant", "date", "licence", "intended_use",
                                                       "limitations", "training_data", "training", "validation", "metrics",
                                                       "validation_data", "native_scale", "weights_bytes", "weights_fnv1a64", "tool",
                                                       "format", "format_version"};
        if (std::find(shown.begin(), shown.end(), k) == shown.end()) rest += (rest.empty() ? "" : " ") + k;
    }
    if (!rest.empty()) line(os, "more in --json", rest);
    return os.str();
}

std::string recard_model_file(const std::string& bytes, const std::string& name, const nlohmann::json& patch) {
    if (!patch.is_object()) throw std::invalid_argument("the card patch must be a JSON object");
    for (const auto& [k, v] : patch.items())
        if (k == "format" || k == "format_version" || k == "model_type" || k == "architecture" || k.rfind("weights_", 0) == 0)
            throw std::invalid_argument("the card patch may not change '" + k + "': the weights depend on it");
    const auto env = parse_model_envelope(bytes, name);
    check_model_weights(bytes, env, name);
    nlohmann::json card = env.card;
    card.merge_patch(patch);
    native_scale(card);  // a malformed native scale is refused here, not at the next read
    return model_file_header(std::move(card)) + bytes.substr(env.weights_offset);
}

}  // namespace sam::io
