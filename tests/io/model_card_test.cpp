// The model-file envelope without LibTorch (issue 13): weights checks, the card's provenance
// fields and their date rule, the human-readable summary, and re-carding that keeps the weights.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../cli/determinism.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/model_card.hpp"
#include "sam_test_paths.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

std::string make_model(nlohmann::json card, const std::string& weights) {
    card["weights_bytes"] = weights.size();
    card["weights_fnv1a64"] = io::fnv1a64_hex(weights);
    return io::model_file_header(std::move(card)) + weights;
}

const std::string weights = std::string("\x00\x01\x02 weights \xff", 13);

TEST(ModelCard, WeightsAreChecked) {
    const std::string bytes = make_model({{"model_type", "node"}}, weights);
    const auto env = io::parse_model_envelope(bytes, "m.pt");
    EXPECT_NO_THROW(io::check_model_weights(bytes, env, "m.pt"));
    std::string flipped = bytes;
    flipped.back() ^= 1;
    EXPECT_THROW(io::check_model_weights(flipped, io::parse_model_envelope(flipped, "m.pt"), "m.pt"), FormatError);
    const std::string cut = bytes.substr(0, bytes.size() - 1);
    EXPECT_THROW(io::check_model_weights(cut, io::parse_model_envelope(cut, "m.pt"), "m.pt"), FormatError);
    const std::string unhashed = io::model_file_header({{"model_type", "node"}}) + weights;
    try {
        io::check_model_weights(unhashed, io::parse_model_envelope(unhashed, "u.pt"), "u.pt");
        FAIL() << "a card without the weights hash was accepted";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("u.pt"), std::string::npos) << e.what();
    }
}

TEST(ModelCard, DateFromOptionThenSourceDateEpochElseNone) {
    {
        test::ScopedEnv env("SOURCE_DATE_EPOCH", std::nullopt);
        EXPECT_EQ(io::model_card_date("2026-12-19"), "2026-12-19");
        EXPECT_EQ(io::model_card_date("2024-02-29"), "2024-02-29");
        EXPECT_EQ(io::model_card_date(""), "");
        for (const char* bad : {"2026-13-01", "2026-02-30", "2023-02-29", "19-12-2026", "2026-1-01", "yesterday"})
            EXPECT_THROW(io::model_card_date(bad), std::invalid_argument) << bad;
    }
    {
        test::ScopedEnv env("SOURCE_DATE_EPOCH", std::string("1766102400"));  // 2025-12-19 00:00 UTC
        EXPECT_EQ(io::model_card_date(""), "2025-12-19");
        EXPECT_EQ(io::model_card_date("2026-01-02"), "2026-01-02");  // the option wins
    }
    {
        test::ScopedEnv env("SOURCE_DATE_EPOCH", std::string("86399"));  // the last second of 1970-01-01
        EXPECT_EQ(io::model_card_date(""), "1970-01-01");
    }
    {
        test::ScopedEnv env("SOURCE_DATE_EPOCH", std::string("soon"));
        EXPECT_THROW(io::model_card_date(""), std::invalid_argument);
    }
}

TEST(ModelCard, ProvenanceFieldsAndSummary) {
    nlohmann::json card = {{"model_type", "edge"}, {"map_type", "sketch"}};
    io::ModelProvenance p;
    p.licence = "CC-BY-4.0";
    p.intended_use = "testing the card";
    p.limitations = "none known";
    p.training_data = {{"description", "2 annotated sketch maps from maps/"}, {"sources", {"maps/"}}};
    io::set_model_provenance(card, p);
    EXPECT_TRUE(card["date"].is_null());  // no date given: recorded as unknown, never the clock
    p.date = "2026-12-19";
    io::set_model_provenance(card, p);
    EXPECT_EQ(card["date"], "2026-12-19");
    const std::string text = io::describe_model_card(card, "edge.pt");
    for (const char* want : {"model:          edge.pt\n", "type:           edge, sketch maps\n", "date:           2026-12-19\n",
                             "licence:        CC-BY-4.0\n", "intended use:   testing the card\n",
                             "limitations:    none known\n", "training data:  2 annotated sketch maps from maps/\n",
                             "  sources:      maps/\n", "validation:     none recorded\n"})
        EXPECT_NE(text.find(want), std::string::npos) << want << "\n" << text;
    // A card from before issue 13 says what it lacks rather than failing.
    const std::string old = io::describe_model_card({{"model_type", "node"}}, "old.pt");
    EXPECT_NE(old.find("licence:        not recorded\n"), std::string::npos) << old;
}

// Fuzz finding (gln, session 11): a card member of another JSON type ("format": 1) made
// json::value throw a type_error, which is no FormatError and named no file.
TEST(ModelCard, MembersOfAnotherTypeAreFormatErrors) {
    for (const char* member : {"format", "format_version", "model_type"}) {
        // A valid header, then the card with one member replaced (same length line rule).
        const std::string good = io::model_file_header({{"model_type", "node"}});
        const std::string first_line = good.substr(0, good.find('\n') + 1);
        auto card = nlohmann::json::parse(good.substr(good.find('{')));
        card[member] = nlohmann::json::array({1});
        const std::string body = card.dump();
        const std::string bytes = first_line + std::to_string(body.size()) + "\n" + body + "\n";
        try {
            io::parse_model_envelope(bytes, "m.pt", "node");
            ADD_FAILURE() << member << ": accepted";
        } catch (const FormatError& e) {
            EXPECT_NE(std::string(e.what()).find("m.pt"), std::string::npos) << e.what();
        }
    }
}

TEST(ModelCard, RecardKeepsTheWeightsByteForByte) {
    const std::string bytes = make_model({{"model_type", "node"}, {"threshold", 0.9}, {"note", "old"}}, weights);
    // An empty patch gives the very same file: the card is written the way it was read.
    EXPECT_EQ(io::recard_model_file(bytes, "m.pt", nlohmann::json::object()), bytes);
    const std::string out = io::recard_model_file(bytes, "m.pt", {{"licence", "MIT"}, {"note", nullptr}});
    const auto env = io::parse_model_envelope(out, "out.pt", "node");
    EXPECT_EQ(out.substr(env.weights_offset), weights);
    EXPECT_NO_THROW(io::check_model_weights(out, env, "out.pt"));
    EXPECT_EQ(env.card["licence"], "MIT");
    EXPECT_FALSE(env.card.contains("note"));  // null removes a key (RFC 7386)
    EXPECT_EQ(env.card["threshold"], 0.9);
    for (const char* key : {"weights_fnv1a64", "weights_bytes", "model_type", "architecture", "format_version"})
        EXPECT_THROW(io::recard_model_file(bytes, "m.pt", {{key, 1}}), std::invalid_argument) << key;
    EXPECT_THROW(io::recard_model_file(bytes, "m.pt", nlohmann::json::array()), std::invalid_argument);
    std::string damaged = bytes;
    damaged.back() ^= 1;
    EXPECT_THROW(io::recard_model_file(damaged, "m.pt", {{"licence", "MIT"}}), FormatError);
}

// The native scale (issue 15): read back as recorded, absent = none, malformed = refused (also
// by recard, so that a bad patch never reaches a read), and shown by sam-model info.
TEST(ModelCard, NativeScale) {
    EXPECT_FALSE(io::native_scale({{"model_type", "node"}}).has_value());
    EXPECT_FALSE(io::native_scale({{"model_type", "node"}, {"native_scale", nullptr}}).has_value());
    const nlohmann::json card = {{"model_type", "node"},
                                 {"native_scale", {{"px_per_metre", 9.8}, {"range", {7.2, 20.5}}, {"maps", 80}, {"how", "median"}}}};
    const auto n = io::native_scale(card);
    ASSERT_TRUE(n.has_value());
    EXPECT_DOUBLE_EQ(n->px_per_metre, 9.8);
    ASSERT_TRUE(n->min && n->max);
    EXPECT_DOUBLE_EQ(*n->min, 7.2);
    EXPECT_DOUBLE_EQ(*n->max, 20.5);
    EXPECT_EQ(n->maps, 80);
    EXPECT_EQ(n->how, "median");
    const auto only = io::native_scale({{"native_scale", {{"px_per_metre", 45}}}});
    ASSERT_TRUE(only.has_value());
    EXPECT_FALSE(only->min.has_value());
    for (const nlohmann::json& bad : {nlohmann::json(9.8), nlohmann::json::object(), nlohmann::json{{"px_per_metre", 0}},
                                     nlohmann::json{{"px_per_metre", -3}}, nlohmann::json{{"px_per_metre", "9.8"}},
                                     nlohmann::json{{"px_per_metre", 9.8}, {"range", {10, 20}}},
                                     nlohmann::json{{"px_per_metre", 9.8}, {"range", {7}}},
                                     nlohmann::json{{"px_per_metre", 9.8}, {"maps", -1}}})
        EXPECT_THROW(io::native_scale({{"native_scale", bad}}), std::invalid_argument) << bad.dump();
    const std::string text = io::describe_model_card(card, "m.pt");
    EXPECT_NE(text.find("native scale:   9.8 px/m (training maps 7.2-20.5), over 80 maps; median\n"), std::string::npos) << text;
    EXPECT_NE(io::describe_model_card({{"model_type", "node"}}, "m.pt").find("native scale:   not recorded"), std::string::npos);
    const std::string bytes = make_model({{"model_type", "node"}}, weights);
    const std::string out = io::recard_model_file(bytes, "m.pt", {{"native_scale", {{"px_per_metre", 12.5}}}});
    EXPECT_DOUBLE_EQ(io::native_scale(io::parse_model_envelope(out, "out.pt").card)->px_per_metre, 12.5);
    EXPECT_THROW(io::recard_model_file(bytes, "m.pt", {{"native_scale", {{"px_per_metre", "big"}}}}), std::invalid_argument);
}

// Every bundled model carries the issue-13 fields, and its weights check out.
TEST(ModelCard, BundledModelsAreCarded) {
    int seen = 0;
    for (const auto& e : fs::directory_iterator(fs::path(test::source_dir) / "models")) {
        const auto ext = e.path().extension();
        if (ext != ".pt" && ext != ".gln") continue;
        ++seen;
        const std::string name = e.path().filename().string();
        const std::string bytes = io::read_all(e.path().string());
        const auto env = io::parse_model_envelope(bytes, name);
        EXPECT_NO_THROW(io::check_model_weights(bytes, env, name));
        for (const char* key : {"licence", "intended_use", "limitations"})
            EXPECT_TRUE(env.card.contains(key) && env.card[key].is_string() && !env.card[key].get<std::string>().empty())
                << name << " lacks " << key;
        ASSERT_TRUE(env.card.contains("date") && env.card["date"].is_string()) << name;
        EXPECT_NO_THROW(io::model_card_date(env.card["date"].get<std::string>())) << name;
        EXPECT_TRUE(env.card.contains("training_data") && env.card["training_data"].contains("description")) << name;
        // Floor-plans have a ground resolution the models learned at (sam-read --px-per-metre).
        if (name.rfind("floorplan_", 0) == 0) {
            const auto n = io::native_scale(env.card);
            EXPECT_TRUE(n && n->px_per_metre > 5 && n->px_per_metre < 30 && n->min && n->maps > 0) << name;
        }
    }
    EXPECT_GE(seen, 9);  // the nine of models/README.md at least: never a vacuous pass
}

}  // namespace
}  // namespace sam
