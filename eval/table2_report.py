#!/usr/bin/env python3
"""Markdown report of eval/table2.sh: our Table II in simulation beside the paper's.

Usage: table2_report.py OUT EPISODES SECONDS  (reads OUT/json/*.json, writes Markdown on stdout)
"""
import json
import re
import os
import sys

out, episodes, seconds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])

# The paper's Table II (Spot robot, real building): SR-HL, PC-HL, SR-Nav, PC-Nav. Our
# "annotated" SAM is the world's floor-plan annotation, so its rows stand beside FP-GT.
PAPER = {
    ("easy", "annotated", "gln-heu"): (12.5, 43.8, 12.5, 43.8),
    ("easy", "annotated", "sls"): (66.7, 77.8, 66.7, 77.8),
    ("easy", "floorplan", "sls"): (88.9, 94.4, 88.9, 94.4),
    ("easy", "floorplan", "sls-aug"): (68.8, 78.1, 62.5, 71.9),
    ("easy", "sketch", "sls"): (70.0, 85.0, 70.0, 85.0),
    ("easy", "sketch", "sls-aug"): (80.0, 90.0, 80.0, 90.0),
    ("medium", "annotated", "gln-heu"): (0.0, 18.8, 0.0, 12.5),
    ("medium", "annotated", "sls"): (37.5, 62.5, 12.5, 43.8),
    ("medium", "floorplan", "sls"): (22.2, 56.7, 22.2, 56.7),
    ("medium", "floorplan", "sls-aug"): (37.5, 65.6, 37.5, 65.6),
    ("medium", "sketch", "sls"): (75.0, 84.4, 62.5, 75.0),
    ("medium", "sketch", "sls-aug"): (75.0, 87.5, 62.5, 75.0),
    ("hard", "annotated", "gln-heu"): (0.0, 15.8, 0.0, 15.8),
    ("hard", "annotated", "sls"): (0.0, 73.9, 0.0, 73.9),
    ("hard", "floorplan", "sls"): (0.0, 33.3, 0.0, 33.3),
    ("hard", "floorplan", "sls-aug"): (50.0, 80.0, 50.0, 80.0),
    ("hard", "sketch", "sls"): (0.0, 71.7, 0.0, 71.7),
    ("hard", "sketch", "sls-aug"): (50.0, 85.0, 50.0, 85.0),
}
# The paper's hand-drawn annotated rows, for the GLN-Heu margin the issue asks about.
PAPER_HM_GT_HEU = {"easy": 45.5, "medium": 12.5, "hard": 0.0}
ROWS = [
    ("annotated", "gln-heu", "annotated SAM + GLN-Heu (GraphNav)"),
    ("annotated", "sls", "annotated SAM + SLS"),
    ("annotated", "sls-aug", "annotated SAM + SLS-Aug"),
    ("floorplan", "sls", "predicted floor-plan SAM + SLS"),
    ("floorplan", "sls-aug", "predicted floor-plan SAM + SLS-Aug"),
    ("sketch", "sls", "predicted sketch SAM + SLS"),
    ("sketch", "sls-aug", "predicted sketch SAM + SLS-Aug"),
    ("annotated", "oracle", "oracle localisation (controller alone)"),
]
GOAL = {"easy": 90, "medium": 80, "hard": 70}


def load(name):
    path = os.path.join(out, "json", name)
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    with open(path) as f:
        return json.load(f)


def pct(x):
    return "%.1f" % (100 * x)


lines = ["# Table II in simulation", ""]
lines.append(
    "Navigation on held-out test-seed worlds (seeds from %s), %d routes per difficulty and row, "
    "made by `make -C eval table2` in %d s. SR = success rate, PC = plan completion, in %%; -HL "
    "forgives controller failures (an operator would correct them), -Nav counts every failure. "
    "Paper: Spot robot in a real building (Table II); our annotated SAM is the world's floor-plan "
    "annotation, so those rows stand beside the paper's FP-GT rows." % (
        (load("annotated_oracle_easy.json") or {}).get("first_seed", "?"), episodes, seconds))
lines.append("")
for d in ("easy", "medium", "hard"):
    lines.append("## %s" % d.capitalize())
    lines.append("")
    lines.append("| setting | SR-HL | PC-HL | SR-Nav | PC-Nav | episodes | failures: behaviour / controller / SAM | paper SR-HL | PC-HL | SR-Nav | PC-Nav |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for sam, loc, label in ROWS:
        j = load("%s_%s_%s.json" % (sam, loc, d))
        paper = PAPER.get((d, sam, loc))
        ps = " | ".join("%.1f" % v for v in paper) if paper else "- | - | - | -"
        if j is None:
            lines.append("| %s | (not run) | | | | | | %s |" % (label, ps))
            continue
        lines.append("| %s | %s | %s | %s | %s | %d | %d / %d / %d | %s |" % (
            label, pct(j["sr_hl"]), pct(j["pc_hl"]), pct(j["sr_nav"]), pct(j["pc_nav"]), j["episodes"],
            j["behaviour_failures"], j["controller_failures"], j["sam_failures"], ps))
    lines.append("")

lines.append("## Goals (issue): SLS-Aug on predicted SAMs, SR-Nav >= 90 / 80 / 70, and 30 points over GLN-Heu")
lines.append("")
lines.append("| difficulty | goal | floor-plan SLS-Aug | sketch SLS-Aug | annotated GLN-Heu | met |")
lines.append("|---|---|---|---|---|---|")
for d in ("easy", "medium", "hard"):
    fp = load("floorplan_sls-aug_%s.json" % d)
    sk = load("sketch_sls-aug_%s.json" % d)
    heu = load("annotated_gln-heu_%s.json" % d)
    if not (fp and sk and heu):
        lines.append("| %s | %d | - | - | - | not run |" % (d, GOAL[d]))
        continue
    v = [100 * fp["sr_nav"], 100 * sk["sr_nav"], 100 * heu["sr_nav"]]
    met = all(x >= GOAL[d] and x >= v[2] + 30 for x in v[:2])
    lines.append("| %s | %d | %.1f | %.1f | %.1f | %s |" % (d, GOAL[d], v[0], v[1], v[2], "yes" if met else "no"))
lines.append("")

lines.append("## The predicted SAMs (sam-read with the bundled models, destinations given), end to end")
lines.append("")
lines.append("| rendering | maps | (A) P / R | (B) P / R | (C) P / R |")
lines.append("|---|---|---|---|---|")
for t in ("floorplan", "sketch"):
    j = load("read_%s.json" % t)
    if not j:
        continue
    tot = j["total"]
    def pr(k):
        return "%.3f / %.3f" % (tot[k]["precision"], tot[k]["recall"])
    lines.append("| %s | %d | %s | %s | %s |" % (t, len(j["maps"]), pr("A"), pr("B"), pr("C")))
lines.append("")

lines.append("## Where episodes fail (predicted sketch SAM + SLS-Aug)")
lines.append("")
for d in ("easy", "medium", "hard"):
    j = load("sketch_sls-aug_%s.json" % d)
    if not j:
        continue
    reasons = {}
    for r in j["runs"]:
        if not r["success_nav"]:
            key = r["failure"] + ": " + re.sub(r"[0-9][0-9.]*", "N", r["reason"].split(" (")[0])[:70]
            reasons[key] = reasons.get(key, 0) + 1
    lines.append("- %s: " % d + ("; ".join("%s (%d)" % (k, v) for k, v in sorted(reasons.items(), key=lambda kv: -kv[1])) or "none"))
    pics = os.path.join(out, "pictures", d)
    if os.path.isdir(pics):
        for name in sorted(os.listdir(pics))[:3]:
            lines.append("  ![%s %s](pictures/%s/%s)" % (d, name, d, name))
lines.append("")
print("\n".join(lines))
