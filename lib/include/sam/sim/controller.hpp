// The behaviour controller: the simulator's stand-in for the paper's learned DECISION
// controller. It sees only the latest depth frame and odometry (no map, no pose) and turns a
// behaviour command into wheel commands (v, omega).
//
// - go-forward: follow the corridor, keep centred, go straight through junctions (the open
//   direction nearest the remembered corridor heading), follow bends when ahead is closed.
// - turn-left / turn-right: follow the corridor until an opening appears on that side (a run of
//   columns reaching well beyond the side wall, at least min_gap wide along the wall), commit,
//   drive to its centre by odometry, turn (about 90 degrees, or less when the way ahead opens
//   up), then follow. A turn is one-shot: after it the controller follows the corridor; a new
//   command received while a committed turn is in progress is adopted when the turn completes.
// - stop: v = omega = 0 (adopted at once, even during a turn).
//
// It fails as reactive controllers do: doors taken for junction arms, openings missed in wide
// halls, commands that arrive after the opening has passed out of view.
#pragma once

#include <vector>

#include "sam/nav/frame.hpp"
#include "sam/sim/sensor.hpp"

namespace sam::sim {

// DECISION behaviour indices (BehaviourSet::decision()).
inline constexpr int turn_left = 0;
inline constexpr int go_forward = 1;
inline constexpr int turn_right = 2;

struct ControllerConfig {
    double robot_radius = 0.3;
    double margin = 0.07;          // extra half-width of the swept tube (m)
    double cruise_speed = 0.7;     // m/s
    double max_turn_rate = 1.2;    // rad/s
    double open_distance = 1.5;    // a direction is open when the robot can travel this far (m)
    double stop_distance = 0.35;   // free travel (m) at which the robot stands still
    double slow_distance = 1.4;    // free travel (m) over which it slows down
    double min_gap = 0.8;          // opening width along the side wall (m)
    double gap_depth = 0.7;        // how far beyond the side wall an opening must reach (m)
    double window_deg = 40.0;      // go-forward search window around the corridor heading
    double heading_tau = 1.5;      // s, memory of the corridor heading
    double turn_lead = 0.25;       // m, start turning this much before the opening's centre
    double max_turn_time = 6.0;    // s, a turn longer than this is ended
};

struct Control {
    double v = 0.0;
    double omega = 0.0;
};

class BehaviourController {
public:
    enum class Phase { follow, approach, turn, stopped };

    explicit BehaviourController(const DepthConfig& depth, const ControllerConfig& config = {});

    // One control cycle. frame.depth must have depth.columns() values.
    Control update(const nav::Frame& frame, const nav::Command& command);
    // Forgets everything (operator correction: the robot was moved).
    void reset();

    // The command the controller is executing (what the supervisor checks for behaviour
    // failures); stop before any command.
    const nav::Command& adopted() const { return m_adopted; }
    Phase phase() const { return m_phase; }
    // Whether an adopted turn command is still waiting to be executed.
    bool turn_armed() const { return m_armed != 0; }

private:
    struct Scan;
    void adopt(const nav::Command& command);
    double free_travel(const Scan& scan, double angle) const;
    // Forward distance (m) to the centre of the nearest opening on side s (+1 left, -1 right),
    // or a negative value when there is none.
    struct Opening {
        double near_x = 0.0;      // forward distance of its near edge
        bool near_known = false;  // the near edge is in view
        bool far_known = false;   // the far edge is in view
        double wall = 0.0;        // lateral distance of the side wall
    };
    double find_opening(const Scan& scan, int s, Opening* info = nullptr) const;
    double follow_direction(const Scan& scan, double ref_rel, bool* bend) const;

    DepthConfig m_depth;
    ControllerConfig m_config;
    std::vector<double> m_angles;
    std::vector<double> m_cos, m_sin;

    nav::Command m_adopted = nav::Command::stop();
    nav::Command m_received = nav::Command::stop();
    bool m_has_received = false;
    nav::Command m_pending = nav::Command::stop();
    bool m_has_pending = false;
    Phase m_phase = Phase::stopped;
    int m_armed = 0;               // +1 left turn armed, -1 right, 0 none
    int m_turn_side = 0;           // side of the committed turn
    double m_ref = 0.0;            // corridor heading, odometry yaw frame
    bool m_ref_valid = false;
    double m_target_odom = 0.0;    // approach: odometry distance at which to turn
    double m_turn_target = 0.0;    // turn: yaw to reach
    double m_turn_start_yaw = 0.0;
    double m_turn_start_t = 0.0;
    double m_last_t = -1.0;
    double m_last_yaw = 0.0;
    double m_arm_yaw = 0.0;        // odometry yaw when the turn command was adopted
};

}  // namespace sam::sim
