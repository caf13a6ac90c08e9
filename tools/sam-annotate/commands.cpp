#include "command.hpp"

#include "sam/cli/runner.hpp"

namespace sam::annotate {

std::unique_ptr<Command> make_import_command();
std::unique_ptr<Command> make_export_command();
std::unique_ptr<Command> make_validate_command();
std::unique_ptr<Command> make_osm_command();
std::unique_ptr<Command> make_from_mask_command();
std::unique_ptr<Command> make_export_geo_command();
std::unique_ptr<Command> make_draw_command();
std::unique_ptr<Command> make_edit_command();

void OutputOptions::add(CLI::App& app, const char* what) {
    app.add_option("-o,--output", output, std::string(what) + " ('-' = stdout)")->capture_default_str();
    app.add_flag("--overwrite", overwrite, "Replace an existing output file");
}

void OutputOptions::check() const { cli::require_new_output(output, overwrite); }

std::vector<std::unique_ptr<Command>> all_commands() {
    std::vector<std::unique_ptr<Command>> out;
    out.push_back(make_import_command());
    out.push_back(make_export_command());
    out.push_back(make_validate_command());
    out.push_back(make_osm_command());
    out.push_back(make_from_mask_command());
    out.push_back(make_export_geo_command());
    out.push_back(make_draw_command());
    out.push_back(make_edit_command());
    return out;
}

}  // namespace sam::annotate
