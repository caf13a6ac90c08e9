#include "sam/io/image.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::io {

namespace {

enum class Format { png, jpeg, tiff, bmp, pnm, webp, unknown };

Format sniff(const std::vector<unsigned char>& b) {
    auto starts = [&](std::initializer_list<unsigned char> sig) {
        return b.size() >= sig.size() && std::equal(sig.begin(), sig.end(), b.begin());
    };
    if (starts({0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A})) return Format::png;
    if (starts({0xFF, 0xD8, 0xFF})) return Format::jpeg;
    if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42})) return Format::tiff;
    if (starts({'B', 'M'})) return Format::bmp;
    if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return Format::pnm;
    if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0) return Format::webp;
    return Format::unknown;
}

std::string format_name(Format f) {
    switch (f) {
        case Format::png: return "PNG";
        case Format::jpeg: return "JPEG";
        case Format::tiff: return "TIFF";
        case Format::bmp: return "BMP";
        case Format::pnm: return "PNM";
        case Format::webp: return "WebP";
        default: return "the";
    }
}

std::uint32_t be32(const unsigned char* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// Walks the PNG chunks: a file cut short has no IEND or a chunk running past the end.
void check_png(const std::vector<unsigned char>& b, const std::string& name) {
    std::size_t off = 8;
    while (off + 12 <= b.size()) {
        const std::uint32_t len = be32(&b[off]);
        if (off + 12 + std::size_t(len) > b.size()) break;
        if (std::memcmp(&b[off + 4], "IEND", 4) == 0) return;
        off += 12 + std::size_t(len);
    }
    throw FormatError(name, 0, "truncated PNG (no IEND chunk)");
}

void check_jpeg(const std::vector<unsigned char>& b, const std::string& name) {
    // The end-of-image marker, allowing a little trailing padding.
    const std::size_t from = b.size() > 4096 ? b.size() - 4096 : 0;
    for (std::size_t i = b.size(); i-- > from + 1;)
        if (b[i - 1] == 0xFF && b[i] == 0xD9) return;
    throw FormatError(name, 0, "truncated JPEG (no end-of-image marker)");
}

std::uint16_t be16(const unsigned char* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::int32_t le32(const unsigned char* p) {
    return static_cast<std::int32_t>(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24));
}

// The tags of the first IFD of a TIFF-structured block ("II"/"MM" header): a TIFF file, or
// the EXIF block of a JPEG's APP1 segment or a PNG's eXIf chunk. Every offset is checked
// against the block: bogus offsets, counts or truncation leave the tags at their defaults.
struct TiffTags {
    std::uint32_t width = 0, height = 0;  // ImageWidth (256), ImageLength (257); 0 when absent
    std::uint32_t bits = 0;               // BitsPerSample (258), the largest; 0 when absent
    int orientation = 1;                  // Orientation (274): 1 (also when absent or not 1-8) to 8
    std::uint32_t max_sample = 0;         // MaxSampleValue (281), else SMaxSampleValue (341); 0 when absent
};

// skip: the IFDs to pass first (a TIFF's page 2 is the second IFD, as GDAL's GTIFF_DIR:2).
TiffTags tiff_tags(const unsigned char* t, std::size_t n, int skip = 0) {
    TiffTags tags;
    if (n < 8) return tags;
    const bool le = t[0] == 'I' && t[1] == 'I';
    if (!le && !(t[0] == 'M' && t[1] == 'M')) return tags;
    auto u16 = [&](std::size_t o) { return le ? std::uint32_t(t[o] | (t[o + 1] << 8)) : std::uint32_t((t[o] << 8) | t[o + 1]); };
    auto u32 = [&](std::size_t o) { return le ? (u16(o) | (u16(o + 2) << 16)) : ((u16(o) << 16) | u16(o + 2)); };
    std::size_t ifd = u32(4);
    for (int i = 0; i < skip; ++i) {  // the next-IFD offset after each IFD's entries
        if (ifd > n || n - ifd < 2 || (n - ifd - 2) / 12 < u16(ifd) || n - ifd - 2 - 12 * std::size_t(u16(ifd)) < 4) return tags;
        ifd = u32(ifd + 2 + 12 * std::size_t(u16(ifd)));
    }
    if (ifd == 0 || ifd > n || n - ifd < 2) return tags;
    const std::size_t entries = u16(ifd);
    std::uint32_t smax = 0;
    for (std::size_t e = 0; e < entries && (n - ifd - 2) / 12 > e; ++e) {
        const std::size_t at = ifd + 2 + 12 * e;
        const std::uint32_t tag = u16(at), type = u16(at + 2), count = u32(at + 4);
        if (type != 3 && type != 4) continue;  // SHORT or LONG: all the tags read here
        // The largest of the first few values (MaxSampleValue has one per sample), inline
        // when they fit in 4 bytes, else at the offset the entry gives.
        const std::size_t size = type == 3 ? 2 : 4, k = std::min<std::uint32_t>(count, 4);
        std::size_t from = at + 8;
        if (k * size > 4) {
            from = u32(at + 8);
            if (from > n || n - from < k * size) continue;
        }
        std::uint32_t value = 0;
        for (std::size_t i = 0; i < k; ++i) value = std::max(value, type == 3 ? u16(from + 2 * i) : u32(from + 4 * i));
        if (tag == 256) tags.width = value;
        if (tag == 257) tags.height = value;
        if (tag == 258) tags.bits = value;
        if (tag == 274 && count == 1 && value >= 1 && value <= 8) tags.orientation = static_cast<int>(value);
        if (tag == 281) tags.max_sample = value;
        if (tag == 341) smax = value;
    }
    if (tags.max_sample == 0) tags.max_sample = smax;
    return tags;
}

// What a PNG says beyond its pixels: the eXIf chunk's orientation and, for a 16-bit image, the
// significant bits of its grey or colour samples (sBIT; alpha left out). Defaults where a chunk
// is absent, cut short or out of range.
struct PngInfo {
    int orientation = 1;
    int significant_bits = 0;  // 1-15 when sBIT says fewer than a 16-bit image's 16, else 0
};

PngInfo png_info(const std::vector<unsigned char>& b) {
    PngInfo info;
    if (b.size() < 33) return info;
    const int depth = b[24], colour = b[25];
    bool exif_seen = false;
    std::size_t off = 8;
    while (off + 12 <= b.size()) {
        const std::size_t len = be32(&b[off]);
        if (len > b.size() - off - 12) break;
        const unsigned char* data = &b[off + 8];
        if (std::memcmp(&b[off + 4], "IEND", 4) == 0) break;  // (eXIf may follow the IDAT chunks)
        if (!exif_seen && std::memcmp(&b[off + 4], "eXIf", 4) == 0) {
            exif_seen = true;
            // Some writers keep JPEG's "Exif\0\0" prefix, which the PNG extension leaves out.
            const std::size_t skip = len >= 6 && std::memcmp(data, "Exif\0\0", 6) == 0 ? 6 : 0;
            info.orientation = tiff_tags(data + skip, len - skip).orientation;
        }
        if (std::memcmp(&b[off + 4], "sBIT", 4) == 0 && depth == 16) {
            // Grey (0): one byte; RGB (2): three; grey + alpha (4): two; RGBA (6): four.
            const std::size_t samples = colour == 0 ? 1 : colour == 2 ? 3 : colour == 4 ? 1 : colour == 6 ? 3 : 0;
            const std::size_t expected = colour == 4 ? 2 : colour == 6 ? 4 : samples;
            if (samples > 0 && len == expected) {
                int bits = 0;
                for (std::size_t i = 0; i < samples; ++i) bits = std::max(bits, int(data[i]));
                const bool valid = std::all_of(data, data + samples, [](unsigned char v) { return v >= 1 && v <= 16; });
                info.significant_bits = valid && bits <= 15 ? bits : 0;
            }
        }
        off += 12 + len;
    }
    return info;
}

// Width and height from the header, where the format makes that cheap: PNG's IHDR, JPEG's
// start-of-frame marker, BMP's info header, a classic TIFF's first IFD, PNM's first line,
// WebP's VP8/VP8L/VP8X header. BigTIFF is bounded after decoding (and by OpenCV's own 1 Gpx
// check).
std::optional<ImageSize> header_size(const std::vector<unsigned char>& b, Format f) {
    if (f == Format::png && b.size() >= 24)
        return ImageSize{static_cast<int>(std::min<std::uint32_t>(be32(&b[16]), 0x7fffffff)),
                         static_cast<int>(std::min<std::uint32_t>(be32(&b[20]), 0x7fffffff))};
    if (f == Format::bmp && b.size() >= 26) return ImageSize{std::abs(le32(&b[18])), std::abs(le32(&b[22]))};
    if (f == Format::tiff && b.size() >= 8) {
        // The first page's ImageWidth (256) and ImageLength (257) tags. OpenCV reads its own
        // limit (OPENCV_IO_MAX_IMAGE_PIXELS) once, before main, so it is 1 Gpx whatever we set.
        const TiffTags tags = tiff_tags(b.data(), b.size());
        const std::uint32_t width = tags.width, height = tags.height;
        if (width == 0 || height == 0) return std::nullopt;  // OpenCV's decoder says what is wrong
        return ImageSize{static_cast<int>(std::min<std::uint32_t>(width, 0x7fffffff)),
                         static_cast<int>(std::min<std::uint32_t>(height, 0x7fffffff))};
    }
    if (f == Format::pnm) {
        // P1-P6: width and height are the first two numbers after the magic ('#' comments).
        std::size_t i = 2;
        std::uint32_t v[2] = {0, 0};
        for (int k = 0; k < 2; ++k) {
            while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
                if (b[i] == '#')
                    while (i < b.size() && b[i] != '\n') ++i;
                else
                    ++i;
            }
            if (i >= b.size() || !std::isdigit(b[i])) return std::nullopt;
            while (i < b.size() && std::isdigit(b[i]) && v[k] < 0x10000000) v[k] = v[k] * 10 + (b[i++] - '0');
        }
        if (v[0] == 0 || v[1] == 0) return std::nullopt;
        return ImageSize{static_cast<int>(v[0]), static_cast<int>(v[1])};
    }
    if (f == Format::webp && b.size() >= 30) {
        auto le16 = [&](std::size_t o) { return std::uint32_t(b[o] | (b[o + 1] << 8)); };
        if (std::memcmp(&b[12], "VP8 ", 4) == 0 && b[23] == 0x9d && b[24] == 0x01 && b[25] == 0x2a)
            return ImageSize{static_cast<int>(le16(26) & 0x3fff), static_cast<int>(le16(28) & 0x3fff)};
        if (std::memcmp(&b[12], "VP8L", 4) == 0 && b[20] == 0x2f) {
            const std::uint32_t bits = le16(21) | (le16(23) << 16);
            return ImageSize{static_cast<int>((bits & 0x3fff) + 1), static_cast<int>(((bits >> 14) & 0x3fff) + 1)};
        }
        if (std::memcmp(&b[12], "VP8X", 4) == 0) {
            const std::uint32_t w = (le16(24) | (std::uint32_t(b[26]) << 16)) + 1, h = (le16(27) | (std::uint32_t(b[29]) << 16)) + 1;
            return ImageSize{static_cast<int>(w), static_cast<int>(h)};
        }
        return std::nullopt;
    }
    if (f == Format::jpeg) {
        std::size_t i = 2;
        while (i + 4 <= b.size()) {
            if (b[i] != 0xFF) return std::nullopt;
            const unsigned char m = b[i + 1];
            if (m == 0xFF) {
                ++i;
                continue;
            }
            if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
                i += 2;
                continue;
            }
            const std::size_t len = be16(&b[i + 2]);
            const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
            if (sof && i + 9 <= b.size()) return ImageSize{be16(&b[i + 7]), be16(&b[i + 5])};
            if (len < 2) return std::nullopt;
            i += 2 + len;
        }
    }
    return std::nullopt;
}

std::string megapixels(double pixels) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", pixels / 1e6);
    return buf;
}

// libpng, libjpeg and libtiff report on stderr, not to OpenCV: "Corrupt JPEG data: premature
// end of data segment" comes with a decoded (partly grey) image. The capture takes their lines,
// so that they reach the user only inside our message naming the file, and so that a decoder
// that warned about corrupt data fails the read instead of passing a damaged map on.
class StderrCapture {
public:
    StderrCapture() {
        std::fflush(stderr);
        m_file = std::tmpfile();
        m_saved = m_file ? ::dup(STDERR_FILENO) : -1;
        if (m_saved < 0 || ::dup2(::fileno(m_file), STDERR_FILENO) < 0) release();
    }
    ~StderrCapture() { finish(); }
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    // Restores stderr and returns what was written to it meanwhile.
    std::string finish() {
        if (m_saved < 0) {
            release();
            return {};
        }
        std::fflush(stderr);
        ::dup2(m_saved, STDERR_FILENO);
        std::string text;
        std::rewind(m_file);
        char buf[4096];
        std::size_t n = 0;
        while ((n = std::fread(buf, 1, sizeof buf, m_file)) > 0 && text.size() < 65536) text.append(buf, n);
        release();
        return text;
    }

private:
    void release() {
        if (m_saved >= 0) ::close(m_saved);
        if (m_file) std::fclose(m_file);
        m_saved = -1;
        m_file = nullptr;
    }
    std::FILE* m_file = nullptr;
    int m_saved = -1;
};

// The decoder's lines, joined, without the library's own prefixes repeated.
std::string decoder_lines(const std::string& text) {
    std::string out;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(start, end - start);
        start = end + 1;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        // OpenCV's own log lines ("[ WARN:0@0.01] global ./modules/imgcodecs/src/grfmt_tiff.cpp
        // (704) readData ...") speak of its sources, not of the file: left out.
        if (line.empty() || line.find("./modules/") != std::string::npos || line.find("OpenCV(") != std::string::npos ||
            line.rfind("[ WARN", 0) == 0 || line.rfind("[ERROR", 0) == 0)
            continue;
        if (!out.empty()) out += "; ";
        out += line;
        if (out.size() > 300) {
            out += "...";
            break;
        }
    }
    return out;
}

// A decoder line that means the pixels are not the file's: the image is refused.
bool reports_corruption(const std::string& text) {
    for (const char* key : {"Corrupt JPEG data", "Premature end of JPEG file", "libpng error", "Read error on strip", "Read error on tile"})
        if (text.find(key) != std::string::npos) return true;
    return false;
}

// The EXIF orientation (tag 0x0112) of a JPEG's APP1 segment: 1 (upright, also when there is
// none) to 8. imdecode with IMREAD_UNCHANGED leaves the pixels as stored (OpenCV 4.6).
int jpeg_orientation(const std::vector<unsigned char>& b) {
    std::size_t i = 2;
    while (i + 4 <= b.size() && b[i] == 0xFF) {
        const unsigned char m = b[i + 1];
        if (m == 0xDA || m == 0xD9) break;  // start of scan: no metadata after it
        const std::size_t len = be16(&b[i + 2]);
        if (len < 2 || i + 2 + len > b.size()) break;
        if (m == 0xE1 && len >= 16 && std::memcmp(&b[i + 4], "Exif\0\0", 6) == 0)
            return tiff_tags(&b[i + 10], len - 8).orientation;  // the TIFF header follows "Exif\0\0"
        i += 2 + len;
    }
    return 1;
}

// A 16-bit image whose file says its samples have fewer significant bits, top = 2^bits - 1 (PNG
// sBIT) or the TIFF's MaxSampleValue: when no grey or colour sample is above top, the samples
// were stored as they came (a 12-bit scan's 0-4095), so they are scaled by 255 / top instead of
// / 257 (which would leave the map nearly black). Samples above top are left-aligned, as the
// PNG specification asks, and keep / 257. Alpha keeps / 257. Other images are left as they are.
void scale_significant_bits(cv::Mat& img, std::uint32_t top) {
    if (img.depth() != CV_16U || top == 0 || top >= 65535) return;
    std::vector<cv::Mat> planes;
    cv::split(img, planes);
    const int colour = img.channels() == 2 || img.channels() == 4 ? img.channels() - 1 : img.channels();
    double most = 0;
    for (int c = 0; c < colour; ++c) {
        double m = 0;
        cv::minMaxLoc(planes[std::size_t(c)], nullptr, &m);
        most = std::max(most, m);
    }
    if (most > double(top)) return;
    for (int c = 0; c < img.channels(); ++c)
        planes[std::size_t(c)].convertTo(planes[std::size_t(c)], CV_8U, c < colour ? 255.0 / double(top) : 1.0 / 257.0);
    cv::merge(planes, img);
}

}  // namespace

// The pixels as a viewer shows them: EXIF orientation 2-8 applied (OpenCV's own ExifTransform).
void orient(cv::Mat& img, int orientation) {
    cv::Mat t;
    switch (orientation) {
        case 2: cv::flip(img, t, 1); break;
        case 3: cv::flip(img, t, -1); break;
        case 4: cv::flip(img, t, 0); break;
        case 5: cv::transpose(img, t); break;
        case 6: cv::transpose(img, t), cv::flip(t, t, 1); break;
        case 7: cv::transpose(img, t), cv::flip(t, t, -1); break;
        case 8: cv::transpose(img, t), cv::flip(t, t, 0); break;
        default: return;
    }
    img = t;
}


std::size_t max_image_pixels() {
    if (const char* env = std::getenv("SAM_MAX_MEGAPIXELS")) {
        char* end = nullptr;
        const double mpx = std::strtod(env, &end);
        if (end != env && *end == '\0' && mpx > 0 && mpx <= 4096) return static_cast<std::size_t>(mpx * 1e6);
    }
    return default_max_image_pixels;
}

cv::Mat decode_image(const std::vector<unsigned char>& bytes, const std::string& name) {
    if (bytes.empty()) throw FormatError(name, 0, "empty file, not an image");
    const Format f = sniff(bytes);
    if (f == Format::unknown) throw FormatError(name, 0, "not an image (PNG, JPEG, TIFF, BMP, PNM or WebP expected)");
    if (f == Format::png) check_png(bytes, name);
    if (f == Format::jpeg) check_jpeg(bytes, name);
    const std::size_t limit = max_image_pixels();
    auto over_limit = [&](const std::string& size) {
        return FormatError(name, 0,
                           size + " is over the limit of " + megapixels(double(limit)) +
                               " Mpx for a map (downscale it, or raise the limit with SAM_MAX_MEGAPIXELS; docs/tools.md, Limits)");
    };
    if (const auto size = header_size(bytes, f)) {
        const double pixels = double(size->width) * double(size->height);
        if (size->width <= 0 || size->height <= 0) throw FormatError(name, 0, "image header gives a size of 0 pixels");
        if (pixels > double(limit))
            throw over_limit(std::to_string(size->width) + " x " + std::to_string(size->height) + " pixels (" + megapixels(pixels) + " Mpx)");
    }
    // OpenCV 4.6 reads this variable once, at its static initialisation (before main), so
    // this reaches it only in a child process; the header checks above and the check after
    // decoding are what bound a map here.
    ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(limit).c_str(), 0);
    cv::Mat img;
    std::string decoder;
    auto undecodable = [&] {
        const std::string lines = decoder_lines(decoder);
        return FormatError(name, 0, "cannot decode " + format_name(f) + " image (corrupt, cut short or unsupported)" +
                                        (lines.empty() ? "" : ": " + lines));
    };
    try {
        StderrCapture capture;
        try {
            img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
        } catch (...) {
            decoder = capture.finish();
            throw;
        }
        decoder = capture.finish();
    } catch (const cv::Exception& e) {
        if (std::string(e.what()).find("CV_IO_MAX_IMAGE") != std::string::npos) throw over_limit("the image");
        throw undecodable();
    }
    if (img.empty()) throw undecodable();
    if (reports_corruption(decoder)) throw FormatError(name, 0, "corrupt " + format_name(f) + " image data: " + decoder_lines(decoder));
    if (double(img.cols) * double(img.rows) > double(limit))
        throw over_limit(std::to_string(img.cols) + " x " + std::to_string(img.rows) + " pixels");
    // OpenCV 4.6's TIFF decoder applies the Orientation tag itself, IMREAD_UNCHANGED or not
    // (tests/io/image_formats_test.cpp, TiffOrientation...); its JPEG and PNG decoders do not.
    std::uint32_t top = 0;  // to_map_pixels: fewer significant bits than 16
    if (f == Format::jpeg) orient(img, jpeg_orientation(bytes));
    if (f == Format::png) {
        const PngInfo png = png_info(bytes);
        orient(img, png.orientation);
        if (png.significant_bits > 0) top = (1u << png.significant_bits) - 1;
    }
    if (f == Format::tiff) {
        // Only a 16-bit TIFF's: OpenCV scales 12-bit (BitsPerSample 12) samples to 16 bits itself.
        const TiffTags tags = tiff_tags(bytes.data(), bytes.size());
        if (tags.bits == 16) top = tags.max_sample;
    }
    return to_map_pixels(img, name, top);
}

int tiff_orientation(const std::vector<unsigned char>& bytes, int page) {
    return page >= 1 && bytes.size() >= 8 ? tiff_tags(bytes.data(), bytes.size(), page - 1).orientation : 1;
}

std::uint32_t tiff_stored_top(const std::vector<unsigned char>& bytes, int page) {
    if (page < 1 || bytes.size() < 8) return 0;
    const TiffTags tags = tiff_tags(bytes.data(), bytes.size(), page - 1);
    if (tags.bits > 8 && tags.bits < 16) return (1u << tags.bits) - 1;  // GDAL gives them as stored
    return tags.bits == 16 ? tags.max_sample : 0;
}

cv::Mat to_map_pixels(cv::Mat img, const std::string& name, std::uint32_t top) {
    scale_significant_bits(img, top);
    if (img.depth() != CV_8U) {
        cv::Mat tmp;
        double scale = img.depth() == CV_16U ? 1.0 / 257.0 : 1.0;
        img.convertTo(tmp, CV_8U, scale);
        img = tmp;
    }
    cv::Mat out;
    switch (img.channels()) {
        case 1: cv::cvtColor(img, out, cv::COLOR_GRAY2BGR); break;
        case 3: out = img; break;
        case 2: {
            // Grey + alpha (OpenCV's PNG decoder expands it to BGRA itself; GDAL gives two bands).
            cv::Mat bgra(img.rows, img.cols, CV_8UC4);
            const int from_to[] = {0, 0, 0, 1, 0, 2, 1, 3};
            cv::mixChannels(&img, 1, &bgra, 1, from_to, 4);
            return to_map_pixels(bgra, name);
        }
        case 4: {
            // Transparency is paper: composited over white (a CAD export's transparent
            // background would otherwise read as black ink).
            out.create(img.rows, img.cols, CV_8UC3);
            for (int y = 0; y < img.rows; ++y) {
                const auto* p = img.ptr<cv::Vec4b>(y);
                auto* q = out.ptr<cv::Vec3b>(y);
                for (int x = 0; x < img.cols; ++x) {
                    const int a = p[x][3];
                    for (int c = 0; c < 3; ++c) q[x][c] = static_cast<uchar>((p[x][c] * a + 255 * (255 - a) + 127) / 255);
                }
            }
            break;
        }
        default: throw FormatError(name, 0, "image has " + std::to_string(img.channels()) + " channels");
    }
    return out;
}

cv::Mat read_image(const std::string& path) { return decode_image(read_bytes(path), display_name(path)); }

ImageSize image_size(const std::string& path) {
    const auto b = read_bytes(path);
    const std::string name = display_name(path);
    if (sniff(b) == Format::png && b.size() >= 24) {
        check_png(b, name);
        const ImageSize stored = *header_size(b, Format::png);
        // Orientation 5-8 (eXIf) turns the image a quarter: the viewer's width is the stored height.
        return png_info(b).orientation >= 5 ? ImageSize{stored.height, stored.width} : stored;
    }
    const cv::Mat m = decode_image(b, name);
    return {m.cols, m.rows};
}

std::string encode_image(const cv::Mat& image, const std::string& path) {
    std::string ext = path == "-" ? ".png" : std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".jpeg") ext = ".jpg";
    if (ext != ".png" && ext != ".jpg") throw UsageError(path + ": image output must end in .png or .jpg");
    std::vector<unsigned char> buf;
    if (!cv::imencode(ext, image, buf)) throw IoError(path + ": cannot encode image");
    return std::string(buf.begin(), buf.end());
}

void write_image(const cv::Mat& image, const std::string& path, bool overwrite) {
    write_all(path, encode_image(image, path), overwrite);
}

}  // namespace sam::io
