// Files and streams: "-" is stdin/stdout; outputs are written atomically.
#pragma once

#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace sam::io {

// The whole content of a file ("-" = stdin). Throws IoError naming the file.
std::string read_all(const std::string& path);
std::vector<unsigned char> read_bytes(const std::string& path);

// Display name of a path for messages: "<stdin>"/"<stdout>" for "-".
std::string display_name(const std::string& path, bool output = false);

// An output written to a temporary file beside its destination and renamed over it on
// commit(), so that a failure never leaves a half-written file. "-" writes to stdout.
// An existing destination is replaced only when overwrite is true (else IoError at open).
class OutputFile {
public:
    explicit OutputFile(std::string path, bool overwrite = true);
    ~OutputFile();
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    std::ostream& stream();
    // Flushes and renames into place. Throws IoError when writing failed.
    void commit();
    const std::string& path() const { return m_path; }
    // Temporary path (empty for stdout); lets writers that need a file name (OpenCV) use it.
    const std::string& temp_path() const { return m_temp; }

private:
    std::string m_path;
    std::string m_temp;
    std::unique_ptr<std::ofstream> m_file;
    bool m_committed = false;
};

// Writes bytes atomically (see OutputFile).
void write_all(const std::string& path, const std::string& data, bool overwrite = true);

}  // namespace sam::io
