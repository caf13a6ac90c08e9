// Georeferenced images and coordinate frames (GDAL/OGR). GDAL stays out of this header.
//
// Pixel convention (the SAM's): node (x, y) = (column, row) of a pixel centre, y down; the
// GDAL geotransform maps the pixel corner, so CRS = GT(x + 0.5, y + 0.5).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "sam/graph/sam.hpp"

namespace sam::osm {

// Where an image lies on the Earth.
struct GeoReference {
    int width = 0;
    int height = 0;
    std::array<double, 6> geotransform{};  // GDAL order: x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow
    std::string crs;                       // "EPSG:<code>" when the CRS has one, else WKT
};

struct GeoReferenceOptions {
    std::string world_file;  // explicit world file (.wld/.tfw/.pgw...): 6 lines A D B E C F
    std::string crs;         // CRS for images without one (world files): EPSG:n, WKT, PROJ
};

// Reads the size, geotransform and CRS of a raster GDAL can open (GeoTIFF, or PNG/JPEG with a
// world file beside it). options.crs overrides / supplies the CRS; options.world_file the
// geotransform. Throws IoError when the image cannot be opened, Error naming the file when it
// has no geotransform ("missing georeferencing") or no CRS, and Error when a CRS is unknown.
GeoReference read_georeference(const std::string& image, const GeoReferenceOptions& options = {});

// The georeference a SAM carries (graph crs + geotransform + image size). Throws Error when
// the graph is not georeferenced. A sam-synth satellite SAM is in its world's local metre
// frame (a LOCAL_CS) and records where that frame lies in UTM (graph utm_epsg, utm_origin =
// "easting0 northing0", docs/synth.md): its georeference is then that UTM zone, with the
// geotransform shifted by the origin, and *node_offset (when given) is set to the origin, which
// node geo_x/geo_y (world metres) need adding to be in the returned CRS ({0, 0} otherwise).
// A local CRS without such an origin is an Error: such a SAM is not georeferenced.
GeoReference georeference_of(const Sam& sam, std::array<double, 2>* node_offset = nullptr);

// Normalises a CRS given as EPSG:n, WKT or PROJ text to "EPSG:n" (when it has an EPSG code)
// or WKT. Throws Error("unknown CRS ...") when GDAL does not know it.
std::string normalise_crs(const std::string& crs);

// Transforms between WGS84 longitude/latitude, the image CRS, pixels, and a local metric
// frame (azimuthal equidistant, metres, centred on the image centre; distances and angles
// within a few km of the centre are true to better than 0.1%).
class GeoFrame {
public:
    // Throws Error when the CRS cannot be transformed to/from WGS84 (unknown or local CRS) or
    // the geotransform is singular.
    explicit GeoFrame(const GeoReference& ref);
    ~GeoFrame();
    GeoFrame(const GeoFrame&) = delete;
    GeoFrame& operator=(const GeoFrame&) = delete;

    const GeoReference& reference() const { return m_ref; }

    // Each returns false when the point cannot be transformed (outside the CRS's domain).
    bool lonlat_to_crs(double lon, double lat, double& x, double& y) const;
    bool crs_to_lonlat(double x, double y, double& lon, double& lat) const;
    bool lonlat_to_metric(double lon, double lat, double& mx, double& my) const;
    bool metric_to_lonlat(double mx, double my, double& lon, double& lat) const;
    void crs_to_pixel(double x, double y, double& px, double& py) const;
    void pixel_to_crs(double px, double py, double& x, double& y) const;
    // Compositions of the above.
    bool lonlat_to_pixel(double lon, double lat, double& px, double& py) const;
    bool pixel_to_lonlat(double px, double py, double& lon, double& lat) const;
    bool metric_to_pixel(double mx, double my, double& px, double& py) const;

    // Ground size of a pixel at the image centre, in metres (mean of the two axes).
    double metres_per_pixel() const { return m_mpp; }

private:
    struct Impl;
    GeoReference m_ref;
    std::array<double, 6> m_inverse{};
    double m_mpp = 0.0;
    std::unique_ptr<Impl> m_impl;
};

// Writes a small single-band GeoTIFF (value 0) of the given georeference; for tests and demos.
void write_blank_geotiff(const std::string& path, const GeoReference& ref);

}  // namespace sam::osm
