#include "sam/io/file.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "sam/error.hpp"

namespace sam::io {

namespace {

// The temporary files of the outputs being written, for the signal handler: a fixed table of
// slots, claimed with an atomic flag, so that the handler reads it without locks or allocation.
// An output beyond the table still works; only its cleanup on a signal is lost.
struct TempSlot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a live temporary path
    char path[4096];
};
constexpr int temp_slots = 256;
TempSlot g_temp[temp_slots];

int register_temp(const std::string& path) {
    if (path.size() >= sizeof(TempSlot::path)) return -1;
    for (int i = 0; i < temp_slots; ++i) {
        int expected = 0;
        if (g_temp[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(g_temp[i].path, path.c_str(), path.size() + 1);
            g_temp[i].state.store(2);
            return i;
        }
    }
    return -1;
}

void unregister_temp(int slot) {
    if (slot >= 0) g_temp[slot].state.store(0);
}

// Six letters or digits for a temporary name, different on every call.
std::string temp_suffix() {
    static std::atomic<unsigned long long> counter{0};
    static const unsigned long long start =
        (static_cast<unsigned long long>(::getpid()) << 32) ^ static_cast<unsigned long long>(std::random_device{}());
    unsigned long long v = (start + counter.fetch_add(1)) * 0x9E3779B97F4A7C15ull;
    static constexpr char alphabet[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    std::string out(6, 'x');
    for (char& c : out) {
        c = alphabet[v % 62];
        v /= 62;
    }
    return out;
}

extern "C" void on_fatal_signal(int sig) {
    remove_temporary_files();
    // SA_RESETHAND restored the default action: raised again, it ends the process as the signal
    // would have (the shell sees 128 + sig) once this handler returns.
    ::raise(sig);
}

}  // namespace

void remove_temporary_files() noexcept {
    for (auto& slot : g_temp)
        if (slot.state.load() == 2) ::unlink(slot.path);
}

void install_interrupt_cleanup() {
    struct sigaction sa {};
    sa.sa_handler = on_fatal_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT}) {
        struct sigaction old {};
        // A signal the caller chose to ignore (nohup, a SIG_IGN inherited from the shell) stays ignored.
        if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        ::sigaction(sig, &sa, nullptr);
    }
}

std::string display_name(const std::string& path, bool output) {
    if (path == "-") return output ? "<stdout>" : "<stdin>";
    return path;
}

std::string read_all(const std::string& path, std::size_t max_bytes) {
    const std::string name = display_name(path);
    auto too_large = [&] {
        const std::string limit = max_bytes >= (std::size_t(1) << 20) ? std::to_string(max_bytes >> 20) + " MiB"
                                                                         : std::to_string(max_bytes) + " bytes";
        return IoError(name + ": larger than " + limit + ", the limit for an input file");
    };
    // Read in pieces, so that an endless input (/dev/zero, a FIFO) stops at the limit instead
    // of filling the memory.
    std::string data;
    auto slurp = [&](std::istream& in) {
        std::vector<char> chunk(1 << 16);
        while (in) {
            in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
            const auto got = static_cast<std::size_t>(in.gcount());
            if (data.size() + got > max_bytes) throw too_large();
            data.append(chunk.data(), got);
        }
    };
    if (path == "-") {
        slurp(std::cin);
        if (std::cin.bad()) throw IoError("<stdin>: read failed");
        return data;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
    if (std::filesystem::is_regular_file(path, ec)) {
        const auto size = std::filesystem::file_size(path, ec);
        if (!ec && size > max_bytes) throw too_large();
        if (!ec) data.reserve(static_cast<std::size_t>(size));
    }
    slurp(in);
    if (in.bad()) throw IoError(path + ": read failed");
    return data;
}

std::vector<unsigned char> read_bytes(const std::string& path, std::size_t max_bytes) {
    const std::string s = read_all(path, max_bytes);
    return {s.begin(), s.end()};
}

OutputFile::OutputFile(std::string path, bool overwrite) : m_path(std::move(path)), m_overwrite(overwrite) {
    if (m_path == "-") return;
    std::error_code ec;
    const auto st = std::filesystem::status(m_path, ec);
    if (std::filesystem::is_directory(st)) throw IoError(m_path + ": is a directory, not a file");
    if (std::filesystem::is_character_file(st) || std::filesystem::is_fifo(st) || std::filesystem::is_socket(st) ||
        std::filesystem::is_block_file(st)) {
        // A device or a pipe (/dev/null, /dev/stdout, a FIFO) is written in place: a rename would
        // replace the device node itself with a regular file.
        m_file = std::make_unique<std::ofstream>(m_path, std::ios::binary);
        if (!*m_file) throw IoError(m_path + ": cannot open for writing: " + std::strerror(errno));
        return;
    }
    if (!overwrite && std::filesystem::exists(st)) throw OutputExistsError(m_path);
    std::filesystem::path dest(m_path);
    std::filesystem::path dir = dest.has_parent_path() ? dest.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(dir, ec))
        throw IoError(m_path + ": cannot write: folder " + dir.string() + " does not exist");
    // The temporary name is registered for the signal handler before the file exists (then
    // created with O_EXCL, as mkstemp would): a signal between creating and registering it would
    // leave the file behind. A name another file already has is never registered for long: the
    // handler could only unlink a file whose name has the process id in it.
    const std::string prefix = (dir / ("." + dest.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-")).string();
    int fd = -1;
    for (int attempt = 0; fd < 0; ++attempt) {
        m_temp = prefix + temp_suffix();
        m_slot = register_temp(m_temp);
        fd = ::open(m_temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        if (fd >= 0) break;
        const int err = errno;
        unregister_temp(m_slot);
        m_slot = -1;
        if (err != EEXIST || attempt == 100) {
            m_temp.clear();
            throw IoError(m_path + ": cannot create temporary file: " + std::strerror(err));
        }
    }
    ::close(fd);
    m_file = std::make_unique<std::ofstream>(m_temp, std::ios::binary | std::ios::trunc);
    if (!*m_file) {
        std::remove(m_temp.c_str());
        unregister_temp(m_slot);
        throw IoError(m_path + ": cannot open for writing");
    }
}

OutputFile::~OutputFile() {
    if (!m_committed && !m_temp.empty()) {
        m_file.reset();
        std::remove(m_temp.c_str());
    }
    unregister_temp(m_slot);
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
    if (m_temp.empty()) {  // a device or pipe, written in place
        m_committed = true;
        return;
    }
    // mkstemp creates 0600; give the file the usual permissions.
    std::error_code ec;
    std::filesystem::permissions(m_temp,
                                 std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                     std::filesystem::perms::group_read | std::filesystem::perms::others_read,
                                 ec);
    if (m_overwrite) {
        if (std::rename(m_temp.c_str(), m_path.c_str()) != 0)
            throw IoError(m_path + ": cannot rename temporary file into place: " + std::strerror(errno));
    } else {
        // Without --overwrite the destination must still be absent now, not only when it was
        // opened: another process may have written it since. renameat2 tests and renames in one
        // step; where the file system lacks it, link() is as atomic (it fails on an existing name).
        if (::renameat2(AT_FDCWD, m_temp.c_str(), AT_FDCWD, m_path.c_str(), RENAME_NOREPLACE) != 0) {
            int err = errno;
            if (err == EINVAL || err == ENOSYS) {
                err = ::link(m_temp.c_str(), m_path.c_str()) == 0 ? 0 : errno;
                if (err == 0) ::unlink(m_temp.c_str());
            }
            if (err == EEXIST) throw OutputExistsError(m_path, "another writer created it meanwhile");
            if (err != 0) throw IoError(m_path + ": cannot rename temporary file into place: " + std::strerror(err));
        }
    }
    m_committed = true;
    unregister_temp(m_slot);
    m_slot = -1;
}

void write_all(const std::string& path, const std::string& data, bool overwrite) {
    OutputFile out(path, overwrite);
    out.stream().write(data.data(), static_cast<std::streamsize>(data.size()));
    out.commit();
}

}  // namespace sam::io
