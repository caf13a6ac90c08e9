// The inputs archives really hold (issue 12 part 2): 16-bit, palette, grey+alpha and 1-bit
// images, EXIF-rotated JPEGs, multi-page TIFF and PDF, GeoTIFF georeferencing. Every input is
// made here (OpenCV, GDAL, a PDF written by hand): no downloaded files.
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/image.hpp"
#include "sam/osm/raster.hpp"
#include "io/pdf_fixture.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

std::vector<unsigned char> encode(const cv::Mat& m, const char* ext, const std::vector<int>& params = {}) {
    std::vector<unsigned char> buf;
    EXPECT_TRUE(cv::imencode(ext, m, buf, params));
    return buf;
}

std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no error)";
}

// A GDAL in-memory raster of Byte bands, written by the named driver (PNG, GTiff) to path.
void gdal_write(const std::string& driver, const std::string& path, const std::vector<cv::Mat>& bands,
                const std::vector<std::string>& options = {}, GDALColorTable* table = nullptr,
                const double* geotransform = nullptr, int epsg = 0) {
    GDALAllRegister();
    GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
    ASSERT_NE(mem, nullptr);
    std::unique_ptr<GDALDataset> ds(mem->Create("", bands[0].cols, bands[0].rows, static_cast<int>(bands.size()), GDT_Byte, nullptr));
    for (std::size_t b = 0; b < bands.size(); ++b) {
        cv::Mat m = bands[b].clone();
        ASSERT_EQ(ds->GetRasterBand(int(b) + 1)->RasterIO(GF_Write, 0, 0, m.cols, m.rows, m.data, m.cols, m.rows, GDT_Byte, 0, 0),
                  CE_None);
    }
    if (table) {
        ds->GetRasterBand(1)->SetColorTable(table);
        ds->GetRasterBand(1)->SetColorInterpretation(GCI_PaletteIndex);
    }
    if (bands.size() == 2) ds->GetRasterBand(2)->SetColorInterpretation(GCI_AlphaBand);
    if (geotransform) ds->SetGeoTransform(const_cast<double*>(geotransform));
    if (epsg) {
        OGRSpatialReference srs;
        srs.importFromEPSG(epsg);
        ds->SetSpatialRef(&srs);
    }
    std::vector<const char*> opts;
    for (const auto& o : options) opts.push_back(o.c_str());
    opts.push_back(nullptr);
    GDALDriver* out = GetGDALDriverManager()->GetDriverByName(driver.c_str());
    ASSERT_NE(out, nullptr);
    std::unique_ptr<GDALDataset> copy(out->CreateCopy(path.c_str(), ds.get(), FALSE, const_cast<char**>(opts.data()), nullptr, nullptr));
    ASSERT_NE(copy, nullptr) << CPLGetLastErrorMsg();
}

// A half-black, half-white grey image: the left half ink.
cv::Mat left_ink(int w = 64, int h = 48) {
    cv::Mat m(h, w, CV_8UC1, cv::Scalar(255));
    m(cv::Rect(0, 0, w / 2, h)).setTo(0);
    return m;
}

TEST(ImageFormats, SixteenBitPngAndTiffAreScaledTo8Bit) {
    cv::Mat grey(40, 50, CV_16UC1);
    for (int y = 0; y < grey.rows; ++y)
        for (int x = 0; x < grey.cols; ++x) grey.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(257 * ((x * 5) % 256));
    cv::Mat bgr(40, 50, CV_16UC3, cv::Scalar(0, 257 * 128, 65535));
    for (const char* ext : {".png", ".tif"}) {
        const cv::Mat g = io::decode_image(encode(grey, ext), std::string("g") + ext);
        ASSERT_EQ(g.type(), CV_8UC3) << ext;
        EXPECT_EQ(g.at<cv::Vec3b>(3, 7), cv::Vec3b(35, 35, 35)) << ext;
        const cv::Mat c = io::decode_image(encode(bgr, ext), std::string("c") + ext);
        ASSERT_EQ(c.type(), CV_8UC3) << ext;
        EXPECT_EQ(c.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 128, 255)) << ext;
    }
}

TEST(ImageFormats, PaletteAndGreyAlphaPngs) {
    const auto dir = test::scratch_dir("image_formats_png");
    // Palette: index 0 = red ink, 1 = paper; written by GDAL's PNG driver as a PLTE image.
    cv::Mat index = left_ink() / 255;  // 0 left, 1 right
    GDALColorTable table;
    const GDALColorEntry red{200, 10, 20, 255}, paper{250, 250, 240, 255};
    table.SetColorEntry(0, &red);
    table.SetColorEntry(1, &paper);
    const std::string pal = (dir / "palette.png").string();
    gdal_write("PNG", pal, {index}, {}, &table);
    ASSERT_EQ(io::read_bytes(pal)[25], 3) << "IHDR colour type 3 (palette) expected";
    const cv::Mat p = io::read_image(pal);
    EXPECT_EQ(p.at<cv::Vec3b>(10, 5), cv::Vec3b(20, 10, 200));
    EXPECT_EQ(p.at<cv::Vec3b>(10, 60), cv::Vec3b(240, 250, 250));
    // Grey + alpha: black ink, the right half transparent (paper, so white).
    cv::Mat alpha(48, 64, CV_8UC1, cv::Scalar(255));
    alpha(cv::Rect(32, 0, 32, 48)).setTo(0);
    const std::string ga = (dir / "grey_alpha.png").string();
    gdal_write("PNG", ga, {cv::Mat(48, 64, CV_8UC1, cv::Scalar(0)), alpha});
    ASSERT_EQ(io::read_bytes(ga)[25], 4) << "IHDR colour type 4 (grey + alpha) expected";
    const cv::Mat a = io::read_image(ga);
    ASSERT_EQ(a.type(), CV_8UC3);
    EXPECT_EQ(a.at<cv::Vec3b>(10, 5), cv::Vec3b(0, 0, 0));
    EXPECT_EQ(a.at<cv::Vec3b>(10, 60), cv::Vec3b(255, 255, 255));
    // The same through the GDAL path (a TIFF page 2 reads so): two bands composited alike.
    EXPECT_EQ(io::to_map_pixels(cv::Mat(2, 2, CV_8UC2, cv::Scalar(0, 0)), "x").at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
}

TEST(ImageFormats, OneBitTiffAndPngReadAsBlackAndWhite) {
    const auto dir = test::scratch_dir("image_formats_1bit");
    for (const char* photometric : {"MINISBLACK", "MINISWHITE"}) {
        const std::string path = (dir / (std::string(photometric) + ".tif")).string();
        gdal_write("GTiff", path, {left_ink() / 255}, {"NBITS=1", std::string("PHOTOMETRIC=") + photometric});
        const cv::Mat m = io::read_image(path);
        ASSERT_EQ(m.type(), CV_8UC3) << photometric;
        // MINISWHITE stores ink as 1: GDAL writes the values given, so 0 is white there.
        const bool white_is_zero = std::string(photometric) == "MINISWHITE";
        EXPECT_EQ(m.at<cv::Vec3b>(10, 5), white_is_zero ? cv::Vec3b(255, 255, 255) : cv::Vec3b(0, 0, 0)) << photometric;
        EXPECT_EQ(m.at<cv::Vec3b>(10, 60), white_is_zero ? cv::Vec3b(0, 0, 0) : cv::Vec3b(255, 255, 255)) << photometric;
    }
    const cv::Mat b = io::decode_image(encode(left_ink(), ".png", {cv::IMWRITE_PNG_BILEVEL, 1}), "bilevel.png");
    EXPECT_EQ(b.at<cv::Vec3b>(10, 5), cv::Vec3b(0, 0, 0));
    EXPECT_EQ(b.at<cv::Vec3b>(10, 60), cv::Vec3b(255, 255, 255));
}

// A TIFF-structured EXIF block holding only IFD0's Orientation (as a JPEG's APP1 segment and a
// PNG's eXIf chunk carry it).
std::vector<unsigned char> exif_block(int orientation, bool little_endian) {
    std::vector<unsigned char> tiff;
    auto u16 = [&](unsigned v) {
        if (little_endian) tiff.insert(tiff.end(), {uchar(v & 0xFF), uchar(v >> 8)});
        else tiff.insert(tiff.end(), {uchar(v >> 8), uchar(v & 0xFF)});
    };
    auto u32 = [&](unsigned v) {
        if (little_endian) u16(v & 0xFFFF), u16(v >> 16);
        else u16(v >> 16), u16(v & 0xFFFF);
    };
    tiff.insert(tiff.end(), little_endian ? std::initializer_list<uchar>{'I', 'I'} : std::initializer_list<uchar>{'M', 'M'});
    u16(42);
    u32(8);                       // IFD0 right after the header
    u16(1);                       // one entry
    u16(0x0112), u16(3), u32(1);  // Orientation, SHORT, count 1
    u16(unsigned(orientation)), u16(0);
    u32(0);  // no next IFD
    return tiff;
}

// An APP1 Exif segment holding only IFD0's Orientation, inserted after the JPEG's SOI.
std::vector<unsigned char> with_orientation(std::vector<unsigned char> jpg, int orientation, bool little_endian) {
    const std::vector<unsigned char> tiff = exif_block(orientation, little_endian);
    std::vector<unsigned char> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
    app1.insert(app1.end(), tiff.begin(), tiff.end());
    const std::size_t len = app1.size() - 2;
    app1[2] = uchar(len >> 8), app1[3] = uchar(len & 0xFF);
    jpg.insert(jpg.begin() + 2, app1.begin(), app1.end());
    return jpg;
}

// A phone photo of a plan, stored sideways with Orientation 6 (rotate 90 degrees clockwise to
// view): the map comes out upright, as a viewer shows it.
TEST(ImageFormats, ExifOrientationSixIsApplied) {
    cv::Mat stored(40, 60, CV_8UC3, cv::Scalar(255, 255, 255));  // 60 wide, 40 tall as stored
    stored(cv::Rect(0, 0, 12, 8)).setTo(cv::Scalar(0, 0, 0));   // ink at the stored top-left
    const auto plain = encode(stored, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 95});
    const cv::Mat as_stored = io::decode_image(plain, "plain.jpg");
    EXPECT_EQ(as_stored.cols, 60);
    for (bool le : {true, false}) {
        const cv::Mat m = io::decode_image(with_orientation(plain, 6, le), "rotated.jpg");
        ASSERT_EQ(m.cols, 40) << le;
        ASSERT_EQ(m.rows, 60) << le;
        // Rotated clockwise, the stored top-left is the viewed top-right.
        EXPECT_LT(m.at<cv::Vec3b>(3, 37)[0], 60) << le;
        EXPECT_GT(m.at<cv::Vec3b>(3, 2)[0], 200) << le;
        EXPECT_GT(m.at<cv::Vec3b>(56, 37)[0], 200) << le;
    }
    const cv::Mat upside = io::decode_image(with_orientation(plain, 3, true), "r180.jpg");
    EXPECT_EQ(upside.cols, 60);
    EXPECT_LT(upside.at<cv::Vec3b>(37, 56)[0], 60);
}

// A TIFF header that declares 20000 x 20000 pixels is refused before its pixels are allocated
// (OpenCV's check after the header; the message gives the limit).
TEST(ImageFormats, HugeTiffIsRefusedFromItsHeader) {
    const auto dir = test::scratch_dir("image_formats_huge");
    const std::string path = (dir / "huge.tif").string();
    // 20000 x 20000 of one constant: deflate makes it a few hundred kB, not 400 MB.
    GDALAllRegister();
    GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    const char* opts[] = {"COMPRESS=DEFLATE", "SPARSE_OK=TRUE", "TILED=YES", nullptr};
    std::unique_ptr<GDALDataset>(gtiff->Create(path.c_str(), 20000, 20000, 1, GDT_Byte, const_cast<char**>(opts))).reset();
    const std::string m = message_of([&] { io::read_image(path); });
    EXPECT_NE(m.find("huge.tif"), std::string::npos) << m;
    // "(400 Mpx)": the header check's words (the check after decoding gives no megapixels; it
    // came after a 20000 x 20000 TIFF of real tiles had taken sam-read from 170 to 570 MB).
    EXPECT_NE(m.find("20000 x 20000 pixels (400 Mpx) is over the limit of 100 Mpx"), std::string::npos) << m;
    const std::string p = message_of([&] { osm::read_map_page(path); });
    EXPECT_NE(p.find("over the limit of 100 Mpx"), std::string::npos) << p;
}

// PNM and WebP likewise, from their headers (the check after decoding gives no megapixels).
TEST(ImageFormats, HugePnmAndWebpAreRefusedFromTheirHeaders) {
    const cv::Mat small(40, 60, CV_8UC3, cv::Scalar(1, 2, 3));
    auto ppm = encode(small, ".ppm");
    const std::string head = "P6\n60 40\n";
    ASSERT_EQ(std::string(ppm.begin(), ppm.begin() + head.size()), head);
    const std::string huge = "P6\n# a comment\n20000 20000\n";
    ppm.erase(ppm.begin(), ppm.begin() + head.size());
    ppm.insert(ppm.begin(), huge.begin(), huge.end());
    const std::string m = message_of([&] { io::decode_image(ppm, "huge.ppm"); });
    EXPECT_NE(m.find("huge.ppm: 20000 x 20000 pixels (400 Mpx) is over the limit"), std::string::npos) << m;
    EXPECT_EQ(io::decode_image(encode(small, ".ppm"), "small.ppm").cols, 60);
    for (int quality : {90, 101}) {  // lossy (VP8) and lossless (VP8L)
        const auto webp = encode(small, ".webp", {cv::IMWRITE_WEBP_QUALITY, quality});
        EXPECT_EQ(io::decode_image(webp, "small.webp").cols, 60) << quality;
        auto big = webp;
        if (quality == 90) {
            big[26] = 0xff, big[27] = 0x3f, big[28] = 0xff, big[29] = 0x3f;  // 16383 x 16383
        } else {
            // 14 bits width - 1, 14 bits height - 1, little-endian from byte 21
            const std::uint32_t bits = 16382u | (16382u << 14) | (std::uint32_t(big[24]) >> 4 << 28);
            for (int k = 0; k < 4; ++k) big[21 + k] = static_cast<unsigned char>(bits >> (8 * k));
        }
        const std::string w = message_of([&] { io::decode_image(big, "huge.webp"); });
        EXPECT_NE(w.find("huge.webp: 16383 x 16383 pixels (268 Mpx) is over the limit"), std::string::npos) << quality << ": " << w;
    }
}

TEST(ImageFormats, MultiPageTiffGivesEachPage) {
    const auto dir = test::scratch_dir("image_formats_multipage");
    const std::string path = (dir / "pages.tif").string();
    std::vector<cv::Mat> pages;
    for (int i = 0; i < 3; ++i) pages.emplace_back(48, 64, CV_8UC3, cv::Scalar(10 * i, 100, 200));
    ASSERT_TRUE(cv::imwrite(path, pages));
    EXPECT_EQ(osm::count_pages(path), 3);
    for (int i = 0; i < 3; ++i) {
        const auto page = osm::read_map_page(path, {i + 1});
        EXPECT_EQ(page.pages, 3);
        ASSERT_EQ(page.image.type(), CV_8UC3);
        EXPECT_EQ(page.image.at<cv::Vec3b>(5, 5), cv::Vec3b(uchar(10 * i), 100, 200)) << "page " << i + 1;
        EXPECT_FALSE(page.georef);
    }
    const std::string m = message_of([&] { osm::read_map_page(path, {4}); });
    EXPECT_NE(m.find("pages.tif: has 3 pages, not 4"), std::string::npos) << m;
    const std::string png = (dir / "one.png").string();
    io::write_image(pages[0], png);
    EXPECT_EQ(osm::count_pages(png), 1);
    EXPECT_NE(message_of([&] { osm::read_map_page(png, {2}); }).find("has one page"), std::string::npos);
    EXPECT_THROW(osm::read_map_page(png, {0}), UsageError);
}

TEST(ImageFormats, PdfPagesAreRasterisedAtTheDpi) {
    const auto dir = test::scratch_dir("image_formats_pdf");
    const std::string path = (dir / "plan.pdf").string();
    // 288 x 144 pt (4 x 2 inch): page 1 ink in the left quarter, page 2 in the right quarter.
    test::write_text(path, test::pdf_of(288, 144, {{{0, 0, 72, 144}}, {{216, 0, 72, 144}, {0, 0, 10, 10}}}));
    EXPECT_EQ(osm::count_pages(path), 2);
    const auto p1 = osm::read_map_page(path);
    EXPECT_EQ(p1.pages, 2);
    ASSERT_EQ(p1.image.type(), CV_8UC3);
    EXPECT_EQ(p1.image.cols, 600);  // 4 inch at the default 150 dpi
    EXPECT_EQ(p1.image.rows, 300);
    EXPECT_EQ(p1.image.at<cv::Vec3b>(150, 50), cv::Vec3b(0, 0, 0));
    EXPECT_EQ(p1.image.at<cv::Vec3b>(150, 550), cv::Vec3b(255, 255, 255));
    const auto p2 = osm::read_map_page(path, {2, 75});
    EXPECT_EQ(p2.image.cols, 300);
    EXPECT_EQ(p2.image.at<cv::Vec3b>(75, 25), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(p2.image.at<cv::Vec3b>(75, 275), cv::Vec3b(0, 0, 0));
    EXPECT_NE(message_of([&] { osm::read_map_page(path, {3}); }).find("plan.pdf: has 2 pages, not 3"), std::string::npos);
    EXPECT_THROW(osm::read_map_page(path, {1, 5000}), UsageError);
    // The limit holds before the page is rendered: at 1200 dpi 4 x 2 inch is 11.5 Mpx.
    ::setenv("SAM_MAX_MEGAPIXELS", "10", 1);
    const std::string big = message_of([&] { osm::read_map_page(path, {1, 1200}); });
    ::unsetenv("SAM_MAX_MEGAPIXELS");
    EXPECT_NE(big.find("4800 x 2400 pixels (12 Mpx) is over the limit of 10 Mpx"), std::string::npos) << big;
    // A file cut short names the file.
    const std::string cut = (dir / "cut.pdf").string();
    test::write_text(cut, "%PDF-1.4\n1 0 obj\n<< /Type /Catalog");
    EXPECT_NE(message_of([&] { osm::read_map_page(cut); }).find("cut.pdf"), std::string::npos);
}

TEST(ImageFormats, GeoTiffKeepsItsGeoreferencing) {
    const auto dir = test::scratch_dir("image_formats_geotiff");
    const std::string path = (dir / "sat.tif").string();
    const double gt[6] = {500000, 0.5, 0, 1200000, 0, -0.5};
    cv::Mat band(48, 64, CV_8UC1, cv::Scalar(90));
    gdal_write("GTiff", path, {band, band, band}, {}, nullptr, gt, 32648);
    const auto page = osm::read_map_page(path);
    ASSERT_TRUE(page.georef);
    EXPECT_EQ(page.georef->crs, "EPSG:32648");
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(page.georef->geotransform[i], gt[i]);
    EXPECT_EQ(page.image.at<cv::Vec3b>(3, 3), cv::Vec3b(90, 90, 90));
    Sam sam;
    NodeProps np;
    np.x = 10;
    np.y = 20;
    sam.add_node(np);
    osm::set_georeference(sam, *page.georef);
    EXPECT_EQ(sam.props().crs, "EPSG:32648");
    ASSERT_TRUE(sam.props().geotransform);
    const auto& n = sam.node(*sam.nodes().begin());
    EXPECT_DOUBLE_EQ(*n.geo_x, 500000 + 0.5 * 10.5);
    EXPECT_DOUBLE_EQ(*n.geo_y, 1200000 - 0.5 * 20.5);
    // A plain TIFF has none.
    const std::string plain = (dir / "plain.tif").string();
    ASSERT_TRUE(cv::imwrite(plain, cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
    EXPECT_FALSE(osm::read_map_page(plain).georef);
}

// The stored image turned as a viewer shows it for EXIF/TIFF orientation o, with OpenCV's
// rotate and flip (not sam's apply_orientation, which is what is tested).
cv::Mat as_viewed(const cv::Mat& stored, int o) {
    cv::Mat out;
    switch (o) {
        case 2: cv::flip(stored, out, 1); break;
        case 3: cv::rotate(stored, out, cv::ROTATE_180); break;
        case 4: cv::flip(stored, out, 0); break;
        case 5: cv::transpose(stored, out); break;  // transpose: the stored top-left stays
        case 6: cv::rotate(stored, out, cv::ROTATE_90_CLOCKWISE); break;
        case 7: cv::rotate(stored, out, cv::ROTATE_90_CLOCKWISE), cv::flip(out, out, 0); break;  // transverse
        case 8: cv::rotate(stored, out, cv::ROTATE_90_COUNTERCLOCKWISE); break;
        default: out = stored.clone();
    }
    return out;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// A map whose every pixel differs, so that any turn or flip shows: 24 x 16, 8-bit BGR.
cv::Mat distinct_pixels() {
    cv::Mat m(16, 24, CV_8UC3);
    for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(10 * x), uchar(15 * y), uchar(x < 12 ? 40 : 220));
    return m;
}

std::uint32_t crc32(const unsigned char* p, std::size_t n) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

// A PNG chunk (length, type, data, CRC) inserted right after IHDR, or before IEND.
std::vector<unsigned char> with_chunk(std::vector<unsigned char> png, const char* type, const std::vector<unsigned char>& data,
                                      bool before_iend = false, std::uint32_t declared = 0xFFFFFFFFu) {
    const std::uint32_t len = declared == 0xFFFFFFFFu ? std::uint32_t(data.size()) : declared;
    std::vector<unsigned char> chunk = {uchar(len >> 24), uchar(len >> 16), uchar(len >> 8), uchar(len)};
    chunk.insert(chunk.end(), type, type + 4);
    chunk.insert(chunk.end(), data.begin(), data.end());
    const std::uint32_t crc = crc32(chunk.data() + 4, chunk.size() - 4);
    chunk.insert(chunk.end(), {uchar(crc >> 24), uchar(crc >> 16), uchar(crc >> 8), uchar(crc)});
    png.insert(before_iend ? png.end() - 12 : png.begin() + 33, chunk.begin(), chunk.end());
    return png;
}

// The TIFF with its IFD number ifd (0 = the first page's) written again at its end, holding one
// more SHORT tag (sorted in), and the header or the IFD before pointing at it: the strips and
// every other entry stay where they were.
std::vector<unsigned char> with_tiff_tag(std::vector<unsigned char> b, unsigned tag, unsigned value, int ifd_index = 0) {
    const bool le = b[0] == 'I';
    auto r16 = [&](std::size_t o) { return le ? unsigned(b[o] | (b[o + 1] << 8)) : unsigned((b[o] << 8) | b[o + 1]); };
    auto r32 = [&](std::size_t o) { return le ? r16(o) | (r16(o + 2) << 16) : (r16(o) << 16) | r16(o + 2); };
    std::vector<unsigned char> ifd;
    auto w16 = [&](unsigned v) {
        if (le) ifd.insert(ifd.end(), {uchar(v & 0xFF), uchar(v >> 8)});
        else ifd.insert(ifd.end(), {uchar(v >> 8), uchar(v & 0xFF)});
    };
    auto w32 = [&](unsigned v) { le ? (w16(v & 0xFFFF), w16(v >> 16)) : (w16(v >> 16), w16(v & 0xFFFF)); };
    std::size_t pointer = 4;  // where the offset of the IFD to rewrite is
    for (int i = 0; i < ifd_index; ++i) pointer = r32(pointer) + 2 + 12 * r16(r32(pointer));
    const std::size_t at = r32(pointer);
    const unsigned n = r16(at);
    w16(n + 1);
    bool added = false;
    for (unsigned e = 0; e <= n; ++e) {
        const bool last = e == n;
        if (!added && (last || r16(at + 2 + 12 * e) > tag)) {
            w16(tag), w16(3), w32(1), w16(value), w16(0);
            added = true;
        }
        if (!last) ifd.insert(ifd.end(), b.begin() + long(at + 2 + 12 * e), b.begin() + long(at + 14 + 12 * e));
    }
    w32(r32(at + 2 + 12 * n));  // the next IFD, as it was
    if (b.size() % 2) b.push_back(0);
    const auto off = static_cast<std::uint32_t>(b.size());
    b.insert(b.end(), ifd.begin(), ifd.end());
    for (int k = 0; k < 4; ++k) b[pointer + std::size_t(le ? k : 3 - k)] = uchar(off >> (8 * k));
    return b;
}

// A scanner TIFF with Orientation 2-8 comes out as a viewer shows it, and turned once only:
// OpenCV 4.6's TIFF decoder applies the tag itself, IMREAD_UNCHANGED or not (measured for
// strips, LZW, deflate, JPEG and YCbCr, band-interleaved, 16-bit tiled and 1-bit TIFFs), so
// decode_image leaves TIFF orientation to it. Both byte orders (GDAL writes the big-endian one).
TEST(ImageFormats, TiffOrientationIsAppliedOnce) {
    const auto dir = test::scratch_dir("image_formats_tiff_orientation");
    const cv::Mat stored = distinct_pixels();
    std::vector<cv::Mat> rgb;
    cv::split(stored, rgb);
    std::swap(rgb[0], rgb[2]);
    const std::string big = (dir / "big_endian.tif").string();
    gdal_write("GTiff", big, rgb, {"ENDIANNESS=BIG", "PHOTOMETRIC=RGB"});
    const auto mm = io::read_bytes(big);
    ASSERT_EQ(mm[0], 'M');
    const auto ii = encode(stored, ".tif");
    ASSERT_EQ(ii[0], 'I');
    for (const auto* tif : {&ii, &mm})
        for (int o = 1; o <= 8; ++o) {
            const cv::Mat m = io::decode_image(with_tiff_tag(*tif, 274, unsigned(o)), "scan.tif");
            EXPECT_TRUE(same_pixels(m, as_viewed(stored, o))) << char((*tif)[0]) << " orientation " << o;
        }
    // 16-bit grey too (OpenCV reads it on another path than 8-bit).
    cv::Mat grey, grey16;
    cv::cvtColor(stored, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(grey16, CV_16U, 257);
    cv::Mat viewed;
    cv::cvtColor(as_viewed(grey, 6), viewed, cv::COLOR_GRAY2BGR);
    EXPECT_TRUE(same_pixels(io::decode_image(with_tiff_tag(encode(grey16, ".tif"), 274, 6), "scan16.tif"), viewed));
    // Orientation 0 and 9 (out of range): libtiff keeps the stored pixels.
    for (unsigned o : {0u, 9u, 65535u}) EXPECT_TRUE(same_pixels(io::decode_image(with_tiff_tag(ii, 274, o), "odd.tif"), stored)) << o;
}

// The other pages of a TIFF are read by GDAL, which leaves them as stored: sam applies their
// Orientation tag (the page's own IFD). A GeoTIFF's geotransform turns with its pixels.
TEST(ImageFormats, TiffPageOrientationAndGeoreferencingTurnTogether) {
    const auto dir = test::scratch_dir("image_formats_tiff_pages_orientation");
    const cv::Mat stored = distinct_pixels();
    const std::string two = (dir / "two.tif").string();
    ASSERT_TRUE(cv::imwrite(two, std::vector<cv::Mat>{stored, stored}));
    for (int o : {1, 3, 6, 7, 8}) {
        const std::string path = (dir / ("page2_" + std::to_string(o) + ".tif")).string();
        const auto turned = with_tiff_tag(io::read_bytes(two), 274, unsigned(o), 1);
        test::write_text(path, std::string(turned.begin(), turned.end()));
        EXPECT_TRUE(same_pixels(osm::read_map_page(path, {1}).image, stored)) << o;  // page 1 has none
        EXPECT_TRUE(same_pixels(osm::read_map_page(path, {2}).image, as_viewed(stored, o))) << o;
    }
    // A GeoTIFF with Orientation 6 (90 degrees clockwise to view): the viewed top-left corner is
    // the stored bottom-left, the viewed bottom-right (16, 24) the stored top-right (24, 0).
    const double gt[6] = {500000, 0.5, 0, 1200000, 0, -0.5};
    std::vector<cv::Mat> rgb;
    cv::split(stored, rgb);
    std::swap(rgb[0], rgb[2]);
    const std::string geo = (dir / "geo.tif").string();
    gdal_write("GTiff", geo, rgb, {"PHOTOMETRIC=RGB"}, nullptr, gt, 32648);
    {
        const std::string path = (dir / "geo6.tif").string();
        const auto turned = with_tiff_tag(io::read_bytes(geo), 274, 6);
        test::write_text(path, std::string(turned.begin(), turned.end()));
        const auto page = osm::read_map_page(path);
        EXPECT_TRUE(same_pixels(page.image, as_viewed(stored, 6)));
        ASSERT_TRUE(page.georef);
        const auto& g = page.georef->geotransform;
        auto at = [&](double u, double v) { return std::pair<double, double>(g[0] + g[1] * u + g[2] * v, g[3] + g[4] * u + g[5] * v); };
        EXPECT_EQ(at(0, 0), std::make_pair(gt[0], gt[3] + gt[5] * 16));
        EXPECT_EQ(at(16, 24), std::make_pair(gt[0] + gt[1] * 24, gt[3]));
    }
}

// A PNG's eXIf chunk (a TIFF-structured EXIF block, no "Exif\0\0" prefix) gives its orientation:
// OpenCV 4.6 ignores the chunk, decode_image applies it like a JPEG's.
TEST(ImageFormats, PngExifOrientationIsApplied) {
    const cv::Mat stored = distinct_pixels();
    const auto png = encode(stored, ".png");
    for (bool le : {true, false})
        for (int o = 1; o <= 8; ++o) {
            const cv::Mat m = io::decode_image(with_chunk(png, "eXIf", exif_block(o, le)), "photo.png");
            EXPECT_TRUE(same_pixels(m, as_viewed(stored, o))) << le << " orientation " << o;
        }
    // After the image data (the chunk's place is not fixed), and with JPEG's "Exif\0\0" prefix
    // that some writers keep.
    EXPECT_TRUE(same_pixels(io::decode_image(with_chunk(png, "eXIf", exif_block(8, true), true), "late.png"), as_viewed(stored, 8)));
    auto prefixed = exif_block(3, false);
    prefixed.insert(prefixed.begin(), {'E', 'x', 'i', 'f', 0, 0});
    EXPECT_TRUE(same_pixels(io::decode_image(with_chunk(png, "eXIf", prefixed), "prefixed.png"), as_viewed(stored, 3)));
    // image_size gives the viewer's size from the header without decoding.
    const auto dir = test::scratch_dir("image_formats_png_exif");
    const auto path = dir / "turned.png";
    const auto turned = with_chunk(png, "eXIf", exif_block(6, true));
    test::write_text(path, std::string(turned.begin(), turned.end()));
    const io::ImageSize size = io::image_size(path.string());
    EXPECT_EQ(size.width, 16);
    EXPECT_EQ(size.height, 24);
}

// Odd or damaged metadata is ignored: the pixels come out as stored, nothing is read past a
// chunk or segment (the ASan stage of scripts/test runs this too).
TEST(ImageFormats, BadOrientationMetadataIsIgnored) {
    const cv::Mat stored = distinct_pixels();
    const auto png = encode(stored, ".png");
    auto put32 = [](std::vector<unsigned char>& t, std::size_t at, std::uint32_t v, bool le) {
        for (int k = 0; k < 4; ++k) t[at + std::size_t(k)] = uchar(v >> (8 * (le ? k : 3 - k)));
    };
    std::vector<std::pair<std::string, std::vector<unsigned char>>> blocks;
    for (bool le : {true, false}) {
        for (int o : {0, 9, 255}) blocks.emplace_back("orientation " + std::to_string(o), exif_block(o, le));
        auto b = exif_block(6, le);
        put32(b, 4, 0xFFFFFFF0u, le);  // IFD offset far past the block
        blocks.emplace_back("IFD offset past the end", b);
        b = exif_block(6, le);
        put32(b, 4, std::uint32_t(b.size() - 1), le);  // IFD's entry count cut in half
        blocks.emplace_back("IFD at the last byte", b);
        b = exif_block(6, le);
        put32(b, 14, 3, le);  // count 3 SHORTs: 6 bytes, so at an offset
        put32(b, 18, 0xFFFFFFFEu, le);
        blocks.emplace_back("value offset past the end", b);
        b = exif_block(6, le);
        b.resize(16);  // cut inside the entry
        blocks.emplace_back("cut inside the entry", b);
        blocks.emplace_back("header only", std::vector<unsigned char>(b.begin(), b.begin() + 4));
    }
    blocks.emplace_back("empty", std::vector<unsigned char>{});
    blocks.emplace_back("not TIFF", std::vector<unsigned char>{'X', 'X', 0, 42, 0, 0, 0, 8, 0, 0});
    for (const auto& [what, block] : blocks) {
        EXPECT_TRUE(same_pixels(io::decode_image(with_chunk(png, "eXIf", block), "odd.png"), stored)) << "eXIf: " << what;
        // The same blocks in a JPEG's APP1 segment.
        const auto jpg = encode(stored, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 95});
        std::vector<unsigned char> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
        app1.insert(app1.end(), block.begin(), block.end());
        app1[2] = uchar((app1.size() - 2) >> 8), app1[3] = uchar((app1.size() - 2) & 0xFF);
        auto odd = jpg;
        odd.insert(odd.begin() + 2, app1.begin(), app1.end());
        EXPECT_EQ(io::decode_image(odd, "odd.jpg").size(), stored.size()) << "APP1: " << what;
    }
    // 65535 entries declared in a block that holds one: the one is read, nothing past the block.
    for (bool le : {true, false}) {
        auto b = exif_block(6, le);
        b[le ? 8 : 9] = 0xFF, b[le ? 9 : 8] = 0xFF;
        b.resize(b.size() - 4);
        EXPECT_TRUE(same_pixels(io::decode_image(with_chunk(png, "eXIf", b), "many.png"), as_viewed(stored, 6))) << le;
    }
    // A chunk whose length runs past the file: check_png refuses it as cut short, not a crash.
    EXPECT_THROW(io::decode_image(with_chunk(png, "eXIf", exif_block(6, true), false, 0x7FFFFFF0u), "cut.png"), FormatError);
    // A TIFF whose IFD offset points past the file: OpenCV's decoder says so, named.
    auto tif = encode(stored, ".tif");
    put32(tif, 4, 0xFFFFFF00u, true);
    EXPECT_NE(message_of([&] { io::decode_image(tif, "bogus.tif"); }).find("bogus.tif"), std::string::npos);
}

// A 12-bit scan stored in 16 bits (0-4095) whose file says so, PNG sBIT or TIFF MaxSampleValue,
// is scaled by 255 / 4095 instead of / 257; without such a marker, or when the samples fill
// the 16 bits (left-aligned, as PNG asks), / 257 as before: ordinary 16-bit images are never
// stretched.
TEST(ImageFormats, TwelveBitScansAreScaledByTheirSignificantBits) {
    cv::Mat grey(8, 16, CV_16UC1);
    for (int x = 0; x < 16; ++x) grey.col(x).setTo(x * 273);  // 0 to 4095 in 16 steps
    const auto png = encode(grey, ".png");
    const cv::Mat dark = io::decode_image(png, "plain.png");
    EXPECT_EQ(dark.at<cv::Vec3b>(0, 15), cv::Vec3b(16, 16, 16));  // no marker: 4095 / 257, kept
    const cv::Mat m = io::decode_image(with_chunk(png, "sBIT", {12}), "scan12.png");
    EXPECT_EQ(m.at<cv::Vec3b>(0, 15), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(m.at<cv::Vec3b>(0, 8), cv::Vec3b(136, 136, 136));  // 2184 * 255 / 4095
    EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
    // Left-aligned 12-bit samples (value * 16) with sBIT 12: / 257.
    const cv::Mat shifted = io::decode_image(with_chunk(encode(grey * 16, ".png"), "sBIT", {12}), "shifted.png");
    EXPECT_EQ(shifted.at<cv::Vec3b>(0, 15), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(shifted.at<cv::Vec3b>(0, 8), cv::Vec3b(136, 136, 136));
    // A grey page without white is scaled by the declared range, not stretched to its maximum.
    const cv::Mat half = io::decode_image(with_chunk(encode(grey / 2, ".png"), "sBIT", {12}), "half.png");
    EXPECT_EQ(half.at<cv::Vec3b>(0, 15), cv::Vec3b(128, 128, 128));  // 2048 * 255 / 4095
    // RGB (three sBIT bytes) and RGBA (four; the alpha keeps / 257).
    cv::Mat bgr(4, 4, CV_16UC3, cv::Scalar(0, 2048, 4095)), bgra(4, 4, CV_16UC4, cv::Scalar(0, 2048, 4095, 65535));
    EXPECT_EQ(io::decode_image(with_chunk(encode(bgr, ".png"), "sBIT", {12, 12, 12}), "rgb.png").at<cv::Vec3b>(1, 1), cv::Vec3b(0, 128, 255));
    EXPECT_EQ(io::decode_image(with_chunk(encode(bgra, ".png"), "sBIT", {12, 12, 12, 16}), "rgba.png").at<cv::Vec3b>(1, 1),
              cv::Vec3b(0, 128, 255));
    // Odd sBIT chunks are ignored (/ 257): wrong length, 0 or more than 16 bits, 16 bits.
    for (const std::vector<unsigned char>& odd : std::vector<std::vector<unsigned char>>{{}, {12, 12}, {0}, {17}, {16}, {255}})
        EXPECT_EQ(io::decode_image(with_chunk(png, "sBIT", odd), "odd.png").at<cv::Vec3b>(0, 15), cv::Vec3b(16, 16, 16)) << odd.size();
    // TIFF: MaxSampleValue (281) 4095 in a 16-bit TIFF; samples above it keep / 257.
    const auto tif = encode(grey, ".tif");
    EXPECT_EQ(io::decode_image(tif, "plain.tif").at<cv::Vec3b>(0, 15), cv::Vec3b(16, 16, 16));
    EXPECT_EQ(io::decode_image(with_tiff_tag(tif, 281, 4095), "scan12.tif").at<cv::Vec3b>(0, 15), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(io::decode_image(with_tiff_tag(encode(grey * 16, ".tif"), 281, 4095), "full.tif").at<cv::Vec3b>(0, 15),
              cv::Vec3b(255, 255, 255));
    EXPECT_EQ(io::decode_image(with_tiff_tag(tif, 281, 65535), "max.tif").at<cv::Vec3b>(0, 15), cv::Vec3b(16, 16, 16));
    // A true 12-bit TIFF (BitsPerSample 12, which OpenCV scales to 16 bits) stays as it is, also
    // when it is so dark that the scaled samples are below 4096 and MaxSampleValue says 4095.
    const auto dir = test::scratch_dir("image_formats_12bit");
    const std::string packed = (dir / "packed12.tif").string();
    {
        GDALAllRegister();
        GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
        std::unique_ptr<GDALDataset> ds(mem->Create("", 16, 8, 1, GDT_UInt16, nullptr));
        cv::Mat values(8, 16, CV_16UC1, cv::Scalar(240));
        ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 16, 8, values.data, 16, 8, GDT_UInt16, 0, 0), CE_None);
        const char* opts[] = {"NBITS=12", nullptr};
        std::unique_ptr<GDALDataset>(GetGDALDriverManager()->GetDriverByName("GTiff")->CreateCopy(
                                         packed.c_str(), ds.get(), FALSE, const_cast<char**>(opts), nullptr, nullptr))
            .reset();
    }
    EXPECT_EQ(io::decode_image(with_tiff_tag(io::read_bytes(packed), 281, 4095), "packed12.tif").at<cv::Vec3b>(0, 0), cv::Vec3b(15, 15, 15));
}

// A little-endian TIFF written by hand: grey pages of 8, 12 (packed) or 16 bits, one strip each,
// samples given as 16-bit values.
std::vector<unsigned char> grey_tiff(const std::vector<std::pair<int, cv::Mat>>& pages) {
    std::vector<unsigned char> b = {'I', 'I', 42, 0, 0, 0, 0, 0};
    auto put16 = [&](std::size_t at, unsigned v) { b[at] = uchar(v & 0xFF), b[at + 1] = uchar(v >> 8); };
    auto put32 = [&](std::size_t at, unsigned v) { put16(at, v & 0xFFFF), put16(at + 2, v >> 16); };
    std::size_t link = 4;  // where the offset of the next IFD goes
    for (const auto& [bits, m] : pages) {
        std::vector<unsigned char> data;
        for (int y = 0; y < m.rows; ++y)
            for (int x = 0; x < m.cols; ++x) {
                const unsigned v = m.at<std::uint16_t>(y, x);
                if (bits == 8) data.push_back(uchar(v));
                if (bits == 16) data.insert(data.end(), {uchar(v & 0xFF), uchar(v >> 8)});
                if (bits == 12 && x % 2 == 0) {
                    const unsigned w = m.at<std::uint16_t>(y, x + 1);
                    data.insert(data.end(), {uchar(v >> 4), uchar(((v & 0xF) << 4) | (w >> 8)), uchar(w & 0xFF)});
                }
            }
        const std::size_t ifd = b.size();
        put32(link, unsigned(ifd));
        const unsigned strip = unsigned(ifd + 2 + 12 * 9 + 4);
        const unsigned entries[9][3] = {{256, 3, unsigned(m.cols)}, {257, 3, unsigned(m.rows)}, {258, 3, unsigned(bits)},
                                        {259, 3, 1}, {262, 3, 1}, {273, 4, strip}, {277, 3, 1}, {278, 3, unsigned(m.rows)},
                                        {279, 4, unsigned(data.size())}};
        b.resize(strip);
        put16(ifd, 9);
        for (int e = 0; e < 9; ++e) {
            const std::size_t at = ifd + 2 + 12 * std::size_t(e);
            put16(at, entries[e][0]), put16(at + 2, entries[e][1]), put32(at + 4, 1), put32(at + 8, entries[e][2]);
        }
        link = ifd + 2 + 12 * 9;
        b.insert(b.end(), data.begin(), data.end());
        if (b.size() % 2) b.push_back(0);
    }
    return b;
}

// TIFF pages after the first, read by GDAL as stored: 12-bit samples (BitsPerSample 12) are
// scaled by 255 / 4095, as OpenCV scales page 1, and a 16-bit page's MaxSampleValue counts
// as it does on page 1.
TEST(ImageFormats, TwelveBitTiffPagesAfterTheFirst) {
    const auto dir = test::scratch_dir("image_formats_12bit_pages");
    cv::Mat twelve(8, 16, CV_16UC1, cv::Scalar(0));
    twelve(cv::Rect(8, 0, 8, 8)).setTo(4095);
    twelve.col(4).setTo(2184);
    const std::string path = (dir / "pages12.tif").string();
    const auto bytes = grey_tiff({{12, twelve}, {12, twelve}, {8, cv::Mat(8, 16, CV_16UC1, cv::Scalar(100))}});
    test::write_text(path, std::string(bytes.begin(), bytes.end()));
    for (int page : {1, 2}) {
        const auto m = osm::read_map_page(path, {page});
        EXPECT_EQ(m.pages, 3);
        EXPECT_EQ(m.image.at<cv::Vec3b>(2, 12), cv::Vec3b(255, 255, 255)) << page;
        EXPECT_EQ(m.image.at<cv::Vec3b>(2, 4), cv::Vec3b(136, 136, 136)) << page;
        EXPECT_EQ(m.image.at<cv::Vec3b>(2, 1), cv::Vec3b(0, 0, 0)) << page;
    }
    EXPECT_EQ(osm::read_map_page(path, {3}).image.at<cv::Vec3b>(2, 2), cv::Vec3b(100, 100, 100));
    // 16-bit pages holding 0-4095: MaxSampleValue 4095 on page 2 only.
    const std::string sixteen = (dir / "pages16.tif").string();
    const auto plain = grey_tiff({{16, twelve}, {16, twelve}});
    const auto marked = with_tiff_tag(plain, 281, 4095, 1);
    test::write_text(sixteen, std::string(marked.begin(), marked.end()));
    EXPECT_EQ(osm::read_map_page(sixteen, {1}).image.at<cv::Vec3b>(2, 12), cv::Vec3b(16, 16, 16));
    EXPECT_EQ(osm::read_map_page(sixteen, {2}).image.at<cv::Vec3b>(2, 12), cv::Vec3b(255, 255, 255));
}

}  // namespace
}  // namespace sam
