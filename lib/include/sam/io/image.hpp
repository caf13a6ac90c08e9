// Map images: PNG, JPEG, TIFF, BMP, PNM, WebP through OpenCV, with structural checks so that a
// truncated file is an error instead of a silently grey image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sam::io {

struct ImageSize {
    int width = 0;
    int height = 0;
};

// The most pixels a map image may have (100 Mpx: 10000 x 10000): reading one costs about
// 30 bytes a pixel in sam-read (eval/bench_memory.sh), so 100 Mpx is about 3 GB. The
// environment variable SAM_MAX_MEGAPIXELS raises or lowers it. A larger image is refused with
// FormatError, from its header where the format allows, before it is decoded.
inline constexpr std::size_t default_max_image_pixels = 100'000'000;
std::size_t max_image_pixels();

// Decodes an image as 8-bit BGR (alpha composited over white, grey expanded, 16 bit scaled to
// 8 (/ 257, or by 255 / (2^bits - 1) for samples that a PNG's sBIT or a 16-bit TIFF's
// MaxSampleValue says have fewer bits, stored unshifted: docs/tools.md), palette expanded, the
// orientation of a JPEG's EXIF, a PNG's eXIf chunk or a TIFF's tag applied so that the map is
// upright as a viewer shows it). A TIFF's first page only (sam/osm/raster.hpp reads the
// others, PDF and GeoTIFF georeferencing). "-" = stdin.
// Throws IoError (missing/unreadable) or FormatError (unknown format, truncated, undecodable).
cv::Mat read_image(const std::string& path);
cv::Mat decode_image(const std::vector<unsigned char>& bytes, const std::string& name);

// Decoded pixels (8 or 16 bit; 1 grey, 2 grey+alpha, 3 BGR or 4 BGRA channels) as a map's 8-bit
// BGR, as decode_image gives them; FormatError naming name for another channel count. top: the
// largest value 16-bit samples can have when the file says they have fewer bits (0: none
// said), as decode_image applies it (docs/tools.md, Conventions: map images).
cv::Mat to_map_pixels(cv::Mat pixels, const std::string& name, std::uint32_t top = 0);

// That top for a TIFF page read as stored (GDAL): 2^bits - 1 for BitsPerSample 9-15, a 16-bit
// page's MaxSampleValue (or SMaxSampleValue), else 0.
std::uint32_t tiff_stored_top(const std::vector<unsigned char>& bytes, int page);

// The Orientation tag (274) of a TIFF's page (1 = the first IFD): 1 (upright) to 8, 1 where
// there is none, it is out of range or the file is not a TIFF. OpenCV applies it to the first
// page in decode_image; GDAL, which reads the other pages, does not: orient() turns them.
int tiff_orientation(const std::vector<unsigned char>& bytes, int page);

// The pixels turned and flipped as an image viewer shows them for EXIF/TIFF orientation 2-8
// (1 or another value: left as they are).
void orient(cv::Mat& pixels, int orientation);

// Width and height from the file header alone where the format allows (PNG, JPEG; a PNG's
// eXIf orientation 5-8 swaps them), else by decoding.
ImageSize image_size(const std::string& path);

// The bytes of image as PNG or JPEG, chosen by path's extension ("-" = PNG); UsageError for
// another extension.
std::string encode_image(const cv::Mat& image, const std::string& path);

// Writes PNG or JPEG (by extension; "-" = PNG on stdout) atomically.
void write_image(const cv::Mat& image, const std::string& path, bool overwrite = true);

}  // namespace sam::io
