// Typed errors of the sam libraries. Library code throws these and never prints or exits;
// the tool runner (sam/cli/runner.hpp) maps them to exit codes in one place.
#pragma once

#include <stdexcept>
#include <string>

namespace sam {

// A runtime or data error: exit code 1.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A file could not be opened, read or written. The message names the file.
class IoError : public Error {
public:
    using Error::Error;
};

// An output exists and the tool was not told to replace it (--overwrite): a runtime error,
// exit code 1, in every tool (as osmium-tool and GDAL treat it). The message is always
// "PATH: exists (use --overwrite to replace it)", then `detail` when given.
class OutputExistsError : public IoError {
public:
    explicit OutputExistsError(const std::string& path, const std::string& detail = {})
        : IoError(path + ": exists (use --overwrite to replace it)" + (detail.empty() ? std::string() : "; " + detail)) {}
};

// A file's content is malformed. The message names the file and, where known, the line.
class FormatError : public Error {
public:
    using Error::Error;
    FormatError(const std::string& file, long line, const std::string& what)
        : Error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what) {}
};

// Wrong usage of a tool (bad option combination, unknown value): exit code 2.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace sam
