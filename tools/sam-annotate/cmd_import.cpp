// sam-annotate import: reference JSON annotation -> GraphML.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"

namespace sam::annotate {
namespace {

class ImportCommand : public Command {
public:
    const char* name() const override { return "import"; }
    const char* description() const override {
        return "Convert a reference-format annotation (NAME_graph.json) to SAM GraphML";
    }
    void setup(CLI::App& app) override {
        app.add_option("annotation", m_input, "Reference JSON annotation ('-' = stdin)")->required();
        app.add_option("--image", m_image,
                       "Map image the annotation belongs to (default: SCENE_NAME.{jpeg,jpg,png} beside the JSON)");
        app.add_option("--width", m_width, "Image width, instead of reading the image")->check(CLI::PositiveNumber);
        app.add_option("--height", m_height, "Image height, instead of reading the image")->check(CLI::PositiveNumber);
        app.add_option("--type", m_type, "Map type recorded in the graph")
            ->check(CLI::IsMember({"sketch", "floorplan", "satellite"}));
        m_out.add(app, "Output GraphML");
    }
    int run() override {
        m_out.check();
        const std::string text = io::read_all(m_input);
        io::ReferenceImportOptions opt;
        opt.map_type = m_type;
        std::string image = m_image;
        if (image.empty() && m_height == 0) image = find_image(text);
        if (!image.empty()) {
            const auto size = io::image_size(image);
            opt.image_width = size.width;
            opt.image_height = size.height;
            opt.image = std::filesystem::path(image).filename().string();
        }
        if (m_height > 0) opt.image_height = m_height;
        if (m_width > 0) opt.image_width = m_width;
        if (opt.image.empty()) opt.image = scene_name(text) + ".png";
        Sam sam = io::parse_reference_json(text, opt, io::display_name(m_input));
        if (opt.map_type.empty()) {
            // The reference keeps sketches in hand_drawn/ and satellite crops in satmap/.
            const std::string dir = std::filesystem::absolute(m_input).parent_path().filename().string();
            if (dir == "hand_drawn") sam.props().map_type = "sketch";
            if (dir == "satmap") sam.props().map_type = "satellite";
        }
        io::write_graphml(sam, m_out.output, m_out.overwrite);
        cli::log(1, "imported " + std::to_string(sam.num_nodes()) + " nodes, " + std::to_string(sam.num_edges()) + " edges");
        return cli::exit_ok;
    }

private:
    static std::string scene_name(const std::string& text) {
        try {
            const auto j = nlohmann::json::parse(text);
            if (j.is_object() && j.contains("scene_name") && j["scene_name"].is_string()) return j["scene_name"];
        } catch (const std::exception&) {
        }
        return {};
    }
    std::string find_image(const std::string& text) const {
        if (m_input == "-") throw UsageError("reading the annotation from stdin: give --image or --height");
        const auto dir = std::filesystem::path(m_input).parent_path();
        std::string stem = scene_name(text);
        if (stem.empty()) {
            stem = std::filesystem::path(m_input).stem().string();
            if (stem.size() > 6 && stem.ends_with("_graph")) stem.resize(stem.size() - 6);
        }
        for (const char* ext : {".jpeg", ".jpg", ".png", ".tif", ".tiff"}) {
            const auto p = dir / (stem + ext);
            if (std::filesystem::exists(p)) return p.string();
        }
        throw sam::Error(m_input + ": no map image " + stem + ".{jpeg,jpg,png,tif} beside it; give --image or --height");
    }

    std::string m_input, m_image, m_type;
    int m_width = 0, m_height = 0;
    OutputOptions m_out;
};

}  // namespace

std::unique_ptr<Command> make_import_command() { return std::make_unique<ImportCommand>(); }

}  // namespace sam::annotate
