#include "sam/draw/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/io/xml.hpp"

namespace sam::draw {

std::string to_hex(Color c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
    return buf;
}

std::string base64(const std::vector<unsigned char>& bytes) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = (unsigned(bytes[i]) << 16) | (unsigned(bytes[i + 1]) << 8) | bytes[i + 2];
        out += digits[(v >> 18) & 63];
        out += digits[(v >> 12) & 63];
        out += digits[(v >> 6) & 63];
        out += digits[v & 63];
    }
    if (i + 1 == bytes.size()) {
        const unsigned v = unsigned(bytes[i]) << 16;
        out += digits[(v >> 18) & 63];
        out += digits[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == bytes.size()) {
        const unsigned v = (unsigned(bytes[i]) << 16) | (unsigned(bytes[i + 1]) << 8);
        out += digits[(v >> 18) & 63];
        out += digits[(v >> 12) & 63];
        out += digits[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

namespace {

constexpr int shift = 4;  // OpenCV sub-pixel bits
constexpr double one = 1 << shift;

cv::Point pt(Vec2 p) { return {static_cast<int>(std::lround(p.x * one)), static_cast<int>(std::lround(p.y * one))}; }
cv::Scalar bgr(Color c) { return {double(c.b), double(c.g), double(c.r)}; }
int thickness(double w) { return std::max(1, static_cast<int>(std::lround(w))); }

// Bold = the double-stroked Hershey face at normal thickness (thicker strokes smudge).
int font(bool bold) { return bold ? cv::FONT_HERSHEY_DUPLEX : cv::FONT_HERSHEY_SIMPLEX; }
double font_scale(double size, bool bold) {
    int base = 0;
    const cv::Size s = cv::getTextSize("H", font(bold), 1.0, 1, &base);
    return size / std::max(1, s.height);
}
int text_thickness(double size, bool) { return std::max(1, static_cast<int>(std::lround(size / 12.0))); }

// Dash pattern (on, off) in multiples of the stroke width.
std::pair<double, double> pattern(Dash d) { return d == Dash::dashed ? std::pair{4.0, 2.5} : std::pair{0.6, 2.2}; }

}  // namespace

bool clip_segment(Vec2& a, Vec2& b, double x0, double y0, double x1, double y1) {
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) return false;
    // Cohen-Sutherland: an endpoint outside moves onto the box edge it lies beyond, the other
    // coordinate interpolated from the other endpoint, so that a far endpoint (1e308) does
    // not swamp the near one's precision.
    enum : unsigned { left = 1, right = 2, top = 4, bottom = 8 };
    auto code = [&](Vec2 p) {
        return (p.x < x0 ? left : 0u) | (p.x > x1 ? right : 0u) | (p.y < y0 ? top : 0u) | (p.y > y1 ? bottom : 0u);
    };
    for (int step = 0; step < 8; ++step) {
        const unsigned ca = code(a), cb = code(b);
        if ((ca | cb) == 0) return true;
        if ((ca & cb) != 0) return false;
        Vec2& o = ca != 0 ? a : b;
        const Vec2 n = ca != 0 ? b : a;
        const unsigned c = ca != 0 ? ca : cb;
        if (c & (left | right)) {
            const double x = c & left ? x0 : x1;
            o = {x, n.y + (o.y - n.y) * ((x - n.x) / (o.x - n.x))};
        } else {
            const double y = c & top ? y0 : y1;
            o = {n.x + (o.x - n.x) * ((y - n.y) / (o.y - n.y)), y};
        }
    }
    return (code(a) | code(b)) == 0;
}

namespace {

// The part of the plane a raster shape can touch: the picture and a margin for strokes and
// marker radii. Geometry beyond it is clipped or skipped, so that a node at 1e308 costs no more
// than one at the border (and no coordinate overflows the fixed-point conversion).
struct View {
    double x0, y0, x1, y1;
    explicit View(const cv::Mat& img, double margin = 256) : x0(-margin), y0(-margin), x1(img.cols + margin), y1(img.rows + margin) {}
    bool near(Vec2 p, double r = 0) const {
        return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= x0 - r && p.x <= x1 + r && p.y >= y0 - r && p.y <= y1 + r;
    }
    Vec2 clamp(Vec2 p) const { return {std::clamp(p.x, x0 - 1e5, x1 + 1e5), std::clamp(p.y, y0 - 1e5, y1 + 1e5)}; }
};

void raster_line(cv::Mat& img, Line l) {
    if (!clip_segment(l.a, l.b, -256, -256, img.cols + 256.0, img.rows + 256.0)) return;
    const cv::Scalar c = bgr(l.stroke.color);
    const int t = thickness(l.stroke.width);
    if (l.stroke.dash == Dash::solid) {
        cv::line(img, pt(l.a), pt(l.b), c, t, cv::LINE_AA, shift);
        return;
    }
    const double len = std::hypot(l.b.x - l.a.x, l.b.y - l.a.y);
    if (len <= 0) return;
    const auto [on_k, off_k] = pattern(l.stroke.dash);
    const double w = std::max(1.0, l.stroke.width);
    const double on = std::max(1.0, on_k * w), off = off_k * w;
    const double dx = (l.b.x - l.a.x) / len, dy = (l.b.y - l.a.y) / len;
    for (double s = 0; s < len; s += on + off) {
        const double e = std::min(len, s + on);
        const Vec2 p{l.a.x + dx * s, l.a.y + dy * s}, q{l.a.x + dx * e, l.a.y + dy * e};
        cv::line(img, pt(p), pt(q), c, t, cv::LINE_AA, shift);
    }
}

void raster_text(cv::Mat& img, const Text& t) {
    if (!View(img, 256 + t.size * static_cast<double>(t.text.size())).near(t.pos)) return;
    const double scale = font_scale(t.size, t.bold);
    const int th = text_thickness(t.size, t.bold);
    const cv::Point org(static_cast<int>(std::lround(t.pos.x)), static_cast<int>(std::lround(t.pos.y)));
    if (t.halo) cv::putText(img, t.text, org, font(t.bold), scale, bgr(*t.halo), th + 2 * std::max(1, th), cv::LINE_AA);
    cv::putText(img, t.text, org, font(t.bold), scale, bgr(t.color), th, cv::LINE_AA);
}

struct Raster {
    cv::Mat& img;
    void operator()(const Line& l) const { raster_line(img, l); }
    void operator()(const Polygon& p) const {
        const View view(img);
        bool visible = false;
        for (const auto& v : p.points) {
            if (!std::isfinite(v.x) || !std::isfinite(v.y)) return;
            visible = visible || view.near(v);
        }
        if (!visible) return;  // small shapes (arrowheads, boxes): one point in view or none
        std::vector<cv::Point> pts;
        for (const auto& v : p.points) pts.push_back(pt(view.clamp(v)));
        if (pts.size() < 2) return;
        if (p.fill) cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, bgr(*p.fill), cv::LINE_AA, shift);
        if (p.stroke) cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, bgr(p.stroke->color),
                                    thickness(p.stroke->width), cv::LINE_AA, shift);
    }
    void operator()(const Circle& c) const {
        if (!View(img).near(c.centre, c.radius) || !(c.radius < 1e5)) return;
        const int r = static_cast<int>(std::lround(c.radius * one));
        if (c.fill) cv::circle(img, pt(c.centre), r, bgr(*c.fill), cv::FILLED, cv::LINE_AA, shift);
        if (c.stroke) cv::circle(img, pt(c.centre), r, bgr(c.stroke->color), thickness(c.stroke->width), cv::LINE_AA, shift);
    }
    void operator()(const Rect& r) const {
        const cv::Rect box(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)),
                           static_cast<int>(std::lround(r.w)), static_cast<int>(std::lround(r.h)));
        const cv::Rect clipped = box & cv::Rect(0, 0, img.cols, img.rows);
        if (r.fill && clipped.area() > 0) {
            cv::Mat roi = img(clipped);
            if (r.opacity >= 1.0) {
                roi.setTo(bgr(*r.fill));
            } else {
                cv::Mat solid(roi.size(), roi.type(), bgr(*r.fill));
                cv::addWeighted(solid, r.opacity, roi, 1.0 - r.opacity, 0.0, roi);
            }
        }
        if (r.stroke) cv::rectangle(img, box, bgr(r.stroke->color), thickness(r.stroke->width), cv::LINE_8);
    }
    void operator()(const Text& t) const { raster_text(img, t); }
};

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    std::string s = buf;
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    return s;
}

// OpenCV's anti-aliased strokes of integer thickness t cover about t + 1 pixels; SVG strokes
// get that width so that both outputs look alike.
double svg_width(double w) { return thickness(w) + 1.0; }

std::string stroke_attrs(const std::optional<Stroke>& s) {
    if (!s) return " stroke=\"none\"";
    std::string out = " stroke=\"" + to_hex(s->color) + "\" stroke-width=\"" + num(svg_width(s->width)) + "\"";
    if (s->dash != Dash::solid) {
        const auto [on, off] = pattern(s->dash);
        const double w = std::max(1.0, svg_width(s->width) - 1.0);
        out += " stroke-dasharray=\"" + num(std::max(1.0, on * w)) + " " + num(off * w) + "\"";
    }
    return out;
}

std::string fill_attr(const std::optional<Color>& c) { return c ? " fill=\"" + to_hex(*c) + "\"" : " fill=\"none\""; }

struct Svg {
    std::ostringstream& out;
    void operator()(const Line& l) const {
        out << "<line x1=\"" << num(l.a.x) << "\" y1=\"" << num(l.a.y) << "\" x2=\"" << num(l.b.x) << "\" y2=\"" << num(l.b.y)
            << "\"" << stroke_attrs(l.stroke) << " stroke-linecap=\"round\"/>\n";
    }
    void operator()(const Polygon& p) const {
        out << "<polygon points=\"";
        for (std::size_t i = 0; i < p.points.size(); ++i) out << (i ? " " : "") << num(p.points[i].x) << "," << num(p.points[i].y);
        out << "\"" << fill_attr(p.fill) << stroke_attrs(p.stroke) << " stroke-linejoin=\"round\"/>\n";
    }
    void operator()(const Circle& c) const {
        out << "<circle cx=\"" << num(c.centre.x) << "\" cy=\"" << num(c.centre.y) << "\" r=\"" << num(c.radius) << "\""
            << fill_attr(c.fill) << stroke_attrs(c.stroke) << "/>\n";
    }
    void operator()(const Rect& r) const {
        out << "<rect x=\"" << num(r.x) << "\" y=\"" << num(r.y) << "\" width=\"" << num(r.w) << "\" height=\"" << num(r.h) << "\""
            << fill_attr(r.fill);
        if (r.fill && r.opacity < 1.0) out << " fill-opacity=\"" << num(r.opacity) << "\"";
        out << stroke_attrs(r.stroke) << "/>\n";
    }
    void operator()(const Text& t) const {
        // Cap height is about 0.72 em in the usual sans-serif faces.
        out << "<text x=\"" << num(t.pos.x) << "\" y=\"" << num(t.pos.y) << "\" font-size=\"" << num(t.size / 0.72)
            << "\" fill=\"" << to_hex(t.color) << "\"";
        if (t.bold) out << " font-weight=\"bold\"";
        if (t.halo)
            out << " stroke=\"" << to_hex(*t.halo) << "\" stroke-width=\"" << num(std::max(1.0, t.size / 4.0))
                << "\" paint-order=\"stroke\" stroke-linejoin=\"round\"";
        out << ">" << io::xml_escape(t.text) << "</text>\n";
    }
};

}  // namespace

double text_width(const std::string& text, double size, bool bold) {
    int base = 0;
    const double scale = font_scale(size, bold);
    return cv::getTextSize(text, font(bold), scale, text_thickness(size, bold), &base).width;
}

cv::Mat render_raster(const Scene& scene) {
    cv::Mat img;
    if (scene.background.empty()) {
        img = cv::Mat(scene.height, scene.width, CV_8UC3, cv::Scalar(255, 255, 255));
    } else if (scene.background.cols == scene.width && scene.background.rows == scene.height) {
        img = scene.background.clone();
    } else {
        cv::resize(scene.background, img, cv::Size(scene.width, scene.height), 0, 0,
                   scene.width < scene.background.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    }
    const Raster r{img};
    for (const auto& s : scene.shapes) std::visit(r, s);
    return img;
}

std::string render_svg(const Scene& scene) {
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" version=\"1.1\" width=\""
        << scene.width << "\" height=\"" << scene.height << "\" viewBox=\"0 0 " << scene.width << " " << scene.height << "\">\n";
    if (scene.background.empty()) {
        if (!scene.transparent) out << "<rect width=\"" << scene.width << "\" height=\"" << scene.height << "\" fill=\"#ffffff\"/>\n";
    } else {
        std::vector<unsigned char> png;
        cv::imencode(".png", scene.background, png);
        out << "<image x=\"0\" y=\"0\" width=\"" << scene.width << "\" height=\"" << scene.height
            << "\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64," << base64(png) << "\"/>\n";
    }
    // Scene coordinates put pixel centres on integers (OpenCV); in SVG a pixel's centre is at +0.5.
    out << "<g transform=\"translate(0.5 0.5)\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
    const Svg s{out};
    for (const auto& shape : scene.shapes) std::visit(s, shape);
    out << "</g>\n</svg>\n";
    return out.str();
}

}  // namespace sam::draw
