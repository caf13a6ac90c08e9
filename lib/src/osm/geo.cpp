#include "sam/osm/geo.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "sam/error.hpp"
#include "sam/io/image.hpp"

namespace sam::osm {
namespace {

void init_gdal() {
    static std::once_flag once;
    std::call_once(once, [] {
        GDALAllRegister();
        // GDAL would print its own messages to stderr; ours name the file instead.
        CPLSetErrorHandler(CPLQuietErrorHandler);
    });
}

std::string last_gdal_error() {
    const char* m = CPLGetLastErrorMsg();
    return (m && *m) ? std::string(m) : std::string("unknown GDAL error");
}

// A spatial reference in longitude-first (x = lon / easting) order whatever its definition
// says: GDAL 3 would otherwise use lat/lon for EPSG:4326.
std::unique_ptr<OGRSpatialReference> make_srs(const std::string& text) {
    auto srs = std::make_unique<OGRSpatialReference>();
    if (srs->SetFromUserInput(text.c_str()) != OGRERR_NONE) {
        std::string shown = text.size() > 80 ? text.substr(0, 80) + "..." : text;
        throw Error("unknown CRS '" + shown + "'");
    }
    srs->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    return srs;
}

std::string label_of(const OGRSpatialReference& srs) {
    OGRSpatialReference copy(srs);
    // AutoIdentifyEPSG fills in the code for common CRSs (UTM, WGS84) described by WKT only.
    copy.AutoIdentifyEPSG();
    const char* name = copy.GetAuthorityName(nullptr);
    const char* code = copy.GetAuthorityCode(nullptr);
    if (name && code && std::string(name) == "EPSG") {
        // Only use the code when it really means the same CRS.
        OGRSpatialReference check;
        const char* same_opts[] = {"IGNORE_DATA_AXIS_TO_SRS_AXIS_MAPPING=YES", nullptr};
        if (check.importFromEPSG(std::atoi(code)) == OGRERR_NONE && check.IsSame(&srs, same_opts))
            return std::string("EPSG:") + code;
    }
    char* wkt = nullptr;
    const char* opts[] = {"FORMAT=WKT2_2018", nullptr};
    srs.exportToWkt(&wkt, opts);
    std::string out = wkt ? wkt : "";
    CPLFree(wkt);
    return out;
}

std::array<double, 6> read_world_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw IoError(path + ": cannot open world file");
    std::array<double, 6> w{};
    for (int i = 0; i < 6; ++i) {
        std::string tok;
        if (!(in >> tok)) throw FormatError(path, i + 1, "world file: expected 6 numbers, got " + std::to_string(i));
        try {
            std::size_t used = 0;
            w[static_cast<std::size_t>(i)] = std::stod(tok, &used);
            if (used != tok.size()) throw std::invalid_argument(tok);
        } catch (const std::exception&) {
            throw FormatError(path, i + 1, "world file: '" + tok + "' is not a number");
        }
    }
    // World file: A (x per col), D (y per col), B (x per row), E (y per row), C, F = centre of
    // the top-left pixel. GDAL: corner of the top-left pixel.
    const double A = w[0], D = w[1], B = w[2], E = w[3], C = w[4], F = w[5];
    return {C - 0.5 * A - 0.5 * B, A, B, F - 0.5 * D - 0.5 * E, D, E};
}

}  // namespace

std::string normalise_crs(const std::string& crs) {
    init_gdal();
    return label_of(*make_srs(crs));
}

GeoReference read_georeference(const std::string& image, const GeoReferenceOptions& options) {
    init_gdal();
    if (!std::filesystem::exists(image)) throw IoError(image + ": no such file");
    GeoReference ref;
    std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(image.c_str(), GA_ReadOnly)));
    std::string crs_text;
    bool have_gt = false;
    if (ds) {
        ref.width = ds->GetRasterXSize();
        ref.height = ds->GetRasterYSize();
        double gt[6];
        if (ds->GetGeoTransform(gt) == CE_None) {
            // GDAL reports the identity transform with CE_None for some drivers: not a georeference.
            const bool identity = gt[0] == 0 && gt[1] == 1 && gt[2] == 0 && gt[3] == 0 && gt[4] == 0 && gt[5] == 1;
            if (!identity) {
                std::copy(gt, gt + 6, ref.geotransform.begin());
                have_gt = true;
            }
        }
        if (const OGRSpatialReference* srs = ds->GetSpatialRef(); srs && !srs->IsEmpty()) crs_text = label_of(*srs);
    } else {
        // Not a raster GDAL reads: fall back to OpenCV for the size (world-file case).
        if (options.world_file.empty()) throw IoError(image + ": cannot open as a raster (" + last_gdal_error() + ")");
        const auto size = io::image_size(image);
        ref.width = size.width;
        ref.height = size.height;
    }
    if (!options.world_file.empty()) {
        ref.geotransform = read_world_file(options.world_file);
        have_gt = true;
    }
    if (!have_gt)
        throw Error(image +
                    ": missing georeferencing: the image has no geotransform (give a GeoTIFF, a world file beside "
                    "the image, or --world-file)");
    if (!options.crs.empty()) crs_text = normalise_crs(options.crs);
    if (crs_text.empty())
        throw Error(image + ": missing georeferencing: the image has no CRS (give --crs, e.g. --crs EPSG:32648)");
    if (ref.width <= 0 || ref.height <= 0) throw FormatError(image, 0, "image has no pixels");
    ref.crs = crs_text;
    return ref;
}

GeoReference georeference_of(const Sam& sam, std::array<double, 2>* node_offset) {
    const auto& gp = sam.props();
    if (gp.crs.empty() || !gp.geotransform)
        throw Error("the SAM is not georeferenced (graph attributes crs and geotransform are needed)");
    GeoReference ref;
    ref.crs = gp.crs;
    ref.geotransform = *gp.geotransform;
    ref.width = gp.image_width;
    ref.height = gp.image_height;
    if (node_offset) *node_offset = {0.0, 0.0};
    init_gdal();
    OGRSpatialReference srs;
    if (srs.SetFromUserInput(gp.crs.c_str()) != OGRERR_NONE || !srs.IsLocal()) return ref;  // GeoFrame reports it
    // A local (engineering) frame: georeferenced only through a recorded UTM origin (sam-synth).
    const auto epsg = gp.extra.find("utm_epsg"), origin = gp.extra.find("utm_origin");
    if (epsg == gp.extra.end() || origin == gp.extra.end())
        throw Error("the SAM is not georeferenced: its CRS is a local engineering frame (metres of a generated "
                    "world), which has no place on the Earth (only sam-synth satellite maps record one, in "
                    "utm_epsg and utm_origin)");
    std::istringstream in(origin->second);
    double e0 = 0, n0 = 0;
    std::string rest;
    int code = 0;
    try {
        code = std::stoi(epsg->second);
    } catch (const std::exception&) {
        code = 0;
    }
    if (!(in >> e0 >> n0) || (in >> rest) || !std::isfinite(e0) || !std::isfinite(n0) || code <= 0)
        throw Error("bad graph attributes utm_epsg '" + epsg->second + "' / utm_origin '" + origin->second +
                    "' (expected an EPSG code and \"EASTING NORTHING\")");
    ref.crs = "EPSG:" + std::to_string(code);
    ref.geotransform[0] += e0;
    ref.geotransform[3] += n0;
    if (node_offset) *node_offset = {e0, n0};
    return ref;
}

struct GeoFrame::Impl {
    std::unique_ptr<OGRSpatialReference> wgs84, crs, metric;
    std::unique_ptr<OGRCoordinateTransformation> to_crs, from_crs, to_metric, from_metric;
};

namespace {
std::unique_ptr<OGRCoordinateTransformation> make_ct(const OGRSpatialReference& a, const OGRSpatialReference& b,
                                                     const std::string& what) {
    std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&a, &b));
    if (!ct) throw Error("cannot transform " + what + ": " + last_gdal_error());
    return ct;
}
bool apply(const OGRCoordinateTransformation& ct, double& x, double& y) {
    double z = 0.0;
    int ok = 0;
    if (!const_cast<OGRCoordinateTransformation&>(ct).Transform(1, &x, &y, &z, &ok) || !ok) return false;
    return std::isfinite(x) && std::isfinite(y);
}
}  // namespace

GeoFrame::GeoFrame(const GeoReference& ref) : m_ref(ref), m_impl(std::make_unique<Impl>()) {
    init_gdal();
    if (GDALInvGeoTransform(m_ref.geotransform.data(), m_inverse.data()) == 0)
        throw Error("the geotransform is singular (a pixel has no area)");
    m_impl->wgs84 = make_srs("EPSG:4326");
    m_impl->crs = make_srs(ref.crs);
    m_impl->to_crs = make_ct(*m_impl->wgs84, *m_impl->crs, "WGS84 to the image CRS (is it a local CRS?)");
    m_impl->from_crs = make_ct(*m_impl->crs, *m_impl->wgs84, "the image CRS to WGS84");
    double clon = 0, clat = 0;
    if (!pixel_to_lonlat(0.5 * (ref.width - 1), 0.5 * (ref.height - 1), clon, clat))
        throw Error("the image centre cannot be transformed to longitude/latitude");
    std::ostringstream proj;
    proj.precision(12);
    proj << "+proj=aeqd +lat_0=" << clat << " +lon_0=" << clon << " +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs";
    m_impl->metric = make_srs(proj.str());
    m_impl->to_metric = make_ct(*m_impl->wgs84, *m_impl->metric, "WGS84 to the local metric frame");
    m_impl->from_metric = make_ct(*m_impl->metric, *m_impl->wgs84, "the local metric frame to WGS84");
    // Pixel size: metric distance between neighbouring pixels at the centre.
    const double cx = 0.5 * (ref.width - 1), cy = 0.5 * (ref.height - 1);
    double ax = 0, ay = 0, bx = 0, by = 0, cxm = 0, cym = 0, lon = 0, lat = 0;
    bool ok = pixel_to_lonlat(cx, cy, lon, lat) && lonlat_to_metric(lon, lat, ax, ay);
    ok = ok && pixel_to_lonlat(cx + 1, cy, lon, lat) && lonlat_to_metric(lon, lat, bx, by);
    ok = ok && pixel_to_lonlat(cx, cy + 1, lon, lat) && lonlat_to_metric(lon, lat, cxm, cym);
    if (!ok) throw Error("the image centre cannot be transformed to metres");
    m_mpp = 0.5 * (std::hypot(bx - ax, by - ay) + std::hypot(cxm - ax, cym - ay));
}

GeoFrame::~GeoFrame() = default;

bool GeoFrame::lonlat_to_crs(double lon, double lat, double& x, double& y) const {
    x = lon;
    y = lat;
    return apply(*m_impl->to_crs, x, y);
}
bool GeoFrame::crs_to_lonlat(double x, double y, double& lon, double& lat) const {
    lon = x;
    lat = y;
    return apply(*m_impl->from_crs, lon, lat);
}
bool GeoFrame::lonlat_to_metric(double lon, double lat, double& mx, double& my) const {
    mx = lon;
    my = lat;
    return apply(*m_impl->to_metric, mx, my);
}
bool GeoFrame::metric_to_lonlat(double mx, double my, double& lon, double& lat) const {
    lon = mx;
    lat = my;
    return apply(*m_impl->from_metric, lon, lat);
}
void GeoFrame::crs_to_pixel(double x, double y, double& px, double& py) const {
    const auto& g = m_inverse;
    px = g[0] + g[1] * x + g[2] * y - 0.5;
    py = g[3] + g[4] * x + g[5] * y - 0.5;
}
void GeoFrame::pixel_to_crs(double px, double py, double& x, double& y) const {
    const auto& g = m_ref.geotransform;
    const double u = px + 0.5, v = py + 0.5;
    x = g[0] + g[1] * u + g[2] * v;
    y = g[3] + g[4] * u + g[5] * v;
}
bool GeoFrame::lonlat_to_pixel(double lon, double lat, double& px, double& py) const {
    double x = 0, y = 0;
    if (!lonlat_to_crs(lon, lat, x, y)) return false;
    crs_to_pixel(x, y, px, py);
    return true;
}
bool GeoFrame::pixel_to_lonlat(double px, double py, double& lon, double& lat) const {
    double x = 0, y = 0;
    pixel_to_crs(px, py, x, y);
    return crs_to_lonlat(x, y, lon, lat);
}
bool GeoFrame::metric_to_pixel(double mx, double my, double& px, double& py) const {
    double lon = 0, lat = 0;
    return metric_to_lonlat(mx, my, lon, lat) && lonlat_to_pixel(lon, lat, px, py);
}

void write_blank_geotiff(const std::string& path, const GeoReference& ref) {
    init_gdal();
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!drv) throw Error("GDAL has no GTiff driver");
    std::unique_ptr<GDALDataset> ds(drv->Create(path.c_str(), ref.width, ref.height, 1, GDT_Byte, nullptr));
    if (!ds) throw IoError(path + ": cannot create GeoTIFF (" + last_gdal_error() + ")");
    auto gt = ref.geotransform;
    ds->SetGeoTransform(gt.data());
    if (!ref.crs.empty()) {
        OGRSpatialReference srs;
        if (srs.SetFromUserInput(ref.crs.c_str()) != OGRERR_NONE) throw Error("unknown CRS '" + ref.crs + "'");
        ds->SetSpatialRef(&srs);
    }
    if (ds->GetRasterBand(1)->Fill(0) != CE_None) throw IoError(path + ": cannot write (" + last_gdal_error() + ")");
    ds.reset();
}

}  // namespace sam::osm
