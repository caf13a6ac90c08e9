#include "sam/io/image.hpp"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

std::vector<unsigned char> encode(const cv::Mat& m, const char* ext) {
    std::vector<unsigned char> buf;
    cv::imencode(ext, m, buf);
    return buf;
}

cv::Mat sample(int channels) {
    cv::Mat m(40, 60, CV_8UC(channels));
    cv::randu(m, 0, 255);
    return m;
}

TEST(ImageTest, DecodesPngJpegAndDropsAlpha) {
    const cv::Mat rgba = sample(4);
    const cv::Mat a = io::decode_image(encode(rgba, ".png"), "a.png");
    EXPECT_EQ(a.channels(), 3);
    EXPECT_EQ(a.cols, 60);
    const cv::Mat g = io::decode_image(encode(sample(1), ".png"), "g.png");
    EXPECT_EQ(g.channels(), 3);
    const cv::Mat j = io::decode_image(encode(sample(3), ".jpg"), "j.jpg");
    EXPECT_EQ(j.rows, 40);
}

TEST(ImageTest, TruncatedAndForeignFilesAreFormatErrors) {
    auto png = encode(sample(3), ".png");
    png.resize(png.size() / 2);
    EXPECT_THROW(io::decode_image(png, "cut.png"), FormatError);
    auto jpg = encode(sample(3), ".jpg");
    jpg.resize(jpg.size() - 10);
    EXPECT_THROW(io::decode_image(jpg, "cut.jpg"), FormatError);
    const std::string text = "hello, not an image";
    EXPECT_THROW(io::decode_image({text.begin(), text.end()}, "x.png"), FormatError);
    EXPECT_THROW(io::decode_image({}, "empty.png"), FormatError);
    try {
        io::decode_image(png, "cut.png");
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("cut.png"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
    }
}

TEST(ImageTest, SizeFromHeaderAndWrite) {
    const auto dir = test::scratch_dir("image_size");
    const auto p = (dir / "m.png").string();
    io::write_image(sample(3), p);
    const auto s = io::image_size(p);
    EXPECT_EQ(s.width, 60);
    EXPECT_EQ(s.height, 40);
    EXPECT_THROW(io::read_image((dir / "missing.png").string()), IoError);
    EXPECT_THROW(io::write_image(sample(3), (dir / "m.gif").string()), UsageError);
}

}  // namespace
}  // namespace sam
