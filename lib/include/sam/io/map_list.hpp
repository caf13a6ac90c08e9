// Annotated maps (an image and its SAM) as the trainers and benchmarks take them: a folder in
// the reference layout, or a manifest. One reader for the node and the edge trainer, so that a
// source means the same to both.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"

namespace sam::io {

struct MapEntry {
    std::string image;     // image path
    std::string graph;     // GraphML, or reference JSON (NAME_graph.json)
    std::string type;      // map type for a reference JSON import (empty: the caller's)
    double scale = 1.0;    // the map is resampled by this when loaded (another ground resolution)
};

// The maps `source` names:
//  - a folder: every NAME_graph.json with NAME.jpeg/.jpg/.png beside it (reference layout), and
//    every NAME.graphml with such an image beside it, sorted by path;
//  - a .json manifest: an array of {"image", "graph" (or "graphml"), "type"?, "scale"?}, or an
//    object with such an array in "maps";
//  - any other file, a CSV manifest: "image,graph" per line, or a header line naming the columns
//    (image, graph or graphml, and optionally scale and type; sam-synth's manifest.csv is one);
//    '#' starts a comment.
// Paths are relative to the manifest's folder. Throws IoError (unreadable, an empty folder) or
// FormatError (line or field at fault; a scale that is not a positive finite number).
std::vector<MapEntry> list_maps(const std::string& source);

// The fields of one line of a simple CSV (no quoting): split at commas, blanks trimmed; a
// trailing comma gives an empty last field.
std::vector<std::string> csv_fields(const std::string& line);

// The data lines of a CSV manifest, with their line numbers: '#' starts a comment, blank lines
// are skipped, fields as csv_fields.
struct CsvRow {
    long line = 0;
    std::vector<std::string> fields;
};
std::vector<CsvRow> csv_rows(const std::string& text);

// Where each of names sits in a header row (-1: absent).
std::vector<int> csv_columns(const std::vector<std::string>& header, const std::vector<std::string>& names);

// A path a manifest names, relative to the manifest's folder `base` (empty: the working folder).
std::string manifest_path(const std::string& base, const std::string& path);

// Pixel positions under a resampling by f (cv::resize maps pixel centres, so these two are
// exact inverses).
cv::Point2d to_scaled(cv::Point2d p, double f);
cv::Point2d from_scaled(cv::Point2d p, double f);

// The image resampled by f: lround(size * f), area averaging when shrinking, bilinear when
// growing. f = 1 returns the image itself.
cv::Mat resample(const cv::Mat& image, double f);

// Moves every node by to_scaled(., f) and records the new image size.
void scale_positions(Sam& sam, double f, cv::Size image_size);

struct AnnotatedMap {
    std::string name;    // the image's file stem
    std::string source;  // the graph file
    cv::Mat image;       // 8-bit BGR, resampled by the entry's scale
    Sam sam;             // in the resampled image's pixels
};

// Reads an entry's image and SAM and applies its scale. `type` is the map type for a reference
// JSON import when the entry names none.
AnnotatedMap load_map(const MapEntry& entry, const std::string& type = {});

}  // namespace sam::io
