// The training manifests of sam-train-export and the trainers (lib/src/train/dataset.cpp
// load_maps: "image,graph" CSV lines, or a JSON array / {"maps": [...]}). The manifest goes to
// a scratch folder (.json when it starts with '[' or '{', else .csv) that also holds a small
// map (map.png, map.graphml, map_graph.json), so that entries naming those load for real. Any
// text gives maps or a typed error (IoError, FormatError); each map has its image.
#include <opencv2/core.hpp>

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"
#include "sam/train/dataset.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    const auto& dir = sam::fuzz::scratch_dir();
    cv::Mat image(24, 32, CV_8UC3, cv::Scalar(255, 255, 255));
    sam::io::write_image(image, (dir / "map.png").string());
    sam::Sam sam;
    sam.props().image = "map.png";
    sam.props().image_width = 32;
    sam.props().image_height = 24;
    const auto a = sam.add_node(sam::NodeKind::changepoint, 5, 5, "n0");
    const auto b = sam.add_node(sam::NodeKind::destination, 20, 12, "n1");
    sam.add_edge(a, b, 0, 0);
    sam.add_edge(b, a, 0, 4);
    sam::io::write_graphml(sam, (dir / "map.graphml").string());
    sam::fuzz::write_scratch("map_graph.json", sam::io::to_reference_json(sam));
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text = sam::fuzz::as_string(data, size);
    const auto first = text.find_first_not_of(" \t\r\n");
    const bool json = first != std::string::npos && (text[first] == '[' || text[first] == '{');
    const std::string path = sam::fuzz::write_scratch(json ? "manifest.json" : "manifest.csv", text);
    std::vector<sam::train::TrainingMap> maps;
    try {
        maps = sam::train::load_maps(path);
    } catch (const sam::Error&) {
        return 0;
    }
    if (maps.empty()) sam::fuzz::fail("load_maps gave no map and no error");
    for (const auto& m : maps)
        if (m.image.empty()) sam::fuzz::fail("a training map without its image");
    return 0;
}
