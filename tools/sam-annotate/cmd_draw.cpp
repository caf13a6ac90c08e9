// sam-annotate draw: a SAM over its map (PNG or SVG), or with --diff a prediction against the
// ground truth.
#include <cmath>
#include <filesystem>

#include "command.hpp"
#include "map_page.hpp"
#include "sam/cli/runner.hpp"
#include "sam/draw/draw.hpp"
#include "sam/error.hpp"
#include "sam/eval/evaluate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"

namespace sam::annotate {
namespace {

class DrawCommand : public Command {
public:
    const char* name() const override { return "draw"; }
    const char* description() const override {
        return "Draw a SAM over its map as PNG or SVG; with --diff GT, its differences from the ground truth";
    }
    void setup(CLI::App& app) override {
        app.add_option("map", m_map, "Map image ('-' = stdin)")->required();
        app.add_option("sam", m_sam, "SAM GraphML ('-' = stdin)")->required();
        app.add_option("--diff", m_gt, "Ground-truth GraphML: draw SAM as a prediction against it");
        app.add_option("--radius", m_radius, "With --diff: node matching radius in px (default: 50 satellite, 20 otherwise)")
            ->check(CLI::PositiveNumber);
        app.add_option("--edges", m_edges, "With --diff: edge mode, paper or end-to-end (as in sam-eval)")
            ->check(CLI::IsMember({"paper", "end-to-end"}))
            ->capture_default_str();
        app.add_option("--format", m_format, "png or svg (default: from the output's extension; png on stdout)")
            ->check(CLI::IsMember({"png", "svg"}));
        app.add_option("--scale", m_opt.scale, "Output size = map size x SCALE")->capture_default_str();
        app.add_option("--line-scale", m_opt.line_scale, "Thicker (> 1) or thinner (< 1) lines and markers")->capture_default_str();
        app.add_option("--fade", m_opt.fade, "How far the map is washed out under the SAM, 0..1")->capture_default_str();
        app.add_option("--title", m_opt.title, "Legend title (default: the SAM's file name)");
        app.add_flag("--labels", m_opt.labels, "Write node ids beside the nodes");
        app.add_flag("--no-legend", m_no_legend, "Leave the legend out");
        app.add_flag("--ignore-size", m_ignore_size, "Draw even when the SAM records another image size than the map's");
        m_page.add(app);
        m_out.add(app, "Output picture, .png or .svg");
    }
    int run() override {
        m_opt.legend = !m_no_legend;
        m_opt.check();
        if (!std::isfinite(m_radius)) throw UsageError("--radius must be a finite number of pixels");
        const int stdin_uses = (m_map == "-") + (m_sam == "-") + (m_gt == "-");
        if (stdin_uses > 1) throw UsageError("'-' (stdin) may stand for one input only");
        draw::Format format = m_out.output == "-" ? draw::Format::png : draw::format_for(m_out.output);
        if (!m_format.empty()) {
            const draw::Format f = m_format == "svg" ? draw::Format::svg : draw::Format::png;
            if (m_out.output != "-" && f != format)
                throw UsageError("--format " + m_format + " does not match the output name " + m_out.output);
            format = f;
        }
        // Refuse early, before any work, rather than fail at the rename.
        m_out.check();

        const Sam sam = io::read_graphml(m_sam);
        const cv::Mat map = read_map_page_for(m_map, &sam, m_page);
        io::require_finite_positions(sam, io::display_name(m_sam));
        check_size(sam, m_sam, map);
        const bool title_given = !m_opt.title.empty();
        if (!title_given) m_opt.title = m_sam == "-" ? std::string("<stdin>") : std::filesystem::path(m_sam).filename().string();

        if (m_gt.empty()) {
            if (m_radius > 0) throw UsageError("--radius needs --diff");
            draw::write_scene(draw::sam_scene(map, sam, m_opt), m_out.output, format, m_out.overwrite);
        } else {
            const Sam gt = io::read_graphml(m_gt);
            io::require_finite_positions(gt, io::display_name(m_gt));
            check_size(gt, m_gt, map);
            eval::EvalOptions eo;
            eo.edge_mode = *eval::parse_edge_mode(m_edges);
            if (m_radius > 0) eo.radius = m_radius;
            const auto ev = eval::evaluate(sam, gt, eo);
            for (const auto& n : ev.notes) cli::log(0, n);
            if (!title_given) m_opt.title = draw::diff_title(m_sam, m_gt);
            draw::write_scene(draw::diff_scene(map, sam, gt, ev, m_opt), m_out.output, format, m_out.overwrite);
            cli::log(1, "A: " + std::to_string(ev.counts.nodes.tp) + " of " + std::to_string(ev.counts.nodes.annotated) +
                            " changepoints matched");
        }
        return cli::exit_ok;
    }

private:
    void check_size(const Sam& s, const std::string& path, const cv::Mat& map) const {
        const auto& p = s.props();
        if (m_ignore_size || p.image_width <= 0 || p.image_height <= 0) return;
        if (p.image_width != map.cols || p.image_height != map.rows)
            throw Error(io::display_name(path) + ": records a " + std::to_string(p.image_width) + " x " + std::to_string(p.image_height) +
                        " image but the map " + io::display_name(m_map) + " is " + std::to_string(map.cols) + " x " +
                        std::to_string(map.rows) + " (wrong map? --ignore-size draws anyway)");
    }

    std::string m_map, m_sam, m_gt, m_edges = "end-to-end", m_format;
    double m_radius = 0.0;
    bool m_no_legend = false, m_ignore_size = false;
    draw::DrawOptions m_opt;
    MapPageOptions m_page;
    OutputOptions m_out;
};

}  // namespace

std::unique_ptr<Command> make_draw_command() { return std::make_unique<DrawCommand>(); }

}  // namespace sam::annotate
