#include "sam/io/geojson.hpp"

namespace sam::io {

std::string geojson_layer_path(const std::string& path, std::string_view layer) {
    std::string stem = path;
    const std::string_view ext = ".geojson";
    if (stem.size() > ext.size() && stem.compare(stem.size() - ext.size(), ext.size(), ext) == 0)
        stem.resize(stem.size() - ext.size());
    return stem + "." + std::string(layer) + std::string(ext);
}

}  // namespace sam::io
