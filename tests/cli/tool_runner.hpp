// Runs a tool binary as a user would (osmium-tool style golden CLI tests): captures the exit
// code, stdout and stderr; optional stdin text.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "sam_test_paths.hpp"

namespace sam::test {

struct ToolResult {
    int rc = -1;
    std::string out;
    std::string err;
};

inline std::string tool_path(const std::string& tool) { return std::string(tools_dir) + "/" + tool + "/" + tool; }

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Runs `tool args` in a shell; args are passed verbatim (quote them yourself).
inline ToolResult run_tool(const std::string& tool, const std::string& args, const std::string& stdin_text = {},
                           const std::string& scratch_name = "run_tool") {
    // Per process: ctest runs test cases in parallel.
    const auto dir = std::filesystem::path(binary_dir) / "scratch" /
                     ("io_" + scratch_name + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto in = dir / "stdin", out = dir / "stdout", err = dir / "stderr";
    std::ofstream(in, std::ios::binary) << stdin_text;
    const std::string cmd = tool_path(tool) + " " + args + " <" + in.string() + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    ToolResult r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

}  // namespace sam::test
