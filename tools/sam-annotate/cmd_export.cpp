// sam-annotate export: GraphML -> reference JSON annotation.
#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/reference_json.hpp"

namespace sam::annotate {
namespace {

class ExportCommand : public Command {
public:
    const char* name() const override { return "export"; }
    const char* description() const override { return "Convert SAM GraphML to the reference JSON annotation format"; }
    void setup(CLI::App& app) override {
        app.add_option("sam", m_input, "SAM GraphML ('-' = stdin)")->required();
        app.add_option("--scene-name", m_scene, "scene_name field (default: image name without extension)");
        app.add_option("--height", m_height, "Image height, when the graph does not record it")->check(CLI::PositiveNumber);
        m_out.add(app, "Output JSON");
    }
    int run() override {
        m_out.check();
        Sam sam = io::read_graphml(m_input);
        io::require_finite_positions(sam, io::display_name(m_input));  // the reference format cannot hold them
        if (m_height > 0) sam.props().image_height = m_height;
        if (sam.props().image_height <= 0)
            throw sam::Error(io::display_name(m_input) + ": the graph records no image_height; give --height");
        io::write_all(m_out.output, io::to_reference_json(sam, m_scene), m_out.overwrite);
        return cli::exit_ok;
    }

private:
    std::string m_input, m_scene;
    int m_height = 0;
    OutputOptions m_out;
};

}  // namespace

std::unique_ptr<Command> make_export_command() { return std::make_unique<ExportCommand>(); }

}  // namespace sam::annotate
