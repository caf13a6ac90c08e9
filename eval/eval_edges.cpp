// (B)/(C) of an edge model on annotated maps with the paper's protocol (edges predicted on the
// annotated nodes), for several thresholds and for each scale alone and all merged. Prints one
// JSON line per (threshold, scales) setting.
//   eval_edges --model M --maps DIR --names A B [--thresholds 0.5,0.3]
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sam/edges/phi_edge.hpp"
#include "sam/edges/train.hpp"
#include "sam/nn/runtime.hpp"

extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

int main(int argc, char** argv) {
    CLI::App app{"(B)/(C) of an edge model on annotated maps", "eval_edges"};
    std::string model_path, map_dir, type = "sketch";
    std::vector<std::string> names;
    std::vector<double> thresholds = {0.5};
    int threads = 1;
    bool per_map = false;
    app.add_option("--model", model_path)->required();
    app.add_option("--maps", map_dir)->required();
    app.add_option("--type", type)->capture_default_str();
    app.add_option("--names", names, "Maps to evaluate (default: all)");
    app.add_option("--thresholds", thresholds)->delimiter(',');
    app.add_option("--threads", threads)->capture_default_str();
    app.add_flag("--per-map", per_map);
    CLI11_PARSE(app, argc, argv);
    sam::nn::set_threads(threads);
    auto maps = sam::edges::load_edge_maps(map_dir, type);
    if (!names.empty()) maps = sam::edges::select_edge_maps(maps, names, true);
    auto model = sam::edges::load_edge_model(model_path);
    std::vector<std::vector<int>> settings;
    for (std::size_t s = 0; s < model.model->size() && model.model->size() > 1; ++s) settings.push_back({static_cast<int>(s)});
    settings.push_back({});
    for (double t : thresholds) {
        for (const auto& sc : settings) {
            sam::edges::PredictOptions po;
            po.threshold = t;
            po.only_scales = sc;
            auto v = sam::edges::validate_edge_model(model, maps, po);
            nlohmann::json out = {{"threshold", t},
                                  {"scales", sc.empty() ? nlohmann::json("all") : nlohmann::json(sc)},
                                  {"B", {{"P", v.edges.precision()}, {"R", v.edges.recall()}, {"tp", v.edges.tp},
                                         {"pred", v.edges.predicted}, {"gt", v.edges.annotated}}},
                                  {"C", {{"P", v.behaviours.precision()}, {"R", v.behaviours.recall()}, {"tp", v.behaviours.tp}}},
                                  {"seconds", v.seconds}};
            if (per_map)
                for (const auto& [n, c] : v.per_map)
                    out["maps"][n] = {c.edges.precision(), c.edges.recall(), c.behaviours.precision(), c.behaviours.recall()};
            std::cout << out.dump() << std::endl;
        }
    }
    return 0;
}
