// sam-read on the inputs archives hold (issue 12 part 2): a GeoTIFF keeps its georeferencing
// (export-geo works on the prediction), a PDF is read a page at a time (--page, --dpi) and a
// batch reads every page to <stem>_pN.graphml. The maps are made here (sam-synth --georef, a
// PDF written by hand); the reads stop after the node stage (--stage nodes), the fast part.
// sam-annotate draw and edit --serve show the page a SAM was read from.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gdal_priv.h>
#include <gtest/gtest.h>

#include "io/pdf_fixture.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam_test_paths.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const auto dir = fs::path(test::binary_dir) / "scratch" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

TEST(SamReadPages, GeoTiffPredictionKeepsItsGeoreferencing) {
    const auto dir = scratch("sam_read_geotiff");
    const auto synth = test::run_tool("sam-synth", "-q --type satellite --seed 100000 --georef --out " + (dir / "sat").string(), {},
                                      "sam_read_geotiff");
    ASSERT_EQ(synth.rc, 0) << synth.err;
    const auto tif = dir / "sat" / "satellite_100000.tif";
    GDALAllRegister();
    std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly)));
    ASSERT_NE(ds, nullptr);
    double gt[6];
    ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
    const auto out = dir / "pred.graphml";
    const auto read = test::run_tool("sam-read", "--type satellite --road-model none --stage nodes " + tif.string() + " -o " + out.string(),
                                     {}, "sam_read_geotiff");
    ASSERT_EQ(read.rc, 0) << read.err;
    const Sam sam = io::read_graphml(out.string());
    EXPECT_EQ(sam.props().crs, "EPSG:32648");
    ASSERT_TRUE(sam.props().geotransform);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR((*sam.props().geotransform)[i], gt[i], 1e-6 * (1 + std::abs(gt[i])));
    ASSERT_GT(sam.num_nodes(), 0u);
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        ASSERT_TRUE(n.geo_x && n.geo_y) << n.id;
        EXPECT_NEAR(*n.geo_x, gt[0] + gt[1] * (n.x + 0.5) + gt[2] * (n.y + 0.5), 1e-6) << n.id;
        EXPECT_NEAR(*n.geo_y, gt[3] + gt[4] * (n.x + 0.5) + gt[5] * (n.y + 0.5), 1e-6) << n.id;
    }
    const auto geo = test::run_tool("sam-annotate", "export-geo --layer nodes " + out.string() + " -o " + (dir / "pred.geojson").string(),
                                    {}, "sam_read_geotiff");
    EXPECT_EQ(geo.rc, 0) << geo.err;
    EXPECT_NE(test::slurp(dir / "pred.geojson").find("\"Point\""), std::string::npos);
    // The same map as PNG: no georeferencing.
    const auto png_out = dir / "png.graphml";
    ASSERT_EQ(test::run_tool("sam-read", "--type satellite --road-model none --stage nodes " + (dir / "sat" / "satellite_100000.png").string() +
                                             " -o " + png_out.string(), {}, "sam_read_geotiff").rc,
              0);
    EXPECT_EQ(io::read_graphml(png_out.string()).props().crs, "");
}

// Two pages of 288 x 144 pt, a black bar on the left of page 1 and on the right of page 2.
std::string two_page_pdf() { return test::pdf_of(288, 144, {{{0, 0, 72, 144}}, {{216, 0, 72, 144}}}); }

TEST(SamReadPages, PdfPagesSingleAndBatch) {
    const auto dir = scratch("sam_read_pdf");
    const auto pdf = dir / "plan.pdf";
    std::ofstream(pdf, std::ios::binary) << two_page_pdf();
    const std::string read = "--type floorplan --road-model none --stage nodes ";
    // One map: page 1 by default (said on stderr), --page 2 at --dpi 75.
    const auto one = test::run_tool("sam-read", read + pdf.string() + " -o " + (dir / "one.graphml").string(), {}, "sam_read_pdf");
    ASSERT_EQ(one.rc, 0) << one.err;
    EXPECT_NE(one.err.find("plan.pdf has 2 pages: reading page 1"), std::string::npos) << one.err;
    EXPECT_EQ(io::read_graphml((dir / "one.graphml").string()).props().image_width, 600);  // 4 inch at 150 dpi
    const auto two = test::run_tool("sam-read", read + "--page 2 --dpi 75 " + pdf.string() + " -o " + (dir / "two.graphml").string(), {},
                                    "sam_read_pdf");
    ASSERT_EQ(two.rc, 0) << two.err;
    const Sam p2 = io::read_graphml((dir / "two.graphml").string());
    EXPECT_EQ(p2.props().image_width, 300);
    EXPECT_NE(p2.props().provenance.parameters.find("\"page\":2"), std::string::npos) << p2.props().provenance.parameters;
    EXPECT_NE(p2.props().provenance.parameters.find("\"dpi\":75"), std::string::npos) << p2.props().provenance.parameters;
    const auto three = test::run_tool("sam-read", read + "--page 3 " + pdf.string() + " -o " + (dir / "three.graphml").string(), {},
                                      "sam_read_pdf");
    EXPECT_EQ(three.rc, 1);
    EXPECT_NE(three.err.find("plan.pdf: has 2 pages, not 3"), std::string::npos) << three.err;
    EXPECT_FALSE(fs::exists(dir / "three.graphml"));
    EXPECT_EQ(test::run_tool("sam-read", read + "--page 0 " + pdf.string(), {}, "sam_read_pdf").rc, 2);
    // A batch: a map per page, <stem>_p1.graphml and <stem>_p2.graphml, the page in the report.
    fs::create_directories(dir / "out");
    const auto batch = test::run_tool("sam-read", read + "--out-dir " + (dir / "out").string() + " --report - " + pdf.string(), {},
                                      "sam_read_pdf");
    ASSERT_EQ(batch.rc, 0) << batch.err;
    EXPECT_TRUE(fs::exists(dir / "out" / "plan_p1.graphml"));
    EXPECT_TRUE(fs::exists(dir / "out" / "plan_p2.graphml"));
    EXPECT_FALSE(fs::exists(dir / "out" / "plan.graphml"));
    EXPECT_NE(batch.out.find("\"output\":\"" + (dir / "out" / "plan_p2.graphml").string() + "\",\"status\":\"ok\",\"page\":2"),
              std::string::npos)
        << batch.out;
    // The batch's page 2 is the single read's page 2 at the same dpi (byte for byte but the dpi).
    const auto single2 = test::run_tool("sam-read", read + "--page 2 " + pdf.string() + " -o " + (dir / "single2.graphml").string(), {},
                                        "sam_read_pdf");
    ASSERT_EQ(single2.rc, 0) << single2.err;
    EXPECT_EQ(test::slurp(dir / "single2.graphml"), test::slurp(dir / "out" / "plan_p2.graphml"));
}

// sam-annotate draw finds the page and resolution the SAM records: page 2 at 75 dpi is 300 px
// wide, where page 1 at the default 150 dpi would be 600 px and refused as the wrong map.
TEST(SamReadPages, DrawShowsThePdfPageTheSamWasReadFrom) {
    const auto dir = scratch("sam_annotate_pdf");
    const auto pdf = dir / "plan.pdf";
    std::ofstream(pdf, std::ios::binary) << two_page_pdf();
    const auto sam = dir / "p2.graphml";
    const auto read = test::run_tool("sam-read", "--type floorplan --road-model none --stage nodes --page 2 --dpi 75 " + pdf.string() +
                                                     " -o " + sam.string(),
                                     {}, "sam_annotate_pdf");
    ASSERT_EQ(read.rc, 0) << read.err;
    const auto drawn = dir / "p2.png";
    const auto draw = test::run_tool("sam-annotate", "draw -v --no-legend " + pdf.string() + " " + sam.string() + " -o " + drawn.string(),
                                     {}, "sam_annotate_pdf");
    ASSERT_EQ(draw.rc, 0) << draw.err;
    EXPECT_NE(draw.err.find("plan.pdf: page 2 of 2 at 75 dpi"), std::string::npos) << draw.err;
    const auto size = io::image_size(drawn.string());
    EXPECT_EQ(size.width, 300);
    EXPECT_EQ(size.height, 150);
    // Given, --page and --dpi win: page 1 at 75 dpi has the size; at 150 dpi the map is another size.
    EXPECT_EQ(test::run_tool("sam-annotate", "draw --page 1 " + pdf.string() + " " + sam.string() + " -o " + (dir / "p1.png").string(), {},
                             "sam_annotate_pdf")
                  .rc,
              0);
    const auto wrong = test::run_tool("sam-annotate", "draw --dpi 150 " + pdf.string() + " " + sam.string() + " -o " +
                                                          (dir / "wrong.png").string(),
                                      {}, "sam_annotate_pdf");
    EXPECT_EQ(wrong.rc, 1);
    EXPECT_NE(wrong.err.find("is 600 x 300"), std::string::npos) << wrong.err;
    EXPECT_FALSE(fs::exists(dir / "wrong.png"));
    EXPECT_EQ(test::run_tool("sam-annotate", "draw --page 3 " + pdf.string() + " " + sam.string() + " -o " + (dir / "p3.png").string(), {},
                             "sam_annotate_pdf")
                  .rc,
              1);
    // Only the editor's --serve shows a map.
    EXPECT_EQ(test::run_tool("sam-annotate", "edit --page 2 " + sam.string() + " -o " + (dir / "e.graphml").string(), {}, "sam_annotate_pdf").rc,
              2);
}

}  // namespace
}  // namespace sam
