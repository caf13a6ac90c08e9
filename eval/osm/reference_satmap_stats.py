#!/usr/bin/python3
"""Measure the pattern of the reference satellite annotations (docs/osm.md, "The SAM").

usage: reference_satmap_stats.py [REFERENCE_DIR=../shared/data/reference]
Reads satmap/TuasSouth{1,2,3}_graph.json (never copied into the repo). Clusters = nodes joined
by turn edges; junction centre = least-squares intersection of the arm lines (arm node ->
its go-forward neighbour outside the cluster). Prints arm distances to the centre, the turn
angles of intra-cluster edges per behaviour, and how well "slot 0 = heading down the image"
predicts the go-forward edges' slots. Needs numpy (/usr/bin/python3).
"""
import collections, json, math, os, sys
import numpy as np

ref = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../../shared/data/reference")
dists = collections.defaultdict(list)
turns = collections.defaultdict(list)
slot_ok = {}
for n in (1, 2, 3):
    j = json.load(open(os.path.join(ref, "satmap", f"TuasSouth{n}_graph.json")))
    P = np.array([(p[0], p[1]) for p in j["graph_node_pos"]])  # y up (reference convention)
    E = j["graph_edges"]
    par = list(range(len(P)))

    def f(a):
        while par[a] != a:
            par[a] = par[par[a]]
            a = par[a]
        return a

    for s, d, b, h in E:
        if b != 1:
            par[f(s)] = f(d)
    cl = collections.defaultdict(list)
    for i in range(len(P)):
        cl[f(i)].append(i)

    def far(x):
        out = [d for s, d, b, h in E if s == x and b == 1 and f(d) != f(x)]
        return out[0] if len(out) == 1 else None

    for v in cl.values():
        if len(v) < 2:
            continue
        A = np.zeros((2, 2))
        bb = np.zeros(2)
        if any(far(a) is None for a in v):
            continue
        for a in v:
            u = P[a] - P[far(a)]
            u /= np.linalg.norm(u)
            M = np.eye(2) - np.outer(u, u)
            A += M
            bb += M @ P[a]
        if abs(np.linalg.det(A)) < 1e-6:
            continue
        c = np.linalg.solve(A, bb)
        for a in v:
            dists[min(len(v), 4)].append(np.linalg.norm(P[a] - c))
    for s, d, b, h in E:
        if f(s) != f(d) or s == d or far(s) is None or far(d) is None:
            continue
        u = P[s] - P[far(s)]
        w = P[far(d)] - P[d]
        turns[b].append(math.degrees(math.atan2(u[0] * w[1] - u[1] * w[0], u @ w)))
    fwd = [(s, d, h) for s, d, b, h in E if b == 1]
    slot_ok[n] = sum((0 if P[d][1] - P[s][1] < 0 else 1) == h for s, d, h in fwd) / len(fwd)

for k, v in sorted(dists.items()):
    v = np.array(v)
    print(f"{k} arms: {len(v)} arm nodes, distance to centre median {np.median(v):.1f} px "
          f"(p10 {np.percentile(v, 10):.1f}, p90 {np.percentile(v, 90):.1f})")
allv = np.concatenate([np.array(v) for v in dists.values()])
print(f"all: median {np.median(allv):.1f} px")
for b, name in enumerate(("turn-left", "go-forward", "turn-right")):
    v = np.array(turns[b])
    print(f"{name}: {len(v)} intra-cluster edges, turn min {v.min():.0f} median {np.median(v):.0f} max {v.max():.0f} deg")
print("slot 0 = heading down the image reproduces the go-forward slots:",
      ", ".join(f"TuasSouth{n} {r:.2f}" for n, r in slot_ok.items()))
