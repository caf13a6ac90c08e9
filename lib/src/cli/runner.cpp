#include "sam/cli/runner.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <new>
#include <sstream>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::cli {

namespace {
CommonOptions g_options;
std::string g_tool = "sam";
}  // namespace

const char* version() { return "0.1.0"; }

void add_common_options(CLI::App& app, CommonOptions& options) {
    app.set_version_flag("--version", std::string(app.get_name()) + " " + version());
    app.add_flag("-v,--verbose", options.verbosity, "More log output on stderr (repeat for more)");
    app.add_flag("-q,--quiet", options.quiet, "Only errors on stderr");
}

int default_threads() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

CLI::Option* add_threads_option(CLI::App& app, int& threads, const std::string& what) {
    threads = default_threads();
    // No default shown in the help: it is this machine's, and the help (and the man pages made
    // from it) must read the same everywhere.
    return app.add_option("--threads", threads, what + " (default: number of cores)")->check(CLI::Range(1, 1024));
}

void set_log_options(const CommonOptions& options, std::string tool) {
    g_options = options;
    g_tool = std::move(tool);
}

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

std::string duration_text(double s) {
    if (!(s >= 0)) s = 0;
    std::ostringstream t;
    if (s >= 3600) t << static_cast<long>(s / 3600) << "h" << std::setw(2) << std::setfill('0') << static_cast<long>(s / 60) % 60 << "m";
    else if (s >= 60) t << static_cast<long>(s / 60) << "m" << std::setw(2) << std::setfill('0') << static_cast<long>(s) % 60 << "s";
    else t << static_cast<long>(s) << "s";
    return t.str();
}

std::string progress_text(std::size_t done, std::size_t total, double elapsed_s, const std::string& unit) {
    const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
    std::ostringstream t;
    t << done << "/" << total << " " << unit << ", " << std::fixed << std::setprecision(2) << rate << " " << unit << "/s, ETA "
      << (rate > 0 && done <= total ? duration_text(static_cast<double>(total - done) / rate) : std::string("-"));
    return t.str();
}

CLI::Validator finite_range(double min, double max, bool min_open) {
    std::ostringstream os;
    os << (min_open ? "(" : "[") << min << " - " << max << "]";
    const std::string desc = os.str();
    return CLI::Validator(
        [=](std::string& text) -> std::string {
            double v = 0;
            std::size_t used = 0;
            try {
                v = std::stod(text, &used);
            } catch (const std::exception&) {
                return "'" + text + "' is not a number";
            }
            if (used != text.size()) return "'" + text + "' is not a number";
            if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
            if (v < min || v > max || (min_open && v == min)) return "'" + text + "' is outside " + desc;
            return {};
        },
        desc);
}

void require_new_output(const std::string& output, bool overwrite) {
    namespace fs = std::filesystem;
    if (output == "-") return;
    struct stat st {};
    if (::stat(output.c_str(), &st) == 0) {
        if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode)) return;  // written in place
        if (S_ISDIR(st.st_mode)) throw IoError(output + ": is a directory, not a file");
        if (!overwrite) throw OutputExistsError(output);
    }
    const fs::path folder = fs::path(output).parent_path().empty() ? fs::path(".") : fs::path(output).parent_path();
    std::error_code ec;
    if (!fs::exists(folder, ec)) throw IoError(output + ": cannot write: folder " + folder.string() + " does not exist");
    if (!fs::is_directory(folder, ec)) throw IoError(output + ": cannot write: " + folder.string() + " is not a folder");
    // The temporary file goes beside the output (io::OutputFile): the folder must take new files.
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw IoError(output + ": cannot write: folder " + folder.string() + " is not writable");
}

bool log_enabled(int level) { return !g_options.quiet && level <= g_options.verbosity; }

void log(int level, const std::string& message) {
    if (g_options.quiet || level > g_options.verbosity) return;
    static std::mutex one_line_at_a_time;  // tools that work on several threads log whole lines
    const std::lock_guard lock(one_line_at_a_time);
    std::cerr << g_tool << ": " << message << '\n';
}

namespace {

// One line for the user: LibTorch's errors carry a C++ backtrace after the message, and its
// allocator's failure reads "[enforce fail at alloc_cpu.cpp...] posix_memalign...".
std::string user_message(const std::string& what) {
    if (what.find("alloc_cpu") != std::string::npos || what.find("can't allocate memory") != std::string::npos)
        return "out of memory (the input is too large for this machine's memory; docs/tools.md, Limits)";
    std::string m = what;
    for (const char* cut : {"\nException raised from", "\nframe #0"})
        if (const auto at = m.find(cut); at != std::string::npos) m.erase(at);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    return m.empty() ? "unknown failure" : m;
}

}  // namespace

std::string current_error_message() {
    try {
        throw;
    } catch (const std::bad_alloc&) {
        return "out of memory (the input is too large for this machine's memory; docs/tools.md, Limits)";
    } catch (const std::exception& e) {
        return user_message(e.what());
    } catch (...) {
        return "unknown failure";
    }
}

namespace {

// Every named subcommand hands the options it does not know to its parent, so -q, -v and
// --version (the root app's) work after a subcommand as well as before it.
void fall_through(CLI::App& app) {
    for (CLI::App* sub : app.get_subcommands([](CLI::App* s) { return !s->get_name().empty(); })) {
        sub->fallthrough();
        fall_through(*sub);
    }
}

}  // namespace

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
    const std::string tool = app.get_name();
    io::install_interrupt_cleanup();
    fall_through(app);
    try {
        try {
            app.parse(argc, argv);
        } catch (const CLI::CallForHelp& e) {
            return app.exit(e);
        } catch (const CLI::CallForAllHelp& e) {
            return app.exit(e);
        } catch (const CLI::CallForVersion& e) {
            return app.exit(e);
        } catch (const CLI::ParseError& e) {
            std::cerr << tool << ": usage error: " << e.what() << "\n"
                      << "Run '" << tool << " --help' for usage.\n";
            return exit_usage;
        }
        return body();
    } catch (const UsageError& e) {
        std::cerr << tool << ": usage error: " << e.what() << "\n";
        return exit_usage;
    } catch (const OutputExistsError& e) {
        // Said here, not left to the std::exception below, so that the code of "output exists"
        // is decided in this one line whatever the class hierarchy becomes.
        std::cerr << tool << ": error: " << e.what() << "\n";
        return exit_error;
    } catch (const CLI::ParseError& e) {
        std::cerr << tool << ": usage error: " << e.what() << "\n";
        return exit_usage;
    } catch (const std::bad_alloc&) {
        std::cerr << tool << ": error: out of memory (the input is too large for this machine's memory; docs/tools.md, Limits)\n";
        return exit_error;
    } catch (const std::exception& e) {
        std::cerr << tool << ": error: " << user_message(e.what()) << "\n";
        return exit_error;
    } catch (...) {
        std::cerr << tool << ": error: unknown failure\n";
        return exit_error;
    }
}

}  // namespace sam::cli
