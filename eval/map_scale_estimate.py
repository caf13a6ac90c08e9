#!/usr/bin/python3
"""Can a floor-plan's scale (px/m) be estimated from the image? (issue 15 section 1)

A prototype, not part of sam-read: for generated floor-plans resampled to 0.5x, 1x and 2x it
measures candidate lengths in pixels, divides by the map's true px/m (from its geotransform), and
prints each candidate in metres. A usable estimate needs one that comes out the same number of
metres on every map at every factor (sam-read then reads at true px/m x 0.8 or x 1.25 about as
well as at the true one: eval/map_scale.sh test). Candidates:
  stroke_med, stroke_p90  ink stroke width (2 x the ink distance transform on its ridge), median
                          and 90th percentile: wall thickness, if walls were the thick strokes
  free_med, free_p25      free-space width (2 x the free-space distance transform on its ridge,
                          at least 1.5 px) after thin ink is opened away (kernel half the p90
                          stroke): corridor and room widths
  walls_med, walls_p25    the same with only the large ink components as obstacles (>= 5% of the
                          ink; text and furniture dropped), inside the building
Usage: eval/map_scale_estimate.py FOLDER [N]   (a sam-synth --type floorplan folder)
Needs numpy, scipy and PIL (python3-numpy, python3-scipy, python3-pil).
"""
import glob
import math
import re
import sys

import numpy as np
from PIL import Image
from scipy import ndimage as ndi


def px_per_metre(graphml):
    g = [float(x) for x in re.search(r'key="g_geotransform">([^<]*)<', open(graphml).read()).group(1).split()]
    return 1 / math.sqrt(abs(g[1] * g[5] - g[2] * g[4]))


def load(png, f):
    im = Image.open(png).convert("L")
    if f != 1:  # as io::resample: area averaging when shrinking, bilinear when enlarging
        w, h = im.size
        im = im.resize((round(w * f), round(h * f)), Image.BOX if f < 1 else Image.BILINEAR)
    return np.asarray(im).astype(np.float32)


def ridge_widths(mask, minimum):
    dt = ndi.distance_transform_edt(mask)
    ridge = mask & (dt >= ndi.maximum_filter(dt, size=3) - 1e-6) & (dt >= minimum)
    return 2 * dt[ridge], ridge


def candidates(grey):
    ink = grey < 128
    strokes, _ = ridge_widths(ink, 0.5)
    p90 = np.percentile(strokes, 90)
    k = max(1, int(round(p90 * 0.5)))
    walls = ndi.binary_opening(ink, structure=np.ones((k, k))) if k > 1 else ink
    free, _ = ridge_widths(~walls, 1.5)
    lab, n = ndi.label(grey < 160, structure=np.ones((3, 3)))
    sizes = ndi.sum(lab > 0, lab, range(1, n + 1))
    keep = np.zeros(n + 1, bool)
    keep[1:] = sizes >= 0.05 * sizes.sum()
    space = ~keep[lab]
    fl, _ = ndi.label(space)
    border = np.unique(np.concatenate([fl[0], fl[-1], fl[:, 0], fl[:, -1]]))
    inside = space & ~np.isin(fl, border)
    big, _ = ridge_widths(inside, 1.0)
    return {"stroke_med": np.median(strokes), "stroke_p90": p90, "free_med": np.median(free),
            "free_p25": np.percentile(free, 25), "walls_med": np.median(big) if big.size else float("nan"),
            "walls_p25": np.percentile(big, 25) if big.size else float("nan")}


def main():
    folder = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    rows = []
    for graphml in sorted(glob.glob(folder + "/*.graphml"))[:n]:
        ppm = px_per_metre(graphml)
        for f in (0.5, 1, 2):
            c = candidates(load(graphml[:-len(".graphml")] + ".png", f))
            rows.append({k: v / (ppm * f) for k, v in c.items()})
    print("candidate (metres)  median  max/min  cv   over %d maps x 3 factors" % (len(rows) // 3))
    for k in rows[0]:
        v = np.array([r[k] for r in rows])
        v = v[np.isfinite(v)]
        print("%-18s %7.3f %8.2f %5.2f" % (k, np.median(v), v.max() / v.min(), v.std() / v.mean()))


if __name__ == "__main__":
    main()
