#!/usr/bin/python3
"""Draw a SAM GraphML made by `sam-annotate osm` over the OSM roads (for eyeballing).

usage: draw_osm_sam.py SAM.graphml OSM_FILE OUT.png [--scale S]
Needs Debian's python3-osmnx, networkx and PIL (/usr/bin/python3).
Colours: turn-left red, go-forward green, turn-right blue; changepoints magenta,
destinations yellow; OSM roads grey.
"""
import sys, bz2, tempfile, os
import networkx as nx
from PIL import Image, ImageDraw

sam_path, osm_path, out = sys.argv[1:4]
S = float(sys.argv[5]) if len(sys.argv) > 5 and sys.argv[4] == '--scale' else 1.0
G = nx.read_graphml(sam_path)
W, H = int(G.graph['image_width']), int(G.graph['image_height'])
gt = [float(v) for v in G.graph['geotransform'].split()]
crs = G.graph['crs']
img = Image.new('RGB', (int(W * S), int(H * S)), (20, 20, 20))
dr = ImageDraw.Draw(img)
try:
    import osmnx as ox
    if osm_path.endswith('.bz2'):
        tmp = tempfile.NamedTemporaryFile(suffix='.osm', delete=False)
        tmp.write(bz2.open(osm_path).read()); tmp.close(); osm_path = tmp.name
    R = ox.graph_from_xml(osm_path, simplify=False, retain_all=True)
    R = ox.project_graph(R, to_crs=crs)
    det = gt[1] * gt[5] - gt[2] * gt[4]
    def px(x, y):
        dx, dy = x - gt[0], y - gt[3]
        u = (gt[5] * dx - gt[2] * dy) / det; v = (-gt[4] * dx + gt[1] * dy) / det
        return ((u - 0.5) * S, (v - 0.5) * S)
    for u, v, d in R.edges(data=True):
        if 'highway' not in d: continue
        a = px(R.nodes[u]['x'], R.nodes[u]['y']); b = px(R.nodes[v]['x'], R.nodes[v]['y'])
        dr.line([a, b], fill=(90, 90, 90), width=max(1, int(3 * S)))
except ImportError:
    pass
col = {'turn-left': (255, 60, 60), 'go-forward': (60, 220, 60), 'turn-right': (80, 80, 255)}
beh = G.graph.get('behaviours', 'turn-left:turn-right,go-forward:go-forward,turn-right:turn-left')
names = [p.split(':')[0] for p in beh.split(',')]
for u, v, d in G.edges(data=True):
    a = (float(G.nodes[u]['x']) * S, float(G.nodes[u]['y']) * S)
    b = (float(G.nodes[v]['x']) * S, float(G.nodes[v]['y']) * S)
    dr.line([a, b], fill=col.get(d['behaviour'] if not str(d['behaviour']).isdigit() else names[int(d['behaviour'])], (255, 255, 255)), width=1)
for n, d in G.nodes(data=True):
    x, y = float(d['x']) * S, float(d['y']) * S
    c = (255, 255, 0) if d.get('kind') == 'destination' else (255, 0, 255)
    dr.ellipse([x - 3, y - 3, x + 3, y + 3], fill=c)
img.save(out)
