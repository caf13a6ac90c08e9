#!/usr/bin/python3
"""Junctions of an OSM extract according to osmnx, for comparison with `sam-annotate osm`.

usage: osmnx_junctions.py OSM_FILE CRS TOLERANCE_M [HIGHWAY,CLASSES|all]
Prints CSV x,y,street_count (x, y in CRS units) of the consolidated intersections:
graph_from_xml (unsimplified, all components) -> keep the highway classes -> simplify_graph ->
project_graph(CRS) -> consolidate_intersections(tolerance, rebuild_graph=True, dead_ends=False)
-> nodes with street_count >= 3. Exit 3 when osmnx is missing.
Needs Debian's python3-osmnx (/usr/bin/python3).
"""
import ast, bz2, os, sys, tempfile, warnings
warnings.filterwarnings("ignore")
try:
    import networkx as nx
    import osmnx as ox
except ImportError as e:
    print(f"osmnx_junctions.py: {e}", file=sys.stderr)
    sys.exit(3)

DEFAULT = ("motorway,motorway_link,trunk,trunk_link,primary,primary_link,secondary,secondary_link,"
           "tertiary,tertiary_link,unclassified,residential,living_street,service,road")
path, crs, tol = sys.argv[1], sys.argv[2], float(sys.argv[3])
classes = set((sys.argv[4] if len(sys.argv) > 4 else DEFAULT).split(","))
if path.endswith(".bz2"):
    tmp = tempfile.NamedTemporaryFile(suffix=".osm", delete=False)
    tmp.write(bz2.open(path).read())
    tmp.close()
    path = tmp.name
G = ox.graph_from_xml(path, simplify=False, retain_all=True)
drop = [(u, v, k) for u, v, k, d in G.edges(keys=True, data=True)
        if "all" not in classes and d.get("highway") not in classes or "highway" not in d
        or d.get("area") == "yes"]
G.remove_edges_from(drop)
G.remove_nodes_from(list(nx.isolates(G)))
G = ox.simplify_graph(G)
Gp = ox.project_graph(G, to_crs=crs)
# graph_from_xml does not set street_count (graph_from_place etc. do, after simplifying), and
# consolidate_intersections needs it to drop dead ends.
nx.set_node_attributes(Gp, ox.stats.count_streets_per_node(Gp), name="street_count")
C = ox.consolidate_intersections(Gp, tolerance=tol, rebuild_graph=True, dead_ends=False)
# The rebuilt graph lacks the dead-end streets (dead_ends=False removed them), so count a
# cluster's streets on the simplified graph: undirected edges with one end in the cluster.
# Parallel simplified edges (two roads between the same pair) count twice, as separate streets.
multi = {}
for u, v, k in Gp.edges(keys=True):
    if u != v:
        multi.setdefault(frozenset((u, v)), set()).add(k)
print("x,y,street_count")
for n, d in C.nodes(data=True):
    o = d["osmid_original"]
    members = set(ast.literal_eval(o)) if isinstance(o, str) else {o}
    streets = 0
    for pair, keys in multi.items():
        a, b = tuple(pair)
        if (a in members) != (b in members):
            streets += len(keys)
    if streets >= 3:
        print(f"{d['x']:.3f},{d['y']:.3f},{streets}")
