// `sam-train-export edge`: trains the multi-scale phi_edge of a map type (one network per crop
// scale, SupCon pre-training then the assignment loss) and writes its model file.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sam/edges/train.hpp"
#include "provenance.hpp"

namespace sam::train_export {

class EdgeCommand {
public:
    void setup(CLI::App& app);
    int run();

private:
    std::string m_type = "sketch";
    std::vector<std::string> m_data, m_val, m_val_names, m_exclude;
    std::string m_output;
    bool m_overwrite = false;
    bool m_no_supcon = false;
    std::vector<int> m_windows;
    std::vector<double> m_min_distance;
    int m_input_size = 64;
    int m_k = 10;
    std::string m_encoding = "stacked";
    double m_width = 0.35;
    double m_budget_s = 600;
    std::vector<double> m_spurious;  // MIN,MAX px; empty = the defaults
    int m_threads = 1;  // cli::add_threads_option sets the default
    double m_threshold = 0.5;
    edges::EdgeTrainOptions m_train;
    ProvenanceOptions m_provenance;
};

}  // namespace sam::train_export
