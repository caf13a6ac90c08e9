// The stream protocol of `sam-nav run` (docs/nav-protocol.md): depth frames in, as JSON lines
// or a compact binary form, and status lines (JSON) out.
//
// JSON frame, one per line:
//   {"t": 12.4, "depth": [1.52, 1.49, ...], "odom": [34.1, 1.57]}
// t in seconds; depth = `columns` ranges in metres, left to right, 0 = no return; odom =
// [distance driven (m), yaw (rad, counter-clockwise)] since the start (optional: [0, 0]).
//
// Binary frame (little-endian), self-delimiting, so the two forms may be mixed:
//   "SAMF"  u16 version (1)  u16 columns  f64 t  f64 odom_distance  f64 odom_yaw
//   f32 depth[columns]  u32 CRC-32 (IEEE) of every byte before it
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sam/graph/sam.hpp"
#include "sam/nav/frame.hpp"
#include "sam/nav/sls.hpp"

namespace sam::nav {

inline constexpr std::uint16_t binary_frame_version = 1;
inline constexpr std::size_t max_json_line = 1 << 20;  // longer lines are dropped (bytes)
inline constexpr int max_columns = 4096;

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

std::string encode_frame_json(const Frame& frame);
std::string encode_frame_binary(const Frame& frame);

// An incremental decoder: feed it bytes as they arrive, take frames out. Malformed input never
// throws: it is skipped and described in warnings() (one line each), so that a robot keeps
// going on bad input. Frames whose column count differs from `columns` are dropped too.
class FrameDecoder {
public:
    explicit FrameDecoder(int columns, std::string source = "<stdin>");
    void feed(const char* data, std::size_t size);
    // The next complete frame, or nullopt when more bytes are needed.
    std::optional<Frame> next();
    // End of input: a trailing JSON line without newline is decoded; a partial binary frame
    // is reported as truncated.
    std::optional<Frame> finish();
    // Warnings since the last call (moved out).
    std::vector<std::string> take_warnings();
    std::size_t frames_decoded() const { return m_frames; }
    std::size_t frames_rejected() const { return m_rejected; }

private:
    std::optional<Frame> parse_line(const std::string& line);
    void warn(const std::string& what);
    // Position of the next binary frame magic in [from, to) (to = npos: the end), or npos.
    std::size_t find_magic(std::size_t from, std::size_t to) const;

    int m_columns;
    std::string m_source;
    std::string m_buffer;
    std::size_t m_pos = 0;          // start of undecoded bytes in m_buffer
    std::size_t m_line = 0;         // JSON lines seen, for messages
    bool m_discarding = false;      // skipping to the next line or binary frame (an over-long line, a bad header)
    bool m_seeking_magic = false;   // skipping to the next binary frame (a damaged one)
    bool m_finishing = false;       // in finish(): no more bytes will come
    std::size_t m_frames = 0, m_rejected = 0;
    std::vector<std::string> m_warnings;
};

// The status line for one processed frame (no trailing newline).
std::string status_json(const Sam& sam, const NavStatus& status);

}  // namespace sam::nav
