// Small helpers shared by the io tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "sam_test_paths.hpp"

namespace sam::test {

// A fresh, empty scratch folder under the build tree, unique per test.
inline std::filesystem::path scratch_dir(const std::string& name) {
    auto dir = std::filesystem::path(binary_dir) / "scratch" / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

inline bool have_reference() { return std::filesystem::is_directory(reference_dir); }

}  // namespace sam::test
