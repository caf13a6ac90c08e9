#include "sam/io/file.hpp"

#include <csignal>
#include <filesystem>
#include <fstream>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

std::size_t files_in(const std::filesystem::path& dir) {
    return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST(OutputFileTest, UncommittedOutputLeavesNothing) {
    const auto dir = test::scratch_dir("output_uncommitted");
    {
        io::OutputFile out((dir / "x.graphml").string());
        out.stream() << "partial";
        // No commit: as if writing had thrown half-way.
    }
    EXPECT_EQ(files_in(dir), 0u);
}

TEST(OutputFileTest, CommitRenamesAndOverwriteIsExplicit) {
    const auto dir = test::scratch_dir("output_commit");
    const auto p = (dir / "x.txt").string();
    io::write_all(p, "one");
    EXPECT_EQ(io::read_all(p), "one");
    EXPECT_EQ(files_in(dir), 1u);
    EXPECT_THROW(io::write_all(p, "two", /*overwrite=*/false), IoError);
    EXPECT_EQ(io::read_all(p), "one");
    io::write_all(p, "two", true);
    EXPECT_EQ(io::read_all(p), "two");
    EXPECT_EQ(files_in(dir), 1u);
}

TEST(OutputFileTest, MissingFolderAndDirectoryInputAreErrors) {
    const auto dir = test::scratch_dir("output_missing");
    EXPECT_THROW(io::OutputFile((dir / "no" / "x.txt").string()), IoError);
    EXPECT_THROW(io::read_all(dir.string()), IoError);
}


// Two writers racing for one name without overwrite: both opened before either committed (so
// both passed the check at open), and exactly one may land; the file is the winner's, whole.
TEST(OutputFileTest, RaceWithoutOverwriteHasOneWinner) {
    const auto dir = test::scratch_dir("output_race");
    const auto p = (dir / "x.txt").string();
    io::OutputFile a(p, /*overwrite=*/false), b(p, /*overwrite=*/false);
    a.stream() << "first writer";
    b.stream() << "second writer";
    a.commit();
    EXPECT_THROW(b.commit(), IoError);
    EXPECT_EQ(io::read_all(p), "first writer");
    EXPECT_EQ(files_in(dir), 2u);  // x.txt and b's temporary, until b goes
}

TEST(OutputFileTest, RaceWithoutOverwriteLeavesNoTemporary) {
    const auto dir = test::scratch_dir("output_race_clean");
    const auto p = (dir / "x.txt").string();
    {
        io::OutputFile a(p, false), b(p, false);
        a.stream() << "a";
        b.stream() << "b";
        b.commit();
        EXPECT_THROW(a.commit(), IoError);
    }
    EXPECT_EQ(files_in(dir), 1u);
    EXPECT_EQ(io::read_all(p), "b");
}

// A signal while an output is being written removes its temporary file, and the process still
// ends by that signal (a shell sees 128 + signal, as without the handler).
TEST(OutputFileTest, SignalRemovesTemporaryFiles) {
    const auto dir = test::scratch_dir("output_signal");
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            io::install_interrupt_cleanup();
            io::OutputFile one((dir / "one.graphml").string()), two((dir / "two.png").string());
            one.stream() << "half";
            ::raise(sig);
            ::_exit(0);  // not reached
        }
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFSIGNALED(status)) << sig;
        if (WIFSIGNALED(status)) {
            EXPECT_EQ(WTERMSIG(status), sig);
        }
        EXPECT_EQ(files_in(dir), 0u) << "signal " << sig << " left a file";
    }
}

TEST(ReadAllTest, InputsOverTheLimitAreRefused) {
    const auto dir = test::scratch_dir("read_limit");
    const auto p = (dir / "big.txt").string();
    std::ofstream(p) << std::string(5000, 'x');
    EXPECT_EQ(io::read_all(p, 5000).size(), 5000u);
    try {
        io::read_all(p, 4096);
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("big.txt: larger than"), std::string::npos) << e.what();
    }
    // An endless stream stops at the limit instead of filling the memory.
    EXPECT_THROW(io::read_all("/dev/zero", 1 << 20), IoError);
}


// A device is written in place, without --overwrite and never replaced: a rename onto /dev/null
// (as root) would turn it into a regular file.
TEST(OutputFileTest, DevicesAreWrittenInPlace) {
    io::write_all("/dev/null", "data", /*overwrite=*/false);
    EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
    const auto dir = test::scratch_dir("output_device");
    EXPECT_THROW(io::OutputFile(dir.string(), true), IoError);  // a directory
}

}  // namespace
}  // namespace sam
