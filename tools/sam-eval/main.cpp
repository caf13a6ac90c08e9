// sam-eval: precision, recall and F1 of predicted SAMs against annotated ones, tasks (A) nodes,
// (B) edges, (C) edges + behaviour (SYSTEM.md section 4), with regression gates for CI.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>

#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/error.hpp"
#include "sam/eval/report.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"

namespace {

struct Options {
    std::vector<std::string> inputs;  // PRED GT PRED GT ...
    std::string manifest;
    std::string edges = "end-to-end";
    double radius = 0.0;  // 0 = per map type
    bool json = false;
    std::string min_precision, min_recall, min_f1;
};

std::string display_stem(const std::string& path) {
    if (path == "-") return "<stdin>";
    std::string stem = std::filesystem::path(path).stem().string();
    return stem.empty() ? path : stem;
}

int run(const Options& opt) {
    using namespace sam;
    eval::Report report;
    const auto mode = eval::parse_edge_mode(opt.edges);
    if (!mode) throw UsageError("--edges must be paper or end-to-end, not '" + opt.edges + "'");
    report.edge_mode = *mode;
    if (!opt.min_precision.empty()) report.thresholds.precision = eval::parse_gate(opt.min_precision, "--min-precision");
    if (!opt.min_recall.empty()) report.thresholds.recall = eval::parse_gate(opt.min_recall, "--min-recall");
    if (!opt.min_f1.empty()) report.thresholds.f1 = eval::parse_gate(opt.min_f1, "--min-f1");

    if (opt.inputs.size() % 2 != 0)
        throw UsageError("inputs come in pairs PRED GT; got " + std::to_string(opt.inputs.size()) + " path(s)");
    std::vector<eval::ManifestEntry> pairs;
    for (std::size_t i = 0; i + 1 < opt.inputs.size(); i += 2) pairs.push_back({opt.inputs[i], opt.inputs[i + 1], {}, 0});
    if (!opt.manifest.empty()) {
        const std::string base = opt.manifest == "-" ? std::string() : std::filesystem::path(opt.manifest).parent_path().string();
        for (auto& e : eval::parse_manifest(io::read_all(opt.manifest), io::display_name(opt.manifest), base)) pairs.push_back(e);
    }
    if (pairs.empty()) throw UsageError("nothing to evaluate: give PRED GT pairs or --manifest FILE");
    std::size_t stdin_uses = opt.manifest == "-";
    for (const auto& p : pairs) stdin_uses += (p.pred == "-") + (p.gt == "-");
    if (stdin_uses > 1) throw UsageError("'-' (stdin) may stand for one input only");

    // Names default to the GT file's stem; where two maps would share one, the path is used.
    std::multiset<std::string> stems;
    for (const auto& p : pairs) stems.insert(display_stem(p.gt));

    eval::EvalOptions eo;
    eo.edge_mode = *mode;
    if (!std::isfinite(opt.radius)) throw UsageError("--radius must be a finite number of pixels");
    if (opt.radius > 0) eo.radius = opt.radius;
    for (const auto& p : pairs) {
        const Sam pred = io::read_graphml(p.pred);
        io::require_finite_positions(pred, io::display_name(p.pred));
        const Sam gt = io::read_graphml(p.gt);
        io::require_finite_positions(gt, io::display_name(p.gt));
        const auto e = eval::evaluate(pred, gt, eo);
        std::string name = p.name;
        if (name.empty()) name = stems.count(display_stem(p.gt)) > 1 ? io::display_name(p.gt) : display_stem(p.gt);
        for (const auto& note : e.notes) cli::log(0, name + ": " + note);
        eval::add_map(report, name, p.pred, p.gt, e);
    }
    eval::check_thresholds(report);
    std::cout << (opt.json ? eval::to_json(report) : eval::format_table(report)) << std::flush;
    if (!report.failures.empty()) {
        for (const auto& f : report.failures) std::cerr << "sam-eval: threshold missed: " << f << '\n';
        return cli::exit_threshold;
    }
    return cli::exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Scores predicted Scene Action Maps against annotated ones: tasks (A) nodes (changepoints,\n"
                 "Hungarian matching within a radius), (B) edges, (C) edges with behaviour; precision, recall\n"
                 "and F1, counts summed over all maps (micro average).\n"
                 "Exit codes: 0 ok, 1 runtime/data error, 2 usage error, 3 a --min-* threshold was missed.",
                 "sam-eval"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    Options opt;
    app.add_option("pairs", opt.inputs, "PRED GT [PRED GT ...]: GraphML files ('-' = stdin, once)");
    app.add_option("--manifest", opt.manifest, "File listing pairs, one 'PRED,GT[,NAME]' a line ('-' = stdin)");
    app.add_option("--edges", opt.edges,
                   "paper: edges compared by node id (edges predicted on the annotated nodes); end-to-end: "
                   "edges carried through the node matching")
        ->check(CLI::IsMember({"paper", "end-to-end"}))
        ->capture_default_str();
    app.add_option("--radius", opt.radius, "Matching radius in px (default: 50 satellite, 20 otherwise)")
        ->check(CLI::PositiveNumber);
    app.add_flag("--json", opt.json, "JSON report instead of the table");
    app.add_option("--min-precision", opt.min_precision, "Gate, e.g. A=0.8,B=0.7: exit 3 when a total precision is lower");
    app.add_option("--min-recall", opt.min_recall, "Gate, e.g. A=0.9: exit 3 when a total recall is lower");
    app.add_option("--min-f1", opt.min_f1, "Gate on F1, e.g. C=0.5: exit 3 when a total F1 is lower");
    sam::cli::examples::add_footers(app);  // docs/man/sam-eval.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        sam::cli::set_log_options(common, "sam-eval");
        return run(opt);
    });
}
