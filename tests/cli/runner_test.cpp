// The shared tool runner (lib/src/cli/runner.cpp): the exit code of every error kind, common
// options after a subcommand, the --threads default, and the output checks made before work.
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
using namespace sam;

namespace {

fs::path scratch() {
    // Per process: ctest runs the cases in parallel.
    const fs::path d = fs::path(test::binary_dir) / "scratch" / ("cli_runner_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

// Runs an app shaped like sam-annotate (common options on the root, one subcommand with a
// positional and --overwrite) on args; body sees what was parsed.
struct Tool {
    CLI::App app{"test tool", "sam-test"};
    cli::CommonOptions common;
    CLI::App* sub = nullptr;
    std::vector<std::string> files;
    bool overwrite = false;
    Tool() {
        cli::add_common_options(app, common);
        app.require_subcommand(1, 1);
        sub = app.add_subcommand("check", "a subcommand");
        sub->add_option("files", files)->required();
        sub->add_flag("--overwrite", overwrite);
    }
    int run(std::vector<std::string> args, const std::function<int()>& body = [] { return cli::exit_ok; }) {
        args.insert(args.begin(), "sam-test");
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        return cli::run(app, static_cast<int>(argv.size()), argv.data(), body);
    }
};

}  // namespace

TEST(CliRunner, CommonOptionsGoBeforeOrAfterTheSubcommand) {
    for (const auto& args : std::vector<std::vector<std::string>>{{"-q", "check", "a"},
                                                                  {"check", "-q", "a"},
                                                                  {"check", "a", "-q"},
                                                                  {"check", "a", "--quiet", "b"}}) {
        Tool t;
        ASSERT_EQ(t.run(args), cli::exit_ok) << args[1];
        EXPECT_TRUE(t.common.quiet) << args[1];
        EXPECT_FALSE(t.files.empty());
    }
    Tool t;
    ASSERT_EQ(t.run({"check", "-vv", "a", "--overwrite", "-v"}), cli::exit_ok);
    EXPECT_EQ(t.common.verbosity, 3);
    EXPECT_TRUE(t.overwrite);
    EXPECT_EQ(t.files, std::vector<std::string>{"a"});
    // What neither the subcommand nor the root knows stays a usage error.
    EXPECT_EQ(Tool().run({"check", "a", "--bogus"}), cli::exit_usage);
    EXPECT_EQ(Tool().run({"--overwrite", "check", "a"}), cli::exit_usage);  // a subcommand's option, not a common one
}

TEST(CliRunner, ExitCodesAreDecidedInOnePlace) {
    auto code = [](const std::function<void()>& f) {
        return Tool().run({"check", "a"}, [&] {
            f();
            return cli::exit_ok;
        });
    };
    EXPECT_EQ(code([] { throw OutputExistsError("out.graphml"); }), cli::exit_error);
    EXPECT_EQ(code([] { throw IoError("x"); }), cli::exit_error);
    EXPECT_EQ(code([] { throw FormatError("f", 3, "bad"); }), cli::exit_error);
    EXPECT_EQ(code([] { throw UsageError("x"); }), cli::exit_usage);
    EXPECT_EQ(code([] { throw std::runtime_error("x"); }), cli::exit_error);
    EXPECT_EQ(code([] {}), cli::exit_ok);
    EXPECT_STREQ(OutputExistsError("a/b.png").what(), "a/b.png: exists (use --overwrite to replace it)");
    EXPECT_STREQ(OutputExistsError("m.csv", "the folder holds a dataset").what(),
                 "m.csv: exists (use --overwrite to replace it); the folder holds a dataset");
}

TEST(CliRunner, ThreadsDefaultToTheCores) {
    const int cores = static_cast<int>(std::thread::hardware_concurrency());
    EXPECT_EQ(cli::default_threads(), cores > 0 ? cores : 1);
    CLI::App app{"t", "t"};
    int threads = -5;
    auto* opt = cli::add_threads_option(app, threads, "Side by side");
    EXPECT_EQ(threads, cli::default_threads());
    EXPECT_NE(opt->get_description().find("(default: number of cores)"), std::string::npos) << opt->get_description();
    // The help says no number: it reads the same on every machine.
    EXPECT_EQ(app.help().find("=" + std::to_string(cli::default_threads())), std::string::npos) << app.help();
    const char* args[] = {"t", "--threads", "3"};
    app.parse(3, const_cast<char**>(args));
    EXPECT_EQ(threads, 3);
    CLI::App bad{"t", "t"};
    int t2 = 0;
    cli::add_threads_option(bad, t2, "x");
    const char* zero[] = {"t", "--threads", "0"};
    EXPECT_THROW(bad.parse(3, const_cast<char**>(zero)), CLI::ValidationError);
}

TEST(CliRunner, RequireNewOutput) {
    const fs::path d = scratch();
    const std::string taken = (d / "taken.graphml").string();
    std::ofstream(taken) << "mine";
    EXPECT_THROW(cli::require_new_output(taken, false), OutputExistsError);
    EXPECT_NO_THROW(cli::require_new_output(taken, true));
    EXPECT_NO_THROW(cli::require_new_output((d / "new.graphml").string(), false));
    EXPECT_NO_THROW(cli::require_new_output("-", false));
    EXPECT_NO_THROW(cli::require_new_output("/dev/null", false));  // a device is written in place
    try {
        cli::require_new_output((d / "no" / "such" / "out.graphml").string(), true);
        ADD_FAILURE() << "a missing folder passed";
    } catch (const OutputExistsError&) {
        ADD_FAILURE() << "a missing folder is not an existing output";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    }
    EXPECT_THROW(cli::require_new_output(d.string(), true), IoError);  // a folder is no output file
    EXPECT_THROW(cli::require_new_output((fs::path(taken) / "x.png").string(), true), IoError);  // its "folder" is a file
    // The same type from the writer itself, which checks again at open.
    EXPECT_THROW(io::OutputFile(taken, false), OutputExistsError);
    fs::remove_all(d);
}

TEST(CliRunner, RequireNewOutputRefusesAFolderItCannotWrite) {
    if (::geteuid() == 0) GTEST_SKIP() << "root writes into any folder: nothing to refuse";
    const fs::path d = scratch() / "read_only";
    fs::create_directories(d);
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(cli::require_new_output((d / "out.graphml").string(), true), IoError);
    fs::permissions(d, fs::perms::owner_all);
    fs::remove_all(d.parent_path());
}

TEST(CliProgress, DurationsAndProgressLines) {
    EXPECT_EQ(cli::duration_text(0), "0s");
    EXPECT_EQ(cli::duration_text(42.9), "42s");
    EXPECT_EQ(cli::duration_text(187), "3m07s");
    EXPECT_EQ(cli::duration_text(3900), "1h05m");
    EXPECT_EQ(cli::duration_text(-1), "0s");
    EXPECT_EQ(cli::progress_text(3, 10, 1.5, "maps"), "3/10 maps, 2.00 maps/s, ETA 3s");
    EXPECT_EQ(cli::progress_text(0, 10, 0.0, "maps"), "0/10 maps, 0.00 maps/s, ETA -");
    EXPECT_EQ(cli::progress_text(10, 10, 5.0, "steps"), "10/10 steps, 2.00 steps/s, ETA 0s");
}
