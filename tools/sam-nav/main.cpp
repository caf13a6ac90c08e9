// sam-nav: navigation with Scene Action Maps (docs/tools.md, docs/nav-protocol.md).
#include <filesystem>
#include <vector>

#include "commands.hpp"
#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/error.hpp"
#include "sam/io/model_dir.hpp"

namespace sam::navtool {

NodeId node_by_id(const Sam& sam, const std::string& id, const std::string& file) {
    if (auto v = sam.find_node(id)) return *v;
    throw Error(file + ": no node '" + id + "'");
}

std::string bundled_model(const std::string& file) {
    std::string path;
    try {
        path = io::find_model_file(file);
    } catch (const IoError& e) {
        throw IoError(std::string(e.what()) + "; give --model");
    }
    cli::log(1, "bundled model " + path);
    return path;
}

}  // namespace sam::navtool

int main(int argc, char** argv) {
    CLI::App app{"Navigation with Scene Action Maps: plan routes as behaviours, run the robot-side runtime\n"
                 "(depth frames on stdin, behaviour commands on stdout), or simulate episodes.\n"
                 "Exit codes: 0 ok, 1 runtime/data error (no route, unknown node, bad file), 2 usage error.",
                 "sam-nav"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    app.require_subcommand(1, 1);
    std::vector<std::pair<CLI::App*, sam::navtool::Body>> subs;
    auto add = [&](const char* name, const char* what, sam::navtool::Body (*setup)(CLI::App&)) {
        CLI::App* sub = app.add_subcommand(name, what);
        subs.emplace_back(sub, setup(*sub));
    };
    add("plan", "Route between two nodes of a SAM, as behaviours", sam::navtool::setup_plan);
    add("run", "The runtime: depth frames on stdin, commands and status as JSON lines on stdout", sam::navtool::setup_run);
    add("sim", "Episodes in the navigation simulator: SR and PC (-HL and -Nav)", sam::navtool::setup_sim);
    sam::cli::examples::add_footers(app);  // docs/man/sam-nav.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        for (auto& [sub, body] : subs) {
            if (sub->parsed()) {
                sam::cli::set_log_options(common, "sam-nav " + sub->get_name());
                return body();
            }
        }
        return sam::cli::exit_usage;
    });
}
