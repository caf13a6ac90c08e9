// `sam-train-export gln`: trains the Graph Localisation Network of the SAM Localisation System
// on trajectories the simulator drives through generated training worlds, and writes its
// model file (torch-free weights that sam-nav reads).
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "sam/sim/collect.hpp"
#include "sam/train/gln_trainer.hpp"
#include "provenance.hpp"

namespace sam::train_export {

class GlnCommand {
public:
    void setup(CLI::App& app);
    int run();

private:
    std::string m_variant = "sls";
    std::uint64_t m_seed0 = 0;
    int m_worlds = 40;
    std::uint64_t m_val_seed0 = 100000;
    int m_val_worlds = 6;
    std::string m_output;
    bool m_overwrite = false;
    sim::CollectOptions m_collect;
    train::GlnTrainOptions m_train;
    ProvenanceOptions m_provenance;
};

}  // namespace sam::train_export
