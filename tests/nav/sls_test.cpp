// The SLS navigator (nav::Navigator) driven by a scripted EdgeScorer on a hand-built T junction:
// commands follow the plan, the changepoint detector switches behaviours, turns are held by
// odometry, GLN-Heu switching, replanning, arrival, lost confidence, frame gaps and errors.
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "junction.hpp"

#include "sam/error.hpp"
#include "sam/nav/planner.hpp"
#include "sam/nav/sls.hpp"

namespace {

using sam::EdgeId;
using sam::NodeKind;
using sam::Sam;
namespace nav = sam::nav;

using sam::test::L;
using sam::test::F;
using sam::test::R;

using sam::test::Junction;

// A scripted scorer: a high logit on the edge chosen for the next frame (none: all equal) and
// the chosen proximity logit on every edge. Records what the navigator gave it.
class ScriptedScorer : public nav::EdgeScorer {
public:
    explicit ScriptedScorer(bool proximity = true) : m_proximity(proximity) {}
    int frames() const override { return 4; }
    int columns() const override { return 8; }
    bool has_proximity() const override { return m_proximity; }
    nav::Gln::Scores score(const std::vector<nav::Frame>& recent, const nav::Crop& crop) override {
        last_history = recent.size();
        ++calls;
        nav::Gln::Scores s;
        s.edge_logits.assign(crop.num_edges(), 0.0f);
        if (edge) {
            const int i = crop.index_of(*edge);
            if (i >= 0) s.edge_logits[static_cast<std::size_t>(i)] = 8.0f;
        }
        if (m_proximity) s.near_logits.assign(crop.num_edges(), near);
        return s;
    }

    std::optional<EdgeId> edge;  // where the "robot" is
    float near = -6.0f;          // proximity logit (sigmoid(-6) = 0.0025, sigmoid(6) = 0.9975)
    std::size_t last_history = 0;
    int calls = 0;

private:
    bool m_proximity;
};

// Feeds frames at 5 Hz with the given odometry.
struct Drive {
    nav::Navigator& navigator;
    double t = 0.0;
    double yaw = 0.0, distance = 0.0;
    nav::NavStatus step() {
        nav::Frame f;
        f.t = t;
        f.depth.assign(8, 2.0f);
        f.odom_distance = distance;
        f.odom_yaw = yaw;
        t += 0.2;
        return navigator.step(f);
    }
};

std::string name(const Sam& sam, const nav::Command& c) {
    return c.kind == nav::Command::Kind::stop ? "stop" : sam.behaviours().name(c.behaviour);
}

std::string plan_text(const Sam& sam, const std::vector<EdgeId>& plan) {
    std::string s;
    for (auto e : plan) s += (s.empty() ? "" : " ") + sam.edge(e).id;
    return s;
}

TEST(SlsNavigator, CommandsFollowThePlanAndTheDetectorSwitches) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);
    navigator.start(j.e("W", "w"), {j.n["S"]});
    ASSERT_EQ(plan_text(j.sam, navigator.plan()), "Ww ws sS");
    Drive d{navigator};

    // Far from the changepoint: go-forward on the first edge.
    scorer.edge = j.e("W", "w");
    for (int i = 0; i < 3; ++i) {
        const auto st = d.step();
        EXPECT_EQ(name(j.sam, st.command), "go-forward");
        EXPECT_FALSE(st.changepoint);
        EXPECT_EQ(st.plan_index, 0u);
        ASSERT_TRUE(st.edge);
        EXPECT_TRUE(*st.edge == j.e("W", "w"));
        EXPECT_GT(st.confidence, 0.9);
        EXPECT_LT(st.near, 0.5);
    }
    // Near fires: the next behaviour (turn-right) at once.
    scorer.near = 6.0f;
    auto st = d.step();
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
    EXPECT_EQ(st.plan_index, 1u);

    // The pose moves onto the turn edge; near stays high, but the turn is held until odometry
    // yaw has changed by turn_hold_yaw (0.87 rad) since it was issued (at yaw 0).
    scorer.edge = j.e("w", "s");
    d.yaw = 0.3;
    st = d.step();
    EXPECT_TRUE(*st.edge == j.e("w", "s"));
    EXPECT_FALSE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
    d.yaw = 0.8;
    st = d.step();
    EXPECT_FALSE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
    d.yaw = 0.9;  // 0.9 rad since the turn was issued
    const double issued_distance = d.distance;
    st = d.step();
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    EXPECT_EQ(st.plan_index, 2u);

    // Last edge into a destination: halt once destination_halt (2 m) has been driven.
    scorer.edge = j.e("s", "S");
    d.distance = issued_distance + 1.0;
    st = d.step();
    EXPECT_FALSE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    d.distance = issued_distance + 2.0;
    st = d.step();
    EXPECT_TRUE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "stop");
    EXPECT_TRUE(navigator.finished());
    st = d.step();
    EXPECT_TRUE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "stop");
}

TEST(SlsNavigator, ProximityIsSmoothedBeforeTheThreshold) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);  // near_smoothing 0.6, near_threshold 0.5
    navigator.start(j.e("W", "w"), {j.n["S"]});
    Drive d{navigator};
    scorer.edge = j.e("W", "w");
    scorer.near = static_cast<float>(std::log(0.7 / 0.3));  // p = 0.7
    auto st = d.step();                                       // 0.6 * 0.7 = 0.42
    EXPECT_NEAR(st.near, 0.42, 1e-6);
    EXPECT_FALSE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    st = d.step();  // 0.4 * 0.42 + 0.6 * 0.7 = 0.588
    EXPECT_NEAR(st.near, 0.588, 1e-6);
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
}

TEST(SlsNavigator, TurnHeldUntilDrivenDistance) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);
    navigator.start(j.e("W", "w"), {j.n["S"]});
    Drive d{navigator};
    scorer.edge = j.e("W", "w");
    scorer.near = 6.0f;
    d.distance = 10.0;
    auto st = d.step();
    ASSERT_TRUE(st.changepoint);
    ASSERT_EQ(name(j.sam, st.command), "turn-right");
    // No yaw change (a turn the controller has not begun): held while under 4 m driven.
    scorer.edge = j.e("w", "s");
    for (double driven : {1.0, 2.0, 3.9}) {
        d.distance = 10.0 + driven;
        st = d.step();
        EXPECT_FALSE(st.changepoint) << driven;
        EXPECT_EQ(name(j.sam, st.command), "turn-right") << driven;
    }
    d.distance = 14.0;
    st = d.step();
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
}

TEST(SlsNavigator, GoForwardIsNotHeld) {
    // Only turns are held: a go-forward edge switches as soon as near fires.
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);
    navigator.start(j.e("E", "e"), {j.n["W"]});
    ASSERT_EQ(plan_text(j.sam, navigator.plan()), "Ee ew wW");
    Drive d{navigator};
    scorer.edge = j.e("E", "e");
    scorer.near = 6.0f;
    auto st = d.step();
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(st.plan_index, 1u);
    scorer.edge = j.e("e", "w");  // on the next edge, still near its end: switches again at once
    st = d.step();
    EXPECT_TRUE(st.changepoint);
    EXPECT_EQ(st.plan_index, 2u);
}

TEST(SlsNavigator, HeuristicSwitchesOnlyWhenTheBestEdgeMovesOn) {
    Junction j;
    ScriptedScorer scorer;
    nav::NavigatorOptions o;
    o.switching = nav::Switching::heuristic;
    nav::Navigator navigator(j.sam, scorer, o);
    navigator.start(j.e("W", "w"), {j.n["S"]});
    Drive d{navigator};
    // A firing proximity head does not switch GLN-Heu.
    scorer.edge = j.e("W", "w");
    scorer.near = 6.0f;
    for (int i = 0; i < 5; ++i) {
        const auto st = d.step();
        EXPECT_FALSE(st.changepoint);
        EXPECT_EQ(st.plan_index, 0u);
        EXPECT_EQ(name(j.sam, st.command), "go-forward");
    }
    // The best edge moves on to the next plan edge: its behaviour.
    scorer.edge = j.e("w", "s");
    auto st = d.step();
    EXPECT_TRUE(*st.edge == j.e("w", "s"));
    EXPECT_EQ(st.plan_index, 1u);
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
    EXPECT_FALSE(st.replanned);
    scorer.edge = j.e("s", "S");
    st = d.step();
    EXPECT_EQ(st.plan_index, 2u);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    // Destination goal: halts after destination_halt metres.
    d.distance += 2.0;
    st = d.step();
    EXPECT_TRUE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "stop");
}

TEST(SlsNavigator, HeuristicHaltsPastAChangepointGoal) {
    Junction j;
    ScriptedScorer scorer;
    nav::NavigatorOptions o;
    o.switching = nav::Switching::heuristic;
    nav::Navigator navigator(j.sam, scorer, o);
    navigator.start(j.e("W", "w"), {j.n["s"]});
    ASSERT_EQ(plan_text(j.sam, navigator.plan()), "Ww ws");
    Drive d{navigator};
    scorer.edge = j.e("W", "w");
    EXPECT_EQ(name(j.sam, d.step().command), "go-forward");
    scorer.edge = j.e("w", "s");
    auto st = d.step();
    EXPECT_EQ(name(j.sam, st.command), "turn-right");
    EXPECT_FALSE(st.arrived);
    scorer.edge = j.e("s", "S");  // the pose has moved on past s
    st = d.step();
    EXPECT_TRUE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "stop");
    EXPECT_TRUE(navigator.finished());
}

TEST(SlsNavigator, LeavingThePlanReplans) {
    Junction j;
    ScriptedScorer scorer;
    nav::NavigatorOptions o;
    o.plan.through_destinations = true;  // from w heading west the way back is through room W
    nav::Navigator navigator(j.sam, scorer, o);
    navigator.start(j.e("E", "e"), {j.n["S"]});
    ASSERT_EQ(plan_text(j.sam, navigator.plan()), "Ee es sS");
    Drive d{navigator};
    scorer.edge = j.e("E", "e");
    scorer.near = 6.0f;
    auto st = d.step();
    ASSERT_EQ(name(j.sam, st.command), "turn-left");
    // The robot went straight on instead of turning.
    scorer.near = -6.0f;
    scorer.edge = j.e("e", "w");
    st = d.step();
    EXPECT_TRUE(st.replanned);
    EXPECT_TRUE(*st.edge == j.e("e", "w"));
    EXPECT_EQ(plan_text(j.sam, navigator.plan()), "ew wW Ww ws sS");
    EXPECT_EQ(st.plan_index, 0u);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    EXPECT_EQ(nav::check_plan(j.sam, nav::Plan{navigator.plan(), 0.0}), "");
    // On the new plan: no further replan.
    st = d.step();
    EXPECT_FALSE(st.replanned);
}

TEST(SlsNavigator, FailedReplanStops) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);  // routes never pass through a room
    navigator.start(j.e("E", "e"), {j.n["S"]});
    Drive d{navigator};
    scorer.edge = j.e("E", "e");
    scorer.near = 6.0f;
    d.step();
    scorer.near = -6.0f;
    scorer.edge = j.e("e", "w");  // heading west at w the only way on is into room W
    // A slip at first: the plan and its command are kept...
    const int frames = nav::NavigatorOptions{}.lost_frames;
    for (int i = 1; i < frames; ++i) {
        const auto st = d.step();
        EXPECT_NE(name(j.sam, st.command), "stop") << i;
        EXPECT_FALSE(st.replanned);
        EXPECT_NE(st.note.find("no route to the goal"), std::string::npos) << st.note;
    }
    // ...until it persists: then the robot stops.
    for (int i = 0; i < 3; ++i) {
        const auto st = d.step();
        EXPECT_EQ(name(j.sam, st.command), "stop");
        EXPECT_FALSE(st.replanned);
        EXPECT_NE(st.note.find("replan failed"), std::string::npos) << st.note;
    }
    // A frame gap at the same time: both are said.
    d.t += 5.0;
    const auto st = d.step();
    EXPECT_NE(st.note.find("history reset"), std::string::npos) << st.note;
    EXPECT_NE(st.note.find("replan failed"), std::string::npos) << st.note;
}

TEST(SlsNavigator, DestinationHaltDistance) {
    Junction j;
    ScriptedScorer scorer;
    nav::NavigatorOptions o;
    o.destination_halt = 2.0;
    nav::Navigator navigator(j.sam, scorer, o);
    navigator.start(j.e("s", "S"), {j.n["S"]});  // already on the last edge
    Drive d{navigator};
    scorer.edge = j.e("s", "S");
    d.distance = 5.0;
    for (double driven : {0.0, 1.0, 1.99}) {
        d.distance = 5.0 + driven;
        const auto st = d.step();
        EXPECT_FALSE(st.arrived) << driven;
        EXPECT_EQ(name(j.sam, st.command), "go-forward") << driven;
    }
    d.distance = 7.0;
    const auto st = d.step();
    EXPECT_TRUE(st.arrived);
    EXPECT_EQ(name(j.sam, st.command), "stop");
    EXPECT_TRUE(navigator.finished());
}

TEST(SlsNavigator, PersistentlyLowConfidenceIsLost) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);  // lost_confidence 0.15, lost_frames 15
    const auto& o = navigator.options();
    navigator.start(j.e("W", "w"), {j.n["S"]});
    Drive d{navigator};
    scorer.edge.reset();  // every edge alike: the belief spreads over the 12 edges
    int doubtful = 0;
    bool was_lost = false;
    for (int i = 0; i < 30; ++i) {
        const auto st = d.step();
        doubtful = st.confidence < o.lost_confidence ? doubtful + 1 : 0;
        EXPECT_EQ(st.lost, doubtful >= o.lost_frames) << "frame " << i << " confidence " << st.confidence;
        if (st.lost) {
            EXPECT_EQ(name(j.sam, st.command), "stop");
            was_lost = true;
        } else {
            EXPECT_EQ(name(j.sam, st.command), "go-forward");
        }
    }
    EXPECT_TRUE(was_lost);
    // The estimate firms up again: the command is back.
    scorer.edge = j.e("W", "w");
    const auto st = d.step();
    EXPECT_FALSE(st.lost);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
}

TEST(SlsNavigator, FrameGapResetsHistory) {
    Junction j;
    ScriptedScorer scorer;
    nav::Navigator navigator(j.sam, scorer);  // frame_timeout 1 s, scorer reads 4 frames
    navigator.start(j.e("W", "w"), {j.n["S"]});
    Drive d{navigator};
    scorer.edge = j.e("W", "w");
    for (std::size_t i = 1; i <= 6; ++i) {
        const auto st = d.step();
        EXPECT_EQ(scorer.last_history, std::min<std::size_t>(i, 4));
        EXPECT_TRUE(st.note.empty()) << st.note;
    }
    d.t += 0.7;  // a 0.9 s gap: within the timeout
    EXPECT_TRUE(d.step().note.empty());
    EXPECT_EQ(scorer.last_history, 4u);
    d.t += 9.8;  // 10 s
    const auto st = d.step();
    EXPECT_NE(st.note.find("history reset"), std::string::npos) << st.note;
    EXPECT_EQ(scorer.last_history, 1u);
    EXPECT_EQ(name(j.sam, st.command), "go-forward");
    d.step();
    EXPECT_EQ(scorer.last_history, 2u);
}

TEST(SlsNavigator, Errors) {
    ScriptedScorer scorer;
    Sam empty;
    empty.add_node(NodeKind::destination, 0, 0, "a");
    EXPECT_THROW(nav::Navigator(empty, scorer), sam::Error);

    Junction j;
    const auto lone = j.sam.add_node(NodeKind::destination, 500, 500, "lone");
    nav::Navigator navigator(j.sam, scorer);
    nav::Frame f;
    f.depth.assign(8, 1.0f);
    EXPECT_THROW(navigator.step(f), sam::Error);  // not started
    try {
        navigator.start(j.e("W", "w"), {lone});
        FAIL() << "no route, no throw";
    } catch (const sam::Error& e) {
        EXPECT_NE(std::string(e.what()).find("lone"), std::string::npos) << e.what();
    }
    EXPECT_THROW(navigator.start(j.e("W", "w"), {}), sam::Error);
    nav::NavigatorOptions bad;
    bad.edge_smoothing = 0.0;
    EXPECT_THROW(nav::Navigator(j.sam, scorer, bad), std::invalid_argument);
}

}  // namespace
