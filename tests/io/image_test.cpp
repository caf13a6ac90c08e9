#include "sam/io/image.hpp"

#include <cstdlib>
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

// A transparent background is paper (white), not black ink; opaque pixels keep their colour.
TEST(ImageTest, TransparencyIsCompositedOverWhite) {
    cv::Mat rgba(10, 10, CV_8UC4, cv::Scalar(0, 0, 0, 0));            // fully transparent black
    rgba.at<cv::Vec4b>(5, 5) = cv::Vec4b(10, 20, 30, 255);             // an opaque ink pixel
    rgba.at<cv::Vec4b>(2, 2) = cv::Vec4b(0, 0, 0, 128);                // half transparent black
    const cv::Mat a = io::decode_image(encode(rgba, ".png"), "a.png");
    EXPECT_EQ(a.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(a.at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
    EXPECT_NEAR(a.at<cv::Vec3b>(2, 2)[0], 127, 1);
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


std::string message_of(const std::vector<unsigned char>& bytes, const std::string& name) {
    try {
        io::decode_image(bytes, name);
    } catch (const FormatError& e) {
        return e.what();
    }
    return "(decoded)";
}

// A map whose header declares more pixels than the limit is refused before it is decoded
// (a 1 MB PNG of 20000 x 20000 used to take sam-read past 5.7 GB).
TEST(ImageTest, ImagesOverThePixelLimitAreRefusedFromTheHeader) {
    auto png = encode(sample(3), ".png");
    // IHDR's width and height, big-endian at bytes 16 and 20: 20000 x 20000. The CRC no longer
    // matches, which does not matter: nothing is decoded.
    for (int at : {16, 20}) {
        png[at] = 0, png[at + 1] = 0, png[at + 2] = 0x4e, png[at + 3] = 0x20;
    }
    const std::string m = message_of(png, "huge.png");
    EXPECT_NE(m.find("huge.png"), std::string::npos) << m;
    EXPECT_NE(m.find("20000 x 20000 pixels (400 Mpx) is over the limit of 100 Mpx"), std::string::npos) << m;

    auto jpg = encode(sample(3), ".jpg");
    // The start-of-frame marker holds height then width.
    for (std::size_t i = 2; i + 9 < jpg.size(); ++i)
        if (jpg[i] == 0xFF && jpg[i + 1] == 0xC0) {
            jpg[i + 5] = 0x4e, jpg[i + 6] = 0x20, jpg[i + 7] = 0x4e, jpg[i + 8] = 0x20;
            break;
        }
    EXPECT_NE(message_of(jpg, "huge.jpg").find("20000 x 20000 pixels"), std::string::npos) << message_of(jpg, "huge.jpg");
}

// SAM_MAX_MEGAPIXELS moves the limit, for every format: TIFF has no header check of ours and
// is bounded after decoding.
TEST(ImageTest, PixelLimitFollowsTheEnvironment) {
    ::setenv("SAM_MAX_MEGAPIXELS", "0.001", 1);  // 1000 pixels; the sample has 2400
    const std::string png = message_of(encode(sample(3), ".png"), "a.png");
    const std::string tif = message_of(encode(sample(3), ".tif"), "a.tif");
    ::unsetenv("SAM_MAX_MEGAPIXELS");
    EXPECT_NE(png.find("over the limit"), std::string::npos) << png;
    EXPECT_NE(tif.find("over the limit"), std::string::npos) << tif;
    EXPECT_EQ(io::decode_image(encode(sample(3), ".tif"), "a.tif").cols, 60);
}

// libjpeg decodes a JPEG cut short, with an end marker appended, into a partly grey picture and
// a warning on stderr; that map is refused, and the decoder's words come only in our message.
TEST(ImageTest, CorruptJpegDataIsRefusedWithTheDecodersReason) {
    cv::Mat m(200, 300, CV_8UC3);
    cv::randu(m, 0, 255);
    auto jpg = encode(m, ".jpg");
    jpg.resize(jpg.size() / 2);
    jpg.push_back(0xFF);
    jpg.push_back(0xD9);
    testing::internal::CaptureStderr();
    const std::string msg = message_of(jpg, "cut.jpg");
    const std::string leaked = testing::internal::GetCapturedStderr();
    EXPECT_NE(msg.find("cut.jpg"), std::string::npos) << msg;
    EXPECT_NE(msg.find("corrupt JPEG image data"), std::string::npos) << msg;
    EXPECT_EQ(leaked, "");
}

TEST(ImageTest, CorruptPngDataSaysSoWithoutRawDecoderLines) {
    cv::Mat m(200, 300, CV_8UC3);
    cv::randu(m, 0, 255);
    auto png = encode(m, ".png");
    for (std::size_t i = 100; i < png.size() - 20; i += 97) png[i] ^= 0x5a;  // inside IDAT
    testing::internal::CaptureStderr();
    const std::string msg = message_of(png, "bad.png");
    const std::string leaked = testing::internal::GetCapturedStderr();
    EXPECT_NE(msg.find("bad.png"), std::string::npos) << msg;
    EXPECT_NE(msg, "(decoded)");
    EXPECT_EQ(leaked, "");
}

}  // namespace
}  // namespace sam
