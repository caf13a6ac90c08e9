#include "map_page.hpp"

#include <cctype>

#include <nlohmann/json.hpp>

#include "sam/cli/runner.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/osm/raster.hpp"

namespace sam::annotate {

void MapPageOptions::add(CLI::App& app, const std::string& with) {
    // "With --serve: page of ..." or "Page of ...".
    auto help = [&](std::string text) {
        if (!with.empty()) text[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
        return with + text;
    };
    app.add_option("--page", page, help("Page of a PDF or multi-page TIFF map (default: the page the SAM records, as sam-read writes it, else 1)"))
        ->check(CLI::PositiveNumber);
    app.add_option("--dpi", dpi, help("Rasterise a PDF map at this resolution (default: the SAM's, else " +
                                      std::to_string(static_cast<int>(osm::default_pdf_dpi)) + ")"))
        ->check(CLI::Range(10.0, 1200.0));
}

cv::Mat read_map_page_for(const std::string& map, const Sam* sam, const MapPageOptions& options) {
    osm::PageOptions po;
    int page = options.page;
    double dpi = options.dpi;
    if (sam && (page <= 0 || dpi <= 0) && !sam->props().provenance.parameters.empty()) {
        // sam-read's parameters: a JSON object; anything else records no page.
        const auto j = nlohmann::json::parse(sam->props().provenance.parameters, nullptr, false);
        if (j.is_object()) {
            if (page <= 0 && j.contains("page") && j["page"].is_number_integer() && j["page"].get<int>() >= 1)
                page = j["page"].get<int>();
            if (dpi <= 0 && j.contains("dpi") && j["dpi"].is_number() && j["dpi"].get<double>() > 0)
                dpi = j["dpi"].get<double>();
        }
    }
    if (page > 0) po.page = page;
    if (dpi > 0) po.dpi = dpi;
    osm::MapPage p = osm::read_map_page(map, po);
    if (p.pages > 1 || p.dpi > 0) {
        std::string what = io::display_name(map) + ": page " + std::to_string(po.page) + " of " + std::to_string(p.pages);
        if (p.dpi > 0) what += " at " + io::format_double(p.dpi) + " dpi";
        cli::log(1, what);
    }
    return std::move(p.image);
}

}  // namespace sam::annotate
