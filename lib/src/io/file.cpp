#include "sam/io/file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "sam/error.hpp"

namespace sam::io {

std::string display_name(const std::string& path, bool output) {
    if (path == "-") return output ? "<stdout>" : "<stdin>";
    return path;
}

std::string read_all(const std::string& path) {
    if (path == "-") {
        std::ostringstream buf;
        buf << std::cin.rdbuf();
        if (std::cin.bad()) throw IoError("<stdin>: read failed");
        return buf.str();
    }
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError(path + ": read failed");
    return data;
}

std::vector<unsigned char> read_bytes(const std::string& path) {
    const std::string s = read_all(path);
    return {s.begin(), s.end()};
}

OutputFile::OutputFile(std::string path, bool overwrite) : m_path(std::move(path)) {
    if (m_path == "-") return;
    std::error_code ec;
    if (!overwrite && std::filesystem::exists(m_path, ec))
        throw IoError(m_path + ": exists (use --overwrite to replace it)");
    std::filesystem::path dest(m_path);
    std::filesystem::path dir = dest.has_parent_path() ? dest.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(dir, ec))
        throw IoError(m_path + ": cannot write: folder " + dir.string() + " does not exist");
    std::string templ = (dir / ("." + dest.filename().string() + ".tmp-XXXXXX")).string();
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    const int fd = ::mkstemp(buf.data());
    if (fd < 0) throw IoError(m_path + ": cannot create temporary file: " + std::strerror(errno));
    ::close(fd);
    m_temp = buf.data();
    m_file = std::make_unique<std::ofstream>(m_temp, std::ios::binary | std::ios::trunc);
    if (!*m_file) {
        std::remove(m_temp.c_str());
        throw IoError(m_path + ": cannot open for writing");
    }
}

OutputFile::~OutputFile() {
    if (!m_committed && !m_temp.empty()) {
        m_file.reset();
        std::remove(m_temp.c_str());
    }
}

std::ostream& OutputFile::stream() { return m_file ? static_cast<std::ostream&>(*m_file) : std::cout; }

void OutputFile::commit() {
    if (m_committed) return;
    if (!m_file) {
        std::cout.flush();
        if (!std::cout) throw IoError("<stdout>: write failed");
        m_committed = true;
        return;
    }
    m_file->flush();
    const bool ok = static_cast<bool>(*m_file);
    m_file->close();
    if (!ok) throw IoError(m_path + ": write failed");
    // mkstemp creates 0600; give the file the usual permissions.
    std::error_code ec;
    std::filesystem::permissions(m_temp,
                                 std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                     std::filesystem::perms::group_read | std::filesystem::perms::others_read,
                                 ec);
    if (std::rename(m_temp.c_str(), m_path.c_str()) != 0)
        throw IoError(m_path + ": cannot rename temporary file into place: " + std::strerror(errno));
    m_committed = true;
}

void write_all(const std::string& path, const std::string& data, bool overwrite) {
    OutputFile out(path, overwrite);
    out.stream().write(data.data(), static_cast<std::streamsize>(data.size()));
    out.commit();
}

}  // namespace sam::io
