// sam-annotate validate: structural checks; the report goes to stdout, exit 1 when invalid.
#include <iostream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"

namespace sam::annotate {
namespace {

class ValidateCommand : public Command {
public:
    const char* name() const override { return "validate"; }
    const char* description() const override {
        return "Check a SAM's structure; prints a report and exits 1 when it is invalid";
    }
    void setup(CLI::App& app) override {
        app.add_option("sam", m_inputs, "SAM GraphML files ('-' = stdin)")->required();
        app.add_flag("--strict-reverse", m_strict, "Reverse edges with an inconsistent behaviour are errors, not warnings");
        app.add_flag("--allow-missing-reverse", m_allow_missing, "Missing reverse edges are warnings, not errors");
        app.add_flag("--json", m_json, "Machine-readable report");
    }
    int run() override {
        ValidationOptions opt;
        opt.inconsistent_reverse_is_error = m_strict;
        opt.missing_reverse_is_error = !m_allow_missing;
        bool all_valid = true;
        nlohmann::json out = nlohmann::json::array();
        for (const auto& input : m_inputs) {
            const Sam sam = io::read_graphml(input);
            const auto report = validate(sam, opt);
            all_valid = all_valid && report.valid();
            if (m_json) {
                nlohmann::json issues = nlohmann::json::array();
                for (const auto& i : report.issues)
                    issues.push_back({{"severity", i.severity == Severity::error ? "error" : "warning"},
                                      {"code", i.code},
                                      {"where", i.where},
                                      {"message", i.message}});
                out.push_back({{"file", input}, {"valid", report.valid()}, {"errors", report.errors()},
                               {"warnings", report.warnings()}, {"nodes", sam.num_nodes()}, {"edges", sam.num_edges()},
                               {"issues", issues}});
            } else {
                std::cout << (m_inputs.size() > 1 ? input + ": " : std::string()) << sam.num_nodes() << " nodes ("
                          << sam.count(NodeKind::changepoint) << " changepoints, " << sam.count(NodeKind::destination)
                          << " destinations), " << sam.num_edges() << " edges\n"
                          << report.to_text();
            }
        }
        if (m_json) std::cout << out.dump(2) << '\n';
        return all_valid ? cli::exit_ok : cli::exit_error;
    }

private:
    std::vector<std::string> m_inputs;
    bool m_strict = false, m_allow_missing = false, m_json = false;
};

}  // namespace

std::unique_ptr<Command> make_validate_command() { return std::make_unique<ValidateCommand>(); }

}  // namespace sam::annotate
