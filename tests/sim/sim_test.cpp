// Tests of the navigation simulator (lib/sim): geometry, sensor, robot, controller, routes,
// episodes. Every test is seeded and deterministic.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/sim/controller.hpp"
#include "sam/sim/episode.hpp"
#include "sam/sim/oracle.hpp"
#include "sam/sim/picture.hpp"
#include "sam/sim/robot.hpp"
#include "sam/sim/routes.hpp"
#include "sam/sim/sensor.hpp"
#include "sam/sim/world.hpp"
#include "sam/synth/dataset.hpp"
#include "sam/synth/geojson.hpp"

namespace {

using namespace sam::sim;
using sam::nav::Command;

Polygon box(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

const sam::synth::GeneratedMap& map_of(std::uint64_t seed) {
    static std::map<std::uint64_t, sam::synth::GeneratedMap> cache;
    auto it = cache.find(seed);
    if (it == cache.end()) it = cache.emplace(seed, sam::synth::generate_map(sam::synth::MapType::floorplan, seed)).first;
    return it->second;
}

// Drives the controller with a fixed command in a world, returning the robot.
Robot drive_with(const SimWorld& world, Pose start, const Command& cmd, double seconds) {
    DepthConfig depth;
    Robot robot(RobotConfig{}, start, 1);
    BehaviourController ctl(depth);
    sam::synth::Rng rng(5);
    for (double t = 0; t < seconds; t += 0.2) {
        sam::nav::Frame f;
        f.t = t;
        f.depth = render_depth(world, robot.pose().x, robot.pose().y, robot.pose().theta, depth, rng);
        f.odom_distance = robot.odom_distance();
        f.odom_yaw = robot.odom_yaw();
        const auto u = ctl.update(f, cmd);
        robot.drive(world, u.v, u.omega, 0.2);
    }
    return robot;
}

TEST(SimWorld, WorldAndGeojsonGiveTheSameGrid) {
    const auto& map = map_of(3);
    const SimWorld a = SimWorld::from_world(map.world);
    const std::string polygons = sam::synth::world_to_geojson(map.world, sam::synth::WorldLayer::polygons);
    const std::string lines = sam::synth::world_to_geojson(map.world, sam::synth::WorldLayer::lines);
    const SimWorld b = SimWorld::from_geojson({{"x.polygons.geojson", polygons}, {"x.lines.geojson", lines}});
    EXPECT_TRUE(a == b);
    // The files as sam-synth writes them: load_sim_world takes the geometry's name or a layer file.
    const auto path = std::filesystem::temp_directory_path() / "sam_sim_test_world.geojson";
    const auto layer = [&](sam::synth::WorldLayer l) { return sam::synth::world_layer_path(path.string(), l); };
    { std::ofstream(layer(sam::synth::WorldLayer::polygons)) << polygons; }
    { std::ofstream(layer(sam::synth::WorldLayer::lines)) << lines; }
    EXPECT_TRUE(load_sim_world(path.string()) == a);
    EXPECT_TRUE(load_sim_world(layer(sam::synth::WorldLayer::lines)) == a);
    // A polygons layer alone has no centre-lines (the supervisor follows bent corridors by them).
    EXPECT_TRUE(SimWorld::from_geojson(polygons, "x.polygons.geojson").centre_lines().empty());
    EXPECT_FALSE(a.centre_lines().empty());
    std::filesystem::remove(layer(sam::synth::WorldLayer::polygons));
    std::filesystem::remove(layer(sam::synth::WorldLayer::lines));
    // Every truth node lies in free space.
    for (auto v : map.rendering.gt.sam.nodes()) {
        const auto p = node_position(map.rendering.gt.sam, v);
        EXPECT_TRUE(a.is_free(p.x(), p.y())) << map.rendering.gt.sam.node(v).id;
    }
}

TEST(SimWorld, BadGeojsonNamesTheFile) {
    try {
        SimWorld::from_geojson("{\"type\":\"FeatureCollection\",\"features\":[]}", "bad.geojson");
        FAIL();
    } catch (const sam::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.geojson"), std::string::npos);
    }
    EXPECT_THROW(SimWorld::from_geojson("not json", "bad2.geojson"), sam::FormatError);
}

TEST(SimWorld, RaycastInABox) {
    // Walls are exact to one grid cell (0.05 m): a cell is free when the polygon covers its centre,
    // ties on the polygon's edge included; the ray itself is exact to the cell boundary.
    const SimWorld w({box(0, 0, 4, 3)}, 0, 0, 4, 3);
    EXPECT_NEAR(w.raycast(1.0, 1.5, 0.0, 10.0), 3.0, 0.051);
    EXPECT_NEAR(w.raycast(1.0, 1.5, M_PI, 10.0), 1.0, 0.051);
    EXPECT_NEAR(w.raycast(1.0, 1.5, M_PI / 2, 10.0), 1.5, 0.051);
    EXPECT_NEAR(w.raycast(1.0, 1.5, -M_PI / 2, 10.0), 1.5, 0.051);
    EXPECT_NEAR(w.raycast(1.0, 1.0, M_PI / 4, 10.0), 2.0 * std::sqrt(2.0), 0.075);
    EXPECT_DOUBLE_EQ(w.raycast(1.0, 1.5, 0.0, 2.0), 2.0);  // nothing within range
    EXPECT_DOUBLE_EQ(w.raycast(5.0, 1.5, 0.0, 2.0), 0.0);  // in the wall
    EXPECT_NEAR(w.clearance(2.0, 1.5), 1.5, 0.05);
    EXPECT_FALSE(w.is_free(-0.1, 1.0));
}

TEST(Sensor, DeterministicAndClipped) {
    const SimWorld w({box(0, 0, 10, 2)}, 0, 0, 10, 2);
    DepthConfig cfg;
    sam::synth::Rng r1(9), r2(9);
    const auto a = render_depth(w, 1.0, 1.0, 0.0, cfg, r1);
    const auto b = render_depth(w, 1.0, 1.0, 0.0, cfg, r2);
    ASSERT_EQ(a.size(), static_cast<std::size_t>(cfg.columns()));
    EXPECT_EQ(a, b);
    int zeros = 0;
    for (float d : a) {
        if (d == 0.0f) ++zeros;
        else EXPECT_TRUE(d >= cfg.min_range && d <= cfg.max_range) << d;
    }
    EXPECT_LT(zeros, 20);
    // Left columns look at the left wall (y = 2): the first column, 70 degrees left, reads ~1/sin(70).
    EXPECT_NEAR(a[1], 1.0 / std::sin(cfg.column_angle(1)), 0.15);
    EXPECT_FLOAT_EQ(a[static_cast<std::size_t>(cfg.columns() / 2)], static_cast<float>(cfg.max_range));
}

TEST(Robot, NeverPenetratesWalls) {
    const SimWorld w({box(0, 0, 4, 3)}, 0, 0, 4, 3);
    Robot robot(RobotConfig{}, Pose{2, 1.5, 0.3}, 1);
    for (int i = 0; i < 100; ++i) {
        robot.drive(w, 0.8, i < 50 ? 0.0 : 0.7, 0.2);
        EXPECT_GE(w.clearance(robot.pose().x, robot.pose().y), 0.3 - 1e-6);
    }
    EXPECT_GT(robot.collisions(), 0);
    EXPECT_GT(robot.odom_distance(), 1.0);
}

TEST(Controller, FollowsAStraightCorridorToItsEnd) {
    const SimWorld w({box(0, 0, 20, 2)}, 0, 0, 20, 2);
    const Robot r = drive_with(w, Pose{1, 0.7, 0.15}, Command::of(go_forward), 40);
    EXPECT_GT(r.pose().x, 18.5);
    EXPECT_EQ(r.collisions(), 0);
    EXPECT_NEAR(r.pose().y, 1.0, 0.35);  // centred
}

TEST(Controller, TakesALeftAtATJunction) {
    // Corridor along x, an arm going north at x in [8, 10].
    const SimWorld w({box(0, 0, 14, 2), box(8, 1, 10, 12)}, 0, 0, 14, 12);
    const Robot left = drive_with(w, Pose{1, 1, 0}, Command::of(turn_left), 30);
    EXPECT_GT(left.pose().y, 6.0);
    EXPECT_NEAR(left.pose().x, 9.0, 0.6);
    EXPECT_EQ(left.collisions(), 0);
    const Robot straight = drive_with(w, Pose{1, 1, 0}, Command::of(go_forward), 30);
    EXPECT_LT(straight.pose().y, 2.0);
    EXPECT_GT(straight.pose().x, 12.0);
}

TEST(Routes, ExecutableAndOfTheStatedDifficulty) {
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
        const auto& sam = map_of(seed).rendering.gt.sam;
        for (auto d : {Difficulty::easy, Difficulty::medium, Difficulty::hard}) {
            const auto routes = make_routes(sam, d, 3, seed);
            const auto [lo, hi] = changepoint_range(d);
            for (const auto& r : routes) {
                EXPECT_EQ(check_route(sam, r), "");
                EXPECT_GE(r.changepoints(), lo);
                EXPECT_LE(r.changepoints(), hi);
                EXPECT_EQ(r.difficulty, to_string(d));
                if (r.circuit) {
                    EXPECT_EQ(r.nodes.front(), r.nodes.back());
                    EXPECT_EQ(r.goals.size(), 2u);
                }
            }
            if (d != Difficulty::hard) {
                EXPECT_FALSE(routes.empty()) << seed;
            }
            // Deterministic.
            const auto again = make_routes(sam, d, 3, seed);
            ASSERT_EQ(again.size(), routes.size());
            for (std::size_t i = 0; i < routes.size(); ++i) EXPECT_EQ(again[i].nodes, routes[i].nodes);
        }
    }
}

TEST(Episode, OracleMostlySucceedsOnTrainingWorlds) {
    int n = 0, ok = 0, ok_hl = 0;
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
        const auto& map = map_of(seed);
        const SimWorld world = SimWorld::from_world(map.world);
        const auto& sam = map.rendering.gt.sam;
        for (auto d : {Difficulty::easy, Difficulty::medium}) {
            for (const auto& r : make_routes(sam, d, 1, seed)) {
                const auto res = run_episode(world, sam, r, make_oracle(sam, r), EpisodeOptions{}, seed);
                ++n;
                ok += res.success_nav;
                ok_hl += res.success_hl;
                EXPECT_EQ(res.route_nodes, static_cast<int>(r.nodes.size()));
                EXPECT_LE(res.pc_nav, res.pc_hl);
                if (res.success_nav) {
                    EXPECT_DOUBLE_EQ(res.pc_nav, 1.0);
                }
            }
        }
    }
    ASSERT_GT(n, 8);
    EXPECT_GE(static_cast<double>(ok) / n, 0.6) << ok << "/" << n;
    EXPECT_GE(static_cast<double>(ok_hl) / n, 0.8) << ok_hl << "/" << n;
}

TEST(Episode, WrongBehavioursAreBehaviourFailures) {
    int behaviour_failures = 0, n = 0;
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
        const auto& map = map_of(seed);
        const SimWorld world = SimWorld::from_world(map.world);
        const auto& sam = map.rendering.gt.sam;
        for (const auto& r : make_routes(sam, Difficulty::medium, 1, seed)) {
            // The oracle's timing with every turn mirrored: the robot turns the wrong way.
            auto oracle = make_oracle(sam, r);
            Policy wrong = [oracle](const sam::nav::Frame& f, const Truth& t) {
                Command c = oracle(f, t);
                if (c.kind == Command::Kind::behaviour && c.behaviour != go_forward) c.behaviour = 2 - c.behaviour;
                return c;
            };
            const auto res = run_episode(world, sam, r, wrong, EpisodeOptions{}, seed);
            ++n;
            EXPECT_FALSE(res.success_hl);
            behaviour_failures += res.failure == FailureKind::behaviour;
        }
    }
    EXPECT_GE(behaviour_failures, n - 1) << behaviour_failures << "/" << n;
}

TEST(Episode, SameSeedSameResult) {
    const auto& map = map_of(2);
    const SimWorld world = SimWorld::from_world(map.world);
    const auto& sam = map.rendering.gt.sam;
    const auto route = make_route(sam, Difficulty::medium, 2);
    ASSERT_TRUE(route);
    EpisodeOptions opt;
    opt.robot.odom_noise = 0.02;
    Trace t1, t2;
    const auto a = run_episode(world, sam, *route, make_oracle(sam, *route), opt, 77, &t1);
    const auto b = run_episode(world, sam, *route, make_oracle(sam, *route), opt, 77, &t2);
    EXPECT_TRUE(a == b);
    ASSERT_EQ(t1.steps.size(), t2.steps.size());
    for (std::size_t i = 0; i < t1.steps.size(); ++i) EXPECT_TRUE(t1.steps[i].pose == t2.steps[i].pose);
    const cv::Mat pic = draw_episode(world, sam, *route, &t1);
    EXPECT_FALSE(pic.empty());
    EXPECT_EQ(pic.type(), CV_8UC3);
}

}  // namespace
