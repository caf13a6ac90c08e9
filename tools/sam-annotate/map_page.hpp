// The map under a SAM, as sam-read saw it: a PDF page rasterised at the SAM's resolution, a TIFF's
// page (sam/osm/raster.hpp). Shared by draw and edit --serve.
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"

namespace sam::annotate {

struct MapPageOptions {
    int page = 0;      // 0 = the SAM's (sam-read records page and dpi), else 1
    double dpi = 0.0;  // 0 = the SAM's, else osm::default_pdf_dpi
    // --page and --dpi; `with` opens their help ("With --serve: ").
    void add(CLI::App& app, const std::string& with = {});
};

// The page of `map` (a path, '-' = stdin) that `sam` was read from: --page / --dpi where given,
// else what the SAM's provenance records (sam-read writes "page" for files of several pages and
// "dpi" for a PDF), else page 1 at the default resolution. Errors as osm::read_map_page.
cv::Mat read_map_page_for(const std::string& map, const Sam* sam, const MapPageOptions& options);

}  // namespace sam::annotate
