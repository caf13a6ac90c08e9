// An editing session of one SAM over its map, as the browser editor (sam-annotate edit --serve)
// drives it: a document, edit operations given as JSON (each request one undo step, applied
// all or nothing), undo/redo, the live validator, the SAM drawn as sam-annotate draw draws it,
// and saving that refuses to overwrite a file changed on disk since it was loaded.
// docs/editor.md describes the operations and the HTTP API around them.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sam/error.hpp"
#include "sam/graph/sam.hpp"

namespace sam::edit {

// A request the session cannot apply (unknown operation, missing field, node that does not
// exist, ...): the document is unchanged. HTTP 400.
class EditError : public Error {
public:
    using Error::Error;
};

// Save refused because the output file changed on disk since it was loaded or last saved.
// HTTP 409.
class StaleFileError : public Error {
public:
    using Error::Error;
};

enum class SaveFormat { graphml, reference };

struct SessionOptions {
    std::string map_name;     // for messages and the page's title
    std::string output;       // the file save writes (never "-")
    SaveFormat format = SaveFormat::graphml;
    bool overwrite = false;   // the output may exist already at start (else EditError at start)
    bool start_is_output = false;  // the SAM started from is the output file (editing in place)
    std::size_t history = 500;  // undo steps kept
    double line_scale = 1.0;  // as sam-annotate draw --line-scale
};

// What the geometry says an edge src -> dst should be.
struct EdgeSuggestion {
    int behaviour = -1;     // -1: the behaviour set is not DECISION-like
    int slot = 0;
    double turn_deg = 0.0;  // signed turn against the heading used, CCW (left) positive
    // "slot-heading": a heading slot's go-forward direction at src; "arrival": the direction
    // of an edge into src; "none": nothing known at src (go-forward suggested).
    std::string basis = "none";
};

// The suggestion for src -> dst: of the travel directions known at src (its slots'
// go-forward headings, else the directions edges arrive in), the one that turns least towards
// dst; the turn gives the behaviour (behaviour_from_turn, threshold_deg). The slot is that
// heading's slot, else slot_towards.
EdgeSuggestion suggest_edge(const Sam& sam, NodeId src, NodeId dst, double threshold_deg = 30.0);

// The distance from a junction centre at which its arm changepoints usually sit in this SAM:
// the median of turn-edge lengths / sqrt(2) when the SAM has at least 3 turn edges, else
// 3.5% of the larger image side (2% on satellite maps), at least 6 px.
double usual_arm_distance(const Sam& sam);

class Session {
public:
    // map: the map image (8-bit BGR, not empty); start: the SAM to start from (its image size
    // must match the map's unless it records none). Throws EditError when the output exists
    // and options.overwrite is false, IoError when it cannot be read.
    Session(cv::Mat map, Sam start, SessionOptions options);

    const Sam& sam() const { return m_doc; }
    const SessionOptions& options() const { return m_opt; }
    // Increases with every change of the document (edit, undo, redo).
    std::uint64_t revision() const { return m_revision; }
    // Changed since loaded or last saved.
    bool dirty() const { return m_revision != m_saved_revision; }

    // The whole state for the page: map size and type, behaviours, nodes, edges, validator
    // issues, undo/redo counts, revision, dirty, written (the output holds the document as of
    // the last save, or is the SAM started from), output name, the usual arm distance.
    nlohmann::json state() const;

    // Applies {"ops": [op, ...], "rev": N (optional)} as one undo step and returns
    // {"created": [new node ids]}. With "rev" given and not the current revision the request
    // is refused (another tab changed the document): EditError. Ops (docs/editor.md):
    //   {"op":"add-node","kind":"changepoint"|"destination","x":X,"y":Y}
    //   {"op":"move","id":ID,"x":X,"y":Y}
    //   {"op":"delete-node","id":ID}
    //   {"op":"set-kind","id":ID,"kind":K}
    //   {"op":"add-edge","src":A,"dst":B,"behaviour":NAME|"suggest","slot":S?,"reverse":true}
    //   {"op":"delete-edge","src":A,"dst":B,"reverse":false}
    //   {"op":"set-behaviour","src":A,"dst":B,"behaviour":NAME,"reverse":true}
    //   {"op":"junction","x":X,"y":Y,"arms":[[X,Y],...],"distance":D?}
    //   {"op":"bidirectional"}
    nlohmann::json apply(const nlohmann::json& request);
    bool undo();
    bool redo();

    // The suggestion for src -> dst by node id (EditError for unknown ids).
    EdgeSuggestion suggest(const std::string& src, const std::string& dst) const;

    // The SAM drawn over a transparent map-sized canvas (sam_scene, no legend): the page lays
    // it over the map image.
    std::string overlay_svg() const;
    // The map as PNG.
    std::vector<unsigned char> map_png() const;

    // Writes the output atomically (GraphML, or reference JSON). Refuses with StaleFileError
    // when the file on disk is not what was loaded or last saved, unless force. Returns the
    // number of bytes written.
    std::size_t save(bool force = false);

private:
    void commit(Sam next);
    bool step(std::deque<Sam>& from, std::deque<Sam>& to);
    // The output's content now: nullopt when it does not exist.
    std::optional<std::string> disk_content() const;

    cv::Mat m_map;
    Sam m_doc;
    SessionOptions m_opt;
    std::deque<Sam> m_undo, m_redo;
    std::uint64_t m_revision = 0, m_saved_revision = 0;
    std::optional<std::string> m_disk;  // the output as loaded or last saved
    bool m_written = false;  // the output holds this session's document as of m_saved_revision
};

}  // namespace sam::edit
