// Reports over many map pairs: micro-averaged totals, regression gates, a human-readable table
// and the JSON document of sam-eval --json (schema: docs/tools.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sam/eval/evaluate.hpp"

namespace sam::eval {

// Minimum values per task; an empty optional = no gate for that task.
struct Gate {
    std::optional<double> a, b, c;
    bool empty() const { return !a && !b && !c; }
};

struct Thresholds {
    Gate precision, recall, f1;
    bool empty() const { return precision.empty() && recall.empty() && f1.empty(); }
};

// Parses "A=0.8,B=0.7" (tasks A, B, C in either case; values in [0, 1]; a task at most once).
// Throws sam::UsageError naming option and the fault.
Gate parse_gate(const std::string& spec, const std::string& option);

// One line per gate the totals miss, e.g. "(A) nodes precision 0.750 < 0.800"; empty when all
// pass. A value passes when it is at least the threshold.
std::vector<std::string> missed_thresholds(const TaskCounts& total, const Thresholds& thresholds);

struct MapReport {
    std::string name;  // shown in the table
    std::string pred;  // input paths as given
    std::string gt;
    double radius = 0.0;
    std::string map_type;
    TaskCounts counts;
    std::vector<std::string> notes;
};

struct Report {
    EdgeMode edge_mode = EdgeMode::end_to_end;
    std::vector<MapReport> maps;
    TaskCounts total;                   // sum over maps (micro average)
    Thresholds thresholds;
    std::vector<std::string> failures;  // missed_thresholds(total, thresholds)
};

// One line of a manifest: a predicted and an annotated SAM, and an optional display name.
struct ManifestEntry {
    std::string pred;
    std::string gt;
    std::string name;  // "" = derive from gt
    long line = 0;     // in the manifest, for messages
};

// Parses a manifest (format: docs/tools.md): one pair a line, "PRED,GT[,NAME]" (fields
// trimmed) or, in a line without commas, "PRED GT [NAME]" separated by blanks; blank lines and
// lines starting with '#' are skipped, and so is a first line "pred,gt..." (a CSV header).
// Relative paths are taken relative to base_dir (when not empty). Throws FormatError naming
// the manifest and the line.
std::vector<ManifestEntry> parse_manifest(const std::string& text, const std::string& name, const std::string& base_dir);

// Adds one evaluated map to the report (and to its total).
void add_map(Report& report, std::string name, std::string pred, std::string gt, const MapEvaluation& evaluation);
// Fills report.failures from the totals and report.thresholds.
void check_thresholds(Report& report);

// Fixed-width table: one row per map, then the total; tp / predicted / annotated, precision,
// recall and F1 of each task.
std::string format_table(const Report& report);
// The JSON document (pretty-printed, ends in a newline). Every ratio is finite.
std::string to_json(const Report& report);

}  // namespace sam::eval
