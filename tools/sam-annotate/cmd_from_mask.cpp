// sam-annotate from-mask: ground-truth SAM from a binary road mask (docs/osm.md, "From a
// road mask"; the library function is sam::osm::sam_from_mask).
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/destinations.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/osm/from_mask.hpp"

namespace sam::annotate {
namespace {

class FromMaskCommand : public Command {
public:
    const char* name() const override { return "from-mask"; }
    const char* description() const override {
        return "Ground-truth SAM of a satellite image from its binary road mask (skeleton -> junctions -> SAM)";
    }
    void setup(CLI::App& app) override {
        app.add_option("image", m_image, "The map image (its name and size go into the SAM)")->required();
        app.add_option("mask", m_mask, "Road mask of the same size: pixels above --threshold are road ('-' = stdin)")
            ->required();
        app.add_option("--road-width", m_width, "Typical road width in px, or 'auto' (median over the skeleton)")
            ->capture_default_str();
        app.add_option("--node-k", m_opt.node_k,
                       "Arm changepoints at node-k x the widest arm's width from a junction or corner centre")
            ->check(CLI::Range(0.05, 10.0))
            ->capture_default_str();
        app.add_option("--min-branch", m_opt.min_branch_px,
                       "Prune dead-end spurs shorter than this (px; default: the road width)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--merge", m_opt.merge_px, "Skeleton junction pixels joined by a shorter chain are one junction (px)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--corner-window", m_opt.corner_window_px,
                       "Chord length on each side of a bend (px; default: 3 x road width)")
            ->check(CLI::PositiveNumber);
        app.add_option("--threshold", m_opt.threshold, "Mask pixels above this are road")
            ->check(CLI::Range(0, 254))
            ->capture_default_str();
        app.add_option("--open", m_opt.open_px, "Radius of the morphological opening, px (0 = none)")
            ->check(CLI::Range(0, 50))
            ->capture_default_str();
        app.add_option("--close", m_opt.close_px, "Radius of the morphological closing, px (0 = none)")
            ->check(CLI::Range(0, 50))
            ->capture_default_str();
        app.add_option("--min-area", m_opt.min_area_px,
                       "Drop road components smaller than this, px^2 (default: 3 x road width^2)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--min-hole", m_opt.min_hole_px, "Fill holes smaller than this, px^2 (default: 2 x road width^2)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--corner-angle", m_opt.corner_angle_deg,
                       "Bends at least this sharp (degrees) become corner clusters; 0 = none")
            ->check(CLI::Range(0.0, 180.0))
            ->capture_default_str();
        app.add_option("--max-deviation", m_opt.max_deviation_px,
                       "Split roads straying farther than this (px) from their straight edge by waypoints; 0 = never")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--turn-threshold", m_opt.turn_threshold_deg,
                       "Turns sharper than this (degrees) are turn-left/right")
            ->check(CLI::Range(1.0, 89.0))
            ->capture_default_str();
        app.add_option("--arm-fraction", m_opt.arm_fraction, "Arm offset at most this fraction of the arm's road")
            ->check(CLI::Range(0.05, 0.5))
            ->capture_default_str();
        app.add_option("--destinations", m_destinations,
                       "Destinations the SAM must end at (GraphML or text of 'x y' pixel positions): the SAM is the "
                       "part of the road network they span; default: every dead end and exit");
        app.add_option("--destination-snap", m_opt.destination_snap_px,
                       "A destination farther than this (px) from every road is left out (default: 4 x road width)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--bridge-gap", m_opt.bridge_gap_k,
                       "Join a road end to the nearest road within this many road widths ahead of it (a road the "
                       "mask breaks in two); 0 = never")
            ->check(CLI::Range(0.0, 100.0))
            ->capture_default_str();
        app.add_option("--bridge-angle", m_opt.bridge_angle_deg,
                       "... and within this many degrees of the end's heading")
            ->check(CLI::Range(1.0, 89.0))
            ->capture_default_str();
        m_out.add(app, "Output SAM GraphML");
    }

    int run() override {
        if (m_width != "auto") {
            try {
                std::size_t used = 0;
                m_opt.road_width_px = std::stod(m_width, &used);
                if (used != m_width.size() || !(m_opt.road_width_px > 0) || !std::isfinite(m_opt.road_width_px))
                    throw std::invalid_argument("bad");
            } catch (const std::exception&) {
                throw UsageError("--road-width: expected a positive number of px or 'auto', got '" + m_width + "'");
            }
        }
        std::string why;
        if (!m_opt.is_valid(&why)) throw UsageError(why);
        m_out.check();

        if (!m_destinations.empty()) m_opt.destinations = io::read_destinations(m_destinations);
        const io::ImageSize size = io::image_size(m_image);
        const cv::Mat mask = io::read_image(m_mask);
        if (mask.cols != size.width || mask.rows != size.height)
            throw Error(m_mask + ": mask is " + std::to_string(mask.cols) + " x " + std::to_string(mask.rows) +
                        " px, the image " + std::to_string(size.width) + " x " + std::to_string(size.height));
        osm::FromMaskStats st;
        Sam sam;
        try {
            sam = osm::sam_from_mask(mask, m_opt, &st);
        } catch (const UsageError&) {
            throw;
        } catch (const std::exception& e) {
            throw Error(m_mask + ": " + e.what());
        }
        sam.props().image = std::filesystem::path(m_image).filename().string();
        sam.props().provenance.tool = "sam-annotate from-mask";
        sam.props().provenance.version = cli::version();
        nlohmann::ordered_json params = {{"mask", std::filesystem::path(m_mask).filename().string()},
                                               {"road_width_px", st.road_width_px},
                                               {"road_width", m_width},
                                               {"node_k", m_opt.node_k},
                                               {"threshold", m_opt.threshold},
                                               {"open_px", m_opt.open_px},
                                               {"close_px", m_opt.close_px},
                                               {"min_branch_px", m_opt.min_branch_px},
                                               {"merge_px", m_opt.merge_px},
                                               {"corner_angle_deg", m_opt.corner_angle_deg},
                                               {"max_deviation_px", m_opt.max_deviation_px},
                                               {"turn_threshold_deg", m_opt.turn_threshold_deg},
                                               {"arm_fraction", m_opt.arm_fraction}};
        if (m_opt.bridge_gap_k > 0) {
            params["bridge_gap_k"] = m_opt.bridge_gap_k;
            params["bridge_angle_deg"] = m_opt.bridge_angle_deg;
            params["bridged_gaps"] = st.bridged_gaps;
        }
        if (!m_destinations.empty()) {
            params["destinations"] = std::filesystem::path(m_destinations).filename().string();
            params["destination_snap_px"] = m_opt.destination_snap_px;
        }
        sam.props().provenance.parameters = params.dump();

        const auto report = validate(sam);
        if (!report.valid()) throw Error(m_mask + ": the SAM read from the mask is invalid (a bug):\n" + report.to_text());
        io::write_graphml(sam, m_out.output, m_out.overwrite);
        cli::log(0, std::to_string(sam.num_nodes()) + " nodes, " + std::to_string(sam.num_edges()) + " edges: " +
                        std::to_string(st.junctions) + " junctions, " + std::to_string(st.corners) + " corners, " +
                        std::to_string(st.dead_ends) + " dead ends, " + std::to_string(st.exits) +
                        " exits; road width " + io::format_double(std::round(st.road_width_px * 100) / 100) + " px, " +
                        std::to_string(st.pruned_spurs) + " spurs pruned" +
                        (m_destinations.empty()
                             ? std::string()
                             : "; destinations: " + std::to_string(st.destinations_at_ends) + " at road ends, " +
                                   std::to_string(st.destinations_on_roads) + " on roads, " +
                                   std::to_string(st.destinations_unsnapped) + " too far from a road (left out), " +
                                   std::to_string(st.destinations_isolated) + " alone on a piece of road (left out), " +
                                   std::to_string(st.pruned_roads) + " roads pruned") +
                        (st.build.dropped_exits ? ", " + std::to_string(st.build.dropped_exits) +
                                                      " exits dropped (more than 3 per heading)"
                                                : ""));
        return cli::exit_ok;
    }

private:
    std::string m_image, m_mask, m_width = "auto", m_destinations;
    osm::FromMaskOptions m_opt;
    OutputOptions m_out;
};

}  // namespace

std::unique_ptr<Command> make_from_mask_command() {
    return std::make_unique<FromMaskCommand>();
}

}  // namespace sam::annotate
