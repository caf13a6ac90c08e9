#include "sam/io/file.hpp"

#include <filesystem>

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

}  // namespace
}  // namespace sam
