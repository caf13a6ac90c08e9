// Tests of sam_osm and `sam-annotate osm` / `export-geo`: georeferencing, the SAM pattern on
// a hand-made OSM world, the real extracts of Debian's python-osmnx-doc against osmnx, and
// bad input.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <osmium/builder/osm_object_builder.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>
#include <osmium/memory/buffer.hpp>

#include "sam/error.hpp"
#include "sam/graph/geometry.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/osm/geo.hpp"
#include "sam/osm/osm.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
using namespace sam;

namespace {

const std::string kOsmnxData = "/usr/share/doc/python-osmnx-doc/examples/tests/input_data";
const std::string kMunich = kOsmnxData + "/planet_10.068,48.135_10.071,48.137.osm";
const std::string kOakland = kOsmnxData + "/West-Oakland.osm.bz2";

std::string tool() {
    return std::string(sam::test::tools_dir) + "/sam-annotate/sam-annotate";
}
std::string eval_dir() {
    return std::string(sam::test::source_dir) + "/eval/osm";
}

fs::path temp_dir() {
    const fs::path d = fs::path(sam::test::binary_dir) / "tests" / "osm" / "tmp" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

struct RunResult {
    int code = -1;
    std::string err;
};

// Runs a shell command, capturing stderr.
RunResult run(const std::string& cmd, const fs::path& dir) {
    const fs::path err = dir / "stderr.txt";
    const int status = std::system((cmd + " 2> '" + err.string() + "'").c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    return r;
}

bool have_osmnx() {
    return std::system("/usr/bin/python3 -c 'import osmnx' > /dev/null 2>&1") == 0;
}

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

// A GeoTIFF grid in crs covering the lon/lat box with a margin, at mpp metres per pixel.
osm::GeoReference grid_for(double lon0, double lat0, double lon1, double lat1, const std::string& crs, double res) {
    osm::GeoReference probe;
    probe.crs = crs;
    probe.width = probe.height = 1;
    probe.geotransform = {0, 1, 0, 0, 0, -1};
    const osm::GeoFrame f(probe);
    double xs[4], ys[4];
    f.lonlat_to_crs(lon0, lat0, xs[0], ys[0]);
    f.lonlat_to_crs(lon1, lat0, xs[1], ys[1]);
    f.lonlat_to_crs(lon0, lat1, xs[2], ys[2]);
    f.lonlat_to_crs(lon1, lat1, xs[3], ys[3]);
    const double x0 = *std::min_element(xs, xs + 4) - 20 * res, x1 = *std::max_element(xs, xs + 4) + 20 * res;
    const double y0 = *std::min_element(ys, ys + 4) - 20 * res, y1 = *std::max_element(ys, ys + 4) + 20 * res;
    osm::GeoReference g;
    g.crs = crs;
    g.width = static_cast<int>(std::ceil((x1 - x0) / res));
    g.height = static_cast<int>(std::ceil((y1 - y0) / res));
    g.geotransform = {x0, res, 0, y1, 0, -res};
    return g;
}

// Junctions in CSV (ours: geo_x, geo_y; osmnx script: x, y).
std::vector<std::pair<double, double>> read_points(const fs::path& csv, const std::string& xcol,
                                                   const std::string& ycol) {
    std::ifstream in(csv);
    std::string header, line;
    std::getline(in, header);
    std::vector<std::string> cols;
    {
        std::stringstream h(header);
        std::string c;
        while (std::getline(h, c, ',')) cols.push_back(c);
    }
    const auto xi = std::find(cols.begin(), cols.end(), xcol) - cols.begin();
    const auto yi = std::find(cols.begin(), cols.end(), ycol) - cols.begin();
    std::vector<std::pair<double, double>> out;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream s(line);
        std::string c;
        while (std::getline(s, c, ',')) f.push_back(c);
        out.push_back({std::stod(f[static_cast<std::size_t>(xi)]), std::stod(f[static_cast<std::size_t>(yi)])});
    }
    return out;
}

// Greedy one-to-one matching, closest pairs first, within radius: number of matches.
std::size_t match(const std::vector<std::pair<double, double>>& a, const std::vector<std::pair<double, double>>& b,
                  double radius, double* max_d = nullptr) {
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t j = 0; j < b.size(); ++j)
            pairs.emplace_back(std::hypot(a[i].first - b[j].first, a[i].second - b[j].second), i, j);
    std::sort(pairs.begin(), pairs.end());
    std::set<std::size_t> ua, ub;
    std::size_t m = 0;
    double md = 0;
    for (const auto& [d, i, j] : pairs)
        if (d <= radius && !ua.count(i) && !ub.count(j)) {
            ua.insert(i);
            ub.insert(j);
            ++m;
            md = std::max(md, d);
        }
    if (max_d) *max_d = md;
    return m;
}

// ------------------------------------------------------------------ a hand-made world

// Roads given in metres east/north of a centre in UTM 48N (Singapore), written as OSM XML.
struct World {
    osm::GeoReference ref;  // 1 m/px, 500 x 550 px, centre C at pixel (250, 250)
    double cx = 360000, cy = 143000;
    std::map<std::string, std::pair<double, double>> nodes;              // name -> metres
    std::vector<std::pair<std::vector<std::string>, std::string>> ways;  // nodes, extra tags

    World() {
        ref.crs = "EPSG:32648";
        ref.width = 500;
        ref.height = 550;
        ref.geotransform = {cx - 250.5, 1.0, 0.0, cy + 250.5, 0.0, -1.0};
    }
    std::string xml() const {
        const osm::GeoFrame f(ref);
        std::ostringstream o;
        o.precision(10);
        o << "<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\" generator=\"test\">\n";
        std::map<std::string, int> id;
        int next = 1;
        for (const auto& [name, xy] : nodes) {
            double lon = 0, lat = 0;
            f.crs_to_lonlat(cx + xy.first, cy + xy.second, lon, lat);
            id[name] = next;
            o << "  <node id=\"" << next++ << "\" version=\"1\" lat=\"" << lat << "\" lon=\"" << lon << "\"/>\n";
        }
        int wid = 100;
        for (const auto& [ns, tags] : ways) {
            o << "  <way id=\"" << wid++ << "\" version=\"1\">\n";
            for (const auto& n : ns) o << "    <nd ref=\"" << id.at(n) << "\"/>\n";
            o << "    <tag k=\"highway\" v=\"residential\"/>\n" << tags << "  </way>\n";
        }
        o << "</osm>\n";
        return o.str();
    }
};

// C: crossroad at the centre; N arm bends east at B (90 deg right); W arm leaves the image;
// S arm ends at a T junction with east/west dead ends; E arm is a dead end.
World cross_world() {
    World w;
    w.nodes = {{"C", {0, 0}},    {"N1", {0, 100}},    {"B", {0, 200}},     {"BE", {150, 200}},  {"E", {200, 0}},
               {"W", {-400, 0}}, {"S1", {0, -100}},   {"T", {0, -200}},    {"TE", {150, -200}}, {"TW", {-150, -200}},
               {"E1", {100, 0}}, {"footA", {50, 50}}, {"footB", {50, 150}}};
    w.ways = {{{"C", "N1", "B", "BE"}, ""},
              {{"W", "C", "E1", "E"}, ""},
              {{"C", "S1", "T"}, ""},
              {{"TW", "T", "TE"}, ""},
              {{"footA", "footB"}, ""}};
    return w;
}

struct CrossFixture {
    fs::path dir, osm, tif;
};

CrossFixture write_cross(const World& w) {
    CrossFixture f;
    f.dir = temp_dir();
    f.osm = f.dir / "cross.osm";
    std::string x = w.xml();
    // The footway must be ignored by the default highway classes.
    const auto pos = x.rfind("v=\"residential\"");
    x.replace(pos, 15, "v=\"footway\"");
    io::write_all(f.osm.string(), x);
    f.tif = f.dir / "cross.tif";
    osm::write_blank_geotiff(f.tif.string(), w.ref);
    return f;
}

std::optional<NodeId> nearest(const Sam& sam, double x, double y, double within = 3.0) {
    std::optional<NodeId> best;
    double bd = within;
    for (NodeId v : sam.nodes()) {
        const double d = std::hypot(sam.node(v).x - x, sam.node(v).y - y);
        if (d <= bd) {
            bd = d;
            best = v;
        }
    }
    return best;
}

std::string behaviour_of(const Sam& sam, NodeId a, NodeId b, int* slot = nullptr) {
    const auto e = sam.find_edge(a, b);
    if (!e) return "none";
    if (slot) *slot = sam.edge(*e).slot;
    return sam.behaviours().name(sam.edge(*e).behaviour);
}

}  // namespace

TEST(OsmGeo, Epsg4326UsesLonLatOrder) {
    osm::GeoReference ref;
    ref.crs = "EPSG:4326";
    ref.width = 100;
    ref.height = 100;
    ref.geotransform = {10.0, 0.001, 0.0, 48.2, 0.0, -0.001};  // x = lon, y = lat
    const osm::GeoFrame f(ref);
    double px = 0, py = 0;
    ASSERT_TRUE(f.lonlat_to_pixel(10.0505, 48.1505, px, py));
    EXPECT_NEAR(px, 50.0, 1e-6);
    EXPECT_NEAR(py, 49.0, 1e-6);
    // A pixel at this latitude is ~74 m east-west and ~111 m north-south.
    EXPECT_NEAR(f.metres_per_pixel(), 0.5 * (74.3 + 111.2), 1.0);
}

TEST(OsmGeo, UtmRoundTripAndWorldFile) {
    const fs::path dir = temp_dir();
    World w;
    const osm::GeoFrame f(w.ref);
    double lon = 0, lat = 0, x = 0, y = 0, px = 0, py = 0;
    ASSERT_TRUE(f.pixel_to_lonlat(250, 250, lon, lat));
    EXPECT_NEAR(lon, 103.74, 0.02);
    EXPECT_NEAR(lat, 1.29, 0.02);
    ASSERT_TRUE(f.lonlat_to_pixel(lon, lat, px, py));
    EXPECT_NEAR(px, 250, 1e-6);
    EXPECT_NEAR(py, 250, 1e-6);
    f.pixel_to_crs(250, 250, x, y);
    EXPECT_NEAR(x, w.cx, 1e-6);
    EXPECT_NEAR(y, w.cy, 1e-6);
    EXPECT_NEAR(f.metres_per_pixel(), 1.0, 0.002);  // UTM scale factor ~0.9996 + AEQD
    // The same georeference from a PNG + world file + --crs.
    cv::Mat img(w.ref.height, w.ref.width, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::imwrite((dir / "map.png").string(), img);
    std::ofstream((dir / "map.wld").string()) << "1\n0\n0\n-1\n"
                                              << std::setprecision(12) << (w.cx - 250) << "\n"
                                              << (w.cy + 250) << "\n";
    osm::GeoReferenceOptions go;
    go.world_file = (dir / "map.wld").string();
    go.crs = "EPSG:32648";
    const auto r = osm::read_georeference((dir / "map.png").string(), go);
    EXPECT_EQ(r.crs, "EPSG:32648");
    EXPECT_EQ(r.width, w.ref.width);
    for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(r.geotransform[static_cast<std::size_t>(i)], w.ref.geotransform[static_cast<std::size_t>(i)], 1e-6);
    // Without --crs: missing georeferencing (no CRS).
    go.crs.clear();
    EXPECT_THROW(osm::read_georeference((dir / "map.png").string(), go), sam::Error);
    EXPECT_THROW(osm::normalise_crs("EPSG:999999"), sam::Error);
}

TEST(OsmSam, CrossWorldFollowsTheReferencePattern) {
    const World w = cross_world();
    const auto f = write_cross(w);
    const fs::path out = f.dir / "cross.graphml";
    const auto r = run(tool() + " osm " + q(f.osm) + " " + q(f.tif) + " -o " + q(out) + " --oneway ignore", f.dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml(out.string());
    const auto report = validate(sam);  // default options: every edge has its reverse
    EXPECT_TRUE(report.valid()) << report.to_text();
    EXPECT_EQ(report.warnings(), 0u) << report.to_text();
    EXPECT_EQ(sam.props().crs, "EPSG:32648");
    ASSERT_TRUE(sam.props().geotransform);
    EXPECT_EQ(sam.props().map_type, "satellite");
    // Nodes: C (4 arms) + T (3) + bend (2) arm changepoints, E/BE/TE/TW dead ends + W boundary.
    EXPECT_EQ(sam.count(NodeKind::changepoint), 9u);
    EXPECT_EQ(sam.count(NodeKind::destination), 5u);
    EXPECT_EQ(sam.num_edges(), 34u);
    // C is pixel (250, 250); north = up. Arm nodes 30 m = 30 px out.
    const auto cs = nearest(sam, 250, 280), cn = nearest(sam, 250, 220), ce = nearest(sam, 280, 250),
               cw = nearest(sam, 220, 250);
    ASSERT_TRUE(cs && cn && ce && cw);
    int slot = -1;
    EXPECT_EQ(behaviour_of(sam, *cs, *cw, &slot), "turn-left");
    EXPECT_EQ(slot, 1);  // heading north (up the image): slot 1
    EXPECT_EQ(behaviour_of(sam, *cs, *ce), "turn-right");
    EXPECT_EQ(behaviour_of(sam, *cs, *cn), "go-forward");
    EXPECT_EQ(behaviour_of(sam, *ce, *cs), "turn-left");
    // Leaving C southwards along the road: go-forward to T's north arm, heading south = slot 0.
    const auto tn = nearest(sam, 250, 420);
    ASSERT_TRUE(tn);
    EXPECT_EQ(behaviour_of(sam, *cs, *tn, &slot), "go-forward");
    EXPECT_EQ(slot, 0);
    // T: from the north arm (heading south), east is to the left.
    const auto te = nearest(sam, 280, 450), tw = nearest(sam, 220, 450);
    ASSERT_TRUE(te && tw);
    EXPECT_EQ(behaviour_of(sam, *tn, *te), "turn-left");
    EXPECT_EQ(behaviour_of(sam, *tn, *tw), "turn-right");
    EXPECT_EQ(behaviour_of(sam, *te, *tw), "go-forward");
    // Bend at (250, 50): from the south arm the road turns right (east).
    const auto bs = nearest(sam, 250, 80), be = nearest(sam, 280, 50);
    ASSERT_TRUE(bs && be);
    EXPECT_EQ(behaviour_of(sam, *bs, *be), "turn-right");
    EXPECT_EQ(behaviour_of(sam, *be, *bs), "turn-left");
    // W leaves the image: boundary destination on the left edge.
    const auto wb = nearest(sam, 0, 250, 1.0);
    ASSERT_TRUE(wb);
    EXPECT_EQ(sam.node(*wb).kind, NodeKind::destination);
    EXPECT_EQ(sam.node(*wb).extra.at("osm_role"), "boundary");
    // Dead ends are destinations with one out edge (go-forward to the arm node).
    const auto de = nearest(sam, 450, 250);
    ASSERT_TRUE(de);
    EXPECT_EQ(sam.node(*de).kind, NodeKind::destination);
    EXPECT_EQ(behaviour_of(sam, *de, *ce), "go-forward");
    // geo_x/geo_y are the CRS coordinates of the pixel.
    const auto& c = sam.node(*cs);
    ASSERT_TRUE(c.geo_x && c.geo_y);
    EXPECT_NEAR(*c.geo_x, w.cx, 1e-3);  // OSM XML keeps 7 decimals of a degree
    EXPECT_NEAR(*c.geo_y, w.cy - 30, 1e-3);
    // Every turn label agrees with the geometry through the junction.
    for (EdgeId e : sam.edges()) {
        const auto& ep = sam.edge(e);
        const auto rev = sam.find_edge(sam.target(e), sam.source(e));
        ASSERT_TRUE(rev);
        EXPECT_EQ(sam.edge(*rev).behaviour, sam.behaviours().reverse(ep.behaviour));
    }
}

TEST(OsmSam, OnewayDestinationsAndDeterminism) {
    World w = cross_world();
    w.ways[2].second = "    <tag k=\"oneway\" v=\"yes\"/>\n";  // C -> S1 -> T only
    const auto f = write_cross(w);
    const fs::path out1 = f.dir / "a.graphml", out2 = f.dir / "b.graphml";
    // A destination 10 m north of the E road, 100 m east of C.
    const osm::GeoFrame frame(w.ref);
    double lon = 0, lat = 0;
    frame.crs_to_lonlat(w.cx + 100, w.cy + 10, lon, lat);
    std::ostringstream d;
    d.precision(12);
    d << lon << "," << lat << ",Depot";
    const std::string cmd = tool() + " osm " + q(f.osm) + " " + q(f.tif) + " --destination " + d.str() + " -o ";
    ASSERT_EQ(run(cmd + q(out1), f.dir).code, 0);
    ASSERT_EQ(run(cmd + q(out2), f.dir).code, 0);
    EXPECT_EQ(io::read_all(out1.string()), io::read_all(out2.string()));
    const Sam sam = io::read_graphml(out1.string());
    ValidationOptions vo;
    vo.missing_reverse_is_error = false;
    EXPECT_TRUE(validate(sam, vo).valid());
    const auto cs = nearest(sam, 250, 280), tn = nearest(sam, 250, 420);
    ASSERT_TRUE(cs && tn);
    EXPECT_TRUE(sam.find_edge(*cs, *tn));
    EXPECT_FALSE(sam.find_edge(*tn, *cs));
    // The depot: a destination at its position hanging off a new T junction on the E road.
    const auto depot = nearest(sam, 350, 240, 1.0);
    ASSERT_TRUE(depot);
    EXPECT_EQ(sam.node(*depot).kind, NodeKind::destination);
    EXPECT_EQ(sam.node(*depot).extra.at("name"), "Depot");
    EXPECT_EQ(boost::out_degree(*depot, sam.graph()), 1u);
}

TEST(OsmSam, ClippingEndsRoadsAtBoundaryNodes) {
    if (!fs::exists(kMunich)) GTEST_SKIP() << "python-osmnx-doc not installed (" << kMunich << ")";
    const fs::path dir = temp_dir();
    // Only the northern half of the extract.
    auto g = grid_for(10.068, 48.1357, 10.071, 48.137, "EPSG:32632", 0.5);
    osm::write_blank_geotiff((dir / "half.tif").string(), g);
    const fs::path out = dir / "half.graphml";
    const auto r = run(tool() + " osm " + q(kMunich) + " " + q(dir / "half.tif") + " -o " + q(out), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml(out.string());
    std::size_t boundary = 0;
    for (NodeId v : sam.nodes()) {
        const auto& n = sam.node(v);
        EXPECT_GE(n.x, -1e-6);
        EXPECT_GE(n.y, -1e-6);
        EXPECT_LE(n.x, g.width - 1 + 1e-6);
        EXPECT_LE(n.y, g.height - 1 + 1e-6);
        if (n.extra.count("osm_role") && n.extra.at("osm_role") == "boundary") {
            ++boundary;
            const bool on_edge = n.x < 1e-6 || n.y < 1e-6 || n.x > g.width - 1 - 1e-6 || n.y > g.height - 1 - 1e-6;
            EXPECT_TRUE(on_edge) << n.id << " at " << n.x << "," << n.y;
        }
    }
    EXPECT_GE(boundary, 2u);
    EXPECT_TRUE(validate(sam).valid());
}

// The junctions found on the real extracts against osmnx's, at the same tolerance.
struct Extract {
    std::string path, crs;
    double lon0, lat0, lon1, lat1, res;
};

class OsmnxComparison : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(OsmnxComparison, JunctionsMatchOsmnx) {
    const Extract ex[] = {
        {kMunich, "EPSG:32632", 10.0682, 48.1350, 10.0710, 48.1364, 0.5},
        {kOakland, "EPSG:32610", -122.3144, 37.8040, -122.2907, 37.8176, 1.0},
        {kOakland, "EPSG:3857", -122.3144, 37.8040, -122.2907, 37.8176, 1.0},
    };
    const auto& [which, tol] = GetParam();
    const Extract& e = ex[which];
    if (!fs::exists(e.path)) GTEST_SKIP() << "python-osmnx-doc not installed (" << e.path << ")";
    const fs::path dir = temp_dir();
    const auto g = grid_for(e.lon0, e.lat0, e.lon1, e.lat1, e.crs, e.res);
    osm::write_blank_geotiff((dir / "grid.tif").string(), g);
    std::ostringstream t;
    t << tol;
    const auto r = run(tool() + " osm " + q(e.path) + " " + q(dir / "grid.tif") + " --tolerance " + t.str() + " -o " +
                           q(dir / "sam.graphml") + " --junctions " + q(dir / "ours.csv"),
                       dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml((dir / "sam.graphml").string());
    ValidationOptions vo;
    vo.missing_reverse_is_error = false;  // one-way roads in Oakland
    EXPECT_TRUE(validate(sam, vo).valid()) << validate(sam, vo).to_text();
    const auto ours = read_points(dir / "ours.csv", "geo_x", "geo_y");
    if (!have_osmnx()) GTEST_SKIP() << "osmnx (python3-osmnx for /usr/bin/python3) missing: no comparison";
    // osmnx works in the image CRS, where its tolerance is in CRS units; EPSG:3857 units are
    // 1/cos(lat) ground metres, so scale its tolerance and the matching radius.
    const double scale = e.crs == "EPSG:3857" ? 1.0 / std::cos(0.5 * (e.lat0 + e.lat1) * 3.14159265358979 / 180) : 1.0;
    std::ostringstream ts;
    ts.precision(10);
    ts << tol * scale;
    const auto rr = run("/usr/bin/python3 " + q(fs::path(eval_dir()) / "osmnx_junctions.py") + " " + q(e.path) + " " +
                            e.crs + " " + ts.str() + " > " + q(dir / "osmnx.csv"),
                        dir);
    ASSERT_EQ(rr.code, 0) << rr.err;
    const auto ref = read_points(dir / "osmnx.csv", "x", "y");
    double maxd = 0;
    const std::size_t m = match(ours, ref, 3.0 * scale, &maxd);
    const double frac = ref.empty() ? 1.0 : static_cast<double>(m) / static_cast<double>(ref.size());
    std::cerr << "[osmnx] " << fs::path(e.path).filename().string() << " " << e.crs << " tolerance " << tol
              << " m: ours " << ours.size() << ", osmnx " << ref.size() << ", matched within 3 m " << m << " (" << frac
              << "), max distance " << maxd / scale << " m\n";
    ASSERT_FALSE(ref.empty());
    // Bounds: counts within 10% (at least 1), >= 90% of osmnx's junctions matched within 3 m.
    const double diff = std::abs(static_cast<double>(ours.size()) - static_cast<double>(ref.size()));
    EXPECT_LE(diff, std::max(1.0, 0.1 * static_cast<double>(ref.size())));
    EXPECT_GE(frac, 0.9);
}

INSTANTIATE_TEST_SUITE_P(Extracts, OsmnxComparison,
                         ::testing::Values(std::make_tuple(0, 10.0), std::make_tuple(1, 5.0), std::make_tuple(1, 10.0),
                                           std::make_tuple(1, 15.0), std::make_tuple(2, 10.0)));

TEST(OsmInput, PbfAndBz2ReadLikeXml) {
    if (!fs::exists(kMunich)) GTEST_SKIP() << "python-osmnx-doc not installed";
    const fs::path dir = temp_dir();
    // Convert the XML extract to PBF and .osm.bz2 with libosmium itself.
    for (const char* ext : {"pbf", "osm.bz2"}) {
        osmium::io::Reader reader(kMunich);
        osmium::io::Header header = reader.header();
        osmium::io::Writer writer((dir / (std::string("munich.") + ext)).string(), header,
                                  osmium::io::overwrite::allow);
        while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
        writer.close();
        reader.close();
    }
    const auto xml = osm::read_osm(kMunich);
    const auto pbf = osm::read_osm((dir / "munich.pbf").string());
    const auto bz2 = osm::read_osm((dir / "munich.osm.bz2").string());
    EXPECT_EQ(xml.ways.size(), 17u);
    EXPECT_EQ(pbf.ways.size(), xml.ways.size());
    EXPECT_EQ(bz2.ways.size(), xml.ways.size());
    EXPECT_EQ(pbf.locations.size(), xml.locations.size());
    auto g = grid_for(10.0682, 48.1350, 10.0710, 48.1364, "EPSG:32632", 0.5);
    osm::write_blank_geotiff((dir / "grid.tif").string(), g);
    const auto a = run(tool() + " osm " + q(kMunich) + " " + q(dir / "grid.tif") + " -o " + q(dir / "a.graphml"), dir);
    const auto b =
        run(tool() + " osm " + q(dir / "munich.pbf") + " " + q(dir / "grid.tif") + " -o " + q(dir / "b.graphml"), dir);
    ASSERT_EQ(a.code, 0) << a.err;
    ASSERT_EQ(b.code, 0) << b.err;
    // Same SAM apart from the provenance naming the input file.
    auto strip = [](std::string s) {
        const auto i = s.find("<data key=\"g_parameters\">");
        if (i != std::string::npos) s.erase(i, s.find('\n', i) - i);
        return s;
    };
    EXPECT_EQ(strip(io::read_all((dir / "a.graphml").string())), strip(io::read_all((dir / "b.graphml").string())));
}

TEST(OsmExport, GeoJsonInLonLatAndOgrReadsIt) {
    const World w = cross_world();
    const auto f = write_cross(w);
    const fs::path sam_path = f.dir / "cross.graphml", gj = f.dir / "cross.geojson";
    ASSERT_EQ(run(tool() + " osm " + q(f.osm) + " " + q(f.tif) + " -o " + q(sam_path), f.dir).code, 0);
    const auto r = run(tool() + " export-geo " + q(sam_path) + " -o " + q(gj), f.dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml(sam_path.string());
    // One file per layer (geojson_test.cpp checks the layers through GDAL).
    const fs::path nodes = f.dir / "cross.nodes.geojson", edges = f.dir / "cross.edges.geojson";
    EXPECT_FALSE(fs::exists(gj));
    const auto j = nlohmann::json::parse(io::read_all(nodes.string()));
    ASSERT_EQ(j["features"].size(), sam.num_nodes());
    EXPECT_EQ(nlohmann::json::parse(io::read_all(edges.string()))["features"].size(), sam.num_edges());
    for (const auto& feat : j["features"]) {
        ASSERT_EQ(feat["geometry"]["type"], "Point");
        const double lon = feat["geometry"]["coordinates"][0], lat = feat["geometry"]["coordinates"][1];
        EXPECT_NEAR(lon, 103.74, 0.02);  // longitude first (RFC 7946), not latitude
        EXPECT_NEAR(lat, 1.29, 0.02);
    }
    if (!fs::exists("/usr/bin/ogrinfo")) GTEST_SKIP() << "ogrinfo (gdal-bin) missing";
    const auto o = run("/usr/bin/ogrinfo -ro -al -so " + q(edges) + " > " + q(f.dir / "ogrinfo.txt"), f.dir);
    ASSERT_EQ(o.code, 0) << o.err;
    const std::string info = io::read_all((f.dir / "ogrinfo.txt").string());
    EXPECT_NE(info.find("Feature Count: " + std::to_string(sam.num_edges())), std::string::npos) << info;
    EXPECT_NE(info.find("Geometry: Line String"), std::string::npos) << info;
    EXPECT_NE(info.find("WGS 84"), std::string::npos) << info;
}

TEST(OsmExport, OsmnxLoadsTheGraphml) {
    const World w = cross_world();
    const auto f = write_cross(w);
    const fs::path out = f.dir / "cross_osmnx.graphml", out2 = f.dir / "via_export.graphml",
                   sam_path = f.dir / "s.graphml";
    ASSERT_EQ(run(tool() + " osm " + q(f.osm) + " " + q(f.tif) + " --format osmnx -o " + q(out), f.dir).code, 0);
    ASSERT_EQ(run(tool() + " osm " + q(f.osm) + " " + q(f.tif) + " -o " + q(sam_path), f.dir).code, 0);
    ASSERT_EQ(run(tool() + " export-geo --format osmnx " + q(sam_path) + " -o " + q(out2), f.dir).code, 0);
    EXPECT_EQ(io::read_all(out.string()), io::read_all(out2.string()));
    if (!have_osmnx()) GTEST_SKIP() << "osmnx missing";
    const std::string py =
        "import sys, osmnx as ox\n"
        "G = ox.load_graphml(sys.argv[1])\n"
        "import pyproj\n"
        "assert pyproj.CRS(G.graph['crs']).to_epsg() == 32648, G.graph['crs']\n"
        "n = next(iter(G.nodes))\n"
        "assert isinstance(G.nodes[n]['x'], float) and isinstance(G.nodes[n]['osmid'], int)\n"
        "for u, v, k, d in G.edges(keys=True, data=True):\n"
        "    assert isinstance(d['length'], float) and isinstance(d['osmid'], int) and isinstance(k, int)\n"
        "P = ox.project_graph(G, to_crs='EPSG:4326')\n"
        "print(len(G.nodes), len(G.edges))\n";
    io::write_all((f.dir / "load.py").string(), py);
    const auto r =
        run("/usr/bin/python3 " + q(f.dir / "load.py") + " " + q(out) + " > " + q(f.dir / "counts.txt"), f.dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml(sam_path.string());
    EXPECT_EQ(io::read_all((f.dir / "counts.txt").string()),
              std::to_string(sam.num_nodes()) + " " + std::to_string(sam.num_edges()) + "\n");
}

TEST(OsmInput, BadInputIsAClearErrorWithExitOne) {
    if (!fs::exists(kMunich)) GTEST_SKIP() << "python-osmnx-doc not installed";
    const fs::path dir = temp_dir();
    auto g = grid_for(10.0682, 48.1350, 10.0710, 48.1364, "EPSG:32632", 0.5);
    osm::write_blank_geotiff((dir / "grid.tif").string(), g);
    const std::string osm = q(kMunich);
    auto expect_error = [&](const std::string& args, const std::string& needle) {
        const fs::path out = dir / "out.graphml";
        const auto r = run(tool() + " osm " + args + " -o " + q(out), dir);
        EXPECT_EQ(r.code, 1) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
        EXPECT_FALSE(fs::exists(out)) << "half-written output";
    };
    // No overlap: the grid moved 50 km east.
    auto far = g;
    far.geotransform[0] += 50000;
    osm::write_blank_geotiff((dir / "far.tif").string(), far);
    expect_error(osm + " " + q(dir / "far.tif"), "no overlap");
    // Missing georeferencing: a plain PNG.
    cv::imwrite((dir / "plain.png").string(), cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
    expect_error(osm + " " + q(dir / "plain.png"), "missing georeferencing");
    // Unknown CRS given by the user, and a local (engineering) CRS in the GeoTIFF.
    expect_error(osm + " " + q(dir / "grid.tif") + " --crs EPSG:999999", "unknown CRS");
    auto local = g;
    local.crs = "LOCAL_CS[\"site grid\",UNIT[\"metre\",1],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";
    osm::write_blank_geotiff((dir / "local.tif").string(), local);
    expect_error(osm + " " + q(dir / "local.tif"), "cannot transform");
    // Truncated OSM: XML cut in the middle, bz2 cut in the middle.
    const std::string xml = io::read_all(kMunich);
    io::write_all((dir / "cut.osm").string(), xml.substr(0, xml.size() / 2));
    expect_error(q(dir / "cut.osm") + " " + q(dir / "grid.tif"), "truncated or malformed OSM data");
    if (fs::exists(kOakland)) {
        const std::string bz = io::read_all(kOakland);
        io::write_all((dir / "cut.osm.bz2").string(), bz.substr(0, bz.size() / 2));
        auto og = grid_for(-122.3144, 37.8040, -122.2907, 37.8176, "EPSG:32610", 1.0);
        osm::write_blank_geotiff((dir / "oak.tif").string(), og);
        expect_error(q(dir / "cut.osm.bz2") + " " + q(dir / "oak.tif"), "truncated or malformed OSM data");
    }
    // Missing files.
    expect_error(q(dir / "nope.osm") + " " + q(dir / "grid.tif"), "no such file");
    expect_error(osm + " " + q(dir / "nope.tif"), "no such file");
}

TEST(OsmInput, DestinationLinesParseOrNameTheLine) {
    const auto d = osm::parse_destination("-122.27,37.8044,Oakland, City Hall", "--destination");
    EXPECT_DOUBLE_EQ(d.lon, -122.27);
    EXPECT_DOUBLE_EQ(d.lat, 37.8044);
    EXPECT_EQ(d.name, "Oakland, City Hall");  // the name keeps its commas
    EXPECT_EQ(osm::parse_destination("180,-90", "x").name, "");
    // Not numbers, not finite, out of range, too few fields: a UsageError naming where.
    for (const std::string bad : {"1", "", ",", "a,2", "1,2x", "nan,0", "0,inf", "1e400,0", "180.5,0", "0,-90.1",
                                  "-1e308,0", "0,1e-400x"}) {
        try {
            osm::parse_destination(bad, "--destination");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const UsageError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("--destination: ", 0), 0u) << e.what();
        }
    }
    // A file: '#' comments and blank lines skipped; a bad line is a FormatError naming FILE:LINE.
    const auto all = osm::parse_destinations("# lon,lat,name\n\n10,20,A\n-10.5,-20\n", "d.txt");
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].name, "A");
    EXPECT_DOUBLE_EQ(all[1].lat, -20);
    EXPECT_TRUE(osm::parse_destinations("", "d.txt").empty());
    try {
        osm::parse_destinations("10,20\n# ok\n10,200,far\n", "d.txt");
        ADD_FAILURE() << "accepted a latitude of 200";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("d.txt:3: coordinates out of range"), std::string::npos) << e.what();
    }
}

TEST(OsmSam, NamedDestinationsAndWaypointsOnOakland) {
    if (!fs::exists(kOakland)) GTEST_SKIP() << "python-osmnx-doc not installed";
    const fs::path dir = temp_dir();
    const auto g = grid_for(-122.3144, 37.8040, -122.2907, 37.8176, "EPSG:32610", 1.0);
    osm::write_blank_geotiff((dir / "grid.tif").string(), g);
    const auto r = run(tool() + " osm " + q(kOakland) + " " + q(dir / "grid.tif") + " --named-destinations -o " +
                           q(dir / "sam.graphml"),
                       dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml((dir / "sam.graphml").string());
    ValidationOptions vo;
    vo.missing_reverse_is_error = false;
    const auto report = validate(sam, vo);
    EXPECT_TRUE(report.valid()) << report.to_text();
    std::size_t named = 0, waypoints = 0;
    for (NodeId v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.extra.count("name")) {
            ++named;
            EXPECT_EQ(n.kind, NodeKind::destination);
            EXPECT_EQ(boost::out_degree(v, sam.graph()), 1u) << n.id;
        }
        if (n.extra.count("osm_role") && n.extra.at("osm_role") == "waypoint") {
            ++waypoints;
            EXPECT_EQ(n.kind, NodeKind::changepoint);
        }
    }
    EXPECT_GE(named, 10u);     // 17 of the 22 named features lie within 50 m of a road
    EXPECT_GE(waypoints, 1u);  // the curved roads in the south
}

TEST(OsmSam, JunctionsDoNotDependOnTheImageCrs) {
    if (!fs::exists(kMunich)) GTEST_SKIP() << "python-osmnx-doc not installed";
    const fs::path dir = temp_dir();
    // The same extract on a UTM grid and on a geographic (EPSG:4326, lon/lat) grid of ~0.5 m.
    const auto utm = grid_for(10.0682, 48.1350, 10.0710, 48.1364, "EPSG:32632", 0.5);
    const auto geo = grid_for(10.0682, 48.1350, 10.0710, 48.1364, "EPSG:4326", 0.000006);
    osm::write_blank_geotiff((dir / "utm.tif").string(), utm);
    osm::write_blank_geotiff((dir / "geo.tif").string(), geo);
    for (const char* n : {"utm", "geo"}) {
        const auto r =
            run(tool() + " osm " + q(kMunich) + " " + q(dir / (std::string(n) + ".tif")) + " -o " +
                    q(dir / (std::string(n) + ".graphml")) + " --junctions " + q(dir / (std::string(n) + ".csv")),
                dir);
        ASSERT_EQ(r.code, 0) << r.err;
    }
    const auto a = read_points(dir / "utm.csv", "lon", "lat");
    const auto b = read_points(dir / "geo.csv", "lon", "lat");
    ASSERT_EQ(a.size(), b.size());
    // Degrees -> metres at 48.1 N.
    std::vector<std::pair<double, double>> am, bm;
    for (const auto& p : a) am.push_back({p.first * 74400.0, p.second * 111200.0});
    for (const auto& p : b) bm.push_back({p.first * 74400.0, p.second * 111200.0});
    EXPECT_EQ(match(am, bm, 0.05), a.size());
    const Sam sam = io::read_graphml((dir / "geo.graphml").string());
    EXPECT_EQ(sam.props().crs, "EPSG:4326");
    EXPECT_TRUE(validate(sam).valid());
    // geo_x is the longitude (lon/lat order even for EPSG:4326).
    for (NodeId v : sam.nodes()) {
        EXPECT_NEAR(*sam.node(v).geo_x, 10.07, 0.01);
        EXPECT_NEAR(*sam.node(v).geo_y, 48.136, 0.01);
    }
}

TEST(OsmSam, OnewayIgnoredGivesEveryEdgeItsReverse) {
    if (!fs::exists(kOakland)) GTEST_SKIP() << "python-osmnx-doc not installed";
    const fs::path dir = temp_dir();
    const auto g = grid_for(-122.3144, 37.8040, -122.2907, 37.8176, "EPSG:32610", 1.0);
    osm::write_blank_geotiff((dir / "grid.tif").string(), g);
    const auto r = run(
        tool() + " osm " + q(kOakland) + " " + q(dir / "grid.tif") + " --oneway ignore -o " + q(dir / "sam.graphml"),
        dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml((dir / "sam.graphml").string());
    ValidationOptions strict;
    strict.inconsistent_reverse_is_error = true;  // junctions with > 3 exits drop both directions
    const auto report = validate(sam, strict);
    EXPECT_TRUE(report.valid()) << report.to_text();
}

// Round trip with the synthetic satellite worlds (branch synth: sam-synth --georef writes a
// GeoTIFF and OSM XML roads): our SAM from them matches the generator's own ground truth.
TEST(OsmSynth, RoundTripMatchesGeneratorGroundTruth) {
    const std::string synth = std::string(sam::test::tools_dir) + "/sam-synth/sam-synth";
    const std::string eval = std::string(sam::test::tools_dir) + "/sam-eval/sam-eval";
    if (!fs::exists(synth) || !fs::exists(eval)) GTEST_SKIP() << "sam-synth or sam-eval not built";
    const fs::path dir = temp_dir();
    const auto g = run(synth + " --type satellite --seed 7 --count 3 --georef --out " + q(dir) + " > /dev/null", dir);
    if (g.code != 0) GTEST_SKIP() << "sam-synth has no --georef here: " << g.err;
    std::string manifest;
    for (int s = 7; s < 10; ++s) {
        char stem[64];
        std::snprintf(stem, sizeof stem, "satellite_%06d", s);
        const fs::path base = dir / stem;
        const auto r = run(tool() + " osm " + q(base.string() + ".osm") + " " + q(base.string() + ".tif") + " -o " +
                               q(base.string() + "_osm.graphml"),
                           dir);
        ASSERT_EQ(r.code, 0) << r.err;
        manifest += base.string() + "_osm.graphml," + base.string() + ".graphml," + stem + "\n";
    }
    io::write_all((dir / "pairs.csv").string(), manifest);
    // Satellite radius (50 px, sam-eval's default for map_type satellite); issue 4 asks for
    // P and R of (A) and (C) >= 0.98.
    const auto e = run(eval + " --manifest " + q(dir / "pairs.csv") +
                           " --min-precision A=0.98,C=0.98 --min-recall A=0.98,C=0.98 > " + q(dir / "eval.txt"),
                       dir);
    EXPECT_EQ(e.code, 0) << io::read_all((dir / "eval.txt").string()) << e.err;
}
