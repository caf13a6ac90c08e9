#!/usr/bin/python3
"""Compare junctions of `sam-annotate osm --junctions` with those of osmnx_junctions.py.

usage: compare_junctions.py OURS.csv OSMNX.csv [RADIUS_M=3]
Greedy one-to-one matching by distance (closest pairs first) within RADIUS_M; prints counts,
matched fraction and the largest matched distance.
"""
import csv, math, sys
ours = [(float(r["geo_x"]), float(r["geo_y"])) for r in csv.DictReader(open(sys.argv[1]))]
ref = [(float(r["x"]), float(r["y"])) for r in csv.DictReader(open(sys.argv[2]))]
R = float(sys.argv[3]) if len(sys.argv) > 3 else 3.0
pairs = sorted((math.dist(a, b), i, j) for i, a in enumerate(ours) for j, b in enumerate(ref))
used_i, used_j, dists = set(), set(), []
for d, i, j in pairs:
    if d <= R and i not in used_i and j not in used_j:
        used_i.add(i); used_j.add(j); dists.append(d)
m = len(dists)
print(f"ours {len(ours)} osmnx {len(ref)} matched {m} (within {R} m) "
      f"matched/osmnx {m / max(1, len(ref)):.3f} matched/ours {m / max(1, len(ours)):.3f} "
      f"max distance {max(dists, default=0):.3f} m mean {sum(dists) / max(1, m):.3f} m")
