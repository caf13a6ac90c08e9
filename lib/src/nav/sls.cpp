#include "sam/nav/sls.hpp"

#include <algorithm>
#include <cmath>

#include "sam/error.hpp"

namespace sam::nav {

namespace {
const void* key(EdgeId e) { return e.get_property(); }
double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

Gln::Scores GlnScorer::score(const std::vector<Frame>& recent, const Crop& crop) {
    m_gln.score(stack_frames(recent, m_gln.frames(), m_gln.columns()), crop, m_scores);
    return m_scores;
}

Navigator::Navigator(const Sam& sam, EdgeScorer& scorer, NavigatorOptions options)
    : m_sam(sam), m_scorer(scorer), m_options(options) {
    if (sam.num_edges() == 0) throw Error("the SAM has no edges: nothing to navigate on");
    if (!(m_options.edge_smoothing > 0 && m_options.edge_smoothing <= 1) ||
        !(m_options.near_smoothing > 0 && m_options.near_smoothing <= 1))
        throw std::invalid_argument("navigator smoothing weights must lie in (0, 1]");
    if (!(m_options.stay_probability >= 0 && m_options.stay_probability <= 1) ||
        !(m_options.transition_floor >= 0 && m_options.transition_floor <= 1))
        throw std::invalid_argument("navigator stay probability and transition floor must lie in [0, 1]");
}

bool Navigator::build_plan(EdgeId from, std::size_t first_goal, std::string* why) {
    std::vector<EdgeId> plan{from};
    std::vector<std::size_t> goal_at;
    for (std::size_t g = first_goal; g < m_goals.size(); ++g) {
        auto leg = plan_from_edge(m_sam, plan.back(), m_goals[g], m_options.plan);
        if (!leg) {
            if (why)
                *why = "no route from edge " + m_sam.edge(plan.back()).id + " to node " + m_sam.node(m_goals[g]).id;
            return false;
        }
        // A leg starts with the edge the previous one ended on.
        if (goal_at.empty()) goal_at.push_back(g);
        for (std::size_t i = 1; i < leg->edges.size(); ++i) {
            plan.push_back(leg->edges[i]);
            goal_at.push_back(g);
        }
        if (leg->edges.size() == 1 && !goal_at.empty()) goal_at.back() = g;
    }
    goal_at.resize(plan.size(), m_goals.empty() ? 0 : m_goals.size() - 1);
    m_plan = std::move(plan);
    m_goal_at = std::move(goal_at);
    m_index = 0;
    m_fired = false;
    m_halt_from.reset();
    m_stall.clear();
    return true;
}

void Navigator::start(EdgeId start, std::vector<NodeId> goals) {
    if (goals.empty()) throw Error("no goal to navigate to");
    m_goals = std::move(goals);
    std::string why;
    if (!build_plan(start, 0, &why)) throw Error(why);
    m_pose = start;
    m_belief.clear();
    m_belief[key(start)] = {start, 1.0};
    m_near = 0.0;
    m_recent.clear();
    m_doubtful = 0;
    m_finished = false;
    m_issued_index = static_cast<std::size_t>(-1);
    m_px_passed = 0.0;
    m_last_t = -1e300;
}

Command Navigator::command_for(std::size_t index) const {
    if (m_finished || index >= m_plan.size()) return Command::stop();
    return Command::of(m_sam.edge(m_plan[index]).behaviour);
}

NavStatus Navigator::step(const Frame& frame) {
    NavStatus st;
    st.t = frame.t;
    if (m_plan.empty()) throw Error("the navigator has not been started");
    if (m_finished) {
        st.command = Command::stop();
        st.edge = m_pose;
        st.arrived = true;
        return st;
    }
    if (!m_recent.empty() && frame.t - m_last_t > m_options.frame_timeout) {
        // Stale history would describe another place: start the frame stack afresh.
        st.note = "gap of " + std::to_string(frame.t - m_last_t) + " s between frames: history reset";
        m_recent.clear();
    }
    m_last_t = frame.t;
    m_recent.push_back(frame);
    while (m_recent.size() > static_cast<std::size_t>(std::max(1, m_scorer.frames()))) m_recent.pop_front();

    // Edge-pose predictor: smoothed probabilities over the crop around the last estimate.
    const Crop crop = make_crop(m_sam, m_pose, m_options.crop);
    const std::vector<Frame> recent(m_recent.begin(), m_recent.end());
    const auto scores = m_scorer.score(recent, crop);
    const std::size_t n = crop.num_edges();
    std::vector<double> p(n);
    const double top = *std::max_element(scores.edge_logits.begin(), scores.edge_logits.end());
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += (p[i] = std::exp(static_cast<double>(scores.edge_logits[i]) - top));
    // A Bayes filter over edge poses: the robot stays on its edge or moves on to one that may
    // follow it (a small floor lets a wrong belief recover), then the GLN's probabilities weigh
    // the prediction. It keeps the pose from jumping along the route on one confusing frame.
    std::map<const void*, double> prior;
    for (std::size_t i = 0; i < n; ++i) prior[key(crop.edges[i])] = m_options.transition_floor / static_cast<double>(n);
    for (const auto& [k, entry] : m_belief) {
        const auto& [e, mass] = entry;
        if (auto it = prior.find(k); it != prior.end()) it->second += m_options.stay_probability * mass;
        std::vector<EdgeId> next;
        for (auto out : boost::make_iterator_range(boost::out_edges(m_sam.target(e), m_sam.graph())))
            if (can_follow(m_sam, e, out)) next.push_back(out);
        for (auto out : next)
            if (auto it = prior.find(key(out)); it != prior.end())
                it->second += (1 - m_options.stay_probability) * mass / static_cast<double>(next.size());
    }
    const double w = m_options.edge_smoothing;
    std::map<const void*, std::pair<EdgeId, double>> belief;
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double b = prior[key(crop.edges[i])] * std::pow(p[i] / sum, w);
        belief[key(crop.edges[i])] = {crop.edges[i], b};
        total += b;
    }
    std::size_t best = 0;
    for (std::size_t i = 0; i < n; ++i) {
        auto& b = belief[key(crop.edges[i])].second;
        b = total > 0 ? b / total : 1.0 / static_cast<double>(n);
        if (b > belief[key(crop.edges[best])].second) best = i;
    }
    m_belief = std::move(belief);
    const double current = m_belief.count(key(m_pose)) ? m_belief[key(m_pose)].second : 0.0;
    const EdgeId previous_pose = m_pose;
    if (!(crop.edges[best] == m_pose) && m_belief[key(crop.edges[best])].second > current + m_options.switch_margin)
        m_pose = crop.edges[best];
    st.edge = m_pose;
    st.confidence = m_belief[key(m_pose)].second;

    // Changepoint detector: smoothed proximity of the edge pose's end.
    const int pose_index = crop.index_of(m_pose);
    double pn = 0.0;
    if (m_scorer.has_proximity() && pose_index >= 0 && !scores.near_logits.empty())
        pn = sigmoid(scores.near_logits[static_cast<std::size_t>(pose_index)]);
    m_near = m_pose == previous_pose ? (1 - m_options.near_smoothing) * m_near + m_options.near_smoothing * pn : pn;
    st.near = m_near;

    // GLN-Heu halts at a changepoint goal once the pose has moved on past it.
    {
        const NodeId goal = m_sam.target(m_plan.back());
        if (m_options.switching == Switching::heuristic && m_index + 1 == m_plan.size() &&
            m_sam.node(goal).kind != NodeKind::destination && m_sam.source(m_pose) == goal) {
            m_finished = true;
            st.arrived = true;
            st.command = Command::stop();
            st.plan_index = m_index;
            return st;
        }
    }
    // Where the pose stands on the plan; off the plan, replan from it.
    std::size_t j = m_plan.size();
    for (std::size_t i = m_index > 0 ? m_index - 1 : 0; i < m_plan.size(); ++i)
        if (m_plan[i] == m_pose) {
            j = i;
            break;
        }
    if (j == m_plan.size()) {
        const std::size_t goal = m_goal_at[std::min(m_index, m_goal_at.size() - 1)];
        std::string why;
        const EdgeId estimate = m_pose;
        if (!build_plan(m_pose, goal, &why)) {
            // An edge pose with no route to the goal is more likely a localisation slip than the
            // truth: keep the plan and its command for a while; stop when it persists.
            ++m_unroutable;
            if (m_unroutable >= m_options.lost_frames) {
                st.command = Command::stop();
                st.note += (st.note.empty() ? "" : "; ") + ("replan failed: " + why);  // keep a gap's note
                return st;
            }
            m_pose = previous_pose;
            st.edge = m_pose;
            st.confidence = m_belief.count(key(m_pose)) ? m_belief[key(m_pose)].second : 0.0;
            const int kept = crop.index_of(m_pose);
            m_near = kept >= 0 && !scores.near_logits.empty() ? sigmoid(scores.near_logits[static_cast<std::size_t>(kept)]) : 0.0;
            st.near = m_near;
            st.note += (st.note.empty() ? "" : "; ") + ("estimate " + m_sam.edge(estimate).id +
                                                        " has no route to the goal: plan kept");
            j = m_index;
        } else {
            m_unroutable = 0;
            st.replanned = true;
            m_near = pn;
            j = 0;  // the new plan starts on the pose
        }
    } else {
        m_unroutable = 0;
    }
    if (j != m_plan.size() && j > m_index) {
        for (std::size_t i = m_index; i < j; ++i) m_px_passed += edge_length(m_sam, m_plan[i]);
        m_index = j;  // the pose moved on along the plan (GLN-Heu's switch; a late one for SLS)
        m_fired = false;
    }

    const std::size_t last = m_plan.size() - 1;
    if (m_index != m_issued_index) {
        m_issued_index = m_index;
        m_issued_yaw = frame.odom_yaw;
        m_issued_distance = frame.odom_distance;
    }
    const int b = m_sam.edge(m_plan[m_index]).behaviour;
    const bool turn = m_sam.behaviours().contains(b) && m_sam.behaviours().mirrored(b) != b;
    const bool held = turn && std::abs(frame.odom_yaw - m_issued_yaw) < m_options.turn_hold_yaw &&
                      frame.odom_distance - m_issued_distance < m_options.turn_hold_distance;
    if (m_options.switching == Switching::proximity && m_scorer.has_proximity() && m_index < last && !held &&
        m_pose == m_plan[m_index] && m_near >= m_options.near_threshold) {
        m_px_passed += edge_length(m_sam, m_plan[m_index]);
        ++m_index;
        m_fired = true;
        st.changepoint = true;
        // The next command is issued with this frame: its turn hold counts from here.
        m_issued_index = m_index;
        m_issued_yaw = frame.odom_yaw;
        m_issued_distance = frame.odom_distance;
    }

    // Arrival at the final goal.
    const NodeId goal = m_sam.target(m_plan[last]);
    if (m_index == last) {
        if (m_sam.node(goal).kind == NodeKind::destination) {
            if (!m_halt_from) {
                m_halt_from = frame.odom_distance;
                // How far along the last edge to halt: its pixel length at the map's scale as the
                // drive so far measured it (odometry per pixel of edges passed); the preset
                // distance while nothing has been passed yet. A room's destination edge is short,
                // a dead end's corridor edge long.
                m_halt_after = m_options.destination_halt;
                // The detector fired detector_lead metres before the changepoint: add them.
                if (m_px_passed > 0 && frame.odom_distance > 0)
                    m_halt_after = std::clamp(edge_length(m_sam, m_plan[last]) * frame.odom_distance / m_px_passed +
                                                  (st.changepoint ? m_options.detector_lead : 0.0),
                                              0.5 * m_options.destination_halt, 50.0);
            }
            m_stall.push_back(frame.odom_distance);
            if (m_stall.size() > 10) m_stall.pop_front();
            const double driven = frame.odom_distance - *m_halt_from;
            // Stalled (the controller stopped before a wall) after some way along the edge: there.
            const bool stalled = m_stall.size() == 10 && m_stall.back() - m_stall.front() < 0.05 &&
                                 driven >= 0.5 * m_options.destination_halt;
            if (driven >= m_halt_after || stalled) m_finished = true;
        } else if (m_options.switching == Switching::proximity && m_scorer.has_proximity()) {
            if (m_pose == m_plan[last] && m_near >= m_options.near_threshold) m_finished = true;
        }
    }
    if (m_finished) {
        st.arrived = true;
        st.command = Command::stop();
        st.plan_index = m_index;
        return st;
    }

    // Lost: a doubtful pose for too long stops the robot until the estimate firms up again.
    m_doubtful = st.confidence < m_options.lost_confidence ? m_doubtful + 1 : 0;
    st.lost = m_doubtful >= m_options.lost_frames;
    st.plan_index = m_index;
    st.command = st.lost ? Command::stop() : command_for(m_index);
    return st;
}

}  // namespace sam::nav
