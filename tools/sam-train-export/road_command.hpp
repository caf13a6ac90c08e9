// `sam-train-export road`: trains phi_road (per-pixel road probability of a satellite map) on
// annotated maps and writes its model file; sam-read --road-model reads a map with it.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "provenance.hpp"
#include "sam/roads/road_train.hpp"

namespace sam::train_export {

class RoadCommand {
public:
    void setup(CLI::App& app);
    int run();

private:
    std::vector<std::string> m_data, m_val, m_exclude;
    std::string m_output;
    bool m_overwrite = false;
    bool m_tune = true;
    roads::RoadTrainOptions m_train;
    ProvenanceOptions m_provenance;
};

}  // namespace sam::train_export
