// Map pages through GDAL: the pages of a multi-page TIFF and of a PDF (rasterised by GDAL's PDF
// driver, which Debian's libgdal builds with poppler), and a GeoTIFF's georeferencing. Every
// other image, and a TIFF's first page, is decoded by sam/io/image.hpp with its checks; every
// page is bounded by the same pixel limit (io::max_image_pixels), checked before its pixels are
// read or rendered. GDAL's drivers are registered on the first call, not at start-up.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"

namespace sam::osm {

inline constexpr double default_pdf_dpi = 150;

struct PageOptions {
    int page = 1;                   // 1-based
    double dpi = default_pdf_dpi;   // PDF rasterisation; other formats have their own pixels
};

// A raster's georeferencing as the SAM keeps it (graph attributes crs and geotransform).
struct PageGeoref {
    std::string crs;                       // "EPSG:code" where that is the same CRS, else WKT
    std::array<double, 6> geotransform{};  // GDAL order, pixel corners
};

struct MapPage {
    cv::Mat image;                      // 8-bit BGR, as io::read_image gives it
    std::optional<PageGeoref> georef;   // a GeoTIFF's (geotransform and CRS both present)
    int pages = 1;                      // the file's page count
    double dpi = 0;                     // a PDF page: the resolution it was rasterised at; else 0
};

// The pages of a map file: a PDF's or a TIFF's page count, 1 for any other image. Reads only
// headers. IoError (missing), FormatError (a PDF or TIFF GDAL cannot open).
int count_pages(const std::string& path);

// One page of a map file as a map image ("-" = stdin). FormatError when the page does not
// exist ("has 3 pages"), is over the pixel limit, or cannot be decoded; UsageError for page < 1
// or a dpi outside 10-1200.
MapPage read_map_page(const std::string& path, const PageOptions& options = {});

// The SAM takes the map's georeferencing: graph attributes crs and geotransform, and each
// node's geo_x/geo_y = geotransform(x + 0.5, y + 0.5) (x, y: the node's pixel centre), as
// sam-synth --georef and sam-annotate osm write them; sam-annotate export-geo reads them.
void set_georeference(Sam& sam, const PageGeoref& ref);

}  // namespace sam::osm
