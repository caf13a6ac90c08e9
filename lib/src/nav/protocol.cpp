#include "sam/nav/protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sam/io/graphml.hpp"

namespace sam::nav {

namespace {

const char magic[4] = {'S', 'A', 'M', 'F'};
constexpr std::size_t header_size = 4 + 2 + 2 + 3 * 8;

std::array<std::uint32_t, 256> make_table() {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[i] = c;
    }
    return t;
}

template <class T>
void put(std::string& out, T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the wire is little-endian, like every host we build for
    out.append(reinterpret_cast<const char*>(b), sizeof(T));
}
template <class T>
T get(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

std::string fmt(double v) { return io::format_double(v); }

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
    static const auto table = make_table();
    const auto* p = static_cast<const unsigned char*>(data);
    crc = ~crc;
    for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

std::string encode_frame_json(const Frame& f) {
    std::string s = "{\"t\":" + fmt(f.t) + ",\"depth\":[";
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
        if (i) s += ',';
        s += std::isfinite(f.depth[i]) ? fmt(f.depth[i]) : "0";  // NaN/INF are not JSON: a dropout
    }
    s += "],\"odom\":[" + fmt(f.odom_distance) + "," + fmt(f.odom_yaw) + "]}\n";
    return s;
}

std::string encode_frame_binary(const Frame& f) {
    std::string s(magic, 4);
    put<std::uint16_t>(s, binary_frame_version);
    put<std::uint16_t>(s, static_cast<std::uint16_t>(f.depth.size()));
    put<double>(s, f.t);
    put<double>(s, f.odom_distance);
    put<double>(s, f.odom_yaw);
    for (float d : f.depth) put<float>(s, d);
    put<std::uint32_t>(s, crc32(s.data(), s.size()));
    return s;
}

FrameDecoder::FrameDecoder(int columns, std::string source) : m_columns(columns), m_source(std::move(source)) {}

void FrameDecoder::warn(const std::string& what) {
    ++m_rejected;
    m_warnings.push_back(m_source + ": " + what);
}

std::vector<std::string> FrameDecoder::take_warnings() { return std::exchange(m_warnings, {}); }

std::size_t FrameDecoder::find_magic(std::size_t from, std::size_t to) const {
    const std::string_view text(m_buffer);
    const std::size_t end = to == std::string::npos ? text.size() : to;
    if (from >= end) return std::string::npos;
    const auto at = text.substr(from, end - from).find(std::string_view(magic, 4));
    return at == std::string_view::npos ? std::string::npos : from + at;
}

void FrameDecoder::feed(const char* data, std::size_t size) {
    if (m_pos > 0 && m_pos * 2 > m_buffer.size()) {
        m_buffer.erase(0, m_pos);
        m_pos = 0;
    }
    m_buffer.append(data, size);
}

std::optional<Frame> FrameDecoder::parse_line(const std::string& line) {
    ++m_line;
    const std::string where = "line " + std::to_string(m_line) + ": ";
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
        warn(where + "not a JSON frame (dropped)");
        return std::nullopt;
    }
    if (!j.is_object() || !j.contains("t") || !j["t"].is_number() || !j.contains("depth") || !j["depth"].is_array()) {
        warn(where + "a frame needs a number \"t\" and an array \"depth\" (dropped)");
        return std::nullopt;
    }
    Frame f;
    f.t = j["t"].get<double>();
    if (!std::isfinite(f.t)) {
        warn(where + "\"t\" is not finite (dropped)");
        return std::nullopt;
    }
    const auto& d = j["depth"];
    if (static_cast<int>(d.size()) != m_columns) {
        warn(where + "depth has " + std::to_string(d.size()) + " columns, expected " + std::to_string(m_columns) +
             " (dropped)");
        return std::nullopt;
    }
    f.depth.reserve(d.size());
    for (const auto& v : d) {
        if (!v.is_number()) {
            warn(where + "depth holds a value that is not a number (dropped)");
            return std::nullopt;
        }
        const double x = v.get<double>();
        // A reading that is not a finite, non-negative range is a dropout; so is one beyond a
        // float's range, which would become infinite (fuzz: 0.751e308).
        f.depth.push_back(std::isfinite(x) && x >= 0 && x <= std::numeric_limits<float>::max() ? static_cast<float>(x) : 0.0f);
    }
    if (j.contains("odom")) {
        const auto& o = j["odom"];
        if (!o.is_array() || o.size() != 2 || !o[0].is_number() || !o[1].is_number() ||
            !std::isfinite(o[0].get<double>()) || !std::isfinite(o[1].get<double>())) {
            warn(where + "\"odom\" must be [distance, yaw], two finite numbers (dropped)");
            return std::nullopt;
        }
        f.odom_distance = o[0].get<double>();
        f.odom_yaw = o[1].get<double>();
    }
    ++m_frames;
    return f;
}

std::optional<Frame> FrameDecoder::next() {
    for (;;) {
        // Skipping to the next binary frame (m_seeking_magic) or to the next line or binary
        // frame (m_discarding), also across feed() calls: the bytes skipped must not depend on
        // how the input was split. Up to 3 bytes are kept back: a magic may start there.
        if (m_discarding || m_seeking_magic) {
            const auto nl = m_seeking_magic ? std::string::npos : m_buffer.find('\n', m_pos);
            const auto mg = find_magic(m_pos, nl);
            if (mg != std::string::npos) {
                m_pos = mg;
            } else if (nl == std::string::npos) {
                m_pos = std::max(m_pos, m_buffer.size() - std::min<std::size_t>(3, m_buffer.size()));
                return std::nullopt;
            } else {
                m_pos = nl + 1;
            }
            m_discarding = m_seeking_magic = false;
            continue;
        }
        while (m_pos < m_buffer.size() && (m_buffer[m_pos] == '\n' || m_buffer[m_pos] == '\r' ||
                                           m_buffer[m_pos] == ' ' || m_buffer[m_pos] == '\t'))
            ++m_pos;
        const std::size_t avail = m_buffer.size() - m_pos;
        if (avail == 0) return std::nullopt;
        const char* p = m_buffer.data() + m_pos;
        if (avail < 4 && std::memcmp(p, magic, avail) == 0) return std::nullopt;  // maybe a binary frame
        // (avail >= 4 first: a short tail that is not a magic's start must not be read past.)
        if (avail >= 4 && std::memcmp(p, magic, 4) == 0) {
            if (avail < header_size) return std::nullopt;
            const auto version = get<std::uint16_t>(p + 4);
            const auto columns = get<std::uint16_t>(p + 6);
            const std::size_t size = header_size + 4u * columns + 4u;
            // Whether another frame (binary or JSON) or the end of the input follows where a frame
            // of this size would end; nullopt while the bytes that tell have not arrived (the
            // end of the bytes fed so far is the end of the input only in finish()), so that the
            // answer does not depend on how the input was split into feed() calls.
            auto plausible_end = [&](std::size_t after) -> std::optional<bool> {
                const std::size_t left = m_buffer.size() - after;
                if (left == 0) return m_finishing ? std::optional<bool>(true) : std::nullopt;
                if (m_buffer[after] == '{' || m_buffer[after] == '\n') return true;
                const std::size_t n = std::min<std::size_t>(4, left);
                if (m_buffer.compare(after, n, magic, n) != 0) return false;
                if (n == 4) return true;
                return m_finishing ? std::optional<bool>(true) : std::nullopt;  // a magic's start
            };
            if (version != binary_frame_version && columns > 0 && columns <= max_columns) {
                // Only the version is wrong: with a sane column count the frame's size is known,
                // so a JSON frame right after it (no magic to resync on) is kept.
                if (avail < size) return std::nullopt;
                const auto end = plausible_end(m_pos + size);
                if (!end) return std::nullopt;
                if (*end) {
                    warn("binary frame with version " + std::to_string(version) + " (skipped)");
                    m_pos += size;
                    continue;
                }
            }
            if (version != binary_frame_version || columns == 0 || columns > max_columns) {
                warn("binary frame with version " + std::to_string(version) + " and " + std::to_string(columns) +
                     " columns (skipped to the next frame)");
                m_pos += 4;
                m_discarding = true;  // to the next line or binary frame
                continue;
            }
            if (avail < size) return std::nullopt;
            if (crc32(p, size - 4) != get<std::uint32_t>(p + size - 4)) {
                // A damaged payload leaves the size right: resume after it when a frame (binary
                // or JSON) starts there, else at the next binary frame.
                const std::size_t after = m_pos + size;
                const auto end = plausible_end(after);
                if (!end) return std::nullopt;
                warn("binary frame fails its checksum (skipped to the next frame)");
                if (*end) {
                    m_pos = after;
                    continue;
                }
                m_pos += 4;
                m_seeking_magic = true;
                continue;
            }
            Frame f;
            f.t = get<double>(p + 8);
            f.odom_distance = get<double>(p + 16);
            f.odom_yaw = get<double>(p + 24);
            m_pos += size;
            if (columns != m_columns) {
                warn("binary frame has " + std::to_string(columns) + " columns, expected " + std::to_string(m_columns) +
                     " (dropped)");
                continue;
            }
            if (!std::isfinite(f.t) || !std::isfinite(f.odom_distance) || !std::isfinite(f.odom_yaw)) {
                warn("binary frame with a time or odometry that is not finite (dropped)");
                continue;
            }
            f.depth.resize(columns);
            for (std::size_t i = 0; i < columns; ++i) {
                const float d = get<float>(p + header_size + 4 * i);
                f.depth[i] = std::isfinite(d) && d >= 0 ? d : 0.0f;
            }
            ++m_frames;
            return f;
        }
        const auto nl = m_buffer.find('\n', m_pos);
        // A binary frame inside a "line" (a damaged magic, a JSON line without its newline):
        // the line ends there, so that a damaged frame cannot swallow the binary frames after it.
        if (const auto mg = find_magic(m_pos, nl); mg != std::string::npos) {
            std::string line = m_buffer.substr(m_pos, mg - m_pos);
            m_pos = mg;
            if (line.size() > max_json_line) {
                warn("line " + std::to_string(++m_line) + ": longer than " + std::to_string(max_json_line) +
                     " bytes (dropped)");
                continue;
            }
            if (auto f = parse_line(line)) return f;
            continue;
        }
        if (nl == std::string::npos) {
            if (avail > max_json_line) {
                warn("line " + std::to_string(++m_line) + ": longer than " + std::to_string(max_json_line) +
                     " bytes (dropped)");
                m_discarding = true;
                m_pos = m_buffer.size();
            }
            return std::nullopt;
        }
        std::string line = m_buffer.substr(m_pos, nl - m_pos);
        m_pos = nl + 1;
        if (line.size() > max_json_line) {
            warn("line " + std::to_string(++m_line) + ": longer than " + std::to_string(max_json_line) + " bytes (dropped)");
            continue;
        }
        if (auto f = parse_line(line)) return f;
    }
}

std::optional<Frame> FrameDecoder::finish() {
    m_finishing = true;
    if (auto f = next()) return f;
    if (m_discarding || m_seeking_magic) {
        m_discarding = m_seeking_magic = false;
        m_pos = m_buffer.size();
        return std::nullopt;
    }
    while (m_pos < m_buffer.size() && std::isspace(static_cast<unsigned char>(m_buffer[m_pos]))) ++m_pos;
    if (m_pos >= m_buffer.size()) return std::nullopt;
    const std::string rest = m_buffer.substr(m_pos);
    m_pos = m_buffer.size();
    if (rest.compare(0, std::min<std::size_t>(4, rest.size()), magic, std::min<std::size_t>(4, rest.size())) == 0) {
        warn("input ends inside a binary frame (" + std::to_string(rest.size()) + " bytes; truncated, dropped)");
        return std::nullopt;
    }
    return parse_line(rest);
}

std::string status_json(const Sam& sam, const NavStatus& st) {
    nlohmann::ordered_json j;
    j["type"] = "status";
    j["t"] = st.t;
    j["command"] = st.command.kind == Command::Kind::stop ? std::string("stop") : sam.behaviours().name(st.command.behaviour);
    if (st.edge) {
        j["edge"] = sam.edge(*st.edge).id;
        j["from"] = sam.node(sam.source(*st.edge)).id;
        j["to"] = sam.node(sam.target(*st.edge)).id;
    } else {
        j["edge"] = nullptr;
    }
    // Three decimals: enough for a robot's log, and stable text for tests.
    j["confidence"] = std::round(st.confidence * 1000) / 1000;
    j["near"] = std::round(st.near * 1000) / 1000;
    j["changepoint"] = st.changepoint;
    j["replanned"] = st.replanned;
    j["arrived"] = st.arrived;
    j["lost"] = st.lost;
    j["plan_index"] = st.plan_index;
    if (!st.note.empty()) j["note"] = st.note;
    return j.dump();
}

}  // namespace sam::nav
