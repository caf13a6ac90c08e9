#include "sam/draw/draw.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::draw {

namespace {

// Okabe-Ito palette.
constexpr Color black{0, 0, 0};
constexpr Color white{255, 255, 255};
constexpr Color orange{230, 159, 0};
constexpr Color sky_blue{86, 180, 233};
constexpr Color bluish_green{0, 158, 115};
constexpr Color yellow{240, 228, 66};
constexpr Color blue{0, 114, 178};
constexpr Color vermillion{213, 94, 0};
constexpr Color reddish_purple{204, 121, 167};
constexpr Color grey{110, 110, 110};
constexpr Color dark{30, 30, 30};

// Diff styles: colour and dash both differ, so that neither alone has to carry the meaning.
constexpr Color c_matched = blue;
constexpr Color c_wrong = orange;
constexpr Color c_missed = vermillion;
constexpr Color c_spurious = reddish_purple;

bool contains(const std::string& s, const char* word) { return s.find(word) != std::string::npos; }

// Sizes, all derived from one unit so that the picture reads the same at every size.
struct Style {
    double unit = 1.0;
    double edge_w = 2.0;
    double casing = 1.0;   // white border on each side of a line
    double node_r = 4.0;
    double offset = 2.0;   // sideways shift of each direction of a two-way edge
    double head_len = 8.0;
    double head_w = 4.0;
    double text = 11.0;    // legend cap height
    double label = 9.0;    // node labels, wrong-behaviour labels
};

Style make_style(int width, int height, const DrawOptions& o) {
    Style s;
    // A 1000 px picture has unit 1; small maps do not shrink below 0.8 so that edges stay
    // 2 px wide and keep their colour.
    // Zooming in (--scale) spreads the nodes apart, so lines may grow, but slower than the
    // picture: a zoomed dense junction would otherwise fill up again.
    const double u = std::max(0.8 * std::sqrt(o.scale), std::max(width, height) / 1000.0) * o.line_scale;
    s.unit = u;
    s.edge_w = 2.0 * u;
    s.casing = std::max(0.8, 0.9 * u);
    s.node_r = 4.2 * u;
    s.offset = 0.5 * s.edge_w + s.casing + 0.6;  // a white gap stays between the two directions
    s.head_len = 9.5 * u;
    s.head_w = 4.6 * u;
    // Text does not follow line_scale: it has to stay legible.
    // Text follows the output size only: a zoomed small map gets no larger legend.
    const double tu = std::max(0.85, std::max(width, height) / 1000.0);
    s.text = 11.0 * tu;
    s.label = 8.5 * tu;
    return s;
}

// Map pixel (index coordinates, x right, y down) to scene coordinates at the output scale.
struct Mapper {
    double scale = 1.0;
    Vec2 operator()(double x, double y) const { return {(x + 0.5) * scale - 0.5, (y + 0.5) * scale - 0.5}; }
};

Vec2 add(Vec2 a, Vec2 b, double k = 1.0) { return {a.x + k * b.x, a.y + k * b.y}; }
double length(Vec2 a, Vec2 b) { return std::hypot(b.x - a.x, b.y - a.y); }

cv::Mat faded(const cv::Mat& map, double fade) {
    cv::Mat out;
    cv::Mat white_img(map.size(), map.type(), cv::Scalar(255, 255, 255));
    cv::addWeighted(map, 1.0 - fade, white_img, fade, 0.0, out);
    return out;
}

// An edge as a line from a to b (already offset and shortened), with its arrowhead.
struct ArrowGeometry {
    Vec2 a, b, tip, left, right;
    bool valid = false;
};

// The visible part of the edge p -> q: shortened by the node markers, shifted to the right of
// the direction of travel when the reverse edge is drawn too, arrowhead at 60% of the way so
// that the two directions' heads never overlap.
ArrowGeometry arrow(Vec2 p, Vec2 q, bool two_way, const Style& st, double r_src, double r_dst) {
    ArrowGeometry g;
    const double len = length(p, q);
    if (len < 1e-6) return g;
    const Vec2 d{(q.x - p.x) / len, (q.y - p.y) / len};
    const Vec2 n{-d.y, d.x};  // right of travel in image coordinates (y down)
    const double off = two_way ? st.offset : 0.0;
    // Offset lines meet the node's circle a little further along.
    const double rs = std::sqrt(std::max(0.0, r_src * r_src - off * off)) + 0.6 * st.casing;
    const double rd = std::sqrt(std::max(0.0, r_dst * r_dst - off * off)) + 0.6 * st.casing;
    const double vis = len - rs - rd;
    if (vis < 1.0) return g;
    g.a = add(add(p, d, rs), n, off);
    g.b = add(add(q, d, -rd), n, off);
    const double hl = std::min(st.head_len, 0.45 * vis);
    const double hw = st.head_w * hl / st.head_len;
    const double tip_at = std::min(vis, 0.6 * vis + 0.5 * hl);
    g.tip = add(g.a, d, tip_at);
    const Vec2 base = add(g.tip, d, -hl);
    // The head sits on the outer side only when two-way, so that the pair stays apart.
    g.left = add(base, n, two_way ? -0.3 * hw : -hw);
    g.right = add(base, n, two_way ? 1.25 * hw : hw);
    g.valid = true;
    return g;
}

void add_arrow(Scene& sc, const ArrowGeometry& g, Stroke s, bool head = true) {
    if (!g.valid) return;
    sc.add(Line{g.a, g.b, s});
    if (head) sc.add(Polygon{{g.tip, g.left, g.right}, s.color, std::nullopt});
}

void add_casing(Scene& sc, const ArrowGeometry& g, const Style& st, double w) {
    if (!g.valid) return;
    sc.add(Line{g.a, g.b, Stroke{white, w + 2 * st.casing, Dash::solid}});
    sc.add(Polygon{{g.tip, g.left, g.right}, std::nullopt, Stroke{white, 2 * st.casing, Dash::solid}});
}

std::vector<Vec2> diamond(Vec2 c, double r) { return {{c.x, c.y - r}, {c.x + r, c.y}, {c.x, c.y + r}, {c.x - r, c.y}}; }

enum class NodeLook { plain, matched, missed, spurious };

// A node marker: circle for changepoints, diamond (larger) for destinations.
void add_node(Scene& sc, Vec2 c, NodeKind kind, NodeLook look, const Style& st) {
    // Missed and spurious nodes are what a diff is looked at for: larger.
    const double big = look == NodeLook::missed || look == NodeLook::spurious ? 1.4 : 1.0;
    const double r = big * (kind == NodeKind::destination ? st.node_r * 1.55 : st.node_r);
    const double ring = std::max(1.0, 0.35 * st.node_r);
    std::optional<Color> fill;
    Stroke stroke{dark, std::max(1.0, 0.3 * st.node_r), Dash::solid};
    switch (look) {
    case NodeLook::plain: fill = kind == NodeKind::destination ? reddish_purple : white; break;
    case NodeLook::matched: fill = c_matched; stroke.color = white; break;
    case NodeLook::missed: fill = white; stroke = {c_missed, ring, Dash::solid}; break;
    case NodeLook::spurious: fill = white; stroke = {c_spurious, ring, Dash::solid}; break;
    }
    if (kind == NodeKind::destination) {
        sc.add(Polygon{diamond(c, r), fill, stroke});
    } else {
        sc.add(Circle{c, r, fill, stroke});
    }
    if (look == NodeLook::spurious) {
        const double k = 0.62 * r;
        const Stroke x{c_spurious, std::max(1.0, 0.28 * st.node_r), Dash::solid};
        sc.add(Line{{c.x - k, c.y - k}, {c.x + k, c.y + k}, x});
        sc.add(Line{{c.x - k, c.y + k}, {c.x + k, c.y - k}, x});
    }
}

double marker_radius(NodeKind kind, const Style& st) { return kind == NodeKind::destination ? st.node_r * 1.55 : st.node_r; }

// --- legend -------------------------------------------------------------------------------

struct LegendRow {
    std::string text;
    bool bold = false;
    std::optional<std::pair<NodeKind, NodeLook>> node;  // marker in the first glyph column
    std::optional<Stroke> edge;                          // arrow in the second glyph column
    std::vector<std::string> cells;                      // right-aligned columns after the text
};

LegendRow text_row(std::string text, bool bold = false) { return {std::move(text), bold, std::nullopt, std::nullopt, {}}; }

// A point the legend should not hide, and how much hiding it costs.
struct Keep {
    Vec2 p;
    double weight = 1.0;
};

// A legend wider than this share of the picture, or larger than this share of its area, is
// put in a margin beside the map instead of over it.
constexpr double kLegendMaxWidthShare = 0.45, kLegendMaxAreaShare = 0.15;

void draw_legend(Scene& sc, const std::vector<LegendRow>& rows, const Style& st, Vec2 o, double w, double h, double ts,
                 const std::vector<double>& col_w, double label_w, double node_w, double edge_w);

// Widens the picture by a white margin that holds a box of w x h: on the right when the box fits
// the map's height, else below (widening too if the box is wider than the map). The background
// is resampled to the map's part of the picture first, so the map itself is drawn as before.
// Returns the margin's top-left corner.
Vec2 add_margin(Scene& sc, double w, double h) {
    const int mw = sc.width, mh = sc.height;
    cv::Mat bg;
    if (sc.background.empty())
        bg = cv::Mat(mh, mw, CV_8UC3, cv::Scalar(255, 255, 255));
    else if (sc.background.cols == mw && sc.background.rows == mh)
        bg = sc.background;
    else
        cv::resize(sc.background, bg, cv::Size(mw, mh), 0, 0, mw < sc.background.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    const bool right = h <= mh;
    const int add_w = right ? static_cast<int>(std::ceil(w)) : std::max(0, static_cast<int>(std::ceil(w)) - mw);
    const int add_h = right ? 0 : static_cast<int>(std::ceil(h));
    cv::copyMakeBorder(bg, sc.background, 0, add_h, 0, add_w, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
    sc.width = sc.background.cols;
    sc.height = sc.background.rows;
    return right ? Vec2{static_cast<double>(mw), 0.0} : Vec2{0.0, static_cast<double>(mh)};
}

// Places the legend where it hides the least (weighted) drawing, trying positions along the
// picture's border, top-right first; on a small map, in a margin beside it.
void add_legend(Scene& sc, const std::vector<LegendRow>& rows, const Style& st, const std::vector<Keep>& keep) {
    if (rows.empty()) return;
    // On short, wide maps a legend at full size would cover most of the height: shrink it to
    // at most 45% of it, but never below a legible 7 px cap height.
    const double rows_h = 1.75 * static_cast<double>(rows.size()) + 1.0;
    const double ts = std::max(std::min(st.text, 0.45 * sc.height / rows_h), std::min(st.text, 7.0));
    const double pad = 0.7 * ts, row_h = 1.75 * ts, col_gap = 1.0 * ts;
    bool any_node = false, any_edge = false;
    std::vector<double> col_w;
    double label_w = 0;  // of rows with cells
    for (const auto& r : rows) {
        any_node = any_node || r.node.has_value();
        any_edge = any_edge || r.edge.has_value();
        if (r.cells.size() > col_w.size()) col_w.resize(r.cells.size(), 0.0);
        for (std::size_t i = 0; i < r.cells.size(); ++i) col_w[i] = std::max(col_w[i], text_width(r.cells[i], ts, r.bold));
    }
    const double node_w = any_node ? 1.9 * ts : 0.0, edge_w = any_edge ? 3.0 * ts : 0.0, glyph_w = node_w + edge_w;
    const double glyph_room = glyph_w > 0 ? glyph_w + 0.4 * ts : 0.0;
    for (const auto& r : rows)
        if (!r.cells.empty()) label_w = std::max(label_w, text_width(r.text, ts, r.bold));
    double table_w = glyph_room + label_w;
    for (double c : col_w) table_w += col_gap + c;
    double w = table_w;
    for (const auto& r : rows)
        if (r.cells.empty()) w = std::max(w, (r.node || r.edge ? glyph_room : 0.0) + text_width(r.text, ts, r.bold));
    w = std::ceil(w + 2 * pad);
    const double h = std::ceil(2 * pad + row_h * static_cast<double>(rows.size()) - 0.4 * ts);
    const double m = std::max(2.0, 0.4 * pad);
    // On a small map the legend would hide a large part of it (up to 3/4 of the width): it goes
    // into a white margin beside the map (right when it fits the height, else below).
    if (w > kLegendMaxWidthShare * sc.width || w * h > kLegendMaxAreaShare * sc.width * sc.height) {
        const Vec2 o = add_margin(sc, w + 2 * m, h + 2 * m);
        draw_legend(sc, rows, st, {o.x + m, o.y + m}, w, h, ts, col_w, label_w, node_w, edge_w);
        return;
    }
    const double x_max = std::max(m, sc.width - w - m), y_max = std::max(m, sc.height - h - m);
    std::vector<Vec2> candidates;
    constexpr int steps = 8;
    for (int i = 0; i <= steps; ++i) candidates.push_back({x_max - (x_max - m) * i / steps, m});      // top, right to left
    for (int i = 0; i <= steps; ++i) candidates.push_back({x_max - (x_max - m) * i / steps, y_max});  // bottom
    for (int i = 1; i < steps; ++i) candidates.push_back({x_max, m + (y_max - m) * i / steps});       // right side
    for (int i = 1; i < steps; ++i) candidates.push_back({m, m + (y_max - m) * i / steps});           // left side
    Vec2 o = candidates.front();
    double best = 1e300;
    const double slack = 1.5 * st.node_r;
    for (const auto& c : candidates) {
        double cost = 0;
        for (const auto& k : keep)
            if (k.p.x >= c.x - slack && k.p.x <= c.x + w + slack && k.p.y >= c.y - slack && k.p.y <= c.y + h + slack) cost += k.weight;
        if (cost < best) {
            best = cost;
            o = c;
        }
    }
    draw_legend(sc, rows, st, o, w, h, ts, col_w, label_w, node_w, edge_w);
}

void draw_legend(Scene& sc, const std::vector<LegendRow>& rows, const Style& st, Vec2 o, double w, double h, double ts,
                 const std::vector<double>& col_w, double label_w, double node_w, double edge_w) {
    const double pad = 0.7 * ts, row_h = 1.75 * ts, col_gap = 1.0 * ts;
    const double glyph_w = node_w + edge_w, glyph_room = glyph_w > 0 ? glyph_w + 0.4 * ts : 0.0;
    sc.add(Rect{o.x, o.y, w, h, white, Stroke{grey, 1.0, Dash::solid}, 0.92});
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        const double cy = o.y + pad + row_h * static_cast<double>(i) + 0.5 * ts;
        const double gx = o.x + pad;
        // A marker alone centres in the whole glyph area; with an arrow it takes the first column.
        if (r.node) add_node(sc, {gx + 0.5 * (r.edge ? node_w : glyph_w), cy}, r.node->first, r.node->second, st);
        if (r.edge) {
            const Vec2 a{gx + node_w + 0.15 * ts, cy}, b{gx + glyph_w - 0.15 * ts, cy};
            sc.add(Line{a, b, *r.edge});
            const double hl = std::min(st.head_len, 0.45 * (b.x - a.x));
            const double hw = st.head_w * hl / st.head_len;
            const Vec2 tip{a.x + 0.6 * (b.x - a.x) + 0.5 * hl, cy};
            sc.add(Polygon{{tip, {tip.x - hl, cy - hw}, {tip.x - hl, cy + hw}}, r.edge->color, std::nullopt});
        }
        const double tx = (r.node || r.edge || !r.cells.empty()) ? gx + glyph_room : gx;
        if (!r.text.empty()) sc.add(Text{{tx, cy + 0.5 * ts}, r.text, ts, dark, r.bold, std::nullopt});
        double cx = gx + glyph_room + label_w;
        for (std::size_t k = 0; k < r.cells.size(); ++k) {
            cx += col_gap + col_w[k];
            sc.add(Text{{cx - text_width(r.cells[k], ts, r.bold), cy + 0.5 * ts}, r.cells[k], ts, dark, r.bold, std::nullopt});
        }
    }
}

std::string fixed3(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

std::string tag(const std::vector<std::string>& tags, int b) {
    return b >= 0 && static_cast<std::size_t>(b) < tags.size() ? tags[static_cast<std::size_t>(b)] : "?";
}

bool has_reverse(const Sam& s, EdgeId e) { return s.find_edge(s.target(e), s.source(e)).has_value(); }

void check_map(const cv::Mat& map) {
    if (map.empty() || map.type() != CV_8UC3) throw std::invalid_argument("draw: the map must be a non-empty 8-bit BGR image");
}

Scene base_scene(const cv::Mat& map, const DrawOptions& o, double fade) {
    check_map(map);
    o.check();
    Scene sc;
    sc.width = std::max(1, static_cast<int>(std::lround(map.cols * o.scale)));
    sc.height = std::max(1, static_cast<int>(std::lround(map.rows * o.scale)));
    sc.background = faded(map, fade);
    return sc;
}

// Points along a segment, for the legend's clutter count: only its part inside the picture.
void sample(std::vector<Keep>& out, Vec2 a, Vec2 b, double step, double weight, const Scene& sc) {
    if (!clip_segment(a, b, 0, 0, sc.width, sc.height)) return;
    const double len = length(a, b);
    const int n = std::max(1, static_cast<int>(len / std::max(1.0, step)));
    for (int i = 0; i <= n; ++i) out.push_back({add(a, {b.x - a.x, b.y - a.y}, double(i) / n), weight});
}

struct Box {
    double x0, y0, x1, y1;
    bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// Node ids beside their nodes without collisions: for each node in turn, the first of a ring of
// candidate places (up-right first, then right, down-right, ..., then the same farther out)
// whose box hits neither a label placed before nor a node marker and lies inside the picture;
// when none is free, the one that overlaps least. Deterministic: node order and fixed candidates.
void add_labels(Scene& sc, const Sam& s, const Mapper& at, const Style& st) {
    std::vector<Box> nodes, placed;
    for (auto v : s.nodes()) {
        const Vec2 c = at(s.node(v).x, s.node(v).y);
        const double r = marker_radius(s.node(v).kind, st);
        nodes.push_back({c.x - r, c.y - r, c.x + r, c.y + r});
    }
    const double th = st.label, gap = 1.5;
    // Unit directions, up-right first, then clockwise (y down).
    static constexpr std::array<std::array<double, 2>, 8> dirs{
        {{1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}}};
    for (auto v : s.nodes()) {
        const auto& n = s.node(v);
        const Vec2 c = at(n.x, n.y);
        const double r = marker_radius(n.kind, st);
        const double tw = text_width(n.id, th);
        Box best{};
        Vec2 best_pos{};
        double best_cost = 1e300;
        for (int ring = 1; ring <= 3 && best_cost > 0; ++ring) {
            const double d = r + gap + (ring - 1) * (th + 2 * gap);
            for (const auto& dir : dirs) {
                // The box's near corner / edge centre sits d from the node centre along dir.
                const double x0 = dir[0] > 0 ? c.x + d : dir[0] < 0 ? c.x - d - tw : c.x - 0.5 * tw;
                const double y1 = dir[1] < 0 ? c.y - d : dir[1] > 0 ? c.y + d + th * 1.3 : c.y + 0.65 * th;
                const Box b{x0 - 1, y1 - 1.3 * th - 1, x0 + tw + 1, y1 + 1};
                double cost = 0;
                for (const auto& o : placed) cost += b.overlaps(o) ? 1.0 : 0.0;
                for (std::size_t k = 0; k < nodes.size(); ++k) cost += b.overlaps(nodes[k]) ? 1.0 : 0.0;
                if (b.x0 < 0 || b.y0 < 0 || b.x1 > sc.width || b.y1 > sc.height) cost += 0.5;
                if (cost < best_cost) {
                    best_cost = cost;
                    best = b;
                    best_pos = {x0, y1 - 0.3 * th};  // baseline: room below it for descenders
                }
                if (cost == 0) break;
            }
        }
        placed.push_back(best);
        sc.add(Text{best_pos, n.id, th, dark, false, white});
    }
}

}  // namespace

std::vector<std::string> behaviour_tags(const BehaviourSet& set) {
    std::vector<std::string> tags;
    for (const auto& n : set.names()) {
        const auto dash = n.find_last_of("-_ ");
        const std::string word = dash == std::string::npos ? n : n.substr(dash + 1);
        tags.push_back(std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(word.empty() ? '?' : word[0])))));
    }
    std::set<std::string> seen(tags.begin(), tags.end());
    if (seen.size() != tags.size())
        for (std::size_t i = 0; i < tags.size(); ++i) tags[i] = std::to_string(i + 1);
    return tags;
}


void DrawOptions::check() const {
    if (!(scale > 0.0 && scale <= 16.0)) throw UsageError("draw: --scale must be in (0, 16]");
    if (!(line_scale > 0.0 && line_scale <= 10.0)) throw UsageError("draw: --line-scale must be in (0, 10]");
    if (!(fade >= 0.0 && fade <= 1.0)) throw UsageError("draw: --fade must be in [0, 1]");
}

Format format_for(const std::string& path) {
    if (path == "-") return Format::png;
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".png") return Format::png;
    if (ext == ".svg") return Format::svg;
    throw UsageError(path + ": the picture must end in .png or .svg");
}

Color behaviour_color(const BehaviourSet& set, int b) {
    if (!set.contains(b)) return grey;
    const std::string& n = set.name(b);
    if (contains(n, "left")) return blue;
    if (contains(n, "right")) return vermillion;
    if (contains(n, "forward") || contains(n, "straight")) return bluish_green;
    // Others: the remaining colours, in order of the behaviours without a fixed one.
    static constexpr std::array<Color, 5> rest{reddish_purple, orange, sky_blue, black, yellow};
    int k = 0;
    for (int i = 0; i < b; ++i) {
        const std::string& m = set.name(i);
        if (!contains(m, "left") && !contains(m, "right") && !contains(m, "forward") && !contains(m, "straight")) ++k;
    }
    return rest[static_cast<std::size_t>(k) % rest.size()];
}

Scene sam_scene(const cv::Mat& map, const Sam& sam, const DrawOptions& o) {
    Scene sc = base_scene(map, o, o.fade);
    const Style st = make_style(sc.width, sc.height, o);
    const Mapper at{o.scale};
    const auto& set = sam.behaviours();
    std::vector<Keep> keep;  // what the legend should not hide

    std::vector<std::pair<ArrowGeometry, Color>> arrows;
    for (auto e : sam.edges()) {
        const auto& s = sam.node(sam.source(e));
        const auto& t = sam.node(sam.target(e));
        const Vec2 p = at(s.x, s.y), q = at(t.x, t.y);
        arrows.emplace_back(arrow(p, q, has_reverse(sam, e), st, marker_radius(s.kind, st), marker_radius(t.kind, st)),
                            behaviour_color(set, sam.edge(e).behaviour));
        sample(keep, p, q, 1.5 * st.text, 1.0, sc);
    }
    // Casings first, then colours: crossing and parallel lines stay apart.
    for (const auto& [g, c] : arrows) add_casing(sc, g, st, st.edge_w);
    for (const auto& [g, c] : arrows) add_arrow(sc, g, Stroke{c, st.edge_w, Dash::solid});
    for (auto v : sam.nodes()) {
        const Vec2 c = at(sam.node(v).x, sam.node(v).y);
        add_node(sc, c, sam.node(v).kind, NodeLook::plain, st);
        keep.push_back({c, 10.0});
    }
    if (o.labels) add_labels(sc, sam, at, st);

    if (o.legend) {
        std::vector<std::size_t> per_behaviour(set.size(), 0);
        std::size_t other = 0;
        for (auto e : sam.edges()) {
            const int b = sam.edge(e).behaviour;
            if (set.contains(b)) ++per_behaviour[static_cast<std::size_t>(b)];
            else ++other;
        }
        std::vector<LegendRow> rows;
        if (!o.title.empty()) rows.push_back(text_row(o.title, true));
        rows.push_back({"changepoint (" + std::to_string(sam.count(NodeKind::changepoint)) + ")", false,
                        std::pair{NodeKind::changepoint, NodeLook::plain}, std::nullopt, {}});
        rows.push_back({"destination (" + std::to_string(sam.count(NodeKind::destination)) + ")", false,
                        std::pair{NodeKind::destination, NodeLook::plain}, std::nullopt, {}});
        for (std::size_t b = 0; b < set.size(); ++b)
            rows.push_back({set.name(static_cast<int>(b)) + " (" + std::to_string(per_behaviour[b]) + ")", false, std::nullopt,
                            Stroke{behaviour_color(set, static_cast<int>(b)), st.edge_w, Dash::solid}, {}});
        if (other > 0)
            rows.push_back({"unknown behaviour (" + std::to_string(other) + ")", false, std::nullopt, Stroke{grey, st.edge_w, Dash::solid}, {}});
        add_legend(sc, rows, st, keep);
    }
    return sc;
}

Scene diff_scene(const cv::Mat& map, const Sam& pred, const Sam& gt, const eval::MapEvaluation& ev, const DrawOptions& o) {
    using eval::DiffStatus;
    const auto& diff = ev.diff;
    if (diff.pred_nodes.size() != pred.num_nodes() || diff.gt_nodes.size() != gt.num_nodes() ||
        diff.pred_edges.size() != pred.num_edges() || diff.gt_edges.size() != gt.num_edges())
        throw std::invalid_argument("draw: the evaluation does not belong to these graphs");
    // The diff needs a quieter background: four styles compete for attention.
    Scene sc = base_scene(map, o, std::max(o.fade, 0.6));
    const Style st = make_style(sc.width, sc.height, o);
    const Mapper at{o.scale};
    std::vector<Keep> keep;  // what the legend should not hide
    const auto ptags = behaviour_tags(pred.behaviours()), gtags = behaviour_tags(gt.behaviours());

    struct Item {
        ArrowGeometry g;
        Stroke s;
        std::string label;
    };
    std::vector<Item> items;  // painting order: missed, spurious, matched, wrong
    std::array<std::size_t, 4> edge_counts{};  // matched, wrong, missed, spurious
    // Errors are what a diff is looked at for: the legend avoids them most.
    constexpr double w_error_edge = 6.0, w_error_node = 1000.0;
    auto pred_arrow = [&](EdgeId e, double weight) {
        const auto& s = pred.node(pred.source(e));
        const auto& t = pred.node(pred.target(e));
        const Vec2 p = at(s.x, s.y), q = at(t.x, t.y);
        sample(keep, p, q, 1.5 * st.text, weight, sc);
        return arrow(p, q, has_reverse(pred, e), st, marker_radius(s.kind, st), marker_radius(t.kind, st));
    };
    for (const auto& d : diff.gt_edges) {
        if (d.status != DiffStatus::missed) continue;
        const auto& s = gt.node(gt.source(d.edge));
        const auto& t = gt.node(gt.target(d.edge));
        const Vec2 p = at(s.x, s.y), q = at(t.x, t.y);
        sample(keep, p, q, 1.5 * st.text, w_error_edge, sc);
        items.push_back({arrow(p, q, has_reverse(gt, d.edge), st, marker_radius(s.kind, st), marker_radius(t.kind, st)),
                         Stroke{c_missed, st.edge_w, Dash::dashed}, {}});
        ++edge_counts[2];
    }
    for (const auto& d : diff.pred_edges)
        if (d.status == DiffStatus::spurious) {
            items.push_back({pred_arrow(d.edge, w_error_edge), Stroke{c_spurious, st.edge_w, Dash::dotted}, {}});
            ++edge_counts[3];
        }
    for (const auto& d : diff.pred_edges)
        if (d.status == DiffStatus::matched) {
            items.push_back({pred_arrow(d.edge, 1.0), Stroke{c_matched, 0.8 * st.edge_w, Dash::solid}, {}});
            ++edge_counts[0];
        }
    for (const auto& d : diff.pred_edges)
        if (d.status == DiffStatus::wrong_behaviour) {
            std::string label = tag(ptags, pred.edge(d.edge).behaviour);
            if (d.other) label += "/" + tag(gtags, gt.edge(*d.other).behaviour);
            items.push_back({pred_arrow(d.edge, w_error_edge), Stroke{c_wrong, 1.3 * st.edge_w, Dash::solid}, label});
            ++edge_counts[1];
        }
    for (const auto& it : items) add_casing(sc, it.g, st, it.s.width);
    for (const auto& it : items) add_arrow(sc, it.g, it.s);

    // Where a matched node sits off its annotation, a thin line shows by how much.
    for (auto v : pred.nodes()) {
        const auto& d = diff.pred_nodes[v];
        if (d.status != DiffStatus::matched || !d.other || d.distance < 1.0) continue;
        const auto& g = gt.node(*d.other);
        sc.add(Line{at(pred.node(v).x, pred.node(v).y), at(g.x, g.y), Stroke{dark, std::max(1.0, 0.5 * st.unit), Dash::solid}});
    }
    std::array<std::size_t, 3> cp{}, dst{};  // matched, missed, spurious
    for (auto v : gt.nodes())
        if (diff.gt_nodes[v].status == DiffStatus::missed) {
            const Vec2 c = at(gt.node(v).x, gt.node(v).y);
            add_node(sc, c, gt.node(v).kind, NodeLook::missed, st);
            keep.push_back({c, w_error_node});
            ++(gt.node(v).kind == NodeKind::destination ? dst : cp)[1];
        }
    for (auto v : pred.nodes()) {
        const bool matched = diff.pred_nodes[v].status == DiffStatus::matched;
        const Vec2 c = at(pred.node(v).x, pred.node(v).y);
        add_node(sc, c, pred.node(v).kind, matched ? NodeLook::matched : NodeLook::spurious, st);
        keep.push_back({c, matched ? 10.0 : w_error_node});
        ++(pred.node(v).kind == NodeKind::destination ? dst : cp)[matched ? 0 : 2];
    }
    for (const auto& it : items)
        if (!it.label.empty() && it.g.valid) {
            // Beside the middle of the edge, on its own side, so that the label never hides it.
            const double len = std::max(1e-9, length(it.g.a, it.g.b));
            const Vec2 d{(it.g.b.x - it.g.a.x) / len, (it.g.b.y - it.g.a.y) / len}, n{-d.y, d.x};
            const double tw = text_width(it.label, st.label, true);
            // Distance from the line to the label's centre: clear of the text box in any direction.
            const double clear = 0.5 * std::abs(n.x) * tw + 0.5 * std::abs(n.y) * st.label + it.s.width + st.casing + 1.0;
            const Vec2 c = add(add(it.g.a, d, 0.5 * len), n, clear);
            sc.add(Text{{c.x - 0.5 * tw, c.y + 0.5 * st.label}, it.label, st.label, dark, true, white});
        }
    if (o.labels) add_labels(sc, pred, at, st);

    if (o.legend) {
        const auto& c = ev.counts;
        std::vector<LegendRow> rows;
        rows.push_back(text_row(o.title.empty() ? std::string("prediction vs ground truth") : o.title, true));
        char setting[96];
        std::snprintf(setting, sizeof setting, "%s edges, radius %g px; diamonds: destinations",
                      eval::to_string(ev.edge_mode), ev.radius);
        rows.push_back(text_row(setting));
        auto row = [&](const char* what, std::size_t i, std::size_t edges, NodeLook look, Stroke stroke) {
            return LegendRow{what, false, std::pair{NodeKind::changepoint, look}, stroke,
                             {std::to_string(cp[i]), std::to_string(dst[i]), std::to_string(edges)}};
        };
        rows.push_back({"", false, std::nullopt, std::nullopt, {"changepoints", "destinations", "edges"}});
        rows.push_back(row("matched", 0, edge_counts[0], NodeLook::matched, Stroke{c_matched, 0.8 * st.edge_w, Dash::solid}));
        rows.push_back(row("missed", 1, edge_counts[2], NodeLook::missed, Stroke{c_missed, st.edge_w, Dash::dashed}));
        rows.push_back(row("spurious", 2, edge_counts[3], NodeLook::spurious, Stroke{c_spurious, st.edge_w, Dash::dotted}));
        rows.push_back({"wrong behaviour: " + std::to_string(edge_counts[1]) + (edge_counts[1] == 1 ? " edge" : " edges") +
                            ", labelled pred/GT",
                        false, std::nullopt, Stroke{c_wrong, 1.3 * st.edge_w, Dash::solid}, {}});
        auto pr = [](const char* task, const eval::Counts& k) {
            return LegendRow{task, false, std::nullopt, std::nullopt,
                             {"P " + fixed3(k.precision()), "R " + fixed3(k.recall()), "F1 " + fixed3(k.f1())}};
        };
        rows.push_back(pr("(A) nodes", c.nodes));
        rows.push_back(pr("(B) edges", c.edges));
        rows.push_back(pr("(C) + behaviour", c.behaviours));
        add_legend(sc, rows, st, keep);
    }
    return sc;
}

std::string diff_title(const std::string& pred_path, const std::string& gt_path) {
    auto parts = [](const std::string& path) {
        std::vector<std::string> out;  // file name first, then its folders outwards
        if (path == "-") return std::vector<std::string>{"<stdin>"};
        for (std::filesystem::path p = std::filesystem::path(path).lexically_normal(); !p.empty() && p.has_filename();
             p = p.parent_path())
            out.push_back(p.filename().string());
        if (out.empty()) out.push_back(path);
        return out;
    };
    const auto a = parts(pred_path), b = parts(gt_path);
    auto shown = [](const std::vector<std::string>& v, std::size_t n) {
        std::string s;
        for (std::size_t i = std::min(n, v.size()); i-- > 0;) s += v[i] + (i ? "/" : "");
        return s;
    };
    std::size_t n = 1;
    while (shown(a, n) == shown(b, n) && (n < a.size() || n < b.size())) ++n;
    return "prediction: " + shown(a, n) + "  truth: " + shown(b, n);
}

std::string encode_scene(const Scene& scene, Format format) {
    if (format == Format::svg) return render_svg(scene);
    std::vector<unsigned char> buf;
    if (!cv::imencode(".png", render_raster(scene), buf)) throw Error("draw: cannot encode the picture as PNG");
    return std::string(buf.begin(), buf.end());
}

void write_scene(const Scene& scene, const std::string& path, Format format, bool overwrite) {
    io::write_all(path, encode_scene(scene, format), overwrite);
}

void draw_sam(const cv::Mat& map, const Sam& sam, const std::string& path, const DrawOptions& options, bool overwrite) {
    const Format f = format_for(path);
    write_scene(sam_scene(map, sam, options), path, f, overwrite);
}

void draw_diff(const cv::Mat& map, const Sam& pred, const Sam& gt, const eval::MapEvaluation& evaluation,
               const std::string& path, const DrawOptions& options, bool overwrite) {
    const Format f = format_for(path);
    write_scene(diff_scene(map, pred, gt, evaluation, options), path, f, overwrite);
}

}  // namespace sam::draw
