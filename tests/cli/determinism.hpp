// Helpers of the determinism tests: run a tool under a thread environment, and compare every
// file of two output folders byte for byte.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "tool_runner.hpp"

namespace sam::test {

// Sets (or, with nullopt, unsets) an environment variable for the tools the test runs, and
// restores it on destruction.
class ScopedEnv {
public:
    ScopedEnv(std::string name, const std::optional<std::string>& value) : m_name(std::move(name)) {
        if (const char* old = std::getenv(m_name.c_str())) m_old = old;
        if (value)
            ::setenv(m_name.c_str(), value->c_str(), 1);
        else
            ::unsetenv(m_name.c_str());
    }
    ~ScopedEnv() {
        if (m_old)
            ::setenv(m_name.c_str(), m_old->c_str(), 1);
        else
            ::unsetenv(m_name.c_str());
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    std::string m_name;
    std::optional<std::string> m_old;
};

// Every regular file under dir (relative path -> bytes).
inline std::map<std::string, std::string> folder_bytes(const std::filesystem::path& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
        if (e.is_regular_file()) out[std::filesystem::relative(e.path(), dir).string()] = slurp(e.path());
    return out;
}

// The same file names with the same bytes; names the first file that differs.
inline ::testing::AssertionResult same_folders(const std::filesystem::path& a, const std::filesystem::path& b) {
    const auto fa = folder_bytes(a), fb = folder_bytes(b);
    if (fa.empty()) return ::testing::AssertionFailure() << a << " holds no files";
    for (const auto& [name, bytes] : fa) {
        auto it = fb.find(name);
        if (it == fb.end()) return ::testing::AssertionFailure() << name << " is in " << a << " but not in " << b;
        if (it->second != bytes)
            return ::testing::AssertionFailure() << name << " differs between " << a << " and " << b;
    }
    for (const auto& [name, bytes] : fb)
        if (!fa.count(name)) return ::testing::AssertionFailure() << name << " is in " << b << " but not in " << a;
    return ::testing::AssertionSuccess();
}

}  // namespace sam::test
