// sam-nav's frame stream (lib/src/nav/protocol.cpp): JSON lines and binary frames, mixed. The
// decoder never throws; every frame it gives has the configured column count, a finite time
// and odometry and finite, non-negative ranges; the frames do not depend on how the bytes were
// split into feed() calls; and every frame re-encoded (JSON and binary) decodes to itself.
#include <cmath>
#include <vector>

#include "fuzz_util.hpp"
#include "sam/nav/protocol.hpp"

namespace {

using sam::nav::Frame;

// Equal values (the frames are finite, so == is exact; -0 and 0 are the same range).
bool same(const Frame& a, const Frame& b) {
    return a.t == b.t && a.odom_distance == b.odom_distance && a.odom_yaw == b.odom_yaw && a.depth == b.depth;
}

// Decodes `bytes` fed in pieces of the given sizes (cycled; empty = all at once).
std::vector<Frame> decode(int columns, const std::string& bytes, const std::vector<std::size_t>& pieces) {
    sam::nav::FrameDecoder decoder(columns, "fuzz");
    std::vector<Frame> out;
    std::size_t at = 0, k = 0;
    while (at < bytes.size()) {
        const std::size_t n = pieces.empty() ? bytes.size() : std::min(pieces[k++ % pieces.size()], bytes.size() - at);
        decoder.feed(bytes.data() + at, n);
        at += n;
        while (auto f = decoder.next()) out.push_back(std::move(*f));
    }
    while (auto f = decoder.finish()) out.push_back(std::move(*f));
    (void)decoder.take_warnings();
    return out;
}

void check(const Frame& f, int columns) {
    if (static_cast<int>(f.depth.size()) != columns) sam::fuzz::fail("frame with another column count");
    if (!std::isfinite(f.t) || !std::isfinite(f.odom_distance) || !std::isfinite(f.odom_yaw))
        sam::fuzz::fail("frame with a non-finite time or odometry");
    for (float d : f.depth)
        if (!std::isfinite(d) || d < 0) sam::fuzz::fail("frame with a range that is not finite and >= 0");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Byte 0: column count (1..16, 64 or 192 as sam-nav's models use); byte 1: the feed piece
    // size for the split run (1..32 bytes).
    if (size < 2) return 0;
    static const int column_choices[] = {1, 2, 3, 4, 5, 8, 16, 64, 192};
    const int columns = column_choices[data[0] % 9];
    const std::size_t piece = 1 + data[1] % 32;
    const std::string bytes = sam::fuzz::as_string(data + 2, size - 2);

    const auto whole = decode(columns, bytes, {});
    for (const auto& f : whole) check(f, columns);
    const auto split = decode(columns, bytes, {piece, 1, piece * 3});
    if (split.size() != whole.size()) sam::fuzz::fail("the frames depend on how the input was split into feed() calls");
    for (std::size_t i = 0; i < whole.size(); ++i)
        if (!same(whole[i], split[i])) sam::fuzz::fail("a frame depends on how the input was split into feed() calls");

    for (const auto& f : whole) {
        const auto bin = decode(columns, sam::nav::encode_frame_binary(f), {});
        if (bin.size() != 1 || !same(bin[0], f)) sam::fuzz::fail("a frame re-encoded as binary does not decode to itself");
        const auto json = decode(columns, sam::nav::encode_frame_json(f), {});
        if (json.size() != 1 || !same(json[0], f)) sam::fuzz::fail("a frame re-encoded as JSON does not decode to itself");
    }
    return 0;
}
