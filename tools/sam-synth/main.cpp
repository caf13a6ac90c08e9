// sam-synth: synthetic maps with exact ground-truth SAMs (docs/synth.md).
#include <chrono>
#include <iostream>
#include <string>

#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/error.hpp"
#include "sam/synth/dataset.hpp"

int main(int argc, char** argv) {
    CLI::App app{"Synthetic maps with exact ground-truth Scene Action Maps: floor-plans, hand-drawn sketches and\n"
                 "satellite-like images of generated worlds. Writes per map <type>_<seed>.png, .graphml, the world\n"
                 "geometry in metres as one GeoJSON layer per geometry type (.points.geojson, .lines.geojson,\n"
                 ".polygons.geojson) and _mask.png with --masks, plus manifest.csv into --out, and prints the\n"
                 "manifest on stdout.\n"
                 "manifest.csv is written last and marks a complete dataset; a folder without it holds an\n"
                 "unfinished (interrupted) run, which a rerun completes without --overwrite.\n"
                 "Deterministic: the same type, seed and size give byte-identical files.\n"
                 "Exit codes: 0 ok, 1 runtime/data error, 2 usage error.",
                 "sam-synth"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    std::string type;
    sam::synth::DatasetOptions o;
    app.add_option("-t,--type", type, "Map type: floorplan, sketch or satellite")->required();
    app.add_option("-s,--seed", o.seed, "First seed (maps use seed .. seed+count-1; see datasets/README.md for splits)")->required();
    app.add_option("-n,--count", o.count, "Number of maps")->capture_default_str();
    app.add_option("-o,--out", o.out_dir, "Output directory (created if missing)")->required();
    app.add_option("--size", o.render.long_side, "Nominal longer image side in pixels, 200..8000")->capture_default_str();
    std::string styles;
    app.add_option("--styles", styles,
                   "Floor-plans only: drawing styles to draw from, comma-separated: filled, outlined, colour (the default\n"
                   "mix, 'classic'), occupancy (robot occupancy grid), grey (grey walls, textured floors), thin (light\n"
                   "thin-line CAD), or 'all'; each equally likely (default: the classic mix, 40/30/30%)");
    app.add_flag("--masks", o.masks, "Also write the free-space mask of each map");
    app.add_flag("--georef", o.georef, "Satellite only: also write <stem>.tif (GeoTIFF, EPSG:32648) and <stem>.osm (OSM XML roads)");
    app.add_flag("--overwrite", o.overwrite, "Replace a complete dataset (a folder with manifest.csv)");
    sam::cli::examples::add_footers(app);  // docs/man/sam-synth.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        sam::cli::set_log_options(common, "sam-synth");
        o.type = sam::synth::parse_map_type(type);
        if (!styles.empty()) {
            if (o.type != sam::synth::MapType::floorplan) throw sam::UsageError("--styles is for --type floorplan");
            o.render.floorplan_styles = sam::synth::parse_floorplan_styles(styles);
        }
        // Progress: on a terminal one line, rewritten (maps done, rate, ETA); otherwise, at -v,
        // a plain line per map.
        const bool tty = sam::cli::stderr_is_tty() && !common.quiet;
        const auto start = std::chrono::steady_clock::now();
        const auto entries = sam::synth::write_dataset(o, [&](int i) {
            const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const auto done = static_cast<std::size_t>(i + 1), total = static_cast<std::size_t>(o.count);
            if (tty) std::cerr << "\r\033[Ksam-synth: " << sam::cli::progress_text(done, total, elapsed, "maps") << std::flush;
            else sam::cli::log(1, "map " + std::to_string(done) + "/" + std::to_string(total) + " (seed " +
                                      std::to_string(o.seed + i) + ") written");
        });
        if (tty) std::cerr << "\n";
        sam::cli::log(1, "wrote " + std::to_string(entries.size()) + " maps to " + o.out_dir);
        std::cout << sam::synth::manifest_csv(entries);
        return sam::cli::exit_ok;
    });
}
