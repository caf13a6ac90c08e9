// The card fields that say what a trained model is for and where it came from (issue 13):
// --licence, --intended-use, --limitations and --date, the same in node, edge and gln.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sam/io/model_card.hpp"

namespace sam::train_export {

struct ProvenanceOptions {
    std::string licence = "unspecified";
    std::string intended_use;  // empty: the model kind's default (make())
    std::string limitations;   // empty: default_limitations
    std::string date;          // empty: SOURCE_DATE_EPOCH, else none (io::model_card_date)

    void setup(CLI::App& app);
    // The date the card will carry; a malformed --date or SOURCE_DATE_EPOCH is a usage error.
    // Call before training, so that a bad date fails at once.
    std::string resolve_date() const;
    io::ModelProvenance make(const std::string& default_use, nlohmann::json training_data) const;
};

inline constexpr const char* default_limitations =
    "Validated only on the maps or worlds its card names; other map styles, scales, sensors and real robots "
    "are untested; no safety assessment for driving a robot.";

// "N maps from A, B (without X, Y)" with the sources, map names and validation maps, for the card's
// training_data.
nlohmann::json map_training_data(const std::string& map_type, const std::vector<std::string>& sources,
                                 const std::vector<std::string>& excluded, const std::vector<std::string>& maps,
                                 const std::vector<std::string>& validation_sources,
                                 const std::vector<std::string>& validation_maps);

}  // namespace sam::train_export
