// XML text escaping shared by every writer of XML (GraphML, SVG, osmnx GraphML).
#pragma once

#include <string>

namespace sam::io {

// `s` made safe for XML 1.0 character data and attribute values (either quote style):
// & < > " ' become entities; tab, newline and carriage return become character references, so
// that they survive attribute-value normalisation and round-trip exactly; the other C0 control
// characters, which XML 1.0 cannot represent at all, are dropped. Bytes >= 0x80 pass unchanged
// (UTF-8 in, UTF-8 out).
std::string xml_escape(const std::string& s);

}  // namespace sam::io
