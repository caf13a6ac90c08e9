// Makes the seed inputs eval/fuzz.sh cannot take from real files as they are:
//   fuzz_seeds pbf IN OUT.osm.pbf   OSM (any format libosmium reads) re-encoded as PBF
//   fuzz_seeds gln DIR              small GLN model files (gln_fuzz inputs: mode byte + file)
//   fuzz_seeds frames DIR           frame streams (frame_stream_fuzz inputs: 2 option bytes +
//                                   JSON lines and binary frames)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>

#include "sam/nav/gln.hpp"
#include "sam/nav/protocol.hpp"

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

void pbf(const std::string& in, const std::string& out) {
    osmium::io::Reader reader(in);
    osmium::io::Header header = reader.header();
    osmium::io::Writer writer(out, header, osmium::io::overwrite::allow);
    while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
    writer.close();
    reader.close();
}

void gln(const std::filesystem::path& dir) {
    int k = 0;
    for (int frames : {1, 2})
        for (int columns : {8, 16})
            for (bool proximity : {false, true}) {
                sam::nav::GlnArchitecture a;
                a.frames = frames;
                a.columns = columns;
                a.feature = 2;
                a.hidden = 2;
                a.blocks = proximity ? 2 : 1;
                a.behaviours = 3;
                a.node_kinds = 2;
                a.proximity = proximity;
                auto tensors = sam::nav::gln_layout(a);
                float v = 0.01f;
                for (auto& t : tensors) {
                    t.data.resize(t.numel());
                    for (auto& x : t.data) x = (v = -v * 1.1f);
                }
                const std::string file = sam::nav::gln_serialize({{"trained_by", "fuzz_seeds"}}, a, tensors);
                write(dir / ("gln" + std::to_string(k) + "_mended"), "\x01" + file);
                write(dir / ("gln" + std::to_string(k) + "_raw"), std::string(1, '\0') + file);
                ++k;
            }
}

void frames(const std::filesystem::path& dir) {
    int k = 0;
    for (int choice : {0, 3, 5}) {  // 1, 4 and 8 columns (frame_stream_fuzz's column table)
        const int columns = choice == 0 ? 1 : choice == 3 ? 4 : 8;
        std::string json, binary, mixed;
        for (int i = 0; i < 3; ++i) {
            sam::nav::Frame f;
            f.t = 0.1 * i;
            f.odom_distance = 0.25 * i;
            f.odom_yaw = -0.5 * i;
            for (int c = 0; c < columns; ++c) f.depth.push_back(c == 1 ? 0.0f : 0.5f + 0.125f * c);
            json += sam::nav::encode_frame_json(f);
            binary += sam::nav::encode_frame_binary(f);
            mixed += i % 2 ? sam::nav::encode_frame_binary(f) : sam::nav::encode_frame_json(f);
        }
        const std::string options{static_cast<char>(choice), static_cast<char>(7)};
        for (const auto* s : {&json, &binary, &mixed}) write(dir / ("frames" + std::to_string(k++)), options + *s);
    }
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv + 1, argv + argc);
    try {
        if (args.size() == 3 && args[0] == "pbf") pbf(args[1], args[2]);
        else if (args.size() == 2 && args[0] == "gln") gln(args[1]);
        else if (args.size() == 2 && args[0] == "frames") frames(args[1]);
        else {
            std::fprintf(stderr, "usage: fuzz_seeds pbf IN OUT.osm.pbf | gln DIR | frames DIR\n");
            return 2;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_seeds: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
