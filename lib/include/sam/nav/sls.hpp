// The SAM Localisation System and the navigator it drives (SYSTEM.md section 5): edge scores
// from a GLN over a crop of the SAM around the last edge pose, an edge-pose predictor that
// smooths them over time, a changepoint detector that smooths and thresholds the GLN's
// proximity score, and the planner's route, turned into one behaviour command per frame.
//
// Closed loop only: every crop is centred on the navigator's own previous estimate, never on
// the truth.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sam/graph/sam.hpp"
#include "sam/nav/crop.hpp"
#include "sam/nav/frame.hpp"
#include "sam/nav/gln.hpp"
#include "sam/nav/planner.hpp"

namespace sam::nav {

// What scores the crop's edges: the GLN, or a stand-in in tests and in the simulator's oracle.
class EdgeScorer {
public:
    virtual ~EdgeScorer() = default;
    virtual int frames() const = 0;   // frames of history it reads
    virtual int columns() const = 0;  // depth columns per frame
    virtual bool has_proximity() const = 0;
    // Edge logits (softmax over the crop) and, with a proximity head, near-the-end logits.
    virtual Gln::Scores score(const std::vector<Frame>& recent, const Crop& crop) = 0;
};

// The GLN as an EdgeScorer.
class GlnScorer : public EdgeScorer {
public:
    explicit GlnScorer(Gln gln) : m_gln(std::move(gln)) {}
    int frames() const override { return m_gln.frames(); }
    int columns() const override { return m_gln.columns(); }
    bool has_proximity() const override { return m_gln.has_proximity(); }
    Gln::Scores score(const std::vector<Frame>& recent, const Crop& crop) override;
    const Gln& gln() const { return m_gln; }

private:
    Gln m_gln;
    Gln::Scores m_scores;
};

enum class Switching {
    proximity,  // SLS: the changepoint detector fires near the end of the current edge
    heuristic,  // GLN-Heu (GraphNav): switch when the most likely edge moves on to the next one
};

struct NavigatorOptions {
    Switching switching = Switching::proximity;
    CropOptions crop;
    PlanOptions plan;
    // Edge-pose predictor: a Bayes filter. Per frame the robot stays on its edge with this
    // probability or moves on to an edge that may follow it; transition_floor (spread over the
    // crop) lets a wrong estimate recover; the GLN's probabilities enter to the power
    // edge_smoothing (1 = full weight; smaller trusts one frame less).
    double stay_probability = 0.9;
    double transition_floor = 0.05;
    double edge_smoothing = 1.0;
    double near_smoothing = 0.6;      // weight of the new frame's proximity probability
    double near_threshold = 0.5;      // smoothed proximity that fires the changepoint detector
    double switch_margin = 0.1;       // a new edge pose must beat the current one by this much
    double lost_confidence = 0.15;    // below this smoothed probability the pose is doubtful...
    int lost_frames = 15;             // ...and after this many doubtful frames in a row, stop
    // Halting at a destination: after the last edge's pixel length at the scale measured so far
    // (odometry per pixel of the edges passed), or this preset before any edge was passed, or
    // when the robot has stalled (stopped before a wall) for 2 s after half the preset.
    double destination_halt = 2.0;
    double detector_lead = 1.5;       // m before a changepoint that the detector fires (the GLN's near distance)
    double frame_timeout = 1.0;       // s: a larger gap between frames stops the robot
    // A turn command is held until the robot has turned this far (odometry yaw) or driven this
    // far since it was issued: inside a junction the next changepoint is often nearer than the
    // detector's range, and switching at once would cancel a turn not yet begun.
    double turn_hold_yaw = 0.87;      // rad (50 degrees)
    double turn_hold_distance = 4.0;  // m
};

// One frame's result, for the runtime's status line.
struct NavStatus {
    double t = 0.0;
    Command command;
    std::optional<EdgeId> edge;       // the edge pose
    double confidence = 0.0;          // smoothed probability of the edge pose
    double near = 0.0;                // smoothed proximity of the edge pose's end
    bool changepoint = false;         // the detector fired: the next behaviour is commanded
    bool replanned = false;
    bool arrived = false;             // halted at the final goal
    bool lost = false;                // stopped: localisation confidence lost
    std::size_t plan_index = 0;       // index into plan() of the edge whose behaviour is commanded
    std::string note;                 // what happened, when anything did
};

class Navigator {
public:
    // sam and scorer must outlive the navigator. Throws sam::Error when the SAM has no edge.
    Navigator(const Sam& sam, EdgeScorer& scorer, NavigatorOptions options = {});

    // Starts on edge pose `start` towards the goals in turn (waypoints, then the final goal).
    // Throws sam::Error when there is no route.
    void start(EdgeId start, std::vector<NodeId> goals);

    // Processes one frame. Frames must come in time order (the runtime drops others).
    NavStatus step(const Frame& frame);

    const std::vector<EdgeId>& plan() const { return m_plan; }
    bool finished() const { return m_finished; }
    const NavigatorOptions& options() const { return m_options; }

private:
    bool build_plan(EdgeId from, std::size_t first_goal, std::string* why);
    Command command_for(std::size_t index) const;

    const Sam& m_sam;
    EdgeScorer& m_scorer;
    NavigatorOptions m_options;
    std::vector<NodeId> m_goals;
    std::vector<EdgeId> m_plan;
    std::vector<std::size_t> m_goal_at;   // per plan edge: index of the goal its leg leads to
    std::size_t m_index = 0;              // plan edge whose behaviour is commanded
    EdgeId m_pose{};                      // edge pose (belief)
    std::map<const void*, std::pair<EdgeId, double>> m_belief;  // filtered edge probabilities, by edge
    double m_near = 0.0;
    bool m_fired = false;                 // the detector fired for plan edge m_index - 1
    std::deque<Frame> m_recent;
    int m_doubtful = 0;
    int m_unroutable = 0;                 // frames in a row whose pose estimate had no route
    std::optional<double> m_halt_from;    // odometry when the last edge's command was issued
    double m_halt_after = 0.0;            // metres to drive on the last edge
    double m_px_passed = 0.0;             // pixel length of the plan edges passed (map scale)
    std::deque<double> m_stall;           // recent odometry on the last edge
    std::size_t m_issued_index = static_cast<std::size_t>(-1);  // plan index of the last command issued
    double m_issued_yaw = 0.0, m_issued_distance = 0.0;        // odometry when it was issued
    bool m_finished = false;
    double m_last_t = -1e300;
};

}  // namespace sam::nav
