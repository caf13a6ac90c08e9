// Datasets on disk: files, manifest, byte-identical reruns, geometry file.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/synth/dataset.hpp"
#include "sam/synth/geojson.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
    const fs::path p = fs::path(sam::test::binary_dir) / "tests" / "synth_tmp" / name;
    fs::remove_all(p);
    return p;
}

TEST(Dataset, WritesFilesAndManifest) {
    const auto dir = temp_dir("write");
    sam::synth::DatasetOptions o;
    o.type = sam::synth::MapType::sketch;
    o.seed = 100;
    o.count = 2;
    o.out_dir = dir.string();
    o.masks = true;
    const auto entries = sam::synth::write_dataset(o);
    ASSERT_EQ(entries.size(), 2u);
    for (const auto& e : entries) {
        for (const auto& f : {e.image, e.graphml, e.mask}) EXPECT_TRUE(fs::exists(dir / f)) << f;
        // The geometry is its layers, one file each (NAME.geojson itself is not written).
        EXPECT_FALSE(fs::exists(dir / e.geometry)) << e.geometry;
        for (const auto l : sam::synth::world_layers)
            EXPECT_TRUE(fs::exists(sam::synth::world_layer_path((dir / e.geometry).string(), l))) << e.geometry;
        const auto sam = sam::io::read_graphml((dir / e.graphml).string());
        EXPECT_TRUE(sam::validate(sam).valid());
        EXPECT_EQ(sam.num_nodes(), e.nodes);
        const auto img = sam::io::read_image((dir / e.image).string());
        EXPECT_EQ(img.cols, e.width);
        EXPECT_EQ(sam.props().image, e.image);
        // The points layer has the SAM's nodes in metres, the lines layer the corridors.
        std::size_t nodes = 0, corridors = 0;
        for (const auto l : {sam::synth::WorldLayer::points, sam::synth::WorldLayer::lines}) {
            const auto j = nlohmann::json::parse(
                sam::io::read_all(sam::synth::world_layer_path((dir / e.geometry).string(), l)));
            EXPECT_EQ(j["type"], "FeatureCollection");
            for (const auto& f : j["features"]) {
                if (f["properties"]["feature"] == "sam_node") ++nodes;
                if (f["properties"]["feature"] == "corridor") ++corridors;
            }
        }
        EXPECT_EQ(nodes, e.nodes);
        EXPECT_GT(corridors, 0u);
    }
    const std::string manifest = sam::io::read_all((dir / "manifest.csv").string());
    EXPECT_EQ(manifest.substr(0, manifest.find('\n')), "image,graphml,geometry,mask,seed,type,width,height,nodes,edges,geotiff,osm");
    EXPECT_NE(manifest.find("sketch_000101.png,sketch_000101.graphml,sketch_000101.geojson,sketch_000101_mask.png,101,sketch,"),
              std::string::npos);
    // No silent replacement.
    EXPECT_THROW(sam::synth::write_dataset(o), sam::IoError);
    o.overwrite = true;
    EXPECT_NO_THROW(sam::synth::write_dataset(o));
}

TEST(Dataset, RerunIsByteIdentical) {
    for (auto type : {sam::synth::MapType::floorplan, sam::synth::MapType::sketch, sam::synth::MapType::satellite}) {
        const auto a = temp_dir(std::string("a_") + sam::synth::to_string(type));
        const auto b = temp_dir(std::string("b_") + sam::synth::to_string(type));
        sam::synth::DatasetOptions o;
        o.type = type;
        o.seed = 42;
        o.count = 2;
        o.masks = true;
        o.out_dir = a.string();
        sam::synth::write_dataset(o);
        o.out_dir = b.string();
        sam::synth::write_dataset(o);
        std::size_t files = 0;
        for (const auto& f : fs::directory_iterator(a)) {
            ++files;
            EXPECT_EQ(sam::io::read_all(f.path().string()), sam::io::read_all((b / f.path().filename()).string()))
                << f.path().filename();
        }
        EXPECT_EQ(files, 13u);  // 2 maps x (png, graphml, mask, 3 GeoJSON layers) + manifest
    }
}

TEST(Dataset, BadOptions) {
    sam::synth::DatasetOptions o;
    o.out_dir = temp_dir("bad").string();
    o.count = 0;
    EXPECT_THROW(sam::synth::write_dataset(o), sam::UsageError);
    o.count = 1;
    o.render.long_side = 10;
    EXPECT_THROW(sam::synth::write_dataset(o), sam::UsageError);
    EXPECT_THROW(sam::synth::parse_map_type("photo"), sam::UsageError);
}

}  // namespace

#include <gdal_priv.h>
#include <ogr_spatialref.h>

namespace {

TEST(Dataset, SatelliteGeoTiffAndOsm) {
    const auto dir = temp_dir("georef");
    sam::synth::DatasetOptions o;
    o.type = sam::synth::MapType::satellite;
    o.seed = 9;
    o.count = 1;
    o.georef = true;
    o.out_dir = dir.string();
    const auto e = sam::synth::write_dataset(o).at(0);
    ASSERT_EQ(e.geotiff, "satellite_000009.tif");
    const auto sam = sam::io::read_graphml((dir / e.graphml).string());
    GDALAllRegister();
    GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen((dir / e.geotiff).string().c_str(), GA_ReadOnly));
    ASSERT_NE(ds, nullptr);
    EXPECT_EQ(ds->GetRasterXSize(), e.width);
    EXPECT_EQ(ds->GetRasterCount(), 3);
    double gt[6];
    ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
    const OGRSpatialReference* srs = ds->GetSpatialRef();
    ASSERT_NE(srs, nullptr);
    EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "32648");
    // A node's pixel through the GeoTIFF geotransform = UTM origin + its world metres; the
    // geotransform maps pixel corners, node x/y are pixel centres (docs/osm.md).
    const std::string origin = sam.props().extra.at("utm_origin");
    const double e0 = std::stod(origin.substr(0, origin.find(' '))), n0 = std::stod(origin.substr(origin.find(' ') + 1));
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        const double u = n.x + 0.5, w = n.y + 0.5;
        EXPECT_NEAR(gt[0] + gt[1] * u + gt[2] * w, e0 + *n.geo_x, 1e-6);
        EXPECT_NEAR(gt[3] + gt[4] * u + gt[5] * w, n0 + *n.geo_y, 1e-6);
    }
    GDALClose(ds);
    const std::string osm = sam::io::read_all((dir / e.osm).string());
    EXPECT_EQ(osm.rfind("<?xml", 0), 0u);
    EXPECT_NE(osm.find("<osm version=\"0.6\""), std::string::npos);
    EXPECT_NE(osm.find("<tag k=\"highway\""), std::string::npos);
    EXPECT_NE(osm.find("lat=\"1."), std::string::npos);  // Singapore, UTM 48N
    // georef is for satellites only.
    o.type = sam::synth::MapType::sketch;
    EXPECT_THROW(sam::synth::write_dataset(o), sam::UsageError);
}

}  // namespace
