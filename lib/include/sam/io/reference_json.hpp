// The reference annotation format of the paper's authors (SYSTEM.md section 2):
// graph_node_pos[i] = [px, py, x, y, z] with py measured from the BOTTOM of the image,
// graph_node_labels[i] (true = destination), graph_edges[j] = [src, dst, behaviour, slot].
#pragma once

#include <string>

#include "sam/graph/sam.hpp"

namespace sam::io {

struct ReferenceImportOptions {
    int image_width = 0;   // 0 = unknown (nothing checks bounds)
    int image_height = 0;  // required: the vertical flip needs it
    std::string image;     // image name recorded in the graph
    std::string map_type;  // sketch / floorplan / satellite
};

// Parses the JSON text. Node i gets id "n<i>", edge j id "e<j>". Image row = H - 1 - py.
// Throws FormatError naming the file and the field at fault.
Sam parse_reference_json(const std::string& text, const ReferenceImportOptions& options,
                         const std::string& name = "<json>");
Sam read_reference_json(const std::string& path, const ReferenceImportOptions& options);

// The JSON text of a SAM in the reference format. Needs the image height; node order is the
// graph's vertex order, behaviours are written as indices into the graph's behaviour set.
// scene_name defaults to the image name without extension.
std::string to_reference_json(const Sam& sam, const std::string& scene_name = {});

}  // namespace sam::io
