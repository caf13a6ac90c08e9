#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/nn/mlp.hpp"
#include "sam/nn/mobilenet.hpp"
#include "sam/nn/model_file.hpp"

using namespace sam::nn;

namespace {
struct TinyImpl : torch::nn::Module {
    explicit TinyImpl(int in) {
        enc = register_module("enc", MobileNetV2(MobileNetV2Options(in).width_mult(0.35).stages({{1, 16, 1, 1}})));
        head = register_module("head", MlpHead(enc->out_channels(), std::vector<int>{8}, 2));
    }
    MobileNetV2 enc{nullptr};
    MlpHead head{nullptr};
};
TORCH_MODULE(Tiny);

nlohmann::json card(const char* type) { return {{"model_type", type}, {"architecture", {{"in", 3}}}, {"seed", 7}}; }
}  // namespace

TEST(ModelFile, SaveLoadIsBitExact) {
    torch::manual_seed(4);
    Tiny a(3);
    a->train();
    a->enc->forward(torch::rand({4, 3, 9, 9}));  // non-trivial BatchNorm running statistics
    const std::string bytes = serialize_model(card("node"), *a);
    ModelFile file = parse_model_file(bytes, "mem", "node");
    EXPECT_EQ(file.card["seed"], 7);
    EXPECT_EQ(file.card["format_version"], model_format_version);
    torch::manual_seed(5);
    Tiny b(3);
    load_weights(*b, file);
    auto pa = a->named_parameters(true), pb = b->named_parameters(true);
    ASSERT_EQ(pa.size(), pb.size());
    for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
    auto ba = a->named_buffers(true), bb = b->named_buffers(true);
    ASSERT_EQ(ba.size(), bb.size());
    for (const auto& p : ba) EXPECT_TRUE(torch::equal(p.value(), bb[p.key()])) << p.key();
    // Saving the loaded model gives the same bytes.
    EXPECT_EQ(serialize_model(file.card, *b), bytes);
}

TEST(ModelFile, RejectsWrongTypeVersionAndGarbage) {
    Tiny a(3);
    const std::string bytes = serialize_model(card("edge"), *a);
    EXPECT_NO_THROW(parse_model_file(bytes, "m", "edge"));
    EXPECT_THROW(parse_model_file(bytes, "m", "node"), sam::FormatError);
    std::string v2 = bytes;
    v2.replace(0, 11, "SAM-MODEL 2");
    EXPECT_THROW(parse_model_file(v2, "m", "edge"), sam::FormatError);
    EXPECT_THROW(parse_model_file("PK\x03\x04 not a model", "m"), sam::FormatError);
    EXPECT_THROW(parse_model_file(bytes.substr(0, 40), "m"), sam::FormatError);
    try {
        parse_model_file(bytes, "some.model", "node");
        FAIL();
    } catch (const sam::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("some.model"), std::string::npos);
    }
    EXPECT_THROW(serialize_model({{"seed", 1}}, *a), std::invalid_argument);
}

TEST(ModelFile, RejectsWeightsOfAnotherArchitecture) {
    Tiny a(3);
    ModelFile file = parse_model_file(serialize_model(card("node"), *a), "m", "node");
    Tiny b(4);  // other input channels: first conv has another shape
    EXPECT_THROW(load_weights(*b, file), sam::FormatError);
}

// The card carries the weights' length and hash: a flipped byte anywhere in the weights, or a
// cut, is refused with the file named (it used to load and change the output silently).
TEST(ModelFile, DamagedWeightsAreRefused) {
    torch::manual_seed(6);
    Tiny a(3);
    const std::string bytes = serialize_model(card("node"), *a);
    const ModelFile good = parse_model_file(bytes, "m.pt", "node");
    EXPECT_EQ(good.card["weights_bytes"].get<std::size_t>(), good.weights.size());
    const std::size_t start = bytes.size() - good.weights.size();
    auto message = [](const std::string& b) {
        try {
            parse_model_file(b, "m.pt", "node");
        } catch (const sam::FormatError& e) {
            return std::string(e.what());
        }
        return std::string("(loaded)");
    };
    for (std::size_t at : {start, start + good.weights.size() / 2, bytes.size() - 1}) {
        std::string flipped = bytes;
        flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
        EXPECT_NE(message(flipped).find("m.pt: weights checksum mismatch"), std::string::npos) << at << ": " << message(flipped);
    }
    EXPECT_NE(message(bytes.substr(0, bytes.size() - 7)).find("truncated weights"), std::string::npos);
    EXPECT_NE(message(bytes + "x").find("1 bytes more"), std::string::npos);
    // A card without the fields (a file from before the check, or hand-made) is refused too.
    nlohmann::json c = good.card;
    c.erase("weights_fnv1a64");
    EXPECT_NE(message(sam::io::model_file_header(c) + good.weights).find("lacks 'weights_bytes' or 'weights_fnv1a64'"), std::string::npos);
}
