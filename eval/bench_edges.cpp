// Benchmark of the edge stage (phi_edge at every scale + Sinkhorn + merge + post-processing) on
// a 1000 x 400 sketch: the map is scaled to fit and padded with white, its annotated nodes
// moved with it, and the stage timed over several runs (median). Prints one JSON line.
//   bench_edges --model models/sketch-edge.model --map M.jpeg --graph M_graph.json [--runs 5]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/edges/phi_edge.hpp"
#include "sam/edges/train.hpp"
#include "sam/eval/evaluate.hpp"
#include "sam/nn/runtime.hpp"

extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

int main(int argc, char** argv) {
    CLI::App app{"Edge-stage benchmark on a 1000 x 400 map", "bench_edges"};
    std::string model_path, map_dir, name;
    int runs = 5, threads = 2, width = 1000, height = 400;
    app.add_option("--model", model_path, "Edge model")->required();
    app.add_option("--maps", map_dir, "Annotated maps (directory or manifest)")->required();
    app.add_option("--name", name, "Map name in --maps")->required();
    app.add_option("--runs", runs, "Timed runs")->capture_default_str();
    app.add_option("--threads", threads, "LibTorch threads")->capture_default_str();
    app.add_option("--width", width)->capture_default_str();
    app.add_option("--height", height)->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    sam::nn::set_threads(threads);
    auto maps = sam::edges::select_edge_maps(sam::edges::load_edge_maps(map_dir, "sketch"), {name}, true);
    auto& m = maps.front();
    const double f = std::min(static_cast<double>(width) / m.image.cols, static_cast<double>(height) / m.image.rows);
    cv::Mat scaled, canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::resize(m.image, scaled, cv::Size(), f, f, f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    scaled.copyTo(canvas(cv::Rect(0, 0, std::min(width, scaled.cols), std::min(height, scaled.rows))));
    sam::Sam gt = m.gt;
    for (auto v : gt.nodes()) {
        gt.node(v).x *= f;
        gt.node(v).y *= f;
    }
    auto model = sam::edges::load_edge_model(model_path);
    // Wall time and process CPU time: on a shared machine the wall time measures the load as
    // much as the code; CPU time is what an idle machine would take on one core.
    std::vector<double> times, cpu;
    sam::Sam pred;
    sam::edges::PredictStats st;
    for (int r = 0; r < runs + 1; ++r) {
        pred = gt;
        sam::clear_edges(pred);
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        st = sam::edges::predict_edges(model, canvas, pred);
        const double c = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r > 0) {  // the first run warms LibTorch up
            times.push_back(s);
            cpu.push_back(c);
        }
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu.begin(), cpu.end());
    sam::eval::EvalOptions eo;
    eo.edge_mode = sam::eval::EdgeMode::paper;
    const auto ev = sam::eval::evaluate(pred, gt, eo);
    nlohmann::json out = {{"map", name},
                          {"size", {width, height}},
                          {"scale", f},
                          {"nodes", gt.num_nodes()},
                          {"threads", threads},
                          {"runs", runs},
                          {"median_s", times[times.size() / 2]},
                          {"min_s", times.front()},
                          {"max_s", times.back()},
                          {"median_cpu_s", cpu[cpu.size() / 2]},
                          {"per_scale_candidates", st.per_scale_candidates},
                          {"per_scale_kept", st.per_scale_kept},
                          {"edges", pred.num_edges()},
                          {"B", {ev.counts.edges.precision(), ev.counts.edges.recall()}},
                          {"C", {ev.counts.behaviours.precision(), ev.counts.behaviours.recall()}}};
    std::cout << out.dump() << "\n";
    return 0;
}
