# A reference annotation (JSON) drawn as a road mask: every edge a line WIDTH px wide.
# usage: road_mask_from_sam.py NAME_graph.json IMAGE OUT_MASK.png WIDTH
import json, sys
from PIL import Image, ImageDraw
g = json.load(open(sys.argv[1])); im = Image.open(sys.argv[2]); w = int(sys.argv[4])
mask = Image.new('L', im.size, 0); d = ImageDraw.Draw(mask)
H = im.size[1]; pos = [(p[0], H - 1 - p[1]) for p in g["graph_node_pos"]]
for e in g['graph_edges']:
    a, b = pos[e[0]], pos[e[1]]
    d.line([(a[0], a[1]), (b[0], b[1])], fill=255, width=w)
for p in pos:
    d.ellipse([p[0]-w/2, p[1]-w/2, p[0]+w/2, p[1]+w/2], fill=255)
mask.save(sys.argv[3])
