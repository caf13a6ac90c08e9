#include "sam/io/model_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

// Sets or unsets $SAM_MODEL_DIR for one test, and puts back what was there.
class ModelDirEnv {
public:
    explicit ModelDirEnv(const char* value) {
        if (const char* old = std::getenv("SAM_MODEL_DIR")) m_old = old, m_had = true;
        if (value) ::setenv("SAM_MODEL_DIR", value, 1);
        else ::unsetenv("SAM_MODEL_DIR");
    }
    ~ModelDirEnv() {
        if (m_had) ::setenv("SAM_MODEL_DIR", m_old.c_str(), 1);
        else ::unsetenv("SAM_MODEL_DIR");
    }
    ModelDirEnv(const ModelDirEnv&) = delete;
    ModelDirEnv& operator=(const ModelDirEnv&) = delete;

private:
    std::string m_old;
    bool m_had = false;
};

fs::path this_executable() { return fs::read_symlink("/proc/self/exe"); }

TEST(ModelDirTest, FirstFolderHoldingTheFileWins) {
    const auto dir = test::scratch_dir("model_dir_first");
    fs::create_directories(dir / "a");
    fs::create_directories(dir / "b");
    fs::create_directories(dir / "c");
    test::write_text(dir / "b" / "m.pt", "b");
    test::write_text(dir / "c" / "m.pt", "c");
    EXPECT_EQ(io::find_model_file("m.pt", {dir / "a", dir / "b", dir / "c"}), (dir / "b" / "m.pt").string());
    // A folder of that name is not a model file.
    fs::create_directories(dir / "a" / "m.pt");
    EXPECT_EQ(io::find_model_file("m.pt", {dir / "a", dir / "c"}), (dir / "c" / "m.pt").string());
}

TEST(ModelDirTest, MissingFileNamesEveryFolderLookedIn) {
    const auto dir = test::scratch_dir("model_dir_missing");
    try {
        io::find_model_file("sketch_node.pt", {dir / "a", dir / "b"});
        FAIL() << "no exception";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "no bundled model sketch_node.pt (looked in " + (dir / "a").string() + ", " +
                                             (dir / "b").string() + ")");
    }
}

TEST(ModelDirTest, SearchPathIsEnvThenBesideTheBinaryThenTheSourceTree) {
    const auto dir = test::scratch_dir("model_dir_env");
    const fs::path installed = (this_executable().parent_path() / "../share/sam/models").lexically_normal();
    const fs::path source = fs::path(test::source_dir) / "models";
    {
        ModelDirEnv env(dir.c_str());
        EXPECT_EQ(io::model_search_path(), (std::vector<fs::path>{dir, installed, source}));
    }
    {
        // This test runs inside the build tree, so the source tree's models come last.
        ModelDirEnv env(nullptr);
        EXPECT_EQ(io::model_search_path(), (std::vector<fs::path>{installed, source}));
    }
    {
        ModelDirEnv env("");  // set but empty: as if unset
        EXPECT_EQ(io::model_search_path(), (std::vector<fs::path>{installed, source}));
    }
}

TEST(ModelDirTest, BundledModelsFromTheBuildTreeAndFromSamModelDir) {
    {
        ModelDirEnv env(nullptr);
        EXPECT_EQ(io::find_model_file("gln_sls_aug.gln"), (fs::path(test::source_dir) / "models" / "gln_sls_aug.gln").string());
    }
    const auto dir = test::scratch_dir("model_dir_override");
    test::write_text(dir / "gln_sls_aug.gln", "x");
    {
        ModelDirEnv env(dir.c_str());
        EXPECT_EQ(io::find_model_file("gln_sls_aug.gln"), (dir / "gln_sls_aug.gln").string());
    }
}

TEST(ModelDirTest, MissingBundledModelSaysSamModelDirIsUnset) {
    ModelDirEnv env(nullptr);
    try {
        io::find_model_file("no_such_model.pt");
        FAIL() << "no exception";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("no bundled model no_such_model.pt (looked in "), std::string::npos) << m;
        EXPECT_NE(m.find((fs::path(test::source_dir) / "models").string()), std::string::npos) << m;
        EXPECT_NE(m.find("; $SAM_MODEL_DIR is not set)"), std::string::npos) << m;
    }
}

}  // namespace
}  // namespace sam
