// sam-model: the cards of sam model files (.pt node and edge models, .gln localisers).
//   sam-model info MODEL [--json]                 the card, human-readable or as JSON
//   sam-model recard MODEL --patch P.json -o OUT  the same weights under an amended card
// LibTorch-free: the envelope (header, card, weights hash) is sam_io's (io/model_card.hpp).
// Exit codes: 0 ok, 1 runtime/data error (missing or damaged model), 2 usage error.
#include <iostream>

#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/model_card.hpp"

namespace {

// Reads a model file and checks its envelope and weights, as every loader does.
sam::io::ModelEnvelope read_checked(const std::string& path, std::string& bytes) {
    bytes = sam::io::read_all(path);
    const std::string name = sam::io::display_name(path);
    auto env = sam::io::parse_model_envelope(bytes, name);
    sam::io::check_model_weights(bytes, env, name);
    return env;
}

struct InfoCommand {
    std::string model;
    bool json = false;

    void setup(CLI::App& app) {
        app.add_option("model", model, "Model file (.pt, .gln; '-' = stdin)")->required();
        app.add_flag("--json", json, "Print the whole card as JSON (the raw card, keys sorted)");
    }
    int run() {
        std::string bytes;
        const auto env = read_checked(model, bytes);
        if (json) std::cout << env.card.dump(2) << '\n';
        else std::cout << sam::io::describe_model_card(env.card, sam::io::display_name(model));
        return sam::cli::exit_ok;
    }
};

struct RecardCommand {
    std::string model;
    std::string patch;
    std::string output;
    bool overwrite = false;

    void setup(CLI::App& app) {
        app.add_option("model", model, "Model file to re-card (.pt, .gln; '-' = stdin)")->required();
        app.add_option("--patch", patch, "JSON merge patch (RFC 7386) for the card: keys to set, null to remove")->required();
        app.add_option("-o,--output", output, "Model file to write ('-' = stdout)")->required();
        app.add_flag("--overwrite", overwrite, "Replace an existing output file (also the input itself)");
    }
    int run() {
        using namespace sam;
        if (model == "-" && patch == "-") throw UsageError("MODEL and --patch cannot both be stdin");
        nlohmann::json p;
        try {
            p = io::parse_shallow_json(io::read_all(patch));
        } catch (const nlohmann::json::exception& e) {
            throw FormatError(io::display_name(patch), 0, std::string("not JSON: ") + e.what());
        } catch (const std::invalid_argument& e) {
            throw FormatError(io::display_name(patch), 0, e.what());
        }
        io::OutputFile out(output, overwrite);  // an existing output fails before the work
        std::string bytes;
        try {
            bytes = io::recard_model_file(io::read_all(model), io::display_name(model), p);
        } catch (const std::invalid_argument& e) {
            throw FormatError(io::display_name(patch), 0, e.what());
        }
        out.stream() << bytes;
        out.commit();
        cli::log(1, "wrote " + io::display_name(output, true) + " (weights unchanged)");
        return cli::exit_ok;
    }
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"The cards of sam model files (node and edge models .pt, GLN localisers .gln): what a model\n"
                 "is, its licence, intended use, limitations, date, training data and validation figures.\n"
                 "Exit codes: 0 ok, 1 runtime/data error (missing or damaged model), 2 usage error.",
                 "sam-model"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    app.require_subcommand(1, 1);
    InfoCommand info;
    auto* info_app = app.add_subcommand("info", "Print a model's card (checks its weights' length and hash)");
    info.setup(*info_app);
    RecardCommand recard;
    auto* recard_app = app.add_subcommand("recard", "Write a model with its card amended and its weights byte for byte kept");
    recard.setup(*recard_app);
    sam::cli::examples::add_footers(app);  // docs/man/sam-model.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        if (recard_app->parsed()) {
            sam::cli::set_log_options(common, "sam-model recard");
            return recard.run();
        }
        sam::cli::set_log_options(common, "sam-model info");
        return info.run();
    });
}
