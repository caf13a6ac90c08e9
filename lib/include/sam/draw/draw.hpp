// Pictures of SAMs over their maps (sam-annotate draw, sam-read --draw): nodes styled by kind,
// edges as arrows coloured by behaviour, and diff pictures of a prediction against the ground
// truth. Sizes scale with the picture, so a 1000 px map and a 400 px map both read well.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "sam/draw/scene.hpp"
#include "sam/eval/evaluate.hpp"
#include "sam/graph/sam.hpp"

namespace sam::draw {

enum class Format { png, svg };

// Format of an output path by extension (.png / .svg, any case); "-" is PNG. Throws
// sam::UsageError for other extensions.
Format format_for(const std::string& path);

struct DrawOptions {
    double scale = 1.0;       // output size = map size x scale, in (0, 16]
    double line_scale = 1.0;  // multiplies stroke widths and marker sizes, in (0, 10]
    double fade = 0.45;       // how far the map is washed towards white under the overlay, [0, 1]
    bool legend = true;       // over the map where it hides least; in a margin beside a small map
    bool labels = false;      // node ids beside the nodes, placed so that they do not collide
    std::string title;        // first legend line, e.g. the SAM's file name
    // Throws sam::UsageError naming the option that is out of range.
    void check() const;
};

// The colour of behaviour b of a set: names with "left" blue, "forward"/"straight" bluish
// green, "right" vermillion (Okabe-Ito, readable with the common colour-vision deficiencies);
// other behaviours take the remaining Okabe-Ito colours in order.
Color behaviour_color(const BehaviourSet& set, int b);

// The SAM over the map (8-bit BGR). The scene is map size x scale.
Scene sam_scene(const cv::Mat& map, const Sam& sam, const DrawOptions& options = {});

// Short tags of a behaviour set, as the diff's wrong-behaviour labels and the editor's keys use
// them: the first letter of each name's last word, upper case ("turn-left" -> "L"), or the
// behaviours' numbers from 1 when two would share a letter (the editor's 0 key fits the view).
std::vector<std::string> behaviour_tags(const BehaviourSet& set);

// pred against gt over the map, from evaluation = eval::evaluate(pred, gt, ...): matched,
// missed and spurious nodes and edges and wrong behaviours in distinct styles, with counts
// and precision/recall in the legend. Missed items are drawn at their annotated positions,
// the rest at their predicted ones.
Scene diff_scene(const cv::Mat& map, const Sam& pred, const Sam& gt, const eval::MapEvaluation& evaluation,
                 const DrawOptions& options = {});

// The diff's legend title, saying which file is which: "prediction: PRED  truth: GT" with the
// file names, or, when the names are the same, with as many parent folders as tell them apart
// ("prediction: a/x.graphml  truth: b/x.graphml"); "-" is "<stdin>".
std::string diff_title(const std::string& pred_path, const std::string& gt_path);

// Renders the scene and writes it atomically (temporary file + rename; "-" = stdout), as PNG
// through OpenCV or as SVG. On failure nothing is left behind.
void write_scene(const Scene& scene, const std::string& path, Format format, bool overwrite = true);
// The encoded bytes of the scene.
std::string encode_scene(const Scene& scene, Format format);

// One call each for the tools: draw and write, format by the path's extension.
void draw_sam(const cv::Mat& map, const Sam& sam, const std::string& path, const DrawOptions& options = {},
              bool overwrite = true);
void draw_diff(const cv::Mat& map, const Sam& pred, const Sam& gt, const eval::MapEvaluation& evaluation,
               const std::string& path, const DrawOptions& options = {}, bool overwrite = true);

}  // namespace sam::draw
