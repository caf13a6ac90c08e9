#include "sam/sim/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sam::sim {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
double wrap(double a) { return std::remainder(a, 2 * pi); }

}  // namespace

// Obstacle points of one frame in the robot frame (x forward, y left).
struct BehaviourController::Scan {
    std::vector<double> px, py;     // per column; valid only where hit
    std::vector<char> hit;          // a return nearer than max range
    std::vector<char> none;         // no return within range (free up to max range)
    std::vector<double> free;       // free travel per candidate direction (every column)
};

BehaviourController::BehaviourController(const DepthConfig& depth, const ControllerConfig& config)
    : m_depth(depth), m_config(config), m_angles(depth.column_angles()) {
    for (double a : m_angles) {
        m_cos.push_back(std::cos(a));
        m_sin.push_back(std::sin(a));
    }
}

void BehaviourController::reset() {
    const DepthConfig d = m_depth;
    const ControllerConfig c = m_config;
    *this = BehaviourController(d, c);
}

void BehaviourController::adopt(const nav::Command& command) {
    m_adopted = command;
    if (command.kind == nav::Command::Kind::stop) {
        m_phase = Phase::stopped;
        m_armed = 0;
        return;
    }
    m_phase = Phase::follow;
    m_arm_yaw = m_last_yaw;
    m_armed = command.behaviour == turn_left ? 1 : command.behaviour == turn_right ? -1 : 0;
}

double BehaviourController::free_travel(const Scan& scan, double angle) const {
    // Distance the robot's disc (plus margin) can travel along `angle` before touching an
    // observed obstacle point.
    const double rad = m_config.robot_radius + m_config.margin;
    const double ux = std::cos(angle), uy = std::sin(angle);
    double best = m_depth.max_range;
    for (std::size_t i = 0; i < scan.hit.size(); ++i) {
        if (!scan.hit[i]) continue;
        const double along = scan.px[i] * ux + scan.py[i] * uy;
        if (along <= -rad) continue;
        const double lat = std::abs(scan.py[i] * ux - scan.px[i] * uy);
        if (lat >= rad) continue;
        best = std::min(best, std::max(0.0, along - std::sqrt(rad * rad - lat * lat)));
    }
    return best;
}

double BehaviourController::follow_direction(const Scan& scan, double ref_rel, bool* bend) const {
    // The open direction nearest the corridor heading inside the window; else (a bend) the open
    // direction nearest it anywhere in view; else the freest direction.
    const double window = m_config.window_deg * deg;
    // Every direction with this much free travel is as good as any other: pick the one nearest
    // the corridor heading ("the opening nearest straight ahead"), not the deepest.
    const double cap = m_config.open_distance + 1.0;
    const double k_dev = 0.5;  // metres of free travel traded per radian off the heading
    double best = 0, best_score = -1e9;
    bool found = false;
    for (int pass = 0; pass < 2 && !found; ++pass) {
        for (std::size_t j = 0; j < m_angles.size(); ++j) {
            const double a = m_angles[j];
            const double dev = std::abs(a - ref_rel);
            if (pass == 0 && dev > window) continue;
            if (scan.free[j] < m_config.open_distance) continue;
            double score = std::min(scan.free[j], cap) - (pass == 0 ? k_dev : 2.0) * dev;
            // An armed turn keeps the robot from drifting to the other side.
            if (m_armed != 0) score -= 1.0 * std::max(0.0, -m_armed * (a - ref_rel));
            if (score > best_score) {
                best_score = score;
                best = a;
                found = true;
            }
        }
        if (found && bend) *bend = pass == 1;
    }
    if (!found) {
        if (bend) *bend = true;
        double top = -1;
        for (std::size_t j = 0; j < m_angles.size(); ++j)
            if (scan.free[j] > top + 1e-9) top = scan.free[j], best = m_angles[j];
    }
    return best;
}

double BehaviourController::find_opening(const Scan& scan, int s, Opening* info) const {
    const int n = static_cast<int>(m_angles.size());
    // Side wall distance: the nearest lateral returns near the edge of the view on that side,
    // which look at the wall beside the robot.
    std::vector<double> lats;
    for (int i = 0; i < n; ++i) {
        const double sa = s * m_angles[static_cast<std::size_t>(i)];
        if (sa < 45 * deg || !scan.hit[static_cast<std::size_t>(i)]) continue;
        const double l = s * scan.py[static_cast<std::size_t>(i)];
        if (l > 0.05) lats.push_back(l);
    }
    double wall = 0.8;
    if (lats.size() >= 3) {
        std::nth_element(lats.begin(), lats.begin() + 2, lats.end());
        wall = lats[2];
    }
    // Columns from the edge of view (beside the robot) towards straight ahead.
    std::vector<int> cols;
    for (int i = 0; i < n; ++i) {
        const double sa = s * m_angles[static_cast<std::size_t>(i)];
        if (sa >= 10 * deg) cols.push_back(i);
    }
    if (s < 0) std::reverse(cols.begin(), cols.end());  // right side: last columns are the edge
    // cols is now ordered from the outermost column (largest |angle|) inwards for s = +1; for
    // s = -1 the reversal does the same.
    std::vector<char> deep(cols.size(), 0);
    char prev = 0;
    for (std::size_t k = 0; k < cols.size(); ++k) {
        const auto i = static_cast<std::size_t>(cols[k]);
        char d = prev;
        if (scan.hit[i]) {
            d = s * scan.py[i] > wall + m_config.gap_depth;
        } else if (scan.none[i]) {
            // Free up to max range: a ray that crosses the side wall's line went through an
            // opening (in wide corridors max range is not enough to see gap_depth beyond it).
            d = m_depth.max_range * std::abs(m_sin[i]) > wall + 0.15;
        }
        deep[k] = d;
        prev = d;
    }
    std::size_t k = 0;
    while (k < cols.size()) {
        if (!deep[k]) {
            ++k;
            continue;
        }
        std::size_t e = k;
        while (e + 1 < cols.size() && deep[e + 1]) ++e;
        // Where the run's rays cross the side wall's line, refined by the returns that bound it.
        auto cross = [&](std::size_t kk) {
            const auto i = static_cast<std::size_t>(cols[kk]);
            return wall * std::abs(m_cos[i] / m_sin[i]);
        };
        double near_x = k > 0 ? cross(k) : 0.0;
        if (k > 0) {
            const auto i = static_cast<std::size_t>(cols[k - 1]);
            if (scan.hit[i]) near_x = std::min(near_x, scan.px[i]);
        }
        double far_x = cross(e);
        bool far_known = false;
        if (e + 1 < cols.size() && scan.hit[static_cast<std::size_t>(cols[e + 1])]) {
            far_x = std::max(far_x, scan.px[static_cast<std::size_t>(cols[e + 1])]);
            far_known = true;
        } else if (e + 1 >= cols.size()) {
            far_x = std::max(far_x, near_x + 2 * m_config.min_gap);
        }
        if (e > k && far_x - near_x >= m_config.min_gap) {
            const double mid = 0.5 * (near_x + far_x);
            if (info) *info = {near_x, k > 0, far_known, wall};
            return far_known ? mid : std::max(mid, near_x + m_config.min_gap);
        }
        k = e + 1;
    }
    return -1.0;
}

Control BehaviourController::update(const nav::Frame& frame, const nav::Command& command) {
    const double dt = m_last_t < 0 ? 1.0 / m_depth.rate_hz : std::max(1e-3, frame.t - m_last_t);
    m_last_t = frame.t;
    const double yaw = frame.odom_yaw;
    m_last_yaw = yaw;
    if (!m_ref_valid) {
        m_ref = yaw;
        m_ref_valid = true;
    }
    // Commands: a change is a new command. Stop is obeyed at once; anything else waits for a
    // committed turn to finish.
    if (!m_has_received || !(command == m_received)) {
        m_received = command;
        m_has_received = true;
        const bool committed = m_phase == Phase::approach || m_phase == Phase::turn;
        if (committed && command.kind != nav::Command::Kind::stop) {
            m_pending = command;
            m_has_pending = true;
        } else {
            m_has_pending = false;
            adopt(command);
        }
    }
    if (m_phase == Phase::stopped) return {};

    Scan scan;
    const std::size_t n = m_angles.size();
    scan.px.assign(n, 0.0);
    scan.py.assign(n, 0.0);
    scan.hit.assign(n, 0);
    scan.none.assign(n, 0);
    for (std::size_t i = 0; i < n && i < frame.depth.size(); ++i) {
        const double r = frame.depth[i];
        if (r <= 0) continue;  // dropout
        if (r >= m_depth.max_range * 0.999) {
            scan.none[i] = 1;
            continue;
        }
        scan.hit[i] = 1;
        scan.px[i] = r * m_cos[i];
        scan.py[i] = r * m_sin[i];
    }
    scan.free.resize(n);
    for (std::size_t j = 0; j < n; ++j) scan.free[j] = free_travel(scan, m_angles[j]);
    const double ahead = free_travel(scan, 0.0);

    auto side_free = [&](int s, double lo, double hi) {
        double best = 0;
        for (std::size_t j = 0; j < n; ++j) {
            const double sa = s * m_angles[j];
            if (sa >= lo && sa <= hi) best = std::max(best, scan.free[j]);
        }
        return best;
    };
    auto start_turn = [&](int s) {
        m_phase = Phase::turn;
        m_turn_side = s;
        m_turn_target = m_ref + s * pi / 2;
        m_turn_start_yaw = yaw;
        m_turn_start_t = frame.t;
    };
    auto finish_turn = [&]() {
        m_phase = Phase::follow;
        m_armed = 0;  // one-shot
        m_ref = yaw;
        if (m_has_pending) {
            m_has_pending = false;
            adopt(m_pending);  // a new turn looks for its own opening from the next frame
        }
    };

    // A turn already made by following (a bend, a doorway onto a corridor) is done.
    if ((m_phase == Phase::approach || (m_phase == Phase::follow && m_armed != 0)) &&
        (m_phase == Phase::approach ? m_turn_side : m_armed) * wrap(yaw - m_arm_yaw) > 60 * deg) {
        finish_turn();
        if (m_phase == Phase::stopped) return {};
    }
    // Turn arming and commitment.
    if (m_phase == Phase::follow && m_armed != 0) {
        const int s = m_armed;
        const double xc = find_opening(scan, s);
        if (ahead < 1.2 && side_free(s, 35 * deg, 75 * deg) >= m_config.open_distance) {
            start_turn(s);  // a T end or a doorway onto a corridor: the turn is now
        } else if (xc >= 0) {
            m_phase = Phase::approach;
            m_turn_side = s;
            m_target_odom = frame.odom_distance + xc - m_config.turn_lead;
        }
    } else if (m_phase == Phase::approach) {
        Opening o;
        const double xc = find_opening(scan, m_turn_side, &o);
        if (xc >= 0 && xc < 3.0) {
            if (o.far_known || !o.near_known) {
                m_target_odom = frame.odom_distance + xc - m_config.turn_lead;
            } else {
                // Far edge not yet seen (a wide arm): its centre is about half a corridor width
                // beyond the near edge (the width of the corridor the robot is in).
                double other = std::numeric_limits<double>::infinity();
                for (std::size_t i = 0; i < n; ++i)
                    if (scan.hit[i] && -m_turn_side * m_angles[i] >= 45 * deg)
                        other = std::min(other, -m_turn_side * scan.py[i]);
                const double width =
                    std::clamp(o.wall + (std::isfinite(other) ? other : o.wall), 2 * m_config.min_gap, 4.5);
                m_target_odom = frame.odom_distance + std::min(xc, o.near_x + 0.5 * width) - m_config.turn_lead;
            }
        }
        if (frame.odom_distance >= m_target_odom || ahead < 0.8) start_turn(m_turn_side);
    }

    Control out;
    if (m_phase == Phase::turn) {
        const double err = wrap(m_turn_target - yaw);
        const double turned = std::abs(wrap(yaw - m_turn_start_yaw));
        const bool opened = turned > 40 * deg && ahead >= 3.0 && free_travel(scan, 8 * deg) >= 2.0 &&
                            free_travel(scan, -8 * deg) >= 2.0;
        if (std::abs(err) < 15 * deg || opened || frame.t - m_turn_start_t > m_config.max_turn_time) {
            finish_turn();
            if (m_phase == Phase::stopped) return {};
        } else {
            out.omega = std::clamp(2.5 * err, -m_config.max_turn_rate, m_config.max_turn_rate);
            out.v = std::clamp(0.5 * (ahead - m_config.stop_distance), 0.0, 0.2);
            return out;
        }
    }

    // Follow (also during approach).
    const double ref_rel = wrap(m_ref - yaw);
    bool bend = false;
    const double target = follow_direction(scan, ref_rel, &bend);
    // Centring between side walls seen just ahead, only where both are present and alike
    // (not across an opening).
    double left = std::numeric_limits<double>::infinity(), right = left;
    for (std::size_t i = 0; i < n; ++i) {
        if (!scan.hit[i] || scan.px[i] < 0.3 || scan.px[i] > 2.0) continue;
        if (scan.py[i] > 0) left = std::min(left, scan.py[i]);
        else right = std::min(right, -scan.py[i]);
    }
    double centre = 0.0;
    // Side distances are capped so that a side opening pulls only a little.
    // A missing side counts as far: in wide corridors and halls this keeps the robot off the
    // one wall it sees, in narrow ones it centres.
    centre = std::clamp(0.5 * (std::min(left, 1.2) - std::min(right, 1.2)), -0.4, 0.4);
    out.omega = std::clamp(1.8 * target + 0.8 * centre, -m_config.max_turn_rate, m_config.max_turn_rate);
    const double slow = std::clamp((ahead - m_config.stop_distance) / m_config.slow_distance, 0.0, 1.0);
    out.v = m_config.cruise_speed * slow * std::clamp(1.0 - std::abs(target) / (70 * deg), 0.15, 1.0);
    if (ahead < m_config.stop_distance && std::abs(target) < 10 * deg) out.v = 0.0;
    // The corridor heading follows the robot slowly (quickly round bends).
    const double tau = bend ? 0.5 : m_config.heading_tau;
    const double goal = bend ? yaw + target : yaw;
    m_ref = wrap(m_ref + std::min(1.0, dt / tau) * wrap(goal - m_ref));
    return out;
}

}  // namespace sam::sim
