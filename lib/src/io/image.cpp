#include "sam/io/image.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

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

}  // namespace

cv::Mat decode_image(const std::vector<unsigned char>& bytes, const std::string& name) {
    if (bytes.empty()) throw FormatError(name, 0, "empty file, not an image");
    const Format f = sniff(bytes);
    if (f == Format::unknown) throw FormatError(name, 0, "not an image (PNG, JPEG, TIFF, BMP, PNM or WebP expected)");
    if (f == Format::png) check_png(bytes, name);
    if (f == Format::jpeg) check_jpeg(bytes, name);
    cv::Mat img;
    try {
        img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        throw FormatError(name, 0, std::string("cannot decode image: ") + e.what());
    }
    if (img.empty()) throw FormatError(name, 0, "cannot decode image (corrupt or unsupported)");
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
        case 4: cv::cvtColor(img, out, cv::COLOR_BGRA2BGR); break;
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
        return {static_cast<int>(be32(&b[16])), static_cast<int>(be32(&b[20]))};
    }
    const cv::Mat m = decode_image(b, name);
    return {m.cols, m.rows};
}

void write_image(const cv::Mat& image, const std::string& path, bool overwrite) {
    std::string ext = path == "-" ? ".png" : std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".jpeg") ext = ".jpg";
    if (ext != ".png" && ext != ".jpg") throw UsageError(path + ": image output must end in .png or .jpg");
    std::vector<unsigned char> buf;
    if (!cv::imencode(ext, image, buf)) throw IoError(path + ": cannot encode image");
    write_all(path, std::string(buf.begin(), buf.end()), overwrite);
}

}  // namespace sam::io
