#include "sam/osm/raster.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>

#include <unistd.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_vsi.h>
#include <gdal_frmts.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/image.hpp"
#include "sam/osm/geo.hpp"

namespace sam::osm {
namespace {

// Only the two drivers read here: GDALAllRegister would cost every map the start of them all.
// (geo.cpp's GDALAllRegister, where a tool needs it, skips drivers already registered.)
void init_drivers() {
    static std::once_flag once;
    std::call_once(once, [] {
        GDALRegister_GTiff();
        GDALRegister_PDF();
        CPLSetErrorHandler(CPLQuietErrorHandler);  // our messages name the file instead
    });
}

// GDAL's reason, or what a file it cannot open without one usually is.
std::string gdal_error() {
    const char* m = CPLGetLastErrorMsg();
    return (m && *m) ? std::string(m) : std::string("corrupt, cut short or unsupported");
}

enum class Kind { pdf, tiff, other };

Kind kind_of(const unsigned char* b, std::size_t n) {
    if (n >= 5 && std::memcmp(b, "%PDF-", 5) == 0) return Kind::pdf;
    if (n >= 4 && (std::memcmp(b, "II*\0", 4) == 0 || std::memcmp(b, "MM\0*", 4) == 0 || std::memcmp(b, "II+\0", 4) == 0 ||
                   std::memcmp(b, "MM\0+", 4) == 0))
        return Kind::tiff;
    return Kind::other;
}

// The file's bytes as a GDAL /vsimem/ file (not copied), for stdin as for files.
class MemFile {
public:
    explicit MemFile(const std::vector<unsigned char>& bytes) {
        static std::atomic<unsigned> serial{0};
        m_path = "/vsimem/sam_page_" + std::to_string(::getpid()) + "_" + std::to_string(serial++);
        VSILFILE* f = VSIFileFromMemBuffer(m_path.c_str(), const_cast<GByte*>(bytes.data()), bytes.size(), FALSE);
        if (f) VSIFCloseL(f);
    }
    ~MemFile() { VSIUnlink(m_path.c_str()); }
    MemFile(const MemFile&) = delete;
    MemFile& operator=(const MemFile&) = delete;
    const std::string& path() const { return m_path; }

private:
    std::string m_path;
};

std::string dpi_option(double dpi) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "DPI=%g", dpi);
    return buf;
}

using Dataset = std::unique_ptr<GDALDataset>;

Dataset open(const std::string& spec, Kind kind, double dpi) {
    const std::string dpi_text = dpi_option(dpi);
    const char* pdf_options[] = {dpi_text.c_str(), nullptr};
    const char* pdf_driver[] = {"PDF", nullptr};
    const char* tiff_driver[] = {"GTiff", nullptr};
    CPLErrorReset();
    return Dataset(GDALDataset::Open(spec.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY,
                                     kind == Kind::pdf ? pdf_driver : tiff_driver, kind == Kind::pdf ? pdf_options : nullptr,
                                     nullptr));
}

int subdataset_count(GDALDataset& ds) {
    int n = 0;
    if (char** md = ds.GetMetadata("SUBDATASETS"))
        for (; md[n]; ++n) {
        }
    return std::max(1, n / 2);  // SUBDATASET_i_NAME and SUBDATASET_i_DESC
}

std::string page_spec(Kind kind, int page, const std::string& path) {
    if (page == 1 && kind == Kind::tiff) return path;
    return std::string(kind == Kind::pdf ? "PDF:" : "GTIFF_DIR:") + std::to_string(page) + ":" + path;
}

std::string mpx(double pixels) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", pixels / 1e6);
    return buf;
}

// The page's pixels, bounded by the pixel limit before they are read (a PDF page is rendered
// only here, at the size its DPI gave).
cv::Mat read_pixels(GDALDataset& ds, const std::string& name, const std::string& at, std::uint32_t top = 0) {
    const int w = ds.GetRasterXSize(), h = ds.GetRasterYSize(), bands = ds.GetRasterCount();
    if (w <= 0 || h <= 0 || bands <= 0) throw FormatError(name, 0, at + "has no pixels");
    const double pixels = double(w) * double(h);
    const std::size_t limit = io::max_image_pixels();
    if (pixels > double(limit))
        throw FormatError(name, 0,
                          at + std::to_string(w) + " x " + std::to_string(h) + " pixels (" + mpx(pixels) + " Mpx) is over the limit of " +
                              mpx(double(limit)) + " Mpx for a map (a PDF: a lower --dpi; else downscale it, or raise the limit with "
                              "SAM_MAX_MEGAPIXELS; docs/tools.md, Limits)");
    GDALRasterBand* first = ds.GetRasterBand(1);
    auto failed = [&] { return FormatError(name, 0, at + "cannot read its pixels (" + gdal_error() + ")"); };
    if (bands == 1 && first->GetColorInterpretation() == GCI_PaletteIndex && first->GetColorTable()) {
        cv::Mat index(h, w, CV_16UC1);
        if (first->RasterIO(GF_Read, 0, 0, w, h, index.data, w, h, GDT_UInt16, 0, static_cast<GSpacing>(index.step)) != CE_None)
            throw failed();
        const GDALColorTable* table = first->GetColorTable();
        const int entries = table->GetColorEntryCount();
        cv::Mat bgra(h, w, CV_8UC4);
        for (int y = 0; y < h; ++y) {
            const auto* p = index.ptr<std::uint16_t>(y);
            auto* q = bgra.ptr<cv::Vec4b>(y);
            for (int x = 0; x < w; ++x) {
                const GDALColorEntry* e = p[x] < entries ? table->GetColorEntry(p[x]) : nullptr;
                q[x] = e ? cv::Vec4b(uchar(e->c3), uchar(e->c2), uchar(e->c1), uchar(e->c4)) : cv::Vec4b(255, 255, 255, 255);
            }
        }
        return io::to_map_pixels(bgra, name);
    }
    // Grey, grey + alpha, RGB, RGBA; more bands (multispectral): the first three as RGB.
    const int n = bands >= 3 ? std::min(bands, 4) : bands;
    const int use = bands > 4 ? 3 : n;
    const bool sixteen = first->GetRasterDataType() == GDT_UInt16 || first->GetRasterDataType() == GDT_Int16;
    const int depth = sixteen ? CV_16U : CV_8U;
    const GDALDataType type = sixteen ? GDT_UInt16 : GDT_Byte;
    cv::Mat img(h, w, CV_MAKETYPE(depth, use));
    std::vector<int> band_list(use);
    for (int i = 0; i < use; ++i) band_list[i] = i + 1;
    const GSpacing elem = sixteen ? 2 : 1;
    if (ds.RasterIO(GF_Read, 0, 0, w, h, img.data, w, h, type, use, band_list.data(), elem * use, static_cast<GSpacing>(img.step),
                    elem, nullptr) != CE_None)
        throw failed();
    if (use == 3) cv::cvtColor(img, img, cv::COLOR_RGB2BGR);
    if (use == 4) cv::cvtColor(img, img, cv::COLOR_RGBA2BGRA);
    return io::to_map_pixels(img, name, sixteen ? top : 0);
}

// A TIFF page's georeferencing for its pixels as turned by its Orientation tag (GDAL's
// geotransform is for the pixels as stored, width x height): viewed (u, v) is stored
// (x, y) = (a + b u + c v, d + e u + f v), composed into the geotransform.
void orient_georef(std::optional<PageGeoref>& ref, int orientation, double width, double height) {
    if (!ref || orientation < 2 || orientation > 8) return;
    const double W = width, H = height;
    // {a, b, c, d, e, f} for orientations 2-8 (flip, 180, flip vertically, transpose, 90
    // clockwise, transverse, 90 counter-clockwise).
    const double m[7][6] = {{W, -1, 0, 0, 0, 1}, {W, -1, 0, H, 0, -1}, {0, 1, 0, H, 0, -1}, {0, 0, 1, 0, 1, 0},
                            {0, 0, 1, H, -1, 0}, {W, 0, -1, H, -1, 0}, {W, 0, -1, 0, 1, 0}};
    const double* k = m[orientation - 2];
    auto& g = ref->geotransform;
    const std::array<double, 6> s = g;
    for (int r = 0; r < 6; r += 3) {
        g[std::size_t(r)] = s[std::size_t(r)] + s[std::size_t(r + 1)] * k[0] + s[std::size_t(r + 2)] * k[3];
        g[std::size_t(r + 1)] = s[std::size_t(r + 1)] * k[1] + s[std::size_t(r + 2)] * k[4];
        g[std::size_t(r + 2)] = s[std::size_t(r + 1)] * k[2] + s[std::size_t(r + 2)] * k[5];
    }
}

std::optional<PageGeoref> georef_of(GDALDataset& ds) {
    double gt[6];
    if (ds.GetGeoTransform(gt) != CE_None) return std::nullopt;
    if (gt[0] == 0 && gt[1] == 1 && gt[2] == 0 && gt[3] == 0 && gt[4] == 0 && gt[5] == 1) return std::nullopt;
    const OGRSpatialReference* srs = ds.GetSpatialRef();
    if (!srs || srs->IsEmpty()) return std::nullopt;
    char* wkt = nullptr;
    if (srs->exportToWkt(&wkt) != OGRERR_NONE || !wkt) return std::nullopt;
    const std::string text = wkt;
    CPLFree(wkt);
    PageGeoref ref;
    try {
        ref.crs = normalise_crs(text);  // EPSG:code where it is the same CRS, as sam-synth writes it
    } catch (const Error&) {
        ref.crs = text;
    }
    std::copy(gt, gt + 6, ref.geotransform.begin());
    return ref;
}

}  // namespace

int count_pages(const std::string& path) {
    const std::string name = io::display_name(path);
    unsigned char head[8] = {};
    std::size_t n = 0;
    if (path != "-") {
        std::FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) throw IoError(name + ": cannot open: " + std::strerror(errno));
        n = std::fread(head, 1, sizeof head, f);
        std::fclose(f);
    }
    const Kind kind = kind_of(head, n);
    if (kind == Kind::other) return 1;
    init_drivers();
    Dataset ds = open(path, kind, default_pdf_dpi);
    if (!ds) throw FormatError(name, 0, std::string("cannot open as ") + (kind == Kind::pdf ? "PDF" : "TIFF") + " (" + gdal_error() + ")");
    return subdataset_count(*ds);
}

MapPage read_map_page(const std::string& path, const PageOptions& options) {
    if (options.page < 1) throw UsageError("--page " + std::to_string(options.page) + ": pages count from 1");
    if (!(options.dpi >= 10 && options.dpi <= 1200)) throw UsageError("--dpi " + dpi_option(options.dpi).substr(4) + " is outside 10-1200");
    const auto bytes = io::read_bytes(path);
    const std::string name = io::display_name(path);
    const Kind kind = kind_of(bytes.data(), bytes.size());
    MapPage out;
    if (kind == Kind::other) {
        if (options.page > 1) throw FormatError(name, 0, "has one page, not " + std::to_string(options.page) + " (only PDF and TIFF have pages)");
        out.image = io::decode_image(bytes, name);
        return out;
    }
    init_drivers();
    const MemFile mem(bytes);
    Dataset ds = open(mem.path(), kind, options.dpi);
    if (!ds) {
        // A TIFF GDAL cannot open: OpenCV's decoder says what is wrong with it, in its words.
        if (kind == Kind::tiff && options.page == 1) {
            out.image = io::decode_image(bytes, name);
            return out;
        }
        throw FormatError(name, 0, std::string("cannot open as ") + (kind == Kind::pdf ? "PDF" : "TIFF") + " (" + gdal_error() + ")");
    }
    out.pages = subdataset_count(*ds);
    if (options.page > out.pages)
        throw FormatError(name, 0, "has " + std::to_string(out.pages) + (out.pages == 1 ? " page" : " pages") + ", not " +
                                       std::to_string(options.page));
    if (kind == Kind::tiff && options.page == 1) {
        // Page 1 through OpenCV as every image (its truncation checks, and it applies the
        // Orientation tag); GDAL for the georeferencing, turned alike.
        out.image = io::decode_image(bytes, name);
        out.georef = georef_of(*ds);
        orient_georef(out.georef, io::tiff_orientation(bytes, 1), ds->GetRasterXSize(), ds->GetRasterYSize());
        return out;
    }
    const std::string at = out.pages > 1 ? "page " + std::to_string(options.page) + ": " : std::string();
    if (out.pages > 1 || kind == Kind::tiff) {
        Dataset page = open(page_spec(kind, options.page, mem.path()), kind, options.dpi);
        if (!page) throw FormatError(name, 0, at + "cannot open (" + gdal_error() + ")");
        ds = std::move(page);
    }
    out.image = read_pixels(*ds, name, at, kind == Kind::tiff ? io::tiff_stored_top(bytes, options.page) : 0);
    if (kind == Kind::tiff) {
        // GDAL leaves the page as stored: its Orientation tag is applied here, as OpenCV does
        // for page 1 (docs/tools.md, Conventions: map images).
        const int orientation = io::tiff_orientation(bytes, options.page);
        io::orient(out.image, orientation);
        out.georef = georef_of(*ds);
        orient_georef(out.georef, orientation, ds->GetRasterXSize(), ds->GetRasterYSize());
    }
    if (kind == Kind::pdf) out.dpi = options.dpi;
    return out;
}

void set_georeference(Sam& sam, const PageGeoref& ref) {
    auto& gp = sam.props();
    gp.crs = ref.crs;
    gp.geotransform = ref.geotransform;
    const auto& g = ref.geotransform;
    for (auto v : sam.nodes()) {
        auto& n = sam.node(v);
        const double u = n.x + 0.5, w = n.y + 0.5;
        n.geo_x = g[0] + g[1] * u + g[2] * w;
        n.geo_y = g[3] + g[4] * u + g[5] * w;
    }
}

}  // namespace sam::osm
