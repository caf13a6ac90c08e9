// OSM input through libosmium. One pass: node locations are kept in a hash map (city-sized
// extracts; a planet file would want osmium's disk index instead).
#include <algorithm>
#include <filesystem>
#include <set>

#include <osmium/handler.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/osm/node.hpp>
#include <osmium/osm/way.hpp>
#include <osmium/visitor.hpp>

#include "sam/error.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {
namespace {

bool has_named_feature_tags(const osmium::TagList& tags) {
    if (!tags.has_key("name")) return false;
    for (const char* k : {"amenity", "shop", "tourism", "building", "office", "leisure", "man_made", "industrial",
                          "landuse", "craft", "public_transport", "railway", "aeroway", "historic", "place"})
        if (tags.has_key(k)) return true;
    return false;
}

class Collector : public osmium::handler::Handler {
public:
    Collector(OsmData& out, const OsmReadOptions& opt) : m_out(out), m_opt(opt) {
        const auto classes = opt.highways.empty() ? default_highway_classes() : opt.highways;
        for (const auto& c : classes) {
            if (c == "all") m_all = true;
            m_classes.insert(c);
        }
    }

    void node(const osmium::Node& n) {
        if (!n.location().valid()) return;
        m_out.locations[n.id()] = {n.location().lon(), n.location().lat()};
        if (m_opt.named_features && n.tags().has_key("name") &&
            (has_named_feature_tags(n.tags()) || !n.tags().has_key("highway"))) {
            m_out.features.push_back(
                {"node/" + std::to_string(n.id()), n.tags()["name"], n.location().lon(), n.location().lat()});
        }
    }

    void way(const osmium::Way& w) {
        const auto& tags = w.tags();
        const char* hw = tags["highway"];
        if (hw && (m_all || m_classes.count(hw)) && !tags.has_tag("area", "yes")) {
            OsmWay way;
            way.id = w.id();
            way.highway = hw;
            if (const char* nm = tags["name"]) way.name = nm;
            if (m_opt.respect_oneway) way.oneway = oneway_of(tags, way.highway);
            for (const auto& nr : w.nodes()) way.nodes.push_back(nr.ref());
            m_out.ways.push_back(std::move(way));
        } else if (m_opt.named_features && has_named_feature_tags(tags) && w.nodes().size() >= 2) {
            // Centroid of the way's nodes (read before the ways in sorted files).
            double sx = 0, sy = 0;
            std::size_t n = 0;
            for (const auto& nr : w.nodes()) {
                auto it = m_out.locations.find(nr.ref());
                if (it == m_out.locations.end()) continue;
                if (w.is_closed() && &nr == &w.nodes().back()) continue;
                sx += it->second.first;
                sy += it->second.second;
                ++n;
            }
            if (n > 0) m_out.features.push_back({"way/" + std::to_string(w.id()), tags["name"], sx / n, sy / n});
        }
    }

private:
    static int oneway_of(const osmium::TagList& tags, const std::string& highway) {
        const char* v = tags["oneway"];
        if (v) {
            const std::string s = v;
            if (s == "yes" || s == "true" || s == "1") return 1;
            if (s == "-1" || s == "reverse") return -1;
            if (s == "no" || s == "false" || s == "0") return 0;
        }
        // Implied oneway (OSM wiki Key:oneway): motorways and roundabouts.
        const char* j = tags["junction"];
        if (j && (std::string(j) == "roundabout" || std::string(j) == "circular")) return 1;
        if (highway == "motorway") return 1;
        return 0;
    }

    OsmData& m_out;
    const OsmReadOptions& m_opt;
    std::set<std::string> m_classes;
    bool m_all = false;
};

}  // namespace

std::vector<std::string> default_highway_classes() {
    return {"motorway",     "motorway_link", "trunk",          "trunk_link", "primary",
            "primary_link", "secondary",     "secondary_link", "tertiary",   "tertiary_link",
            "unclassified", "residential",   "living_street",  "service",    "road"};
}

OsmData read_osm(const std::string& path, const OsmReadOptions& options) {
    if (path != "-" && !std::filesystem::exists(path)) throw IoError(path + ": no such file");
    OsmData out;
    try {
        if (path == "-" && options.format.empty())
            throw UsageError("reading OSM data from stdin needs its format (--osm-format)");
        osmium::io::File file(path == "-" ? std::string() : path, options.format);
        osmium::io::Reader reader(file, osmium::osm_entity_bits::node | osmium::osm_entity_bits::way);
        Collector collector(out, options);
        osmium::apply(reader, collector);
        reader.close();
    } catch (const UsageError&) {
        throw;
    } catch (const std::system_error& e) {
        throw IoError(path + ": cannot read OSM data: " + e.what());
    } catch (const std::exception& e) {
        // xml_error, pbf_error, bzip2_error, gzip_error, format_version_error, ...
        throw FormatError(path, 0, std::string("truncated or malformed OSM data: ") + e.what());
    }
    for (const auto& w : out.ways)
        for (auto id : w.nodes)
            if (!out.locations.count(id)) ++out.missing_node_refs;
    return out;
}

}  // namespace sam::osm
