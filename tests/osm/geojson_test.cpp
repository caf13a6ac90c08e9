// GeoJSON that GIS tools read well (issue 13), read back through GDAL/OGR as QGIS does:
// one geometry type per file (export-geo), typed properties, the local-metre CRS of sam-synth
// world geometry, and export-geo on sam-synth --georef output against its GeoTIFF.
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <ogrsf_frmts.h>

#include "sam/graph/sam.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/osm/geo.hpp"
#include "sam/osm/osm.hpp"
#include "sam/synth/dataset.hpp"
#include "sam/synth/geojson.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
using namespace sam;

namespace {

std::string tool(const std::string& name) {
    return std::string(sam::test::tools_dir) + "/" + name + "/" + name;
}

fs::path temp_dir() {
    const fs::path d = fs::path(sam::test::binary_dir) / "tests" / "osm" / "tmp_geojson" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

int run(const std::string& cmd) {
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

struct Closer {
    void operator()(GDALDataset* d) const { GDALClose(d); }
};
using Dataset = std::unique_ptr<GDALDataset, Closer>;

Dataset open_vector(const fs::path& p) {
    GDALAllRegister();
    return Dataset(GDALDataset::Open(p.string().c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
}

OGRFieldType field_type(OGRLayer* layer, const char* name) {
    const int i = layer->GetLayerDefn()->GetFieldIndex(name);
    EXPECT_GE(i, 0) << name;
    return i < 0 ? OFTMaxType : layer->GetLayerDefn()->GetFieldDefn(i)->GetType();
}

// A georeferenced SAM with extra attributes of every kind.
Sam small_geo_sam() {
    Sam sam;
    sam.props().crs = "EPSG:32648";
    sam.props().geotransform = std::array<double, 6>{340000, 1, 0, 130100, 0, -1};
    sam.props().image_width = sam.props().image_height = 100;
    NodeProps a;
    a.id = "a";
    a.x = 10;
    a.y = 20;
    a.score = 0.5;
    a.extra = {{"count", "7"}, {"ratio", "-1.5e-3"}, {"flag", "true"}, {"zip", "007"}, {"nan", "nan"}, {"name", "x y"}};
    NodeProps b;
    b.id = "b";
    b.x = 60;
    b.y = 20;
    b.extra = {{"count", "8"}, {"ratio", "2"}, {"flag", "false"}, {"zip", "010"}, {"nan", "inf"}, {"name", "z"}};
    const NodeId va = sam.add_node(a), vb = sam.add_node(b);
    EdgeProps e;
    e.id = "e0";
    e.extra = {{"length", "50.25"}, {"osmid", "123456789012"}};
    sam.add_edge(va, vb, e);
    return sam;
}

TEST(GeoJsonExport, ExtraAttributesAreTyped) {
    const Sam sam = small_geo_sam();
    const auto nodes = nlohmann::json::parse(osm::to_geojson(sam, osm::GeoLayer::nodes));
    const auto& p = nodes["features"][0]["properties"];
    EXPECT_TRUE(p["count"].is_number_integer()) << p;
    EXPECT_TRUE(p["ratio"].is_number_float()) << p;
    EXPECT_TRUE(p["flag"].is_boolean()) << p;
    EXPECT_TRUE(p["zip"].is_string()) << p;  // not JSON number syntax: kept as text
    EXPECT_TRUE(p["nan"].is_string()) << p;
    EXPECT_TRUE(p["name"].is_string()) << p;
    EXPECT_TRUE(p["x"].is_number() && p["score"].is_number()) << p;
    EXPECT_EQ(p["count"].get<int>(), 7);
    const auto edges = nlohmann::json::parse(osm::to_geojson(sam, osm::GeoLayer::edges));
    const auto& ep = edges["features"][0]["properties"];
    EXPECT_TRUE(ep["length"].is_number_float()) << ep;
    EXPECT_EQ(ep["osmid"].get<long long>(), 123456789012LL);
    EXPECT_TRUE(ep["slot"].is_number_integer()) << ep;
}

TEST(GeoJsonExport, LayerFileNames) {
    EXPECT_EQ(osm::geojson_layer_path("a/x.geojson", osm::GeoLayer::nodes), "a/x.nodes.geojson");
    EXPECT_EQ(osm::geojson_layer_path("a/x", osm::GeoLayer::edges), "a/x.edges.geojson");
    EXPECT_EQ(osm::geojson_layer_path("x.json", osm::GeoLayer::edges), "x.json.edges.geojson");
}

// sam-synth --georef output: export-geo works, one geometry type per file as OGR reads it,
// typed fields, and every node where the GeoTIFF of the same map puts its pixel.
TEST(GeoJsonExport, ExportGeoOnSynthGeorefOutputMatchesTheGeoTiff) {
    const fs::path dir = temp_dir();
    ASSERT_EQ(run(tool("sam-synth") + " -q --type satellite --seed 100003 --size 300 --georef --out " +
                  q(dir / "sat") + " > /dev/null"),
              0);
    const fs::path sam_path = dir / "sat" / "satellite_100003.graphml", tif = dir / "sat" / "satellite_100003.tif";
    ASSERT_EQ(run(tool("sam-annotate") + " export-geo " + q(sam_path) + " -o " + q(dir / "sat.geojson")), 0);
    ASSERT_EQ(run(tool("sam-annotate") + " export-geo --format osmnx " + q(sam_path) + " -o " +
                  q(dir / "sat_osmnx.graphml")),
              0);
    EXPECT_NE(io::read_all((dir / "sat_osmnx.graphml").string()).find("<data key=\"crs\">EPSG:32648</data>"),
              std::string::npos);

    const Sam sam = io::read_graphml(sam_path.string());
    const osm::GeoFrame frame(osm::read_georeference(tif.string()));
    EXPECT_EQ(frame.reference().crs, "EPSG:32648");

    auto nodes = open_vector(dir / "sat.nodes.geojson");
    ASSERT_TRUE(nodes);
    ASSERT_EQ(nodes->GetLayerCount(), 1);
    OGRLayer* nl = nodes->GetLayer(0);
    EXPECT_EQ(wkbFlatten(nl->GetGeomType()), wkbPoint);
    EXPECT_EQ(nl->GetFeatureCount(), static_cast<GIntBig>(sam.num_nodes()));
    ASSERT_TRUE(nl->GetSpatialRef());
    EXPECT_TRUE(nl->GetSpatialRef()->IsGeographic());
    EXPECT_EQ(field_type(nl, "x"), OFTReal);
    EXPECT_EQ(field_type(nl, "id"), OFTString);
    // The GeoTIFF's origin is the world's UTM origin: world metres + that = UTM.
    const auto& tgt = frame.reference().geotransform;
    const auto& sgt = *sam.props().geotransform;
    const double e0 = tgt[0] - sgt[0], n0 = tgt[3] - sgt[3];
    EXPECT_GT(e0, 100000.0);
    std::map<std::string, NodeId> by_id;
    for (auto v : sam.nodes()) by_id[sam.node(v).id] = v;
    nl->ResetReading();
    int checked = 0;
    const double pixel_deg = std::abs(tgt[1]) / 110000.0;  // one pixel in degrees, about
    for (auto& feat : *nl) {
        const auto* pt = feat->GetGeometryRef()->toPoint();
        const auto& n = sam.node(by_id.at(feat->GetFieldAsString("id")));
        ASSERT_TRUE(n.geo_x && n.geo_y);
        double lon = 0, lat = 0;
        ASSERT_TRUE(frame.crs_to_lonlat(*n.geo_x + e0, *n.geo_y + n0, lon, lat));
        EXPECT_NEAR(pt->getX(), lon, 1e-9);  // longitude first (RFC 7946)
        EXPECT_NEAR(pt->getY(), lat, 1e-9);
        // And on the GeoTIFF's pixel of the node: pixel centres at whole numbers, as GraphML x/y.
        double cx = 0, cy = 0, plon = 0, plat = 0;
        frame.pixel_to_crs(feat->GetFieldAsDouble("x"), feat->GetFieldAsDouble("y"), cx, cy);
        ASSERT_TRUE(frame.crs_to_lonlat(cx, cy, plon, plat));
        EXPECT_NEAR(pt->getX(), plon, pixel_deg * 1e-3);
        EXPECT_NEAR(pt->getY(), plat, pixel_deg * 1e-3);
        ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(sam.num_nodes()));

    auto edges = open_vector(dir / "sat.edges.geojson");
    ASSERT_TRUE(edges);
    OGRLayer* el = edges->GetLayer(0);
    EXPECT_EQ(wkbFlatten(el->GetGeomType()), wkbLineString);
    EXPECT_EQ(el->GetFeatureCount(), static_cast<GIntBig>(sam.num_edges()));
    EXPECT_EQ(field_type(el, "slot"), OFTInteger);
}

TEST(GeoJsonExport, StdoutNeedsOneLayer) {
    const fs::path dir = temp_dir();
    const Sam sam = small_geo_sam();
    io::write_graphml(sam, (dir / "s.graphml").string(), false);
    EXPECT_EQ(run(tool("sam-annotate") + " export-geo " + q(dir / "s.graphml") + " > /dev/null 2>&1"), 2);
    ASSERT_EQ(run(tool("sam-annotate") + " export-geo --layer edges " + q(dir / "s.graphml") + " > " +
                  q(dir / "e.geojson")),
              0);
    const auto j = nlohmann::json::parse(io::read_all((dir / "e.geojson").string()));
    ASSERT_EQ(j["features"].size(), 1u);
    EXPECT_EQ(j["features"][0]["geometry"]["type"], "LineString");
    // An existing layer file stops the export before either is written.
    std::ofstream(dir / "out.edges.geojson") << "mine";
    EXPECT_EQ(run(tool("sam-annotate") + " export-geo " + q(dir / "s.graphml") + " -o " + q(dir / "out.geojson") +
                  " 2> /dev/null"),
              1);
    EXPECT_FALSE(fs::exists(dir / "out.nodes.geojson"));
    EXPECT_EQ(io::read_all((dir / "out.edges.geojson").string()), "mine");
}

TEST(GeoJsonExport, LocalCrsWithoutOriginIsNotGeoreferenced) {
    Sam sam = small_geo_sam();
    sam.props().crs = synth::local_crs_wkt();
    try {
        (void)osm::to_geojson(sam, osm::GeoLayer::nodes);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not georeferenced"), std::string::npos) << e.what();
    }
}

// A generated georeferenced map's node geo_x/geo_y (world metres) is pixel_to_crs(x, y) of its
// own geotransform and of its GeoTIFF's: one pixel convention (pixel centres at whole numbers,
// the geotransform on pixel corners, docs/osm.md), not half a pixel apart.
TEST(SynthGeoref, NodeGeoIsPixelToCrs) {
    const fs::path dir = temp_dir();
    for (const auto t : {synth::MapType::floorplan, synth::MapType::satellite}) {
        synth::DatasetOptions o;
        o.type = t;
        o.seed = 100002;
        o.render.long_side = 300;
        o.georef = t == synth::MapType::satellite;
        o.out_dir = (dir / synth::to_string(t)).string();
        const auto e = synth::write_dataset(o).at(0);
        const Sam sam = io::read_graphml((fs::path(o.out_dir) / e.graphml).string());
        ASSERT_TRUE(sam.props().geotransform) << e.graphml;
        const auto& gt = *sam.props().geotransform;
        std::unique_ptr<osm::GeoFrame> tiff;
        std::array<double, 2> origin{};
        if (o.georef) {
            tiff = std::make_unique<osm::GeoFrame>(osm::read_georeference((fs::path(o.out_dir) / e.geotiff).string()));
            (void)osm::georeference_of(sam, &origin);
            EXPECT_GT(origin[0], 100000.0);
        }
        for (auto v : sam.nodes()) {
            const auto& n = sam.node(v);
            ASSERT_TRUE(n.geo_x && n.geo_y) << n.id;
            const double u = n.x + 0.5, w = n.y + 0.5;
            EXPECT_NEAR(gt[0] + gt[1] * u + gt[2] * w, *n.geo_x, 1e-6) << e.graphml << " " << n.id;
            EXPECT_NEAR(gt[3] + gt[4] * u + gt[5] * w, *n.geo_y, 1e-6) << e.graphml << " " << n.id;
            if (tiff) {
                double x = 0, y = 0;
                tiff->pixel_to_crs(n.x, n.y, x, y);
                EXPECT_NEAR(x, *n.geo_x + origin[0], 1e-6) << n.id;
                EXPECT_NEAR(y, *n.geo_y + origin[1], 1e-6) << n.id;
            }
        }
    }
}

// sam-synth world geometry as GIS tools read it: one file per geometry type (points, lines,
// polygons), each one OGR layer of that type with typed fields, in the local metre CRS (not
// the WGS 84 GeoJSON implies without a "crs" member).
TEST(SynthGeoJson, OneLayerPerGeometryTypeInTheLocalMetreCrs) {
    const fs::path dir = temp_dir();
    for (const auto t : {synth::MapType::floorplan, synth::MapType::satellite}) {
        const std::string type = synth::to_string(t);
        const fs::path out = dir / type;
        ASSERT_EQ(run(tool("sam-synth") + " -q --type " + type + " --seed 100001 --size 300 --out " + q(out) +
                      " > /dev/null"),
                  0);
        const fs::path name = out / (synth::map_stem(t, 100001) + ".geojson");
        EXPECT_FALSE(fs::exists(name)) << "no mixed-geometry file";
        const std::map<synth::WorldLayer, OGRwkbGeometryType> want = {{synth::WorldLayer::points, wkbPoint},
                                                                     {synth::WorldLayer::lines, wkbLineString},
                                                                     {synth::WorldLayer::polygons, wkbMultiPolygon}};
        for (const auto& [l, geom] : want) {
            const fs::path p = synth::world_layer_path(name.string(), l);
            EXPECT_EQ(p.filename().string(), synth::map_stem(t, 100001) + "." + synth::to_string(l) + ".geojson");
            auto ds = open_vector(p);
            ASSERT_TRUE(ds) << p;
            ASSERT_EQ(ds->GetLayerCount(), 1) << p;
            OGRLayer* layer = ds->GetLayer(0);
            EXPECT_EQ(layer->GetGeomType(), geom) << p;  // not wkbUnknown ("Geometry: Unknown")
            EXPECT_GT(layer->GetFeatureCount(), 0) << p;
            const OGRSpatialReference* srs = layer->GetSpatialRef();
            ASSERT_TRUE(srs) << p;
            EXPECT_TRUE(srs->IsLocal()) << p;
            EXPECT_FALSE(srs->IsGeographic()) << p;
            EXPECT_EQ(srs->GetLinearUnits(nullptr), 1.0) << p;
            // Typed fields: ids are integers in every feature kind of the layer.
            EXPECT_EQ(field_type(layer, "id"), OFTInteger) << p;
            EXPECT_EQ(field_type(layer, "feature"), OFTString) << p;
            if (l == synth::WorldLayer::points) {
                EXPECT_EQ(field_type(layer, "sam_id"), OFTString) << p;  // the GraphML node id
                EXPECT_EQ(field_type(layer, "degree"), OFTInteger) << p;
            } else if (l == synth::WorldLayer::lines) {
                EXPECT_EQ(field_type(layer, "width"), OFTReal) << p;
                EXPECT_EQ(field_type(layer, "a"), OFTInteger) << p;
            } else {
                EXPECT_EQ(field_type(layer, "source"), OFTString) << p;
            }
            // Unique FIDs (the feature ids), not the per-kind ids that repeat.
            std::set<GIntBig> fids;
            for (auto& feat : *layer) fids.insert(feat->GetFID());
            EXPECT_EQ(static_cast<GIntBig>(fids.size()), layer->GetFeatureCount()) << p;
        }
    }
}

}  // namespace
