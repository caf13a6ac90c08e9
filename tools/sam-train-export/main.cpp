// sam-train-export: trains a network and writes its model file (weights + JSON card).
//   sam-train-export edge --type sketch --data DIR_OR_MANIFEST [--val-maps NAME ...] -o edge.model
// Exit codes: 0 ok, 1 runtime/data error, 2 usage error.
#include "edge_command.hpp"
#include "sam/cli/runner.hpp"

// LibTorch allocates and frees large blocks every step; jemalloc keeping freed pages makes
// training 4-10x faster here.
extern "C" const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";

int main(int argc, char** argv) {
    CLI::App app{"Trains a sam network and writes its model file (weights + JSON card).\n"
                 "Exit codes: 0 ok, 1 runtime/data error, 2 usage error.",
                 "sam-train-export"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    app.require_subcommand(1, 1);
    sam::train_export::EdgeCommand edge;
    auto* edge_app = app.add_subcommand("edge", "Train phi_edge (multi-scale edge predictor)");
    edge.setup(*edge_app);
    return sam::cli::run(app, argc, argv, [&] {
        if (edge_app->parsed()) {
            sam::cli::set_log_options(common, "sam-train-export edge");
            return edge.run();
        }
        return sam::cli::exit_usage;
    });
}
