// Reads a reference-JSON annotation and its map image, writes the SAM as GraphML, reads that back
// and writes it again: the two GraphML texts must be the same bytes. Uses sam_io (images through
// OpenCV, JSON, GraphML through expat) and sam_graph (the validator).
#include <iostream>
#include <string>

#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"

int main(int argc, char** argv) {
    if (argc != 4) {
        std::cerr << "usage: sam_consumer ANNOTATION.json MAP.png OUT.graphml\n";
        return 2;
    }
    try {
        const auto size = sam::io::image_size(argv[2]);
        sam::io::ReferenceImportOptions options;
        options.image_width = size.width;
        options.image_height = size.height;
        options.image = argv[2];
        const sam::Sam sam = sam::io::read_reference_json(argv[1], options);
        sam::io::write_graphml(sam, argv[3]);
        const std::string again = sam::io::to_graphml(sam::io::read_graphml(argv[3]));
        if (again != sam::io::to_graphml(sam)) {
            std::cerr << "sam_consumer: GraphML did not read back the same\n";
            return 1;
        }
        const auto report = sam::validate(sam);
        std::cout << sam.num_nodes() << " nodes, " << sam.num_edges() << " edges, " << report.errors() << " errors\n";
        return 0;
    } catch (const sam::Error& e) {
        std::cerr << "sam_consumer: " << e.what() << '\n';
        return 1;
    }
}
