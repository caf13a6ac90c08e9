// Synthetic worlds in metres: indoor building floors and outdoor road networks, the true
// geometry from which ground-truth SAMs and every rendering are derived (docs/synth.md).
//
// World coordinates: x east, y north (upright, y up), metres, origin at the bottom-left of
// the world's extent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sam::synth {

using Vec2 = Eigen::Vector2d;

enum class WorldKind { indoor, outdoor };

// A vertex of the corridor / road network: a junction (degree >= 3), a corner (degree 2,
// bend), or an end (degree 1: dead end, or an exit that leaves the building or the map).
struct Junction {
    Vec2 p;
    bool exit = false;  // degree-1 end that is open (building entrance / road leaving the map)
};

// A corridor or road between two junctions: centre-line polyline from junction a to b.
struct Corridor {
    int a = 0;
    int b = 0;
    std::vector<Vec2> line;  // >= 2 points, line.front() = junctions[a].p, line.back() = junctions[b].p
    double width = 2.0;      // free width, metres
    bool main = false;       // a wider main corridor / arterial road
};

enum class RoomKind { office, hall, stairs, toilet, store };

// A rectangular room beside a corridor; corners counter-clockwise.
struct Room {
    std::vector<Vec2> poly;  // 4 corners
    Vec2 centre;
    RoomKind kind = RoomKind::office;
    std::string label;       // e.g. "204", "LAB 3"
    int door = -1;           // index into World::doors, -1 = no door onto a corridor
    int corridor = -1;       // corridor it sits beside
    int side = 1;            // +1 = left of the corridor's a->b direction, -1 = right
};

// An opening from a corridor into a room. The door centre lies on the corridor centre-line
// at arclength s from junction a; the room lies on side `side`.
struct Door {
    int corridor = 0;
    double s = 0.0;
    int side = 1;
    double width = 1.0;  // opening width, metres
    int room = 0;
    bool leaf = true;    // a door leaf (floor-plan arc); halls have open archways
};

struct Building {
    std::vector<Vec2> poly;  // corners counter-clockwise
    double height = 8.0;     // metres (shadow length, occlusion lean)
    int roof = 0;            // roof colour family: 0 grey, 1 white, 2 brick, 3 blue, 4 dark, 5 green
    bool occluder = false;   // tall building that leans over a junction in the satellite view
    Vec2 lean{0, 0};         // apparent roof displacement in the satellite view, metres
};

struct Tree {
    Vec2 p;
    double radius = 3.0;
};

struct World {
    WorldKind kind = WorldKind::indoor;
    std::uint64_t seed = 0;
    std::string style;          // indoor: "offices", outdoor: "grid" / "industrial" / "curved"
    double width = 100.0;       // extent, metres
    double height = 60.0;
    double wall = 0.2;          // wall thickness (indoor), metres
    double node_k = 0.9;        // arm changepoint distance from a junction centre / corridor width
    std::vector<Junction> junctions;
    std::vector<Corridor> corridors;
    std::vector<Room> rooms;
    std::vector<Door> doors;
    std::vector<Building> buildings;
    std::vector<Tree> trees;
    std::vector<std::vector<Vec2>> water;  // polygons
};

// Parameter ranges of the generators (datasets/README.md lists the defaults).
struct IndoorOptions {
    int min_grid = 3, max_grid = 6;           // lattice columns (rows: 1 .. 3)
    double min_spacing = 9.0, max_spacing = 30.0;  // lattice spacing, metres
    double min_width = 1.6, max_width = 3.2;  // corridor width, metres
    double extra_edge_p = 0.4;                // loops beyond the spanning tree
    double door_p = 0.55;                     // a room gets a door onto its corridor
    double hall_p = 0.35;                     // the floor has an open hall
    double exit_p = 0.4;                      // a dead end is an open exit instead
};

struct OutdoorOptions {
    double min_extent = 600.0, max_extent = 1000.0;  // metres (0.45-1 px per metre)
    double min_block = 70.0, max_block = 190.0;
    double min_width = 7.0, max_width = 14.0;       // road width, metres
    double water_p = 0.4;
    int max_occluders = 2;
};

// Generates an indoor floor: a jittered lattice of corridors (spanning tree plus loops),
// corners, dead ends and exits, rooms with doors, optionally a hall. Deterministic in seed.
// Guarantees: corridors meet at junctions of degree <= 4 whose arms lie within about 10
// degrees of a cross; consecutive changepoint sites along a corridor are separated.
World generate_indoor(std::uint64_t seed, const IndoorOptions& options = {});

// Generates an outdoor road network ("grid", "industrial" or "curved", drawn from the seed)
// with roads leaving the map, dead-end spurs, buildings, trees and optional water.
World generate_outdoor(std::uint64_t seed, const OutdoorOptions& options = {});

// Degree of each junction.
std::vector<int> junction_degrees(const World& world);

// Length of a polyline and the point / unit tangent at arclength s (clamped).
double polyline_length(const std::vector<Vec2>& line);
Vec2 polyline_point(const std::vector<Vec2>& line, double s);
Vec2 polyline_tangent(const std::vector<Vec2>& line, double s);

// Unit direction in which corridor c leaves junction j (j must be one of its ends; for a
// corridor with both ends at j the a-end is used).
Vec2 arm_direction(const World& world, int corridor, int junction);

}  // namespace sam::synth
