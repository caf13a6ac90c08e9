// Map images: PNG, JPEG, TIFF, BMP, PNM, WebP through OpenCV, with structural checks so that a
// truncated file is an error instead of a silently grey image.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sam::io {

struct ImageSize {
    int width = 0;
    int height = 0;
};

// Decodes an image as 8-bit BGR (alpha dropped, grey expanded). "-" = stdin.
// Throws IoError (missing/unreadable) or FormatError (unknown format, truncated, undecodable).
cv::Mat read_image(const std::string& path);
cv::Mat decode_image(const std::vector<unsigned char>& bytes, const std::string& name);

// Width and height from the file header alone where the format allows (PNG, JPEG), else by
// decoding.
ImageSize image_size(const std::string& path);

// Writes PNG or JPEG (by extension; "-" = PNG on stdout) atomically.
void write_image(const cv::Mat& image, const std::string& path, bool overwrite = true);

}  // namespace sam::io
