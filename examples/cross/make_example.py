#!/usr/bin/python3
"""Draws the bundled example: a hand-sketch-like cross junction (600 x 400 px) and writes its
SAM in the reference annotation format (origin at the bottom-left, see docs/graphml.md).
Made for the project; no third-party map is copied. Run: /usr/bin/python3 make_example.py"""
import json
import math
import random

from PIL import Image, ImageDraw

W, H = 600, 400
random.seed(3)
img = Image.new("RGB", (W, H), (250, 249, 245))
d = ImageDraw.Draw(img)


def wobbly(points, width=3):
    """A pen stroke through points with a little hand tremor."""
    pts = []
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / 8))
        for i in range(n):
            t = i / n
            pts.append((x0 + t * (x1 - x0) + random.uniform(-1.2, 1.2), y0 + t * (y1 - y0) + random.uniform(-1.2, 1.2)))
    pts.append(points[-1])
    d.line(pts, fill=(30, 30, 40), width=width, joint="curve")


cy, cx, hw = 200, 300, 22   # corridor centre lines and half width
# Walls of the cross-shaped corridor, with dead ends.
wobbly([(40, cy - hw), (cx - hw, cy - hw), (cx - hw, 40)])
wobbly([(cx + hw, 40), (cx + hw, cy - hw), (560, cy - hw)])
wobbly([(560, cy + hw), (cx + hw, cy + hw), (cx + hw, 360)])
wobbly([(cx - hw, 360), (cx - hw, cy + hw), (40, cy + hw)])
for a, b in [((40, cy - hw), (40, cy + hw)), ((560, cy - hw), (560, cy + hw)),
             ((cx - hw, 40), (cx + hw, 40)), ((cx - hw, 360), (cx + hw, 360))]:
    wobbly([a, b])
# Rooms along the corridors (blocked areas hatched, as in real sketches).
for x0, y0, x1, y1 in [(60, 60, 250, 160), (350, 60, 540, 160), (60, 240, 250, 340), (350, 240, 540, 340)]:
    wobbly([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], width=2)
    for k in range(x0 + 10, x1, 18):
        d.line([(k, y0 + 4), (min(k + 30, x1 - 2), y1 - 4)], fill=(120, 120, 130), width=1)
d.text((12, 380), "Level 1 (sketch)", fill=(30, 30, 40))
img.save("cross.png")

# Nodes in image coordinates (x right, y down); stored with py = H - 1 - y.
nodes = [
    ("W", cx - 36, cy, False), ("E", cx + 36, cy, False), ("N", cx, cy - 36, False), ("S", cx, cy + 36, False),
    ("dW", 62, cy, True), ("dE", 538, cy, True), ("dN", cx, 62, True), ("dS", cx, 338, True),
]
idx = {n[0]: i for i, n in enumerate(nodes)}
L, F, R = 0, 1, 2
# (src, dst, behaviour, slot). Slots: horizontal nodes 0 = east, 1 = west; vertical 0 = north, 1 = south.
edges = [
    ("W", "E", F, 0), ("W", "N", L, 0), ("W", "S", R, 0), ("W", "dW", F, 1),
    ("E", "W", F, 1), ("E", "N", R, 1), ("E", "S", L, 1), ("E", "dE", F, 0),
    ("N", "S", F, 1), ("N", "E", L, 1), ("N", "W", R, 1), ("N", "dN", F, 0),
    ("S", "N", F, 0), ("S", "W", L, 0), ("S", "E", R, 0), ("S", "dS", F, 1),
    ("dW", "W", F, 0), ("dE", "E", F, 0), ("dN", "N", F, 0), ("dS", "S", F, 0),
]
pos = []
for name, x, y, dest in nodes:
    py = H - 1 - y
    pos.append([x, py, 0.1 * x, 0.5, 0.1 * py - 0.1 * H])
out = {
    "scene_name": "cross",
    "scene_dir": "cross.png",
    "graph_node_pos": pos,
    "graph_node_labels": [n[3] for n in nodes],
    "graph_edges": [[idx[s], idx[t], b, sl] for s, t, b, sl in edges],
}
with open("cross_graph.json", "w") as f:
    json.dump(out, f, indent=1)
    f.write("\n")
