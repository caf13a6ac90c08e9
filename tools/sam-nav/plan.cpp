// sam-nav plan: the route between two nodes as behaviours, one a line.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nav/planner.hpp"

namespace sam::navtool {

namespace {

struct PlanArgs {
    std::string sam_path;
    std::string from, to;
    std::vector<std::string> via;
    std::string weight = "length";
    bool through_destinations = false;
    bool json = false;
};

int run_plan(const PlanArgs& a) {
    const nav::PlanOptions po{nav::parse_weight(a.weight), a.through_destinations};
    const std::string name = io::display_name(a.sam_path);
    const Sam sam = io::read_graphml(a.sam_path);
    io::require_finite_positions(sam, name);  // edge lengths and headings come from positions
    const NodeId from = node_by_id(sam, a.from, name);
    std::vector<NodeId> goals;
    for (const auto& v : a.via) goals.push_back(node_by_id(sam, v, name));
    goals.push_back(node_by_id(sam, a.to, name));

    // Leg by leg: each leg continues from the edge the last one arrived on (no U-turn at a
    // waypoint that is a changepoint).
    nav::Plan plan;
    NodeId at = from;
    for (NodeId g : goals) {
        std::optional<nav::Plan> leg = plan.edges.empty() ? nav::plan_from_node(sam, at, g, po)
                                                          : nav::plan_from_edge(sam, plan.edges.back(), g, po);
        if (!leg)
            throw Error(name + ": no route from " + sam.node(at).id + " to " + sam.node(g).id +
                        (plan.edges.empty() ? std::string() : " (arriving along edge " + sam.edge(plan.edges.back()).id + ")"));
        const std::size_t skip = plan.edges.empty() ? 0 : 1;
        const double already = plan.edges.empty() ? 0.0 : (po.weight == nav::Weight::hops ? 1.0 : nav::edge_length(sam, plan.edges.back()));
        for (std::size_t i = skip; i < leg->edges.size(); ++i) plan.edges.push_back(leg->edges[i]);
        plan.cost += leg->cost - already;
        at = g;
    }
    if (const auto why = nav::check_plan(sam, plan); !why.empty()) throw Error(name + ": internal planner error: " + why);

    if (a.json) {
        nlohmann::ordered_json j;
        j["from"] = a.from;
        j["to"] = a.to;
        j["via"] = a.via;
        j["weight"] = a.weight;
        j["cost"] = plan.cost;
        j["steps"] = nlohmann::json::array();
        for (auto e : plan.edges) {
            nlohmann::ordered_json s;
            s["edge"] = sam.edge(e).id;
            s["from"] = sam.node(sam.source(e)).id;
            s["to"] = sam.node(sam.target(e)).id;
            s["behaviour"] = sam.behaviours().name(sam.edge(e).behaviour);
            s["slot"] = sam.edge(e).slot;
            j["steps"].push_back(s);
        }
        std::cout << j.dump(2) << '\n';
    } else {
        for (auto e : plan.edges)
            std::cout << sam.behaviours().name(sam.edge(e).behaviour) << '\t' << sam.node(sam.source(e)).id << '\t'
                      << sam.node(sam.target(e)).id << '\t' << sam.edge(e).id << '\n';
    }
    std::cout << std::flush;
    cli::log(1, std::to_string(plan.edges.size()) + " edges, cost " + std::to_string(plan.cost));
    return cli::exit_ok;
}

}  // namespace

Body setup_plan(CLI::App& app) {
    auto a = std::make_shared<PlanArgs>();
    app.description(
        "Route between two nodes of a SAM, as behaviours: one line per edge, 'BEHAVIOUR<TAB>FROM<TAB>TO<TAB>EDGE'\n"
        "(JSON with --json). Every step is executable: the behaviour exists in the heading slot in which\n"
        "the robot arrives. Exit 1 when there is no route or a node does not exist.");
    app.add_option("sam", a->sam_path, "SAM GraphML ('-' = stdin)")->required();
    app.add_option("--from", a->from, "Start node id")->required();
    app.add_option("--to", a->to, "Goal node id")->required();
    app.add_option("--via", a->via, "Waypoint node ids, visited in order (repeat)");
    app.add_option("--weight", a->weight, "Edge weight: length (pixels) or hops")
        ->check(CLI::IsMember({"length", "hops"}))
        ->capture_default_str();
    app.add_flag("--through-destinations", a->through_destinations,
                 "Let a route pass through destinations (turning round in a room)");
    app.add_flag("--json", a->json, "JSON output: {from, to, via, weight, cost, steps: [{edge, from, to, behaviour, slot}]}");
    return [a] { return run_plan(*a); };
}

}  // namespace sam::navtool
