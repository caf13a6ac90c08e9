#include "sam/io/model_dir.hpp"

#include <cstdlib>
#include <system_error>

#include "sam/error.hpp"

// Set by lib/src/io/CMakeLists.txt for this file only.
#ifndef SAM_SOURCE_MODEL_DIR
#define SAM_SOURCE_MODEL_DIR ""
#endif
#ifndef SAM_BUILD_DIR
#define SAM_BUILD_DIR ""
#endif
#ifndef SAM_RELATIVE_MODEL_DIR
#define SAM_RELATIVE_MODEL_DIR "../share/sam/models"
#endif

namespace sam::io {

namespace fs = std::filesystem;

namespace {

// The running executable, or empty where /proc is not mounted.
fs::path running_executable() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe;
}

bool inside(const fs::path& file, const fs::path& dir) {
    std::error_code ec;
    const fs::path d = fs::weakly_canonical(dir, ec);
    if (ec || d.empty()) return false;
    const fs::path rel = file.lexically_relative(d);
    return !rel.empty() && *rel.begin() != "..";
}

std::string looked_in(const std::vector<fs::path>& dirs) {
    std::string s;
    for (const auto& d : dirs) s += (s.empty() ? "" : ", ") + d.string();
    return s.empty() ? std::string("no folder") : s;
}

// The first of dirs holding name; else IoError, note (if any) after the folders looked in.
std::string find_in(const std::string& name, const std::vector<fs::path>& dirs, const std::string& note) {
    for (const auto& d : dirs) {
        std::error_code ec;
        if (fs::is_regular_file(d / name, ec)) return (d / name).string();
    }
    throw IoError("no bundled model " + name + " (looked in " + looked_in(dirs) + (note.empty() ? "" : "; " + note) + ")");
}

}  // namespace

std::vector<fs::path> model_search_path() {
    std::vector<fs::path> dirs;
    if (const char* env = std::getenv("SAM_MODEL_DIR"); env && *env) dirs.emplace_back(env);
    const fs::path exe = running_executable();
    if (!exe.empty()) {
        dirs.push_back((exe.parent_path() / SAM_RELATIVE_MODEL_DIR).lexically_normal());
        if (*SAM_BUILD_DIR && *SAM_SOURCE_MODEL_DIR && inside(exe, SAM_BUILD_DIR)) dirs.emplace_back(SAM_SOURCE_MODEL_DIR);
    }
    return dirs;
}

std::string find_model_file(const std::string& name, const std::vector<fs::path>& dirs) { return find_in(name, dirs, {}); }

std::string find_model_file(const std::string& name) {
    const char* env = std::getenv("SAM_MODEL_DIR");
    return find_in(name, model_search_path(), env && *env ? std::string() : std::string("$SAM_MODEL_DIR is not set"));
}

}  // namespace sam::io
