// SAMs as GraphML (schema: docs/graphml.md). Loads in NetworkX read_graphml and Gephi;
// writes doubles in shortest round-trip form, so write -> read -> write is byte-identical.
#pragma once

#include <iosfwd>
#include <string>

#include "sam/graph/sam.hpp"

namespace sam::io {

// Parses GraphML. name is used in error messages (FormatError with the line). Attributes the
// schema does not know are kept in the extra maps. Throws FormatError on malformed input,
// DTD entity declarations, node ids that repeat, edges naming nodes that do not exist, or nodes
// without a position (NaN and infinite positions are read: the validator reports them).
Sam parse_graphml(const std::string& text, const std::string& name = "<graphml>");
// Reads a file ("-" = stdin).
Sam read_graphml(const std::string& path);

// Throws FormatError naming `name` and the node when a node's position is NaN or infinite: for
// the tools that compute with positions (scoring, drawing, routing, export).
void require_finite_positions(const Sam& sam, const std::string& name);

void write_graphml(const Sam& sam, std::ostream& out);
std::string to_graphml(const Sam& sam);
// Writes atomically ("-" = stdout).
void write_graphml(const Sam& sam, const std::string& path, bool overwrite = true);

// Shortest decimal text that reads back as exactly the same double.
std::string format_double(double v);

}  // namespace sam::io
