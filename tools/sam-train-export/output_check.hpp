// Checks on a trainer's output made before any work: training takes minutes to hours, and an
// output that cannot be written must not be found only when the model is saved.
#pragma once

#include <filesystem>
#include <string>

#include "sam/cli/runner.hpp"
#include "sam/error.hpp"

namespace sam::train_export {

// cli::require_new_output, and the output's folder exists (IoError naming the output).
inline void require_writable_output(const std::string& output, bool overwrite) {
    cli::require_new_output(output, overwrite);
    if (output == "-") return;
    const auto folder = std::filesystem::path(output).parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
        throw IoError(output + ": cannot write: folder " + folder.string() + " does not exist");
}

}  // namespace sam::train_export
