#include "sam/io/destinations.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"

namespace sam::io {

std::vector<cv::Point2d> parse_destinations(const std::string& text, const std::string& name, bool graphml) {
    const auto first = text.find_first_not_of(" \t\r\n");
    std::vector<cv::Point2d> out;
    if (graphml || (first != std::string::npos && text[first] == '<')) {
        Sam sam = parse_graphml(text, name);
        for (NodeId v : sam.nodes())
            if (sam.node(v).kind == NodeKind::destination) out.emplace_back(sam.node(v).x, sam.node(v).y);
        return out;
    }
    std::istringstream in(text);
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream fields(line);
        double x = 0, y = 0;
        std::string rest;
        if (!(fields >> x)) {
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            throw FormatError(name, number, "expected 'x y' pixel position");
        }
        if (!(fields >> y) || (fields >> rest) || !std::isfinite(x) || !std::isfinite(y))
            throw FormatError(name, number, "expected 'x y' pixel position");
        out.emplace_back(x, y);
    }
    return out;
}

std::vector<cv::Point2d> read_destinations(const std::string& path) {
    const bool graphml = path.size() > 8 && path.substr(path.size() - 8) == ".graphml";
    return parse_destinations(read_all(path), display_name(path), graphml);
}

}  // namespace sam::io
