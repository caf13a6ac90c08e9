// The one place where the sam tools turn errors into exit codes and messages.
//
// Exit codes (every tool, documented in docs/tools.md):
//   0  success
//   1  runtime or data error (missing file, malformed input, invalid SAM, an output that
//      exists without --overwrite, ...)
//   2  usage error (bad options)
//   3  sam-eval only: a --min-precision / --min-recall threshold was missed
#pragma once

#include <cstddef>

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace sam::cli {

inline constexpr int exit_ok = 0;
inline constexpr int exit_error = 1;
inline constexpr int exit_usage = 2;
inline constexpr int exit_threshold = 3;

// Options every tool has.
struct CommonOptions {
    int verbosity = 0;  // -v repeats
    bool quiet = false;
};

// Version string of the toolchain.
const char* version();

// Adds --version, -v/--verbose and -q/--quiet to app. cli::run makes them valid anywhere on
// the command line, after a subcommand too (`sam-annotate validate -q FILE`).
void add_common_options(CLI::App& app, CommonOptions& options);

// The default of every --threads: the machine's cores (std::thread::hardware_concurrency),
// at least 1.
int default_threads();

// Adds --threads to app, bound to threads (set here to default_threads()), in [1, 1024], its
// help `what` followed by "(default: number of cores)". One definition for every tool.
CLI::Option* add_threads_option(CLI::App& app, int& threads, const std::string& what);

// Parses argv, then runs body (which returns the exit code). Maps CLI11 parse errors to 2
// (help to 0), sam::UsageError to 2, sam::Error and other std::exceptions to 1, printing
// "<tool>: error: <message>" to stderr; sam::OutputExistsError (an output exists, no
// --overwrite) is one of those runtime errors, exit 1, in every tool. Every subcommand of app
// passes the options it does not know to its parent (CLI11 fallthrough), so the common
// options work before and after a subcommand. Never lets an exception escape.
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

// Inside a catch block: the one-line message cli::run would print for the exception being
// handled (LibTorch backtraces cut, allocator failures as "out of memory ..."), for tools that
// report a failure and go on (sam-read's batch mode).
std::string current_error_message();

// Log to stderr: level 0 = normal (suppressed by --quiet), 1 = -v, 2 = -vv.
void log(int level, const std::string& message);
void set_log_options(const CommonOptions& options, std::string tool);
bool stderr_is_tty();
// Whether log(level, ...) would print.
bool log_enabled(int level);

// "1h05m", "3m07s", "42s": a duration for progress lines.
std::string duration_text(double seconds);

// A progress line for long loops over items (maps, steps): "DONE/TOTAL UNIT, R UNIT/s, ETA T"
// from the elapsed seconds; the ETA assumes the rate so far.
std::string progress_text(std::size_t done, std::size_t total, double elapsed_s, const std::string& unit);

// A CLI11 check for a real number in [min, max] (in (min, max] when min_open) that also
// refuses NaN and infinities, which CLI::Range lets through (every comparison with NaN is false).
CLI::Validator finite_range(double min, double max, bool min_open = false);

// Whether output may be written, checked before any slow work (reading models, training,
// reading a large map) rather than when the tool writes: throws OutputExistsError when output
// exists and overwrite is off, IoError when output is a folder, or when its folder does not
// exist, is not a folder or is not writable. "-" (stdout) and devices (/dev/null, a FIFO:
// written in place) always pass. The write itself (io::OutputFile) checks again, atomically.
void require_new_output(const std::string& output, bool overwrite);

}  // namespace sam::cli
