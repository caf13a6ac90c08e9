// sam-eval's manifest (lib/src/eval/report.cpp parse_manifest): any text gives entries or a
// FormatError; every entry has both paths, a line number inside the text, and at most the
// fields the format has.
#include <algorithm>

#include "fuzz_util.hpp"
#include "sam/error.hpp"
#include "sam/eval/report.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text = sam::fuzz::as_string(data, size);
    // Byte 0's low bit: with a base folder (paths resolved against it) or without.
    const std::string base = size > 0 && (data[0] & 1) ? "/base/dir" : "";
    std::vector<sam::eval::ManifestEntry> entries;
    try {
        entries = sam::eval::parse_manifest(text, "fuzz.csv", base);
    } catch (const sam::FormatError&) {
        return 0;
    }
    if (entries.empty()) sam::fuzz::fail("an empty manifest was accepted");
    const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n')) + 1;
    for (const auto& e : entries) {
        if (e.pred.empty() || e.gt.empty()) sam::fuzz::fail("an entry with an empty path");
        if (e.line < 1 || e.line > lines) sam::fuzz::fail("an entry's line number is outside the text");
    }
    return 0;
}
