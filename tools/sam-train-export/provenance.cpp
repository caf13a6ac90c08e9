#include "provenance.hpp"

#include <stdexcept>

#include "sam/error.hpp"

namespace sam::train_export {

void ProvenanceOptions::setup(CLI::App& app) {
    app.add_option("--licence", licence, "Licence of the model, recorded in the card")->capture_default_str();
    app.add_option("--intended-use", intended_use, "Intended use, recorded in the card (default: the model kind's)");
    app.add_option("--limitations", limitations, "Known limitations, recorded in the card (default: a general warning)");
    app.add_option("--date", date, "Date for the card, YYYY-MM-DD (default: SOURCE_DATE_EPOCH's UTC day, else none)");
}

std::string ProvenanceOptions::resolve_date() const {
    try {
        return io::model_card_date(date);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--date: ") + e.what());
    }
}

io::ModelProvenance ProvenanceOptions::make(const std::string& default_use, nlohmann::json training_data) const {
    io::ModelProvenance p;
    p.licence = licence;
    p.intended_use = intended_use.empty() ? default_use : intended_use;
    p.limitations = limitations.empty() ? std::string(default_limitations) : limitations;
    p.date = resolve_date();
    p.training_data = std::move(training_data);
    return p;
}

namespace {
std::string join(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
}
}  // namespace

nlohmann::json map_training_data(const std::string& map_type, const std::vector<std::string>& sources,
                                 const std::vector<std::string>& excluded, const std::vector<std::string>& maps,
                                 const std::vector<std::string>& validation_sources,
                                 const std::vector<std::string>& validation_maps) {
    std::string d = std::to_string(maps.size()) + " annotated " + map_type + " maps from " + join(sources);
    if (!excluded.empty()) d += " without " + join(excluded);
    if (!validation_maps.empty()) d += "; validated on " + std::to_string(validation_maps.size()) + " other maps";
    nlohmann::json j = {{"description", d}, {"sources", sources}, {"maps", maps}, {"validation", validation_maps}};
    if (!excluded.empty()) j["excluded"] = excluded;
    if (!validation_sources.empty()) j["validation_sources"] = validation_sources;
    return j;
}

}  // namespace sam::train_export
