#include "sam/synth/geojson.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "raster.hpp"
#include "sam/io/geojson.hpp"
#include "sam/synth/georef.hpp"

namespace sam::synth {

namespace {

using Json = nlohmann::ordered_json;

double mm(double v) { return std::round(v * 1000.0) / 1000.0; }
Json pt(const Vec2& p) { return Json::array({mm(p.x()), mm(p.y())}); }
Json line(const std::vector<Vec2>& ps) {
    Json a = Json::array();
    for (const auto& p : ps) a.push_back(pt(p));
    return a;
}
Json ring(const std::vector<Vec2>& ps) {
    Json a = line(ps);
    a.push_back(pt(ps.front()));
    return a;
}
Json feature(const char* type, Json coords, Json props) {
    Json f;
    f["type"] = "Feature";
    f["geometry"] = {{"type", type}, {"coordinates", std::move(coords)}};
    f["properties"] = std::move(props);
    return f;
}

const char* room_kind(RoomKind k) {
    switch (k) {
    case RoomKind::office: return "office";
    case RoomKind::hall: return "hall";
    case RoomKind::stairs: return "stairs";
    case RoomKind::toilet: return "toilet";
    case RoomKind::store: return "store";
    }
    return "office";
}

}  // namespace

const char* local_crs_wkt() {
    return "LOCAL_CS[\"sam-synth world\",LOCAL_DATUM[\"sam-synth\",0],UNIT[\"metre\",1],AXIS[\"X\",EAST],AXIS[\"Y\",NORTH]]";
}

const char* to_string(WorldLayer layer) {
    switch (layer) {
    case WorldLayer::points: return "points";
    case WorldLayer::lines: return "lines";
    case WorldLayer::polygons: return "polygons";
    }
    return "points";
}

std::string world_layer_path(const std::string& path, WorldLayer layer) {
    return io::geojson_layer_path(path, to_string(layer));
}

std::string world_to_geojson(const World& w, WorldLayer layer, const PlacedGroundTruth* placed) {
    Json root;
    root["type"] = "FeatureCollection";
    // Local metres, not WGS 84 (RFC 7946's only CRS): the legacy "crs" member with the local
    // engineering CRS, which GDAL (3.6 tested) reads back as that ENGCRS; without it OGR and QGIS
    // would place the world at 0..100 degrees of longitude/latitude.
    root["crs"] = {{"type", "name"}, {"properties", {{"name", local_crs_wkt()}}}};
    root["sam_synth"] = {{"format", 2},
                         {"layer", to_string(layer)},
                         {"kind", w.kind == WorldKind::indoor ? "indoor" : "outdoor"},
                         {"style", w.style},
                         {"seed", w.seed},
                         {"units", "metre"},
                         {"axes", "x east, y north"},
                         {"crs_wkt", local_crs_wkt()},
                         {"extent", {0.0, 0.0, mm(w.width), mm(w.height)}},
                         {"wall_thickness", mm(w.wall)},
                         {"node_k", mm(w.node_k)}};
    if (w.kind == WorldKind::outdoor) {
        const GeoReference g = georeference_for(w);
        root["sam_synth"]["utm"] = {{"epsg", g.epsg}, {"easting0", g.easting0}, {"northing0", g.northing0}};
    }
    // One geometry type per layer (OGR reads a file as one layer of one type): Points, LineStrings,
    // and MultiPolygons (a single polygon as a one-part MultiPolygon, since OGR reads a file
    // mixing Polygon and MultiPolygon as "Unknown" too).
    Json fs = Json::array();
    auto multi = [](Json rings) { return Json::array({std::move(rings)}); };
    const char* lane = w.kind == WorldKind::indoor ? "corridor" : "road";
    switch (layer) {
    case WorldLayer::points: {
        const auto deg = junction_degrees(w);
        for (std::size_t j = 0; j < w.junctions.size(); ++j) {
            const char* role = deg[j] >= 3 ? "junction" : deg[j] == 2 ? "corner" : w.junctions[j].exit ? "exit" : "dead-end";
            fs.push_back(feature("Point", pt(w.junctions[j].p), {{"feature", "junction"}, {"id", j}, {"degree", deg[j]}, {"role", role}}));
        }
        for (std::size_t t = 0; t < w.trees.size(); ++t)
            fs.push_back(feature("Point", pt(w.trees[t].p), {{"feature", "tree"}, {"id", t}, {"radius", mm(w.trees[t].radius)}}));
        if (placed) {
            const auto& sam = placed->sam;
            for (auto v : sam.nodes()) {
                const auto& n = sam.node(v);
                fs.push_back(feature("Point", pt(placed->world[v]),
                                     {{"feature", "sam_node"}, {"id", v}, {"sam_id", n.id}, {"kind", to_string(n.kind)}}));
            }
        }
        break;
    }
    case WorldLayer::lines:
        for (std::size_t c = 0; c < w.corridors.size(); ++c) {
            const auto& cc = w.corridors[c];
            fs.push_back(feature("LineString", line(cc.line),
                                 {{"feature", lane}, {"id", c}, {"a", cc.a}, {"b", cc.b}, {"width", mm(cc.width)}, {"main", cc.main}}));
        }
        break;
    case WorldLayer::polygons:
        for (std::size_t c = 0; c < w.corridors.size(); ++c) {
            Json polys = Json::array();
            for (const auto& piece : raster::corridor_pieces(w, static_cast<int>(c))) polys.push_back(Json::array({ring(piece)}));
            fs.push_back(feature("MultiPolygon", polys, {{"feature", "free_space"}, {"source", lane}, {"id", c}}));
        }
        for (std::size_t r = 0; r < w.rooms.size(); ++r) {
            const auto& room = w.rooms[r];
            fs.push_back(feature("MultiPolygon", multi(Json::array({ring(room.poly)})),
                                 {{"feature", "room"}, {"id", r}, {"kind", room_kind(room.kind)}, {"label", room.label},
                                  {"door", room.door}, {"corridor", room.corridor}}));
        }
        for (std::size_t d = 0; d < w.doors.size(); ++d) {
            const auto& door = w.doors[d];
            const auto opening = raster::door_opening(w, door);
            fs.push_back(feature("MultiPolygon", multi(Json::array({ring(opening)})),
                                 {{"feature", "door"}, {"id", d}, {"corridor", door.corridor}, {"s", mm(door.s)},
                                  {"side", door.side}, {"width", mm(door.width)}, {"room", door.room}, {"leaf", door.leaf}}));
        }
        for (std::size_t b = 0; b < w.buildings.size(); ++b) {
            const auto& bd = w.buildings[b];
            fs.push_back(feature("MultiPolygon", multi(Json::array({ring(bd.poly)})),
                                 {{"feature", "building"}, {"id", b}, {"height", mm(bd.height)}, {"occluder", bd.occluder}}));
        }
        for (std::size_t k = 0; k < w.water.size(); ++k)
            fs.push_back(feature("MultiPolygon", multi(Json::array({ring(w.water[k])})), {{"feature", "water"}, {"id", k}}));
        break;
    }
    // A unique feature id (the index): GDAL takes it as the FID, so the per-kind "id" property
    // stays a field and the features can be copied into one table (ogr2ogr to GeoPackage).
    for (std::size_t i = 0; i < fs.size(); ++i) {
        Json f;
        f["type"] = "Feature";
        f["id"] = i;
        f["geometry"] = std::move(fs[i]["geometry"]);
        f["properties"] = std::move(fs[i]["properties"]);
        fs[i] = std::move(f);
    }
    root["features"] = std::move(fs);
    return root.dump() + "\n";
}

}  // namespace sam::synth
