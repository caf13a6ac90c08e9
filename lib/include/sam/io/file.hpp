// Files and streams: "-" is stdin/stdout; outputs are written atomically.
#pragma once

#include <cstddef>
#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace sam::io {

// The most bytes read_all() takes from one input (512 MiB): a larger file, or an endless
// stream such as /dev/zero, is refused with IoError instead of filling the memory.
inline constexpr std::size_t max_input_bytes = std::size_t(512) << 20;

// The whole content of a file ("-" = stdin). Throws IoError naming the file (missing,
// unreadable, a directory, larger than max_bytes).
std::string read_all(const std::string& path, std::size_t max_bytes = max_input_bytes);
std::vector<unsigned char> read_bytes(const std::string& path, std::size_t max_bytes = max_input_bytes);

// Display name of a path for messages: "<stdin>"/"<stdout>" for "-".
std::string display_name(const std::string& path, bool output = false);

// An output written to a temporary file beside its destination and renamed over it on
// commit(), so that a failure never leaves a half-written file. "-" writes to stdout.
// An existing destination is replaced only when overwrite is true (else OutputExistsError at open, and
// again at commit when another process created it meanwhile: of two writers racing for one
// name without overwrite, exactly one succeeds). Two writers with overwrite end with one
// complete file, the last renamed. The temporary file is removed on failure, on destruction
// without commit() and, after install_interrupt_cleanup(), when a signal ends the process.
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
    bool m_overwrite = true;
    bool m_committed = false;
    int m_slot = -1;  // the temporary file's entry in the table remove_temporary_files() clears
};

// Installs handlers for SIGINT, SIGTERM, SIGHUP, SIGPIPE and SIGQUIT that remove the temporary
// files of uncommitted outputs and then end the process as the signal would have (exit status
// 128 + signal). Signals set to be ignored stay ignored. cli::run calls it for every tool; a
// tool that handles a signal itself (the editor's server) installs its own handler after it.
void install_interrupt_cleanup();
// Removes the temporary files of every uncommitted OutputFile (async-signal-safe).
void remove_temporary_files() noexcept;

// Writes bytes atomically (see OutputFile).
void write_all(const std::string& path, const std::string& data, bool overwrite = true);

}  // namespace sam::io
