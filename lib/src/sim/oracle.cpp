#include "sam/sim/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <numbers>

#include "sam/sim/controller.hpp"

namespace sam::sim {

Policy make_oracle(const Sam& truth, const Route& route, const OracleOptions& options) {
    struct State {
        std::size_t plan = 0;     // plan index: the route edge whose behaviour is due (latched)
        bool holding = false;     // a turn command is being held
        int held = -1;            // the held turn's behaviour
        std::size_t held_plan = 0;
        double hold_yaw = 0.0;    // odometry when the held turn was first issued
        double hold_odom = 0.0;
        nav::Command last = nav::Command::stop();
        double min_distance = 1e300;
        std::deque<Vec2> recent;  // last positions, to notice that the robot stands still
    };
    auto state = std::make_shared<State>();
    std::vector<Vec2> pos;
    for (auto v : route.nodes) pos.push_back(node_position(truth, v));
    std::vector<int> beh;
    for (auto e : route.edges) beh.push_back(truth.edge(e).behaviour);
    const std::size_t n_edges = route.edges.size();

    return [state, pos, beh, n_edges, options](const nav::Frame& frame, const Truth& t) -> nav::Command {
        const auto i = static_cast<std::size_t>(t.index);
        const Vec2 here(t.pose.x, t.pose.y);
        auto& st = *state;
        if (i + 1 == n_edges) {
            // Final edge: stop near the goal, or once past its nearest point, or when stalled there.
            const double d = (here - pos.back()).norm();
            st.min_distance = std::min(st.min_distance, d);
            st.recent.push_back(here);
            if (st.recent.size() > 15) st.recent.pop_front();
            const bool stalled = st.recent.size() == 15 && (st.recent.front() - here).norm() < 0.05;
            if (d <= options.stop_distance ||
                (d <= options.goal_distance && (d > st.min_distance + options.stop_passed || stalled)))
                return st.last = nav::Command::stop();
        }
        // The runtime's changepoint switch: the plan index moves on to edge i+1 once near the end
        // of edge i, and never back.
        st.plan = std::max(st.plan, std::min(n_edges - 1, i + (t.near ? 1 : 0)));
        // A turn, once issued, is held until odometry has turned options.hold_yaw_deg or driven
        // options.hold_distance since.
        if (st.holding) {
            const double turned = std::abs(frame.odom_yaw - st.hold_yaw);
            if (turned >= options.hold_yaw_deg * std::numbers::pi / 180.0 ||
                frame.odom_distance - st.hold_odom >= options.hold_distance)
                st.holding = false;
            else
                return st.last = nav::Command::of(st.held);
        }
        const int b = beh[st.plan];
        const bool turn = b == turn_left || b == turn_right;
        const bool issued_before = st.held_plan == st.plan && st.held >= 0;
        if (turn && !issued_before) {
            st.holding = true;
            st.held = b;
            st.held_plan = st.plan;
            st.hold_yaw = frame.odom_yaw;
            st.hold_odom = frame.odom_distance;
        }
        return st.last = nav::Command::of(b);
    };
}

}  // namespace sam::sim
