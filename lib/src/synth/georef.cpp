#include "sam/synth/georef.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include <Eigen/Dense>
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::synth {

GeoReference georeference_for(const World& w) {
    GeoReference g;
    g.easting0 = 340000.0 + static_cast<double>(w.seed % 40) * 1000.0;
    g.northing0 = 130000.0 + static_cast<double>((w.seed / 40) % 25) * 1000.0;
    return g;
}

namespace {

std::string wkt_of(int epsg) {
    OGRSpatialReference srs;
    if (srs.importFromEPSG(epsg) != OGRERR_NONE) throw Error("synth: unknown EPSG code " + std::to_string(epsg));
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    std::string out = wkt ? wkt : "";
    CPLFree(wkt);
    return out;
}

}  // namespace

std::array<double, 6> world_geotransform(const Transform& T) {
    if (T.warped()) throw Error("synth: a warped rendering has no geotransform");
    // Pixel -> world is affine: invert the world -> pixel map sampled at three points.
    const Vec2 o = T.to_pixel({0, 0}), ex = T.to_pixel({1, 0}) - o, ey = T.to_pixel({0, 1}) - o;
    Eigen::Matrix2d A;
    A << ex.x(), ey.x(), ex.y(), ey.y();
    const Eigen::Matrix2d inv = A.inverse();
    // world = inv (centre - o) with centre = corner - (0.5, 0.5).
    const Eigen::Vector2d w0 = -inv * (o + Eigen::Vector2d(0.5, 0.5));
    return {w0.x(), inv(0, 0), inv(0, 1), w0.y(), inv(1, 0), inv(1, 1)};
}

void write_geotiff(const cv::Mat& image, const Transform& T, const World& w, const GeoReference& ref,
                   const std::string& path, bool overwrite) {
    if (T.warped() || T.rotated()) throw Error("synth: a GeoTIFF needs a north-up, un-warped rendering");
    if (!overwrite && std::filesystem::exists(path)) throw OutputExistsError(path);
    GDALAllRegister();
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!drv) throw Error("synth: GDAL has no GTiff driver");
    // Encoded in GDAL's memory file system, then written through io::write_all: one atomic
    // writer for every output, whose temporary file an interrupt removes.
    char name[64];
    std::snprintf(name, sizeof name, "/vsimem/sam-synth-%p.tif", static_cast<const void*>(&image));
    const char* opts[] = {"COMPRESS=DEFLATE", "PHOTOMETRIC=RGB", nullptr};
    GDALDataset* ds = drv->Create(name, image.cols, image.rows, 3, GDT_Byte, const_cast<char**>(opts));
    if (!ds) throw IoError(path + ": cannot create GeoTIFF");
    // The GraphML's geotransform (pixel corners -> world metres) moved to the UTM origin.
    std::array<double, 6> gt = world_geotransform(T);
    gt[0] += ref.easting0;
    gt[3] += ref.northing0;
    ds->SetGeoTransform(gt.data());
    ds->SetProjection(wkt_of(ref.epsg).c_str());
    std::vector<unsigned char> band(static_cast<std::size_t>(image.cols) * static_cast<std::size_t>(image.rows));
    bool ok = true;
    for (int b = 0; b < 3 && ok; ++b) {
        const int ch = 2 - b;  // BGR -> RGB
        for (int y = 0; y < image.rows; ++y) {
            const auto* row = image.ptr<cv::Vec3b>(y);
            for (int x = 0; x < image.cols; ++x) band[static_cast<std::size_t>(y) * static_cast<std::size_t>(image.cols) + static_cast<std::size_t>(x)] = row[x][ch];
        }
        ok = ds->GetRasterBand(b + 1)->RasterIO(GF_Write, 0, 0, image.cols, image.rows, band.data(), image.cols, image.rows,
                                                GDT_Byte, 0, 0) == CE_None;
    }
    GDALClose(ds);
    vsi_l_offset size = 0;
    GByte* data = VSIGetMemFileBuffer(name, &size, TRUE);  // takes the buffer and unlinks the memory file
    std::unique_ptr<GByte, decltype(&VSIFree)> owned(data, &VSIFree);
    if (!ok || !data) throw IoError(path + ": writing the GeoTIFF failed");
    io::write_all(path, std::string(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size)), overwrite);
    (void)w;
}

std::string world_to_osm_xml(const World& w, const GeoReference& ref) {
    OGRSpatialReference utm, wgs;
    utm.importFromEPSG(ref.epsg);
    wgs.importFromEPSG(4326);
    utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&utm, &wgs));
    if (!ct) throw Error("synth: no coordinate transformation UTM -> WGS 84");
    auto latlon = [&](const Vec2& p) {
        double x = ref.easting0 + p.x(), y = ref.northing0 + p.y();
        if (!ct->Transform(1, &x, &y)) throw Error("synth: UTM -> WGS 84 failed");
        return Vec2(x, y);  // lon, lat
    };
    const auto deg = junction_degrees(w);
    std::ostringstream nodes, ways;
    char buf[160];
    auto node = [&](long id, const Vec2& p) {
        const Vec2 ll = latlon(p);
        std::snprintf(buf, sizeof buf, "  <node id=\"%ld\" version=\"1\" lat=\"%.8f\" lon=\"%.8f\"/>\n", id, ll.y(), ll.x());
        nodes << buf;
    };
    // Junction nodes; roads leaving the map run on 60 m beyond the border.
    for (std::size_t j = 0; j < w.junctions.size(); ++j) {
        Vec2 p = w.junctions[j].p;
        if (deg[j] == 1 && w.junctions[j].exit) {
            for (const auto& c : w.corridors) {
                if (c.a == static_cast<int>(j)) p -= polyline_tangent(c.line, 0.0) * 60.0;
                else if (c.b == static_cast<int>(j)) p += polyline_tangent(c.line, polyline_length(c.line)) * 60.0;
            }
        }
        node(static_cast<long>(j) + 1, p);
    }
    long next = static_cast<long>(w.junctions.size()) + 1;
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const auto& cc = w.corridors[c];
        ways << "  <way id=\"" << c + 1 << "\" version=\"1\">\n";
        ways << "    <nd ref=\"" << cc.a + 1 << "\"/>\n";
        for (std::size_t i = 1; i + 1 < cc.line.size(); ++i) {
            node(next, cc.line[i]);
            ways << "    <nd ref=\"" << next++ << "\"/>\n";
        }
        ways << "    <nd ref=\"" << cc.b + 1 << "\"/>\n";
        const bool spur = (deg[static_cast<std::size_t>(cc.a)] == 1 && !w.junctions[static_cast<std::size_t>(cc.a)].exit) ||
                          (deg[static_cast<std::size_t>(cc.b)] == 1 && !w.junctions[static_cast<std::size_t>(cc.b)].exit);
        const char* highway = cc.main ? "primary" : spur ? "service" : (w.style == "grid" ? "residential" : "tertiary");
        std::snprintf(buf, sizeof buf, "%.1f", cc.width);
        ways << "    <tag k=\"highway\" v=\"" << highway << "\"/>\n";
        ways << "    <tag k=\"width\" v=\"" << buf << "\"/>\n";
        ways << "    <tag k=\"lanes\" v=\"" << (cc.width >= 12 ? 4 : 2) << "\"/>\n";
        ways << "  </way>\n";
    }
    const Vec2 lo = latlon({0, 0}), hi = latlon({w.width, w.height});
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<osm version=\"0.6\" generator=\"sam-synth\">\n";
    std::snprintf(buf, sizeof buf, "  <bounds minlat=\"%.8f\" minlon=\"%.8f\" maxlat=\"%.8f\" maxlon=\"%.8f\"/>\n", lo.y(), lo.x(), hi.y(), hi.x());
    out << buf << nodes.str() << ways.str() << "</osm>\n";
    return out.str();
}

}  // namespace sam::synth
