// sam-annotate osm's destinations: "LON,LAT[,NAME]" from the command line or a file (docs/osm.md).
// Moved from the tool so that the file parser has a fuzz target (fuzz/osm_destinations_fuzz.cpp).
#include <cmath>
#include <exception>
#include <sstream>

#include "sam/error.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    std::istringstream in(s);
    while (std::getline(in, cur, sep)) out.push_back(cur);
    return out;
}

double parse_coord(const std::string& s, const std::string& where) {
    try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used == s.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw UsageError(where + ": '" + s + "' is not a number");
}

}  // namespace

DestinationSpec parse_destination(const std::string& text, const std::string& where) {
    const auto parts = split(text, ',');
    if (parts.size() < 2) throw UsageError(where + ": expected LON,LAT[,NAME], got '" + text + "'");
    DestinationSpec d;
    d.lon = parse_coord(parts[0], where);
    d.lat = parse_coord(parts[1], where);
    for (std::size_t i = 2; i < parts.size(); ++i) d.name += (i > 2 ? "," : "") + parts[i];
    if (d.lat < -90 || d.lat > 90 || d.lon < -180 || d.lon > 180)
        throw UsageError(where + ": coordinates out of range: '" + text + "'");
    return d;
}

std::vector<DestinationSpec> parse_destinations(const std::string& text, const std::string& name) {
    std::vector<DestinationSpec> out;
    std::istringstream in(text);
    std::string line;
    long n = 0;
    while (std::getline(in, line)) {
        ++n;
        if (line.empty() || line[0] == '#') continue;
        try {
            out.push_back(parse_destination(line, name + ":" + std::to_string(n)));
        } catch (const UsageError& e) {
            throw FormatError(e.what());  // a data error; the message already names NAME:LINE
        }
    }
    return out;
}

}  // namespace sam::osm
