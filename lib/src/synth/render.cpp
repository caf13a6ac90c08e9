#include "sam/synth/render.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "draw_util.hpp"
#include "floorplan_styles.hpp"
#include "geom.hpp"
#include "raster.hpp"
#include "sam/error.hpp"

namespace sam::synth {

namespace {
constexpr double pi = std::numbers::pi;

// Layout constants in pixels (margins, the shorter image side, the node gap, the sketch's
// corridor width) were chosen for the default long side of 1000 px; below it they shrink in
// proportion, so that a small map is the same map, smaller (above it they stay as they are).
double size_factor(const RenderOptions& o) { return std::min(1.0, o.long_side / 1000.0); }
int scaled(int px, double f) { return f >= 1.0 ? px : std::max(1, static_cast<int>(std::lround(px * f))); }

// Leaves the doors of the given rooms out of a world (the rooms become closed blocks).
void close_rooms(World& w, const std::set<int>& rooms) {
    if (rooms.empty()) return;
    std::vector<int> remap(w.doors.size(), -1);
    std::vector<Door> kept;
    for (std::size_t d = 0; d < w.doors.size(); ++d) {
        if (rooms.count(w.doors[d].room)) continue;
        remap[d] = static_cast<int>(kept.size());
        kept.push_back(w.doors[d]);
    }
    for (auto& room : w.rooms)
        if (room.door >= 0) room.door = remap[static_cast<std::size_t>(room.door)];
    w.doors = std::move(kept);
}

// The rooms whose doors to leave out after a placement conflict: a conflict that involves a
// door cluster's node closes that door's room (of two doors, the room numbered later).
std::set<int> rooms_in_conflict(const World& w, const GroundTruth& gt, const PlacementError& e) {
    std::set<int> rooms;
    for (const auto& [a, b] : e.conflicts()) {
        const int da = gt.nodes[static_cast<std::size_t>(a)].door, db = gt.nodes[static_cast<std::size_t>(b)].door;
        if (da < 0 && db < 0) continue;
        const int ra = da >= 0 ? w.doors[static_cast<std::size_t>(da)].room : -1;
        const int rb = db >= 0 ? w.doors[static_cast<std::size_t>(db)].room : -1;
        if (rooms.count(ra) || rooms.count(rb)) continue;
        rooms.insert(std::max(ra, rb));
    }
    return rooms;
}

// A rendering's geometry: the world as drawn, world -> pixel transform, image size and the
// placed ground truth.
struct Layout {
    World world;
    Transform transform;
    int width = 0, height = 0;
    PlacedGroundTruth gt;
    LayoutRetry retry;
};

// Places the ground truth in the layouts make(attempt, closed_rooms, layout) sets up (world,
// transform, size) for attempt = 0 .. attempts-1: the renderer's own sequence, e.g. a
// weakening warp; the first that keeps the rules wins. When the last attempt still breaks
// them, the layout is simplified deterministically and the sequence starts over: first the
// doors involved are left out (their rooms become closed blocks), and when no door is
// involved, the node gap is halved (down to 0: then only the order along corridors counts,
// which a similarity transform of the world always keeps). Seeds whose first sequence works
// are laid out exactly as before the simplifications existed.
template <typename Make>
Layout place_layout(int attempts, double min_gap_px, Make make) {
    std::set<int> closed;
    double gap = min_gap_px;
    for (int round = 0;; ++round) {
        Layout layout;
        for (int attempt = 0; attempt < attempts; ++attempt) {
            make(attempt, closed, layout);
            const GroundTruth gt = derive_ground_truth(layout.world);
            PlaceOptions po;
            po.min_gap_px = gap;
            po.image_width = layout.width;
            po.image_height = layout.height;
            try {
                layout.gt = place_ground_truth(gt, layout.world, layout.transform, po);
                layout.retry.rounds = round;
                layout.retry.closed_rooms = static_cast<int>(closed.size());
                layout.retry.min_gap_px = gap < min_gap_px ? gap : -1.0;
                return layout;
            } catch (const PlacementError& e) {
                if (attempt + 1 < attempts) continue;
                const auto more = rooms_in_conflict(layout.world, gt, e);
                if (!more.empty()) {
                    closed.insert(more.begin(), more.end());
                } else if (gap > 0.0) {
                    gap = gap > 0.5 ? gap / 2 : 0.0;
                } else {
                    throw Error(std::string("synth: cannot lay out the map: ") + e.what());
                }
            }
        }
    }
}

void set_props(Rendering& r, MapType type, cv::Size size) {
    auto& p = r.gt.sam.props();
    p.image_width = size.width;
    p.image_height = size.height;
    p.map_type = to_string(type);
}

// Room frame: centre, unit along-corridor axis u, unit away-from-corridor axis v, half sizes.
struct RoomFrame {
    Vec2 c, u, v;
    double hu = 1, hv = 1;
};

RoomFrame room_frame(const World& w, const Room& room) {
    RoomFrame f;
    f.c = room.centre;
    const Corridor& cc = w.corridors[static_cast<std::size_t>(room.corridor)];
    // The tangent of the nearest point of the corridor.
    double best = 1e300, bs = 0;
    const double len = polyline_length(cc.line);
    for (double s = 0; s <= len; s += 0.5) {
        const double d = (polyline_point(cc.line, s) - room.centre).norm();
        if (d < best) { best = d; bs = s; }
    }
    f.u = polyline_tangent(cc.line, bs);
    f.v = geom::perp(f.u) * room.side;
    f.hu = 0, f.hv = 0;
    for (const auto& p : room.poly) {
        f.hu = std::max(f.hu, std::abs((p - f.c).dot(f.u)));
        f.hv = std::max(f.hv, std::abs((p - f.c).dot(f.v)));
    }
    return f;
}

std::vector<Vec2> local_rect(const RoomFrame& f, double u0, double v0, double u1, double v1) {
    return {f.c + f.u * u0 + f.v * v0, f.c + f.u * u1 + f.v * v0, f.c + f.u * u1 + f.v * v1, f.c + f.u * u0 + f.v * v1};
}

// The world as a sketcher draws it: corridors f times wider (rooms pushed outwards to
// stay beside them), and only some rooms drawn with their doors. Rooms whose pushed-out
// shape would run into another corridor or room lose their door (they become blocks).
World sketch_world(const World& w, double f, double keep_door_p, Rng& rng) {
    World s = w;
    for (auto& c : s.corridors) c.width *= f;
    for (std::size_t i = 0; i < s.rooms.size(); ++i) {
        Room& room = s.rooms[i];
        const RoomFrame fr = room_frame(w, w.rooms[i]);
        const Vec2 shift = fr.v * ((f - 1) * w.corridors[static_cast<std::size_t>(room.corridor)].width / 2);
        for (auto& p : room.poly) p += shift;
        room.centre += shift;
    }
    std::vector<Door> doors;
    for (std::size_t i = 0; i < s.rooms.size(); ++i) {
        Room& room = s.rooms[i];
        if (room.door < 0) continue;
        const bool keep = rng.chance(keep_door_p);
        bool clear = keep;
        for (std::size_t c = 0; clear && c < s.corridors.size(); ++c) {
            if (static_cast<int>(c) == room.corridor) continue;
            if (geom::polygon_polyline_distance(room.poly, s.corridors[c].line) < s.corridors[c].width / 2 + s.wall) clear = false;
        }
        for (std::size_t k = 0; clear && k < s.rooms.size(); ++k)
            if (k != i && s.rooms[k].door >= 0 && geom::polygon_distance(room.poly, s.rooms[k].poly) < s.wall * 0.5) clear = false;
        if (!clear) { room.door = -1; continue; }
        Door d = w.doors[static_cast<std::size_t>(room.door)];
        // Sketchers draw rooms as open alcoves of the corridor more often than as doors.
        if (d.leaf && rng.chance(0.6)) {
            const RoomFrame fr = room_frame(s, room);
            d.width = std::max(d.width, 2 * fr.hu * rng.uniform(0.4, 0.95));
            d.leaf = false;
        }
        room.door = static_cast<int>(doors.size());
        doors.push_back(d);
    }
    s.doors = std::move(doors);
    return s;
}

}  // namespace

const char* to_string(FloorplanStyle style) {
    switch (style) {
        case FloorplanStyle::filled: return "filled";
        case FloorplanStyle::outlined: return "outlined";
        case FloorplanStyle::colour: return "colour";
        case FloorplanStyle::occupancy: return "occupancy";
        case FloorplanStyle::grey: return "grey";
        case FloorplanStyle::thin: return "thin";
    }
    return "?";
}

std::vector<FloorplanStyle> parse_floorplan_styles(const std::string& list) {
    static constexpr FloorplanStyle all[] = {FloorplanStyle::filled,    FloorplanStyle::outlined, FloorplanStyle::colour,
                                             FloorplanStyle::occupancy, FloorplanStyle::grey,     FloorplanStyle::thin};
    std::vector<FloorplanStyle> out;
    std::size_t at = 0;
    while (at <= list.size()) {
        const std::size_t end = std::min(list.find(',', at), list.size());
        const std::string name = list.substr(at, end - at);
        if (name == "all") {
            out.insert(out.end(), std::begin(all), std::end(all));
        } else if (name == "classic") {
            out.insert(out.end(), std::begin(all), std::begin(all) + 3);
        } else {
            auto it = std::find_if(std::begin(all), std::end(all), [&](FloorplanStyle s) { return name == to_string(s); });
            if (it == std::end(all))
                throw UsageError("unknown floor-plan style '" + name +
                                 "' (filled, outlined, colour, occupancy, grey, thin, classic or all)");
            out.push_back(*it);
        }
        at = end + 1;
    }
    // Each style once, in the order of the enum (a list and its permutations draw alike).
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

const char* to_string(MapType type) {
    switch (type) {
    case MapType::floorplan: return "floorplan";
    case MapType::sketch: return "sketch";
    case MapType::satellite: return "satellite";
    }
    return "?";
}

MapType parse_map_type(const std::string& name) {
    if (name == "floorplan") return MapType::floorplan;
    if (name == "sketch") return MapType::sketch;
    if (name == "satellite") return MapType::satellite;
    throw UsageError("unknown map type '" + name + "' (expected floorplan, sketch or satellite)");
}

Rendering render(MapType type, const World& world, std::uint64_t seed, const RenderOptions& options) {
    switch (type) {
    case MapType::floorplan: return render_floorplan(world, seed, options);
    case MapType::sketch: return render_sketch(world, seed, options);
    case MapType::satellite: return render_satellite(world, seed, options);
    }
    throw Error("synth: unknown map type");
}

// ---------------------------------------------------------------------------------------
// Hand-drawn sketch

Rendering render_sketch(const World& w, std::uint64_t seed, const RenderOptions& o) {
    if (w.kind != WorldKind::indoor) throw Error("synth: sketches are rendered from indoor worlds");
    Rng rng(Rng::mix(seed, 11));
    const double fs = size_factor(o);
    double rot = 0;
    if (w.height > w.width * 1.15 && rng.chance(0.75)) rot = (rng.chance(0.5) ? 1 : -1) * pi / 2;
    if (rng.chance(0.3)) rot += rng.uniform(-0.45, 0.45);
    const int long_side = static_cast<int>(std::lround(o.long_side * rng.uniform(0.86, 1.0)));
    const int margin = scaled(rng.integer(15, 60), fs);
    const double strength = rng.uniform(1.15, 1.6), shear = rng.uniform(0.1, 0.35);
    // Sketchers draw corridors wide: aim at a median corridor of 32-52 px (at 1000 px).
    std::vector<double> widths;
    for (const auto& c : w.corridors) widths.push_back(c.width);
    std::sort(widths.begin(), widths.end());
    const double approx_scale = (long_side - 2.0 * margin) / std::max(w.width, w.height);
    const double widen = std::clamp(rng.uniform(32.0, 52.0) * fs / (widths[widths.size() / 2] * approx_scale), 1.0, 2.5);
    const double keep_door_p = rng.uniform(0.35, 0.8);
    const std::uint64_t world_seed = Rng::mix(seed, 13);
    Rng warp_rng(Rng::mix(seed, 12));
    // The warp weakens over 8 attempts (the last has none) until the clusters keep their spacing.
    Layout lay = place_layout(8, 6.0 * fs, [&](int attempt, const std::set<int>& closed, Layout& l) {
        const double fa = attempt < 7 ? std::pow(0.6, attempt) : 0.0;
        Rng room_rng(world_seed);
        l.world = sketch_world(w, 1 + (widen - 1) * fa, keep_door_p, room_rng);
        close_rooms(l.world, closed);
        const Warp warp = fa > 0 ? Warp::random(warp_rng, l.world.width, l.world.height, 1 + (strength - 1) * fa, shear * fa) : Warp{};
        l.transform = Transform::fit(raster::extent_points(l.world), warp, rot, long_side, margin, scaled(380, fs), l.width,
                                     l.height);
    });
    const World& sw = lay.world;
    const Transform& T = lay.transform;
    const int W = lay.width, H = lay.height;
    Rendering r;
    r.type = MapType::sketch;
    r.transform = T;
    r.gt = std::move(lay.gt);
    r.retry = lay.retry;
    const cv::Size size(W, H);
    if (o.layout_only) {
        set_props(r, MapType::sketch, size);
        return r;
    }
    r.free_mask = raster::free_mask(sw, T, size, {true, false});
    const int paper = rng.integer(244, 255);
    r.image = cv::Mat(size, CV_8UC3, cv::Scalar(paper, paper, paper));

    draw::PenStyle pen;
    // Pens and hatching thin out on small maps, but no further than 0.4x (a line stays visible).
    const double pen_f = std::max(0.4, fs);
    pen.thickness = rng.uniform(2.3, 4.6) * pen_f;
    pen.thickness_jitter = rng.uniform(0.3, 1.2) * pen_f;
    pen.wobble = rng.uniform(0.4, 1.8) * pen_f;
    const int ink = rng.integer(5, 55);
    pen.colour = cv::Scalar(ink + rng.integer(0, 25), ink, ink);

    // Blocked areas: holes enclosed by corridors, and rooms without a door.
    cv::Mat free_dil;
    cv::dilate(r.free_mask, free_dil, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hier;
    cv::findContours(r.free_mask.clone(), contours, hier, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
    const double hatch_p = rng.uniform(0.6, 1.0);
    const double base_angle = rng.chance(0.7) ? rng.uniform(0.6, 1.1) : rng.uniform(-1.3, 1.3);
    cv::Mat hatched(size, CV_8UC1, cv::Scalar(0));
    auto hatch_block = [&](const cv::Mat& block) {
        cv::Mat m;
        cv::bitwise_and(block, ~free_dil, m);
        cv::bitwise_and(m, ~hatched, m);
        hatched |= m;
        const cv::Rect roi = cv::boundingRect(m);
        if (roi.area() < 20) return;
        const double angle = base_angle + rng.uniform(-0.25, 0.25) + (rng.chance(0.15) ? pi / 2 : 0.0);
        draw::PenStyle hp = pen;
        hp.thickness = std::max(1.5 * pen_f, pen.thickness * rng.uniform(0.6, 0.9));
        draw::hatch(r.image, m, roi, angle, rng.uniform(9.0, 22.0) * pen_f, hp, rng);
    };
    for (std::size_t i = 0; i < contours.size(); ++i) {
        if (hier[i][3] < 0 || cv::contourArea(contours[i]) < 150 * fs * fs || !rng.chance(hatch_p)) continue;
        cv::Mat block(size, CV_8UC1, cv::Scalar(0));
        cv::drawContours(block, contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED);
        hatch_block(block);
    }
    std::vector<std::vector<Vec2>> extra_outlines;
    for (const auto& room : sw.rooms) {
        // Sketchers hatch big blocked areas, not every store cupboard.
        if (room.door >= 0 || std::abs(geom::signed_area(room.poly)) < 20.0 || !rng.chance(0.4)) continue;
        auto px = raster::to_pixels(room.poly, T, true);
        cv::Mat block(size, CV_8UC1, cv::Scalar(0));
        raster::fill(block, px, cv::Scalar(255));
        // Rooms inside an already hatched block are part of it.
        cv::Mat overlap;
        cv::bitwise_and(block, hatched, overlap);
        if (cv::countNonZero(overlap) * 3 > cv::countNonZero(block)) continue;
        hatch_block(block);
        extra_outlines.push_back(px);
    }
    // Walls: the outline of free space, then the hatched rooms' outlines.
    for (const auto& c : contours) {
        std::vector<cv::Point> simple;
        cv::approxPolyDP(c, simple, 1.2, true);
        std::vector<Vec2> pts;
        for (const auto& p : simple) pts.emplace_back(p.x + 0.5, p.y + 0.5);
        draw::stroke(r.image, pts, true, pen, rng);
    }
    for (const auto& px : extra_outlines) draw::stroke(r.image, px, true, pen, rng);
    // Open ends (exits) get squiggles instead of a closing wall; so do some doors.
    const auto deg = junction_degrees(sw);
    const cv::Scalar paper_c(paper, paper, paper);
    for (std::size_t c = 0; c < sw.corridors.size(); ++c) {
        const Corridor& cc = sw.corridors[c];
        for (int e = 0; e < 2; ++e) {
            const int j = e == 0 ? cc.a : cc.b;
            if (deg[static_cast<std::size_t>(j)] != 1 || !sw.junctions[static_cast<std::size_t>(j)].exit) continue;
            const double len = polyline_length(cc.line);
            const double s = e == 0 ? 0.0 : len;
            const Vec2 p = polyline_point(cc.line, s);
            const Vec2 t = polyline_tangent(cc.line, s) * (e == 0 ? -1.0 : 1.0);  // outward
            const Vec2 n = geom::perp(t);
            const Vec2 a = T.to_pixel(p + n * (cc.width / 2)), b = T.to_pixel(p - n * (cc.width / 2));
            const Vec2 out = T.direction(p, t).normalized();
            raster::polyline(r.image, {a + out * 1.0, b + out * 1.0}, false, paper_c, static_cast<int>(pen.thickness + 4));
            draw::squiggle(r.image, a, b, out, rng.uniform(4.0, 9.0) * pen_f, pen, rng);
        }
    }
    for (const auto& d : sw.doors) {
        if (!d.leaf || !rng.chance(0.3)) continue;
        const Corridor& cc = sw.corridors[static_cast<std::size_t>(d.corridor)];
        const Vec2 c = polyline_point(cc.line, d.s);
        const Vec2 t = polyline_tangent(cc.line, d.s);
        const Vec2 n = geom::perp(t) * d.side;
        const Vec2 m = c + n * (cc.width / 2 + sw.wall / 2);
        const Vec2 a = T.to_pixel(m - t * (d.width / 2)), b = T.to_pixel(m + t * (d.width / 2));
        draw::squiggle(r.image, a, b, T.direction(m, -n).normalized(), rng.uniform(2.0, 4.0) * pen_f, pen, rng);
    }
    // Phone-camera / app export: JPEG artefacts.
    std::vector<unsigned char> buf;
    cv::imencode(".jpg", r.image, buf, {cv::IMWRITE_JPEG_QUALITY, rng.integer(70, 92)});
    r.image = cv::imdecode(buf, cv::IMREAD_COLOR);
    set_props(r, MapType::sketch, size);
    return r;
}

// ---------------------------------------------------------------------------------------
// CAD-like floor-plan

Rendering render_floorplan(const World& world, std::uint64_t seed, const RenderOptions& o) {
    if (world.kind != WorldKind::indoor) throw Error("synth: floor-plans are rendered from indoor worlds");
    Rng rng(Rng::mix(seed, 21));
    const double fs = size_factor(o);
    double rot = 0;
    if (world.height > world.width * 1.15 ? rng.chance(0.6) : rng.chance(0.1)) rot = (rng.chance(0.5) ? 1 : -1) * pi / 2;
    const int margin = scaled(rng.integer(45, 90), fs);
    // Varied resolution, but no closer than about 24 px per metre (tiny floors stay small).
    const double max_ppm = rng.uniform(16.0, 26.0);
    // ... and no coarser than 7 px per metre (big floors get bigger images, up to 1.6x).
    const double extent = std::max(world.width, world.height);
    int long_side = static_cast<int>(std::lround(o.long_side * rng.uniform(0.75, 1.3)));
    long_side = std::max(long_side, std::min(static_cast<int>(o.long_side * 1.6), static_cast<int>(extent * 7.0) + 2 * margin));
    long_side = std::min(long_side, static_cast<int>(extent * max_ppm) + 2 * margin);
    Layout lay = place_layout(1, 6.0 * fs, [&](int, const std::set<int>& closed, Layout& l) {
        l.world = world;
        close_rooms(l.world, closed);
        l.transform = Transform::fit(raster::extent_points(l.world), Warp{}, rot, long_side, margin, scaled(420, fs), l.width,
                                     l.height);
    });
    const World& w = lay.world;
    const Transform& T = lay.transform;
    const int W = lay.width, H = lay.height;
    Rendering r;
    r.type = MapType::floorplan;
    r.transform = T;
    r.gt = std::move(lay.gt);
    r.retry = lay.retry;
    const cv::Size size(W, H);
    if (o.layout_only) {
        set_props(r, MapType::floorplan, size);
        return r;
    }
    r.free_mask = raster::free_mask(w, T, size, {true, true});
    const double s = T.scale();
    auto P = [&](const Vec2& p) { return T.to_pixel(p); };

    // Styles: 0 = black filled walls, 1 = outlined walls (hatched or not), 2 = colour CAD (the
    // classic mix); with RenderOptions::floorplan_styles, one of those drawn from its own stream
    // (the classic draws stay as they were). Grey walls are drawn as filled walls, thin-line CAD
    // as outlined walls, each with its own colours; the occupancy grid replaces the drawing.
    int style = rng.weighted({0.4, 0.3, 0.3});
    static constexpr FloorplanStyle classic[] = {FloorplanStyle::filled, FloorplanStyle::outlined, FloorplanStyle::colour};
    FloorplanStyle fstyle = classic[style];
    if (!o.floorplan_styles.empty()) {
        Rng pick(Rng::mix(seed, 23));
        fstyle = o.floorplan_styles[static_cast<std::size_t>(pick.integer(0, static_cast<int>(o.floorplan_styles.size()) - 1))];
        style = fstyle == FloorplanStyle::outlined || fstyle == FloorplanStyle::thin ? 1 : fstyle == FloorplanStyle::colour ? 2 : 0;
    }
    Rng xrng(Rng::mix(seed, 24));  // the draws of the styles beyond the classic mix
    r.style = to_string(fstyle);
    const int paper = rng.integer(242, 255);
    const cv::Scalar bg = style == 2 ? cv::Scalar(255, 255, 255)
                                     : cv::Scalar(paper - rng.integer(0, 6), paper - rng.integer(0, 4), paper);
    r.image = cv::Mat(size, CV_8UC3, bg);
    const int dark = rng.integer(0, 70);
    cv::Scalar wall_c = style == 2 ? (rng.chance(0.5) ? cv::Scalar(60, 170, 60) : cv::Scalar(190, 120, 40)) : cv::Scalar(dark, dark, dark);
    cv::Scalar line_c = style == 2 ? cv::Scalar(180, 60, 200) : cv::Scalar(dark + 20, dark + 20, dark + 20);
    cv::Scalar text_c = style == 2 ? cv::Scalar(200, 200, 20) : cv::Scalar(dark, dark, dark);
    cv::Scalar door_c = style == 2 ? cv::Scalar(0, 160, 230) : line_c;
    int thin = std::max(1, static_cast<int>(std::lround(s * rng.uniform(0.03, 0.08))));
    if (fstyle == FloorplanStyle::thin) {
        // Light strokes, as CAD exports print them: greys 110-200 or pastel layer colours.
        auto light = [&] {
            if (xrng.chance(0.5)) {
                const int v = xrng.integer(110, 200);
                return cv::Scalar(v, v, v);
            }
            return cv::Scalar(xrng.integer(120, 240), xrng.integer(120, 240), xrng.integer(120, 240));
        };
        wall_c = light();
        line_c = xrng.chance(0.5) ? wall_c : light();
        text_c = xrng.chance(0.5) ? wall_c : light();
        door_c = xrng.chance(0.5) ? line_c : light();
        thin = 1;
    } else if (fstyle == FloorplanStyle::grey) {
        const int v = xrng.integer(90, 170);
        wall_c = cv::Scalar(v, v, v);
    }

    const int wall_px = std::max(2, static_cast<int>(std::lround(w.wall * s * rng.uniform(1.0, 2.0))));
    cv::Mat wall;
    cv::dilate(r.free_mask, wall, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * wall_px + 1, 2 * wall_px + 1)));
    wall &= ~r.free_mask;
    // Exits: open the end wall.
    const auto deg = junction_degrees(w);
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const Corridor& cc = w.corridors[c];
        for (int e = 0; e < 2; ++e) {
            const int j = e == 0 ? cc.a : cc.b;
            if (deg[static_cast<std::size_t>(j)] != 1 || !w.junctions[static_cast<std::size_t>(j)].exit) continue;
            const double len = polyline_length(cc.line);
            const Vec2 p = polyline_point(cc.line, e == 0 ? 0.0 : len);
            const Vec2 t = polyline_tangent(cc.line, e == 0 ? 0.0 : len) * (e == 0 ? -1.0 : 1.0);
            const Vec2 n = geom::perp(t);
            const double hw = cc.width / 2 - 0.05;
            raster::fill(wall, raster::to_pixels({p - n * hw - t * 0.1, p + n * hw - t * 0.1, p + n * hw + t * (w.wall * 3 + 0.5), p - n * hw + t * (w.wall * 3 + 0.5)}, T, true), cv::Scalar(0));
            const Vec2 q = P(p + t * (w.wall * 3 + 1.2));
            if (q.x() > 30 && q.y() > 10 && q.x() < W - 30 && q.y() < H - 10)
                draw::centred_text(r.image, rng.chance(0.5) ? "EXIT" : "ENTRANCE", q, cc.width * s * 1.5, cv::FONT_HERSHEY_SIMPLEX, 0.25, 0.5, text_c, 1);
        }
    }
    if (fstyle == FloorplanStyle::occupancy) {
        // A robot's map: the free space as a scan sees it; no drawing, text or furniture.
        // Rooms without a door were never entered: unknown, like the outside (mostly).
        if (xrng.chance(0.7)) r.free_mask = raster::free_mask(w, T, size, {true, false});
        // Furniture stands in the rooms, clear of the corridors and of the doorways (where the
        // ground truth's destinations and spurs run).
        cv::Mat clear = raster::free_mask(w, T, size, {false, false});
        for (const auto& d : w.doors) raster::fill(clear, raster::to_pixels(raster::door_opening(w, d), T, true), cv::Scalar(255));
        cv::dilate(clear, clear, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * static_cast<int>(0.8 * s) + 1, 2 * static_cast<int>(0.8 * s) + 1)));
        cv::Mat clutter = r.free_mask & ~clear;
        for (auto v : r.gt.sam.nodes()) {  // and clear of every node of the SAM
            const auto& n = r.gt.sam.node(v);
            cv::circle(clutter, cv::Point(static_cast<int>(n.x), static_cast<int>(n.y)), static_cast<int>(std::lround(1.0 * s)), cv::Scalar(0), cv::FILLED);
        }
        styles::occupancy_grid(r.image, r.free_mask, clutter, s, xrng);
        set_props(r, MapType::floorplan, size);
        return r;
    }
    auto outline_walls = [&](const cv::Scalar& colour, int px) {
        std::vector<std::vector<cv::Point>> wc;
        cv::findContours(wall.clone(), wc, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
        cv::drawContours(r.image, wc, -1, colour, px, cv::LINE_AA);
    };
    if (style == 0) {
        r.image.setTo(wall_c, wall);
        // Grey walls, when thick, outlined in the ink colour.
        if (fstyle == FloorplanStyle::grey && wall_px >= 4 && xrng.chance(0.6)) outline_walls(cv::Scalar(dark, dark, dark), 1);
    } else {
        // Outlined walls (thin-line CAD too: one pixel in its light colour), hatched or not.
        if (style == 1 && rng.chance(0.5)) {
            draw::PenStyle hp{1.0, 0.0, 0.0, line_c};
            draw::hatch(r.image, wall, cv::Rect(0, 0, W, H), pi / 4, std::max(3.0, wall_px * 1.2), hp, rng);
        }
        outline_walls(wall_c, style == 2 ? 1 : thin);
    }
    // Textured floors (grey style: tiles or boards in most rooms, sometimes the corridors) and
    // tiled wet rooms (thin-line CAD).
    if (fstyle == FloorplanStyle::grey || fstyle == FloorplanStyle::thin) {
        const bool grey = fstyle == FloorplanStyle::grey;
        const double room_p = grey ? xrng.uniform(0.4, 1.0) : 0.0;
        const int tv = xrng.integer(165, 225);
        const cv::Scalar tile_c = grey ? cv::Scalar(tv, tv, tv) : line_c;
        const double angle = T.rotation();
        for (const auto& room : w.rooms) {
            const bool wet = room.kind == RoomKind::toilet;
            if (!(xrng.chance(room_p) || (wet && xrng.chance(0.8)))) continue;
            const bool tiles = wet || xrng.chance(0.5);
            const double spacing = (tiles ? xrng.uniform(0.3, 0.6) : xrng.uniform(0.15, 0.3)) * s;
            styles::grid_lines(r.image, styles::room_mask(room, T, size), angle, spacing, tiles, tile_c);
        }
        if (grey && xrng.chance(0.3)) {
            cv::Mat corridors = raster::free_mask(w, T, size, {false, false});
            styles::grid_lines(r.image, corridors, angle, xrng.uniform(0.4, 0.8) * s, true, tile_c);
        }
    }
    // Doors: leaf and swing arc inside the room.
    for (const auto& d : w.doors) {
        const Corridor& cc = w.corridors[static_cast<std::size_t>(d.corridor)];
        const Vec2 c = polyline_point(cc.line, d.s);
        const Vec2 t = polyline_tangent(cc.line, d.s);
        const Vec2 n = geom::perp(t) * d.side;
        const double off = cc.width / 2 + w.wall;
        if (!d.leaf) {
            // Archway: thin lines marking the wall faces.
            for (double f : {cc.width / 2, off}) {
                const Vec2 a = P(c + n * f - t * (d.width / 2)), b = P(c + n * f + t * (d.width / 2));
                raster::polyline(r.image, {a, b}, false, door_c, 1, cv::LINE_AA);
            }
            continue;
        }
        const double hs = rng.chance(0.5) ? 1.0 : -1.0;
        const Vec2 hinge = c + n * off - t * (d.width / 2) * hs;
        const Vec2 leaf = hinge + n * d.width * 0.95;
        const Vec2 jamb = hinge + t * d.width * 0.95 * hs;
        const Vec2 ph = P(hinge), pl = P(leaf), pj = P(jamb);
        raster::polyline(r.image, {ph, pl}, false, door_c, std::max(1, thin), cv::LINE_AA);
        double a1 = std::atan2(pl.y() - ph.y(), pl.x() - ph.x()) * 180 / pi;
        double a2 = std::atan2(pj.y() - ph.y(), pj.x() - ph.x()) * 180 / pi;
        if (a2 - a1 > 180) a2 -= 360;
        if (a1 - a2 > 180) a1 -= 360;
        const int rad = static_cast<int>(std::lround((pl - ph).norm()));
        cv::ellipse(r.image, cv::Point(static_cast<int>(std::lround(ph.x())), static_cast<int>(std::lround(ph.y()))),
                    cv::Size(rad, rad), 0, std::min(a1, a2), std::max(a1, a2), door_c, 1, cv::LINE_AA);
    }
    // Furniture and fittings, labels.
    const int font = rng.weighted({0.5, 0.25, 0.25}) == 0 ? cv::FONT_HERSHEY_SIMPLEX : (rng.chance(0.5) ? cv::FONT_HERSHEY_PLAIN : cv::FONT_HERSHEY_DUPLEX);
    double furniture_p = rng.uniform(0.4, 0.9);
    if (fstyle == FloorplanStyle::thin) furniture_p = 1.0;  // furnished throughout
    for (const auto& room : w.rooms) {
        const RoomFrame f = room_frame(w, room);
        auto draw_rect = [&](double u0, double v0, double u1, double v1) {
            raster::polyline(r.image, raster::to_pixels(local_rect(f, u0, v0, u1, v1), T, true), true, line_c, 1, cv::LINE_AA);
        };
        auto draw_circle = [&](double u, double v, double rad) {
            const Vec2 p = P(f.c + f.u * u + f.v * v);
            cv::circle(r.image, cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))),
                       std::max(1, static_cast<int>(std::lround(rad * s))), line_c, 1, cv::LINE_AA);
        };
        if (room.kind == RoomKind::stairs) {
            for (double v = -f.hv + 0.3; v < f.hv - 0.3; v += 0.28) {
                for (double side : {-1.0, 1.0}) {
                    const double u0 = side < 0 ? -f.hu + 0.1 : 0.1, u1 = side < 0 ? -0.1 : f.hu - 0.1;
                    const Vec2 a = P(f.c + f.u * u0 + f.v * v), b = P(f.c + f.u * u1 + f.v * v);
                    raster::polyline(r.image, {a, b}, false, line_c, 1, cv::LINE_AA);
                }
            }
            raster::polyline(r.image, {P(f.c - f.v * (f.hv - 0.3)), P(f.c + f.v * (f.hv - 0.3))}, false, line_c, 1, cv::LINE_AA);
        } else if (rng.chance(furniture_p)) {
            if (room.kind == RoomKind::office && f.hv > 1.4) {
                for (double u = -f.hu + 0.2; u + 1.4 < f.hu - 0.1; u += 1.6) {
                    draw_rect(u, f.hv - 0.1 - 0.7, u + 1.4, f.hv - 0.1);
                    if (f.hv > 2.2) draw_circle(u + 0.7, f.hv - 1.1, 0.25);
                }
                if (f.hu > 2.0 && rng.chance(0.5)) draw_rect(f.hu - 0.6, -f.hv + 0.8, f.hu - 0.1, f.hv - 1.0);  // cabinet
            } else if (room.kind == RoomKind::toilet) {
                for (double u = -f.hu + 0.5; u + 0.4 < f.hu; u += 1.0) {
                    const Vec2 p = P(f.c + f.u * u + f.v * (f.hv - 0.35));
                    cv::ellipse(r.image, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())),
                                cv::Size(std::max(1, static_cast<int>(0.18 * s)), std::max(1, static_cast<int>(0.25 * s))),
                                -T.rotation() * 180 / pi, 0, 360, line_c, 1, cv::LINE_AA);
                    raster::polyline(r.image, {P(f.c + f.u * (u + 0.5) + f.v * f.hv), P(f.c + f.u * (u + 0.5) + f.v * (f.hv - 1.2))}, false, line_c, 1);
                }
            } else if (room.kind == RoomKind::hall) {
                for (double u = -f.hu + 1.5; u < f.hu - 1.0; u += 2.6)
                    for (double v = -f.hv + 1.5; v < f.hv - 1.0; v += 2.6) {
                        if (std::hypot(u, v) < 1.8) continue;
                        draw_circle(u, v, 0.55);
                        for (int k = 0; k < 4; ++k) draw_circle(u + 0.85 * std::cos(k * pi / 2), v + 0.85 * std::sin(k * pi / 2), 0.18);
                    }
            } else if (room.kind == RoomKind::store) {
                draw_rect(-f.hu + 0.1, -f.hv + 0.6, -f.hu + 0.6, f.hv - 0.1);
                draw_rect(f.hu - 0.6, -f.hv + 0.6, f.hu - 0.1, f.hv - 0.1);
            }
        }
        // Label (and sometimes the area) between the room centre and its door wall, only
        // where it fits.
        const double label_w = std::min(2 * f.hu, 2 * f.hv) * s * 0.7;
        const Vec2 label_at = P(f.c - f.v * (f.hv * 0.3));
        draw::centred_text(r.image, room.label, label_at, label_w, font, 0.25, 0.6, text_c, 1);
        if (2 * f.hv * s > 70 && rng.chance(0.3)) {
            char area[32];
            std::snprintf(area, sizeof area, "%.1f m2", 4 * f.hu * f.hv);
            draw::centred_text(r.image, area, label_at + Vec2(0, 16), label_w * 0.7, font, 0.25, 0.4, text_c, 1);
        }
    }
    // Columns on some main corridors.
    if (rng.chance(0.4)) {
        for (const auto& cc : w.corridors) {
            if (!cc.main) continue;
            const double len = polyline_length(cc.line);
            for (double sd = 4; sd < len - 4; sd += 6) {
                const Vec2 p = polyline_point(cc.line, sd) + geom::perp(polyline_tangent(cc.line, sd)) * (cc.width / 2 - 0.25);
                raster::fill(r.image, raster::to_pixels(geom::oriented_rect(p, polyline_tangent(cc.line, sd), 0.2, 0.2), T, true), wall_c);
            }
        }
    }
    // Title, scale bar, north arrow, overall dimension.
    static const double bar_lengths[] = {1, 2, 5, 10, 20, 50};
    double bar_m = 1;
    for (double b : bar_lengths) if (b * s <= std::max(80.0, W * 0.18)) bar_m = b;
    const int bx = rng.integer(15, 40), by = H - rng.integer(15, 30);
    const int seg = static_cast<int>(std::lround(bar_m * s / 4));
    for (int i = 0; i < 4; ++i) {
        const cv::Rect rr(bx + i * seg, by - 6, seg, 6);
        if (i % 2 == 0) cv::rectangle(r.image, rr, text_c, cv::FILLED);
        else cv::rectangle(r.image, rr, text_c, 1);
    }
    cv::putText(r.image, "0", cv::Point(bx - 3, by - 9), font, 0.35, text_c, 1, cv::LINE_AA);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g m", bar_m);
    cv::putText(r.image, buf, cv::Point(bx + 4 * seg - 6, by - 9), font, 0.35, text_c, 1, cv::LINE_AA);
    {
        static const char* titles[] = {"LEVEL %d", "FLOOR PLAN - L%d", "LEVEL %d PLAN", "%dF GENERAL ARRANGEMENT", "BLOCK B L%d"};
        std::snprintf(buf, sizeof buf, titles[rng.integer(0, 4)], rng.integer(1, 12));
        cv::putText(r.image, buf, cv::Point(rng.integer(12, 40), rng.integer(18, 30)), font, rng.uniform(0.45, 0.7), text_c, 1, cv::LINE_AA);
        std::snprintf(buf, sizeof buf, "SCALE 1:%d", rng.chance(0.5) ? 100 : 200);
        cv::putText(r.image, buf, cv::Point(bx + 4 * seg + 40, by), font, 0.35, text_c, 1, cv::LINE_AA);
    }
    if (rng.chance(0.7)) {
        const Vec2 c(W - rng.integer(25, 45), rng.integer(28, 45));
        const Vec2 up = T.direction({0, 0}, {0, 1}).normalized();
        const Vec2 side = geom::perp(up);
        raster::fill(r.image, {c + up * 14, c - up * 8 + side * 6, c - up * 3, c - up * 8 - side * 6}, text_c, cv::LINE_AA);
        draw::centred_text(r.image, "N", c + up * 22, 10, font, 0.35, 0.45, text_c, 1);
    }
    if (rng.chance(0.6)) {
        // Overall dimension line above the building.
        const cv::Rect bb = cv::boundingRect(r.free_mask);
        const int y = std::max(8, bb.y - rng.integer(12, 25));
        cv::line(r.image, {bb.x, y}, {bb.x + bb.width, y}, line_c, 1, cv::LINE_AA);
        for (int x : {bb.x, bb.x + bb.width}) cv::line(r.image, {x - 4, y + 4}, {x + 4, y - 4}, line_c, 1, cv::LINE_AA);
        std::snprintf(buf, sizeof buf, "%.2f", bb.width / s);
        draw::centred_text(r.image, buf, Vec2(bb.x + bb.width / 2.0, y - 7), 60, font, 0.3, 0.4, text_c, 1);
    }
    set_props(r, MapType::floorplan, size);
    return r;
}

}  // namespace sam::synth
