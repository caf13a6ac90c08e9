// sam-annotate: ground truth SAMs: import, export, validate, draw (see docs/tools.md).
#include <utility>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"

int main(int argc, char** argv) {
    CLI::App app{"Ground-truth Scene Action Maps: import, export, validate and draw SAMs.\n"
                 "Exit codes: 0 ok, 1 runtime/data error (or invalid SAM for validate), 2 usage error.",
                 "sam-annotate"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    app.require_subcommand(1, 1);
    auto commands = sam::annotate::all_commands();
    std::vector<std::pair<CLI::App*, sam::annotate::Command*>> subs;
    for (auto& c : commands) {
        CLI::App* sub = app.add_subcommand(c->name(), c->description());
        c->setup(*sub);
        subs.emplace_back(sub, c.get());
    }
    sam::cli::examples::add_footers(app);  // docs/man/sam-annotate.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        for (auto& [sub, cmd] : subs) {
            if (sub->parsed()) {
                sam::cli::set_log_options(common, std::string("sam-annotate ") + cmd->name());
                return cmd->run();
            }
        }
        return sam::cli::exit_usage;
    });
}
