// The editor's page (lib/src/edit/page), embedded by embed.cmake.
#pragma once

#include <string_view>

namespace sam::edit::page {
extern const std::string_view index_html;
extern const std::string_view editor_js;
extern const std::string_view editor_css;
}  // namespace sam::edit::page
