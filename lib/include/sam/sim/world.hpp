// The simulator's world: free space of a synthetic world rasterised to an occupancy grid with a
// clearance map, and the geometric queries the sensor, the robot and the supervisor need.
//
// Coordinates: world metres, x east, y north (as in sam/synth and its .geojson layer files).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sam/synth/world.hpp"

namespace sam::sim {

using Vec2 = Eigen::Vector2d;
using Polygon = std::vector<Vec2>;

class SimWorld {
public:
    static constexpr double default_resolution = 0.05;  // metres per cell

    SimWorld() = default;
    // Free space = union of the polygons (every other point of the extent, and everything outside
    // it, is wall). `centre_lines` are the corridor centre-lines (optional; the supervisor uses
    // them to follow gently bent corridor edges). Throws sam::Error on an empty extent.
    SimWorld(const std::vector<Polygon>& free_polygons, double x0, double y0, double x1, double y1,
             std::vector<std::vector<Vec2>> centre_lines = {}, double resolution = default_resolution);

    // The free space of a generated world, via its GeoJSON layers (so that a world and its
    // .geojson files give identical grids).
    static SimWorld from_world(const synth::World& world, double resolution = default_resolution);
    // Parses sam-synth GeoJSON layers (docs/synth.md, "Geometry files"): the free-space polygons
    // (free_space, room, door) and corridor centre-lines of every layer given, the extent of
    // the first; `name` (a file name) is used in FormatError messages.
    struct GeoJsonText {
        std::string name;
        std::string text;
    };
    static SimWorld from_geojson(const std::vector<GeoJsonText>& layers, double resolution = default_resolution);
    // One FeatureCollection text (the polygons layer, or any collection holding them).
    static SimWorld from_geojson(const std::string& text, const std::string& name,
                                 double resolution = default_resolution);

    double resolution() const { return m_res; }
    double x0() const { return m_x0; }
    double y0() const { return m_y0; }
    double x1() const { return m_x1; }
    double y1() const { return m_y1; }
    // CV_8U grid, 255 = free, 0 = wall; row r covers y in [gy0 + r*res, gy0 + (r+1)*res), i.e.
    // row 0 is the SOUTH edge (flip vertically to show north up). Column c covers x likewise.
    const cv::Mat& occupancy() const { return m_occ; }
    // CV_32F, metres from each free cell's centre to the nearest wall surface (0 in walls).
    const cv::Mat& clearance_map() const { return m_clear; }
    double grid_x0() const { return m_gx0; }  // world x of the grid's left edge (extent minus a margin)
    double grid_y0() const { return m_gy0; }
    const std::vector<std::vector<Vec2>>& centre_lines() const { return m_lines; }

    bool is_free(double x, double y) const;
    // Distance (m) to the nearest wall, bilinear between cell centres; 0 in walls / outside.
    double clearance(double x, double y) const;
    // Distance along the ray from (x, y) at heading theta (rad, CCW from east) to the first wall
    // cell, exact to the cell boundary (grid DDA); max_range when nothing is hit before it.
    // 0 when (x, y) is itself in a wall.
    double raycast(double x, double y, double theta, double max_range) const;
    // Whether the straight segment a-b stays in free space (sampled at half a cell).
    bool line_of_sight(const Vec2& a, const Vec2& b) const;

    friend bool operator==(const SimWorld& a, const SimWorld& b);

private:
    bool cell_free(int c, int r) const {
        return c >= 0 && r >= 0 && c < m_occ.cols && r < m_occ.rows && m_occ.at<unsigned char>(r, c) != 0;
    }

    double m_res = default_resolution;
    double m_x0 = 0, m_y0 = 0, m_x1 = 0, m_y1 = 0;
    double m_gx0 = 0, m_gy0 = 0;
    cv::Mat m_occ;
    cv::Mat m_clear;
    std::vector<std::vector<Vec2>> m_lines;
};

// Reads a sam-synth world geometry (docs/synth.md, "Geometry files"): path is its name
// (NAME.geojson, as in the manifest) or one of its layer files; reads NAME.polygons.geojson and
// NAME.lines.geojson. Throws IoError when one cannot be read, FormatError naming the file when
// it is not sam-synth geometry.
SimWorld load_sim_world(const std::string& path, double resolution = SimWorld::default_resolution);

}  // namespace sam::sim
