// The sam-nav subcommands: plan (routes as behaviours), run (the runtime on a robot: frames on
// stdin, commands on stdout), sim (episodes in the navigation simulator).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "sam/graph/sam.hpp"

namespace sam::navtool {

// Each subcommand binds its options to `app` and returns the function that runs it.
using Body = std::function<int()>;
Body setup_plan(CLI::App& app);
Body setup_run(CLI::App& app);
Body setup_sim(CLI::App& app);

// A node by id, or an Error naming the file.
NodeId node_by_id(const Sam& sam, const std::string& id, const std::string& file);
// A bundled model file by name (io::find_model_file: $SAM_MODEL_DIR, the installed model folder
// beside the running binary, the source tree from the build tree), logged at -v.
std::string bundled_model(const std::string& file);

}  // namespace sam::navtool
