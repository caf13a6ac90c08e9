// A backend-neutral picture: a background image and vector primitives on top, rendered either
// as a raster (OpenCV, anti-aliased) or as SVG text (written by hand, the background embedded
// as a base64 PNG). Drawing code builds one Scene and both outputs show the same thing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <opencv2/core.hpp>

namespace sam::draw {

struct Color {
    std::uint8_t r = 0, g = 0, b = 0;
    friend bool operator==(const Color&, const Color&) = default;
};

// "#rrggbb".
std::string to_hex(Color c);

struct Vec2 {
    double x = 0.0, y = 0.0;
};

enum class Dash { solid, dashed, dotted };

struct Stroke {
    Color color;
    double width = 1.0;  // px
    Dash dash = Dash::solid;
};

struct Line {
    Vec2 a, b;
    Stroke stroke;
};

// Closed polygon (arrowheads, diamonds).
struct Polygon {
    std::vector<Vec2> points;
    std::optional<Color> fill;
    std::optional<Stroke> stroke;
};

struct Circle {
    Vec2 centre;
    double radius = 1.0;
    std::optional<Color> fill;
    std::optional<Stroke> stroke;
};

struct Rect {
    double x = 0, y = 0, w = 0, h = 0;
    std::optional<Color> fill;
    std::optional<Stroke> stroke;
    double opacity = 1.0;  // of the fill
};

// Text with its baseline starting at pos; size = cap height in px.
struct Text {
    Vec2 pos;
    std::string text;  // printable ASCII (the raster font has nothing else)
    double size = 10.0;
    Color color;
    bool bold = false;
    std::optional<Color> halo;  // outline that keeps text readable over lines
};

using Shape = std::variant<Line, Polygon, Circle, Rect, Text>;

struct Scene {
    int width = 0;         // output size, px
    int height = 0;
    cv::Mat background;    // 8-bit BGR, drawn stretched to width x height; may be empty (white)
    bool transparent = false;  // SVG only: with no background, leave the canvas transparent (overlays)
    std::vector<Shape> shapes;  // in painting order

    void add(Shape s) { shapes.push_back(std::move(s)); }
};

// Clips segment a-b to the box [x0, x1] x [y0, y1] in place; false when nothing of it is
// inside or a coordinate is not finite. Drawing clips with it so that far-off geometry costs
// nothing.
bool clip_segment(Vec2& a, Vec2& b, double x0, double y0, double x1, double y1);

// Width in px of text of the given cap height, as the raster font sets it (layout uses it for
// both outputs; the SVG font is narrower, so boxes sized by it fit either).
double text_width(const std::string& text, double size, bool bold = false);

// The raster picture (8-bit BGR, width x height).
cv::Mat render_raster(const Scene& scene);
// A standalone SVG 1.1 document; deterministic (fixed number formatting).
std::string render_svg(const Scene& scene);

// Base64 (RFC 4648, with padding).
std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace sam::draw
