#include "sam/eval/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"

namespace sam::eval {

namespace {

struct TaskView {
    const char* key;    // "A"
    const char* title;  // "(A) nodes"
    const Counts& counts;
};

std::vector<TaskView> tasks(const TaskCounts& c) {
    return {{"A", "(A) nodes", c.nodes}, {"B", "(B) edges", c.edges}, {"C", "(C) edges + behaviour", c.behaviours}};
}

std::string fixed(double v, int decimals = 3) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string trim(std::string s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace

Gate parse_gate(const std::string& spec, const std::string& option) {
    Gate g;
    std::stringstream in(spec);
    std::string item;
    bool any = false;
    while (std::getline(in, item, ',')) {
        item = trim(item);
        const auto eq = item.find('=');
        if (eq == std::string::npos)
            throw UsageError(option + ": '" + item + "' is not TASK=VALUE (e.g. A=0.8,B=0.7)");
        const std::string task = trim(item.substr(0, eq));
        const std::string value = trim(item.substr(eq + 1));
        std::optional<double>* slot = nullptr;
        if (task == "A" || task == "a") slot = &g.a;
        if (task == "B" || task == "b") slot = &g.b;
        if (task == "C" || task == "c") slot = &g.c;
        if (!slot) throw UsageError(option + ": unknown task '" + task + "' (tasks are A, B, C)");
        if (*slot) throw UsageError(option + ": task " + task + " given twice");
        double v = 0.0;
        std::size_t used = 0;
        try {
            v = std::stod(value, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != value.size() || !std::isfinite(v) || v < 0.0 || v > 1.0)
            throw UsageError(option + ": '" + value + "' for task " + task + " is not a number in [0, 1]");
        *slot = v;
        any = true;
    }
    if (!any) throw UsageError(option + ": empty threshold list");
    return g;
}

std::vector<std::string> missed_thresholds(const TaskCounts& total, const Thresholds& thresholds) {
    std::vector<std::string> out;
    // Ratios of small counts (4/5) equal their decimal threshold (0.8) only up to rounding.
    constexpr double slack = 1e-12;
    auto check = [&](const Gate& gate, const char* what, double (Counts::*metric)() const) {
        for (const auto& t : tasks(total)) {
            const std::optional<double>& min = t.key[0] == 'A' ? gate.a : t.key[0] == 'B' ? gate.b : gate.c;
            if (!min) continue;
            const double v = (t.counts.*metric)();
            if (v + slack < *min)
                out.push_back(std::string(t.title) + " " + what + " " + fixed(v) + " < " + fixed(*min) + " (" +
                              std::to_string(t.counts.tp) + " tp, " + std::to_string(t.counts.predicted) + " predicted, " +
                              std::to_string(t.counts.annotated) + " annotated)");
        }
    };
    check(thresholds.precision, "precision", &Counts::precision);
    check(thresholds.recall, "recall", &Counts::recall);
    check(thresholds.f1, "F1", &Counts::f1);
    return out;
}

std::vector<ManifestEntry> parse_manifest(const std::string& text, const std::string& name, const std::string& base_dir) {
    std::vector<ManifestEntry> out;
    std::stringstream in(text);
    std::string line;
    long number = 0;
    bool first = true;
    auto resolve = [&](const std::string& p) {
        if (p == "-" || base_dir.empty() || std::filesystem::path(p).is_absolute()) return p;
        return (std::filesystem::path(base_dir) / p).string();
    };
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::string t = trim(line);
        if (t.empty() || t[0] == '#') continue;
        std::vector<std::string> fields;
        if (t.find(',') != std::string::npos) {
            std::stringstream f(t);
            std::string field;
            while (std::getline(f, field, ',')) fields.push_back(trim(field));
            if (t.back() == ',') fields.emplace_back();
        } else {
            std::stringstream f(t);
            std::string field;
            while (f >> field) fields.push_back(field);
        }
        const bool was_first = first;
        first = false;
        if (was_first && fields.size() >= 2) {
            std::string a = fields[0], b = fields[1];
            for (auto* s : {&a, &b}) std::transform(s->begin(), s->end(), s->begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            if (a == "pred" && b == "gt") continue;
        }
        if (fields.size() < 2 || fields.size() > 3)
            throw FormatError(name, number, "expected PRED,GT[,NAME] or PRED GT [NAME], found " + std::to_string(fields.size()) + " field(s)");
        for (std::size_t i = 0; i < 2; ++i)
            if (fields[i].empty()) throw FormatError(name, number, i == 0 ? "empty PRED path" : "empty GT path");
        out.push_back({resolve(fields[0]), resolve(fields[1]), fields.size() == 3 ? fields[2] : std::string(), number});
    }
    if (out.empty()) throw FormatError(name, 0, "the manifest lists no pairs");
    return out;
}

void add_map(Report& report, std::string name, std::string pred, std::string gt, const MapEvaluation& evaluation) {
    MapReport m;
    m.name = std::move(name);
    m.pred = std::move(pred);
    m.gt = std::move(gt);
    m.radius = evaluation.radius;
    m.map_type = evaluation.map_type;
    m.counts = evaluation.counts;
    m.notes = evaluation.notes;
    report.total += m.counts;
    report.maps.push_back(std::move(m));
}

void check_thresholds(Report& report) { report.failures = missed_thresholds(report.total, report.thresholds); }

std::string format_table(const Report& report) {
    std::size_t name_w = 5;
    for (const auto& m : report.maps) name_w = std::max(name_w, m.name.size());
    const std::string total_name = "TOTAL (" + std::to_string(report.maps.size()) + (report.maps.size() == 1 ? " map)" : " maps)");
    name_w = std::max(name_w, total_name.size());

    std::ostringstream out;
    auto pad_right = [](const std::string& s, std::size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
    auto pad_left = [](const std::string& s, std::size_t w) { return std::string(w > s.size() ? w - s.size() : 0, ' ') + s; };
    constexpr std::size_t task_w = 33;  // "  tp  pred   ann      P      R     F1" per task
    auto task_cells = [&](const Counts& c) {
        return pad_left(std::to_string(c.tp), 6) + pad_left(std::to_string(c.predicted), 6) + pad_left(std::to_string(c.annotated), 6) +
               pad_left(fixed(c.precision()), 7) + pad_left(fixed(c.recall()), 7) + pad_left(fixed(c.f1()), 7);
    };

    out << "edges: " << to_string(report.edge_mode) << "; a node pair matches when closer than the radius\n";
    std::string titles = pad_right("", name_w) + pad_left("", 8);
    for (const auto& t : tasks(report.total)) titles += "   " + pad_right(t.title, task_w + 3);
    out << trim(titles).insert(0, titles.find_first_not_of(' '), ' ') << "\n" << pad_right("map", name_w) << pad_left("radius", 8);
    for (std::size_t i = 0; i < 3; ++i) out << "   " << pad_left("tp", 3) << pad_left("pred", 6) << pad_left("ann", 6) << pad_left("P", 7) << pad_left("R", 7) << pad_left("F1", 7);
    out << "\n";
    for (const auto& m : report.maps) {
        out << pad_right(m.name, name_w) << pad_left(fixed(m.radius, 1), 8);
        for (const auto& t : tasks(m.counts)) out << task_cells(t.counts);
        out << "\n";
    }
    out << pad_right(total_name, name_w) << pad_left("", 8);
    for (const auto& t : tasks(report.total)) out << task_cells(t.counts);
    out << "\n";
    const Counts& d = report.total.destinations;
    out << "destinations matched: " << d.tp << " of " << d.predicted << " predicted, " << d.annotated << " annotated\n";
    return out.str();
}

namespace {

nlohmann::ordered_json counts_json(const Counts& c) {
    const double p = c.precision(), r = c.recall(), f = c.f1();
    if (!std::isfinite(p) || !std::isfinite(r) || !std::isfinite(f)) throw std::logic_error("non-finite ratio in report");
    return {{"tp", c.tp}, {"predicted", c.predicted}, {"annotated", c.annotated}, {"precision", p}, {"recall", r}, {"f1", f}};
}

nlohmann::ordered_json task_counts_json(const TaskCounts& c) {
    return {{"A", counts_json(c.nodes)}, {"B", counts_json(c.edges)}, {"C", counts_json(c.behaviours)},
            {"destinations", counts_json(c.destinations)}};
}

nlohmann::ordered_json gate_json(const Gate& g) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    if (g.a) j["A"] = *g.a;
    if (g.b) j["B"] = *g.b;
    if (g.c) j["C"] = *g.c;
    return j;
}

}  // namespace

std::string to_json(const Report& report) {
    nlohmann::ordered_json maps = nlohmann::ordered_json::array();
    for (const auto& m : report.maps) {
        nlohmann::ordered_json j = {{"name", m.name}, {"pred", m.pred}, {"gt", m.gt}, {"map_type", m.map_type}, {"radius", m.radius}};
        j.update(task_counts_json(m.counts));
        j["notes"] = m.notes;
        maps.push_back(std::move(j));
    }
    nlohmann::ordered_json doc = {{"edge_mode", to_string(report.edge_mode)}, {"maps", maps}, {"total", task_counts_json(report.total)}};
    doc["thresholds"] = {{"min_precision", gate_json(report.thresholds.precision)},
                         {"min_recall", gate_json(report.thresholds.recall)},
                         {"min_f1", gate_json(report.thresholds.f1)},
                         {"passed", report.failures.empty()},
                         {"failures", report.failures}};
    return doc.dump(2) + "\n";
}

}  // namespace sam::eval
