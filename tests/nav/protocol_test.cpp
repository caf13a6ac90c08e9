// The sam-nav run stream protocol (docs/nav-protocol.md): JSON and binary frames round-trip
// exactly, in any chunking and mixed; every kind of malformed input is dropped with a warning
// and never stops the next good frame; the status line.
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sam/nav/protocol.hpp"

namespace {

namespace nav = sam::nav;

constexpr int C = 6;

nav::Frame frame(double t, float base = 1.0f) {
    nav::Frame f;
    f.t = t;
    // Values that are not short decimals, to catch any rounding on the way.
    for (int i = 0; i < C; ++i) f.depth.push_back(base + 0.1f * static_cast<float>(i) + 1e-7f * static_cast<float>(i));
    f.depth[2] = 0.0f;  // a dropout
    f.odom_distance = 12.345678901234567 + t;
    f.odom_yaw = -1.0 / 3.0;
    return f;
}

// Bitwise equality, so that a rounding anywhere fails.
void expect_same(const nav::Frame& a, const nav::Frame& b) {
    EXPECT_EQ(std::memcmp(&a.t, &b.t, sizeof(double)), 0) << a.t << " vs " << b.t;
    EXPECT_EQ(std::memcmp(&a.odom_distance, &b.odom_distance, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.odom_yaw, &b.odom_yaw, sizeof(double)), 0);
    ASSERT_EQ(a.depth.size(), b.depth.size());
    for (std::size_t i = 0; i < a.depth.size(); ++i)
        EXPECT_EQ(std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)), 0) << i << ": " << a.depth[i] << " vs " << b.depth[i];
}

// All frames of `bytes` fed in chunks of `chunk` bytes (0 = at once), then finish().
struct Decoded {
    std::vector<nav::Frame> frames;
    std::vector<std::string> warnings;
};
Decoded decode(const std::string& bytes, std::size_t chunk = 0, int columns = C) {
    nav::FrameDecoder d(columns, "test");
    Decoded out;
    auto drain = [&] {
        while (auto f = d.next()) out.frames.push_back(*f);
        for (auto& w : d.take_warnings()) out.warnings.push_back(w);
    };
    if (chunk == 0) chunk = bytes.size() + 1;
    for (std::size_t i = 0; i < bytes.size(); i += chunk) {
        d.feed(bytes.data() + i, std::min(chunk, bytes.size() - i));
        drain();
    }
    if (auto f = d.finish()) out.frames.push_back(*f);
    for (auto& w : d.take_warnings()) out.warnings.push_back(w);
    return out;
}

std::string warnings_text(const Decoded& d) {
    std::string s;
    for (const auto& w : d.warnings) s += w + "\n";
    return s;
}

bool has_warning(const Decoded& d, const std::string& part) {
    for (const auto& w : d.warnings)
        if (w.find(part) != std::string::npos) return true;
    return false;
}

TEST(Protocol, Crc32KnownValue) {
    EXPECT_EQ(nav::crc32("123456789", 9), 0xCBF43926u);  // the CRC-32 (IEEE) check value
    EXPECT_EQ(nav::crc32("", 0), 0u);
    // Incremental: crc of a whole = crc of the second part seeded with the first's.
    EXPECT_EQ(nav::crc32("6789", 4, nav::crc32("12345", 5)), 0xCBF43926u);
}

TEST(Protocol, JsonFrameRoundTrips) {
    const auto f = frame(12.4);
    const std::string line = nav::encode_frame_json(f);
    ASSERT_FALSE(line.empty());
    EXPECT_EQ(line.back(), '\n');
    EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1);
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["depth"].size(), static_cast<std::size_t>(C));
    EXPECT_EQ(j["odom"].size(), 2u);
    const auto d = decode(line);
    EXPECT_TRUE(d.warnings.empty()) << warnings_text(d);
    ASSERT_EQ(d.frames.size(), 1u);
    expect_same(d.frames[0], f);
}

TEST(Protocol, BinaryFrameRoundTripsAndHasTheDocumentedLayout) {
    const auto f = frame(0.2);
    const std::string b = nav::encode_frame_binary(f);
    ASSERT_EQ(b.size(), 4u + 2 + 2 + 3 * 8 + 4 * C + 4);
    EXPECT_EQ(b.substr(0, 4), "SAMF");
    std::uint16_t version = 0, columns = 0;
    std::memcpy(&version, b.data() + 4, 2);
    std::memcpy(&columns, b.data() + 6, 2);
    EXPECT_EQ(version, nav::binary_frame_version);
    EXPECT_EQ(columns, C);
    double t = 0;
    std::memcpy(&t, b.data() + 8, 8);
    EXPECT_EQ(t, 0.2);
    float d0 = 0;
    std::memcpy(&d0, b.data() + 32, 4);
    EXPECT_EQ(d0, f.depth[0]);
    std::uint32_t crc = 0;
    std::memcpy(&crc, b.data() + b.size() - 4, 4);
    EXPECT_EQ(crc, nav::crc32(b.data(), b.size() - 4));
    const auto d = decode(b);
    EXPECT_TRUE(d.warnings.empty()) << warnings_text(d);
    ASSERT_EQ(d.frames.size(), 1u);
    expect_same(d.frames[0], f);
}

TEST(Protocol, ByteByByteAndMixed) {
    std::vector<nav::Frame> sent;
    std::string bytes;
    for (int i = 0; i < 8; ++i) {
        sent.push_back(frame(0.2 * i, 0.5f + static_cast<float>(i)));
        bytes += i % 2 ? nav::encode_frame_binary(sent.back()) : nav::encode_frame_json(sent.back());
    }
    bytes += "\r\n  \n";  // blank lines between frames are fine
    sent.push_back(frame(9.0));
    bytes += nav::encode_frame_binary(sent.back());
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{37}}) {
        SCOPED_TRACE("chunk " + std::to_string(chunk));
        const auto d = decode(bytes, chunk);
        EXPECT_TRUE(d.warnings.empty()) << warnings_text(d);
        ASSERT_EQ(d.frames.size(), sent.size());
        for (std::size_t i = 0; i < sent.size(); ++i) expect_same(d.frames[i], sent[i]);
    }
}

TEST(Protocol, FramesComeOutAsSoonAsComplete) {
    // A robot must get its answer without waiting for the next frame.
    nav::FrameDecoder d(C);
    const std::string b = nav::encode_frame_binary(frame(1.0));
    d.feed(b.data(), b.size() - 1);
    EXPECT_FALSE(d.next());
    d.feed(b.data() + b.size() - 1, 1);
    EXPECT_TRUE(d.next());
    const std::string j = nav::encode_frame_json(frame(2.0));
    d.feed(j.data(), j.size());
    EXPECT_TRUE(d.next());
    EXPECT_EQ(d.frames_decoded(), 2u);
    EXPECT_EQ(d.frames_rejected(), 0u);
}

TEST(Protocol, GarbageLinesAreSkippedWithAWarning) {
    const auto good = frame(3.0);
    const std::string bytes = std::string("hello robot\n") + "{\"t\": 1.0}\n" + "[1, 2, 3]\n" +
                              "{\"t\": \"1\", \"depth\": [1,1,1,1,1,1]}\n" + "{\"t\": 1, \"depth\": [1,1,null,1,1,1]}\n" +
                              "{\"t\": 1, \"depth\": [1,1,1,1,1,1], \"odom\": [1]}\n" +
                              "{\"t\": 1, \"depth\": [1,1,1,1,1,1], \"odom\": \"x\"}\n" + "{\"t\": 1, \"dep" + "\n" +
                              nav::encode_frame_json(good);
    nav::FrameDecoder dec(C, "frames.jsonl");
    dec.feed(bytes.data(), bytes.size());
    const auto f = dec.next();
    ASSERT_TRUE(f);
    expect_same(*f, good);
    const auto w = dec.take_warnings();
    ASSERT_EQ(w.size(), 8u);
    for (const auto& line : w) EXPECT_EQ(line.rfind("frames.jsonl: line ", 0), 0u) << line;
    EXPECT_NE(w[0].find("line 1: not a JSON frame"), std::string::npos) << w[0];
    EXPECT_NE(w[1].find("needs a number \"t\""), std::string::npos) << w[1];
    EXPECT_NE(w[4].find("not a number"), std::string::npos) << w[4];
    EXPECT_NE(w[5].find("odom"), std::string::npos) << w[5];
    EXPECT_EQ(dec.frames_rejected(), 8u);
    EXPECT_EQ(dec.frames_decoded(), 1u);
    EXPECT_FALSE(dec.next());
    EXPECT_TRUE(dec.take_warnings().empty());  // moved out
}

TEST(Protocol, FlippedByteFailsTheChecksumAndTheDecoderResyncs) {
    const auto a = frame(1.0), b = frame(1.2), c = frame(1.4);
    const std::size_t header = 32;
    // A flip in every part of the frame after the magic: version, columns, t, odometry, depth, CRC.
    for (std::size_t at : {std::size_t{5}, std::size_t{6}, std::size_t{9}, std::size_t{20}, header + 5, header + 4 * C + 1}) {
        SCOPED_TRACE("flipped byte " + std::to_string(at));
        std::string bad = nav::encode_frame_binary(a);
        bad[at] = static_cast<char>(bad[at] ^ 0x10);
        const auto d = decode(bad + nav::encode_frame_binary(b) + nav::encode_frame_json(c));
        ASSERT_EQ(d.frames.size(), 2u) << warnings_text(d);
        expect_same(d.frames[0], b);
        expect_same(d.frames[1], c);
        EXPECT_EQ(d.warnings.size(), 1u) << warnings_text(d);
    }
    std::string bad = nav::encode_frame_binary(a);
    bad[header + 1] = static_cast<char>(bad[header + 1] ^ 0x01);
    const auto d = decode(bad + nav::encode_frame_binary(b));
    ASSERT_EQ(d.frames.size(), 1u);
    expect_same(d.frames[0], b);
    EXPECT_TRUE(has_warning(d, "checksum")) << warnings_text(d);
}

TEST(Protocol, DamagedBinaryFrameFollowedByJson) {
    // The damaged frame's size is still right: decoding resumes right after it, so that the
    // JSON frames after it (which hold no binary magic to resync on) are kept.
    std::string bad = nav::encode_frame_binary(frame(1.0));
    bad[40] = static_cast<char>(bad[40] ^ 0x01);
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}}) {
        const auto d = decode(bad + nav::encode_frame_json(frame(1.2)) + nav::encode_frame_json(frame(1.4)), chunk);
        ASSERT_EQ(d.frames.size(), 2u) << warnings_text(d);
        expect_same(d.frames[0], frame(1.2));
        EXPECT_EQ(d.warnings.size(), 1u) << warnings_text(d);
    }
}

TEST(Protocol, BinaryFrameOfAnotherVersionFollowedByJson) {
    // Only the version is wrong: the frame is skipped whole and the JSON frames after it (which
    // hold no binary magic to resync on) are kept, also when the bytes come one at a time.
    std::string other = nav::encode_frame_binary(frame(1.0));
    other[4] = static_cast<char>(nav::binary_frame_version + 1);
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}}) {
        SCOPED_TRACE("chunk " + std::to_string(chunk));
        const auto d = decode(other + nav::encode_frame_json(frame(1.2)) + nav::encode_frame_json(frame(1.4)), chunk);
        ASSERT_EQ(d.frames.size(), 2u) << warnings_text(d);
        expect_same(d.frames[0], frame(1.2));
        expect_same(d.frames[1], frame(1.4));
        ASSERT_EQ(d.warnings.size(), 1u) << warnings_text(d);
        EXPECT_TRUE(has_warning(d, "version")) << warnings_text(d);
    }
}

TEST(Protocol, FlippedMagicResyncsOnTheNextBinaryFrame) {
    // A binary-only stream (as sam-nav sim --pipe sends) with a corrupted magic: the bytes up to
    // the next frame are garbage; the frames after it still decode.
    std::vector<nav::Frame> sent;
    for (int i = 0; i < 5; ++i) sent.push_back(frame(0.2 * i));
    std::string bytes;
    for (const auto& f : sent) bytes += nav::encode_frame_binary(f);
    bytes[1] = 'X';
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{50}}) {
        SCOPED_TRACE("chunk " + std::to_string(chunk));
        const auto d = decode(bytes, chunk);
        ASSERT_EQ(d.frames.size(), 4u) << warnings_text(d);
        for (std::size_t i = 0; i < 4; ++i) expect_same(d.frames[i], sent[i + 1]);
        EXPECT_EQ(d.warnings.size(), 1u) << warnings_text(d);
    }
}

TEST(Protocol, TruncatedBinaryFrameAtTheEnd) {
    const auto a = frame(1.0);
    const std::string whole = nav::encode_frame_binary(a);
    for (std::size_t keep : {std::size_t{2}, std::size_t{4}, std::size_t{20}, whole.size() - 1}) {
        SCOPED_TRACE("kept " + std::to_string(keep));
        nav::FrameDecoder d(C, "<stdin>");
        const std::string bytes = nav::encode_frame_json(a) + whole.substr(0, keep);
        d.feed(bytes.data(), bytes.size());
        ASSERT_TRUE(d.next());
        EXPECT_FALSE(d.next());  // waiting for the rest
        EXPECT_TRUE(d.take_warnings().empty());
        EXPECT_FALSE(d.finish());
        const auto w = d.take_warnings();
        ASSERT_EQ(w.size(), 1u);
        EXPECT_NE(w[0].find("truncated"), std::string::npos) << w[0];
        EXPECT_EQ(w[0].rfind("<stdin>: ", 0), 0u) << w[0];
        EXPECT_FALSE(d.finish());
    }
}

TEST(Protocol, TrailingJsonLineWithoutNewlineIsDecodedAtTheEnd) {
    const auto a = frame(4.0);
    std::string line = nav::encode_frame_json(a);
    line.pop_back();
    const auto d = decode(line);
    ASSERT_EQ(d.frames.size(), 1u);
    expect_same(d.frames[0], a);
    EXPECT_TRUE(d.warnings.empty());
    // A truncated JSON line at the end is a garbage line.
    const auto cut = decode(line.substr(0, line.size() / 2));
    EXPECT_TRUE(cut.frames.empty());
    EXPECT_TRUE(has_warning(cut, "not a JSON frame")) << warnings_text(cut);
}

TEST(Protocol, WrongColumnCountIsDropped) {
    const auto good = frame(2.0);
    auto wide = frame(1.0);
    wide.depth.push_back(1.0f);
    const auto d = decode(nav::encode_frame_json(wide) + nav::encode_frame_binary(wide) + nav::encode_frame_json(good));
    ASSERT_EQ(d.frames.size(), 1u);
    expect_same(d.frames[0], good);
    ASSERT_EQ(d.warnings.size(), 2u);
    EXPECT_NE(d.warnings[0].find("7 columns, expected 6"), std::string::npos) << d.warnings[0];
    EXPECT_NE(d.warnings[1].find("binary frame has 7 columns, expected 6"), std::string::npos) << d.warnings[1];
    // A binary frame claiming 0 or more than max_columns columns is skipped.
    std::string zero = nav::encode_frame_binary(good);
    zero[6] = zero[7] = 0;
    const auto z = decode(zero + nav::encode_frame_binary(good));
    ASSERT_EQ(z.frames.size(), 1u);
    EXPECT_TRUE(has_warning(z, "0 columns")) << warnings_text(z);
    nav::Frame huge;
    huge.depth.assign(nav::max_columns + 1, 1.0f);
    const auto h = decode(nav::encode_frame_binary(huge) + nav::encode_frame_binary(good), 0, C);
    ASSERT_EQ(h.frames.size(), 1u) << warnings_text(h);
    expect_same(h.frames[0], good);
}

TEST(Protocol, BadRangesAreDropouts) {
    nav::Frame f = frame(1.0);
    f.depth = {std::numeric_limits<float>::quiet_NaN(), -1.0f, std::numeric_limits<float>::infinity(),
               -std::numeric_limits<float>::infinity(), 2.5f, -0.0f};
    const auto b = decode(nav::encode_frame_binary(f));
    ASSERT_EQ(b.frames.size(), 1u);
    EXPECT_EQ(b.frames[0].depth, (std::vector<float>{0, 0, 0, 0, 2.5f, 0}));
    EXPECT_TRUE(b.warnings.empty());
    // JSON has no NaN (nor numbers beyond a double: 1e999 is a malformed line): negative
    // ranges are dropouts.
    const auto j = decode("{\"t\": 1, \"depth\": [-1, -0.5, -1e300, 2.5, 0, 3]}\n");
    ASSERT_EQ(j.frames.size(), 1u) << warnings_text(j);
    EXPECT_EQ(j.frames[0].depth, (std::vector<float>{0, 0, 0, 2.5f, 0, 3}));
    EXPECT_TRUE(decode("{\"t\": 1, \"depth\": [1e999, 1, 1, 1, 1, 1]}\n").frames.empty());
    // The encoder writes what the decoder accepts: a NaN range goes out as a dropout, not as
    // a line that would be dropped whole.
    const auto e = decode(nav::encode_frame_json(f));
    ASSERT_EQ(e.frames.size(), 1u) << warnings_text(e);
    EXPECT_EQ(e.frames[0].depth[0], 0.0f);
    EXPECT_EQ(e.frames[0].depth[4], 2.5f);
}

TEST(Protocol, BinaryFrameWithNonFiniteTimeIsDropped) {
    auto f = frame(std::numeric_limits<double>::quiet_NaN());
    const auto d = decode(nav::encode_frame_binary(f) + nav::encode_frame_binary(frame(1.0)));
    ASSERT_EQ(d.frames.size(), 1u);
    EXPECT_EQ(d.frames[0].t, 1.0);
    EXPECT_TRUE(has_warning(d, "not finite")) << warnings_text(d);
}

TEST(Protocol, OdometryIsOptional) {
    const auto d = decode("{\"t\": 0.5, \"depth\": [1, 2, 3, 4, 5, 6]}\n");
    ASSERT_EQ(d.frames.size(), 1u);
    EXPECT_EQ(d.frames[0].odom_distance, 0.0);
    EXPECT_EQ(d.frames[0].odom_yaw, 0.0);
    EXPECT_EQ(d.frames[0].t, 0.5);
    // Keys in any order, extra keys ignored.
    const auto e = decode("{\"odom\": [3, -1.5], \"extra\": true, \"depth\": [1, 2, 3, 4, 5, 6], \"t\": 2}\n");
    ASSERT_EQ(e.frames.size(), 1u);
    EXPECT_EQ(e.frames[0].odom_distance, 3.0);
    EXPECT_EQ(e.frames[0].odom_yaw, -1.5);
}

TEST(Protocol, TimeMustBeAFiniteNumber) {
    const std::string depth = ", \"depth\": [1, 2, 3, 4, 5, 6]}\n";
    for (const std::string t : {"\"1\"", "null", "true", "1e999", "-1e999", "[1]"}) {
        SCOPED_TRACE(t);
        const auto d = decode("{\"t\": " + t + depth);
        EXPECT_TRUE(d.frames.empty());
        ASSERT_EQ(d.warnings.size(), 1u);
    }
    EXPECT_TRUE(has_warning(decode("{\"depth\": [1, 2, 3, 4, 5, 6]}\n"), "needs a number \"t\""));
    // A negative time is a time (the runtime orders frames, not the decoder).
    EXPECT_EQ(decode("{\"t\": -3" + depth).frames.size(), 1u);
}

long resident_kib() {
    std::ifstream in("/proc/self/status");
    std::string key;
    while (in >> key) {
        if (key == "VmRSS:") {
            long v = -1;
            in >> v;
            return v;
        }
        std::getline(in, key);
    }
    return -1;
}

TEST(Protocol, OverlongLinesAreDroppedInBoundedMemory) {
    nav::FrameDecoder d(C, "<stdin>");
    const std::string chunk(1 << 16, 'x');
    const long before = resident_kib();
    const std::size_t total = 48u << 20;  // 48 MiB without a newline
    std::size_t warnings = 0;
    for (std::size_t sent = 0; sent < total; sent += chunk.size()) {
        d.feed(chunk.data(), chunk.size());
        EXPECT_FALSE(d.next());
        warnings += d.take_warnings().size();
    }
    const long after = resident_kib();
    EXPECT_EQ(warnings, 1u);
    if (before > 0 && after > 0) {
        EXPECT_LT(after - before, 16 * 1024) << "the decoder kept the over-long line";
    }
    const auto good = frame(1.0);
    const std::string rest = "\n" + nav::encode_frame_json(good);
    d.feed(rest.data(), rest.size());
    const auto f = d.next();
    ASSERT_TRUE(f);
    expect_same(*f, good);
    EXPECT_EQ(d.frames_rejected(), 1u);

    // An over-long line that arrives whole, newline included, goes the same way.
    const std::string line(nav::max_json_line + 10, ' ');
    const auto w = decode("{\"t\": 1, \"depth\": [" + line + "1,2,3,4,5,6]}\n" + nav::encode_frame_json(good), 1 << 21);
    ASSERT_EQ(w.frames.size(), 1u);
    EXPECT_TRUE(has_warning(w, "longer than")) << warnings_text(w);
    // Just under the limit is fine.
    const std::string ok(nav::max_json_line - 100, ' ');
    EXPECT_EQ(decode("{\"t\": 1, \"depth\": [" + ok + "1,2,3,4,5,6]}\n").frames.size(), 1u);
}

TEST(Protocol, StatusLine) {
    sam::Sam sam;
    const auto a = sam.add_node(sam::NodeKind::destination, 0, 0, "A");
    const auto b = sam.add_node(sam::NodeKind::changepoint, 10, 0, "B");
    const auto e = sam.add_edge(a, b, 1, 0, "ab");
    nav::NavStatus st;
    st.t = 1.5;
    st.command = nav::Command::of(2);
    st.edge = e;
    st.confidence = 0.123456;
    st.near = 0.9996;
    st.changepoint = true;
    st.plan_index = 3;
    const std::string line = nav::status_json(sam, st);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(line,
              "{\"type\":\"status\",\"t\":1.5,\"command\":\"turn-right\",\"edge\":\"ab\",\"from\":\"A\",\"to\":\"B\","
              "\"confidence\":0.123,\"near\":1.0,\"changepoint\":true,\"replanned\":false,\"arrived\":false,"
              "\"lost\":false,\"plan_index\":3}");
    nav::NavStatus stop;
    stop.t = 2;
    stop.note = "gap";
    stop.lost = true;
    const auto j = nlohmann::json::parse(nav::status_json(sam, stop));
    EXPECT_EQ(j["command"], "stop");
    EXPECT_TRUE(j["edge"].is_null());
    EXPECT_FALSE(j.contains("from"));
    EXPECT_EQ(j["note"], "gap");
    EXPECT_EQ(j["lost"], true);
}

// Found by fuzz/frame_stream_fuzz: what the decoder skipped after a damaged binary frame
// depended on where the input was split into feed() calls (the end of the bytes fed so far was
// taken for the end of the input, and a resync to the next frame stopped at it). Here the
// damaged frame is followed by a byte that starts no frame, so the decoder skips to the next
// binary frame, the JSON frame in between with it, however the bytes arrive.
TEST(Protocol, ResyncAfterDamageDoesNotDependOnTheChunking) {
    std::string bad = nav::encode_frame_binary(frame(1.0));
    bad[40] = static_cast<char>(bad[40] ^ 0x01);
    const std::string bytes = bad + "\xa0" + nav::encode_frame_json(frame(1.2)) + nav::encode_frame_binary(frame(1.4));
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{7},
                              bad.size(), bad.size() + 1, bad.size() + 2}) {
        SCOPED_TRACE("chunk " + std::to_string(chunk));
        const auto d = decode(bytes, chunk);
        ASSERT_EQ(d.frames.size(), 1u) << warnings_text(d);
        expect_same(d.frames[0], frame(1.4));
        ASSERT_EQ(d.warnings.size(), 1u) << warnings_text(d);
        EXPECT_TRUE(has_warning(d, "checksum")) << warnings_text(d);
    }
}

// Found by fuzz/frame_stream_fuzz: a tail of 1 to 3 bytes that is not the start of "SAMF" was
// compared as 4 bytes, reading past the buffer. 30 bytes fed into an empty decoder make its
// buffer exactly that long, so AddressSanitizer (SAM_SANITIZE, SAM_FUZZ builds) sees the read.
TEST(Protocol, ShortTailAtTheBufferEndIsNotReadPast) {
    const std::string line = "{\"t\":0,   \"depth\":[0.5]}    \n";
    ASSERT_EQ(line.size(), 29u);
    nav::FrameDecoder decoder(1, "fuzz");
    const std::string bytes = line + "x";
    decoder.feed(bytes.data(), bytes.size());
    const auto f = decoder.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->depth, std::vector<float>{0.5f});
    EXPECT_FALSE(decoder.next().has_value());  // "x" may be the start of a JSON line
    EXPECT_FALSE(decoder.finish().has_value());
    const auto warnings = decoder.take_warnings();
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("not a JSON frame"), std::string::npos) << warnings[0];
}

// Fuzz finding (frame_stream, session 11): 0.751e308 is a finite double but no float; it read
// as an infinite range. Beyond a float's range is a dropout (0), as NaN and infinities are.
TEST(Protocol, RangeBeyondAFloatIsADropout) {
    nav::FrameDecoder decoder(3, "fuzz");
    const std::string line = "{\"t\":0,\"depth\":[0.5,0.751e308,3.4e38]}\n";
    decoder.feed(line.data(), line.size());
    const auto f = decoder.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->depth, (std::vector<float>{0.5f, 0.0f, 3.4e38f}));
}

}  // namespace
