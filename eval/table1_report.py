#!/usr/bin/python3
"""Assembles the Table I report from what eval/table1.sh left in OUT.

Reads OUT/columns.tsv (per map type: ok, skip or nomodel), OUT/runs.tsv (one line per timed
sam-read run) and the sam-eval --json reports OUT/<type>/{A,B,E}.json (A: the nodes run, B: edges
on the annotated nodes scored with --edges paper, E: end-to-end). Prints the table on stdout and
writes OUT/table1.md. Per map it also counts the pieces (weakly connected components) of the
end-to-end prediction and of the ground truth, and the pairs of destinations (rooms) that the
prediction connects (a directed path), of those the ground truth connects. Standard library only
(run with Debian's /usr/bin/python3).
"""
import argparse
import csv
import datetime
import hashlib
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

TYPES = ["sketch", "floorplan", "satellite", "floorplan-real"]
TITLES = {"sketch": "sketch (hand-drawn)", "floorplan": "floor-plan", "satellite": "satellite",
          "floorplan-real": "floor-plan, real"}
# The map type (sam-read --type, model files) of a column.
MAP_TYPE = {"floorplan-real": "floorplan"}

# The paper's Table I (precision, recall) on its held-out test set; SYSTEM.md section 4.
PAPER = {
    "A": {"sketch": (0.848, 0.975), "floorplan": (0.732, 0.779), "satellite": (0.865, 0.621)},
    "B": {"sketch": (0.754, 0.605), "floorplan": (0.820, 0.643), "satellite": (0.863, 0.751)},
    "C": {"sketch": (0.667, 0.535), "floorplan": (0.630, 0.494), "satellite": (0.761, 0.662)},
}

# Table rows: label, run (which sam-read run / sam-eval report), task in that report.
ROWS = [
    ("(A) nodes", "A", "A"),
    ("(B) edges", "B", "B"),
    ("(C) edges + behaviour", "B", "C"),
    ("end-to-end (A) nodes", "E", "A"),
    ("end-to-end (B) edges", "E", "B"),
    ("end-to-end (C) edges + behaviour", "E", "C"),
]
RUNS = {"A": "nodes (`--stage nodes`)", "B": "edges on the annotated nodes (`--nodes-from`)",
        "E": "end-to-end"}
# Which models a run needs.
NEEDS = {"A": ("node",), "B": ("edge",), "E": ("node", "edge")}


def read_tsv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f, delimiter="\t"))


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None


def read_card(path):
    """The JSON card at the start of a sam model file ("SAM-MODEL 1\\n<length>\\n<json>"), or None."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
        magic, length, rest = head.split(b"\n", 2)
        if not magic.startswith(b"SAM-MODEL"):
            return None
        n = int(length)
        if n > len(rest):
            with open(path, "rb") as f:
                rest = f.read()[len(magic) + len(length) + 2:]
        return json.loads(rest[:n])
    except (OSError, ValueError):
        return None


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def training_maps(card):
    maps = (card or {}).get("training", {}).get("maps", [])
    return [m.get("name", "?") if isinstance(m, dict) else str(m) for m in maps]


def compress_names(names):
    """Names with runs of consecutive numeric suffixes folded: floorplan_000000-000079 (80 maps)."""
    out, run = [], None  # run: [prefix, width, first, last]

    def flush():
        if run:
            p, w, a, b = run
            if b - a < 2:
                out.extend("%s%0*d" % (p, w, i) for i in range(a, b + 1))
            else:
                out.append("%s%0*d-%0*d (%d maps)" % (p, w, a, w, b, b - a + 1))

    for n in names:
        head = n.rstrip("0123456789")
        digits = n[len(head):]
        if digits and run and run[0] == head and run[1] == len(digits) and int(digits) == run[3] + 1:
            run[3] = int(digits)
            continue
        flush()
        run = [head, len(digits), int(digits), int(digits)] if digits else None
        if not digits:
            out.append(n)
    flush()
    return ", ".join(out)


def read_sam(path):
    """(nodes {id: (kind, x, y)}, edges [(src, dst)]) of a SAM GraphML file, or None."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return None
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    keys = {k.get("id"): k.get("attr.name") for k in root.findall("g:key", ns)}
    nodes, edges = {}, []
    for n in root.iter("{%s}node" % ns["g"]):
        d = {keys.get(x.get("key")): x.text for x in n.findall("g:data", ns)}
        nodes[n.get("id")] = (d.get("kind"), float(d.get("x", "nan")), float(d.get("y", "nan")))
    for e in root.iter("{%s}edge" % ns["g"]):
        edges.append((e.get("source"), e.get("target")))
    return nodes, edges


def pieces(sam):
    """Number of weakly connected components and the largest one's size."""
    nodes, edges = sam
    parent = {v: v for v in nodes}

    def find(v):
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    for a, b in edges:
        if a in parent and b in parent:
            parent[find(a)] = find(b)
    sizes = {}
    for v in nodes:
        r = find(v)
        sizes[r] = sizes.get(r, 0) + 1
    return len(sizes), max(sizes.values(), default=0)


def reach_pairs(sam, dests):
    """Ordered pairs (a, b) of the given destination ids with a directed path a -> b."""
    nodes, edges = sam
    out = {}
    for a, b in edges:
        out.setdefault(a, []).append(b)
    pairs = set()
    for a in dests:
        seen, stack = {a}, [a]
        while stack:
            for w in out.get(stack.pop(), []):
                if w not in seen:
                    seen.add(w)
                    stack.append(w)
        pairs |= {(a, b) for b in dests if b != a and b in seen}
    return pairs


def connectivity(pred_path, gt_path):
    """Pieces of the prediction and the ground truth, and the destination pairs the prediction
    connects of those the ground truth connects (destinations matched by position, 1 px), or None."""
    pred, gt = read_sam(pred_path), read_sam(gt_path)
    if pred is None or gt is None:
        return None
    gd = [v for v, (k, _, _) in gt[0].items() if k == "destination"]
    pd = [v for v, (k, _, _) in pred[0].items() if k == "destination"]
    to_gt = {}
    for v in pd:
        _, x, y = pred[0][v]
        near = [g for g in gd if abs(gt[0][g][1] - x) <= 1 and abs(gt[0][g][2] - y) <= 1]
        if near:
            to_gt[v] = near[0]
    want = reach_pairs(gt, gd)
    got = {(to_gt[a], to_gt[b]) for a, b in reach_pairs(pred, list(to_gt))}
    return {"pieces": pieces(pred), "gt_pieces": pieces(gt), "pairs": len(got & want), "gt_pairs": len(want)}


def pr(c):
    return "%.3f / %.3f" % (c["precision"], c["recall"])


def counts(c):
    return "%d tp, %d pred, %d ann" % (c["tp"], c["predicted"], c["annotated"])


class Column:
    """One map type: its status, models and sam-eval reports."""

    def __init__(self, out, models, type_, status):
        self.type = type_
        self.status = status.get("status", "missing") if status else "missing"
        self.message = status.get("message", "") if status else "not run"
        self.model_files = {net: os.path.join(models, "%s_%s.pt" % (MAP_TYPE.get(type_, type_), net))
                            for net in ("node", "edge")}
        self.have = {net: os.path.isfile(p) for net, p in self.model_files.items()}
        self.reports = {run: read_json(os.path.join(out, type_, run + ".json")) for run in RUNS}

    def cell(self, run, task):
        """(text, counts or None) for one table cell."""
        if self.status == "skip":
            return "skipped", None
        if self.status == "missing":
            return "not run", None
        missing = [n for n in NEEDS[run] if not self.have[n]]
        if missing:
            return "no model", None
        rep = self.reports[run]
        if rep is None:
            return "error", None
        return pr(rep["total"][task]), rep["total"][task]

    def maps(self, run):
        rep = self.reports[run]
        return {m["name"]: m for m in rep["maps"]} if rep else {}


def text_table(cols):
    w0 = max(len(r[0]) for r in ROWS) + 2
    w = 15
    lines = ["Table I on validation data: precision / recall, ours beside the paper's (held-out test set)"]
    lines.append(" " * w0 + "".join(TITLES[t].ljust(2 * w) for t in TYPES).rstrip())
    lines.append(("task".ljust(w0) + ("ours".ljust(w) + "paper".ljust(w)) * len(TYPES)).rstrip())
    for label, run, task in ROWS:
        line = label.ljust(w0)
        for t in TYPES:
            text, _ = cols[t].cell(run, task)
            paper = "%.3f / %.3f" % PAPER[task][t] if run != "E" and t in PAPER[task] else "-"
            line += text.ljust(w) + paper.ljust(w)
        lines.append(line.rstrip())
    return "\n".join(lines)


def md_table(cols):
    out = ["| task | " + " | ".join("%s ours | %s paper" % (TITLES[t], TITLES[t]) for t in TYPES) + " |",
           "|---|" + "---|---|" * len(TYPES)]
    for label, run, task in ROWS:
        cells = []
        for t in TYPES:
            text, c = cols[t].cell(run, task)
            if c is not None:
                text = "**%s**<br><sub>%s</sub>" % (text, counts(c))
            cells.append(text)
            cells.append("%.3f / %.3f" % PAPER[task][t] if run != "E" and t in PAPER[task] else "-")
        out.append("| %s | %s |" % (label, " | ".join(cells)))
    return "\n".join(out)


def git_head(path):
    try:
        r = subprocess.run(["git", "-C", path, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        dirty = subprocess.run(["git", "-C", path, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return r.stdout.strip() + (" (with uncommitted changes)" if dirty else "") if r.returncode == 0 else "?"
    except OSError:
        return "?"


def card_summary(card):
    """A few lines on a model card: what it was trained on, how long, what it measured."""
    if card is None:
        return ["card unreadable"]
    tr = card.get("training", {})
    lines = []
    meta = [("type", "%s %s" % (card.get("map_type", card.get("params", {}).get("map_type", "?")),
                                 card.get("model_type", "?"))),
            ("tool", card.get("tool", "?")), ("seed", tr.get("seed", "?")),
            ("training seconds", "%.0f" % tr["seconds"] if isinstance(tr.get("seconds"), (int, float)) else "?")]
    lines.append(", ".join("%s: %s" % kv for kv in meta))
    maps = training_maps(card)
    if maps:
        lines.append("training maps: " + compress_names(maps))
    for k in ("data", "dataset", "synthetic"):
        if k in tr:
            lines.append("training %s: %s" % (k, json.dumps(tr[k])[:300]))
    val = card.get("validation")
    if isinstance(val, dict):
        vm = val.get("maps")
        figs = []
        for task in ("A", "B", "C"):
            if isinstance(val.get(task), dict) and "precision" in val[task]:
                figs.append("(%s) %.3f / %.3f" % (task, val[task]["precision"], val[task]["recall"]))
        if "precision" in val and "recall" in val:
            figs.append("%.3f / %.3f" % (val["precision"], val["recall"]))
        lines.append("card's own validation%s: %s%s" % (
            " on " + compress_names(map(str, vm)) if isinstance(vm, list) else "",
            "; ".join(figs) if figs else "(no figures)",
            " (" + val["protocol"] + ")" if "protocol" in val else ""))
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--models", required=True)
    ap.add_argument("--ref", required=True)
    ap.add_argument("--split", action="append", default=[], help="TYPE=description of its validation maps")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--tool", default="sam-read")
    a = ap.parse_args()

    status = {r["type"]: r for r in read_tsv(os.path.join(a.out, "columns.tsv"))}
    runs = read_tsv(os.path.join(a.out, "runs.tsv"))
    cols = {t: Column(a.out, a.models, t, status.get(t)) for t in TYPES}
    split = dict(s.split("=", 1) for s in a.split)

    table = text_table(cols)
    print(table)
    for t in TYPES:
        c = cols[t]
        if c.status == "skip":
            print("%s: skipped: %s" % (t, c.message))
        elif c.message and c.status == "ok":
            print("%s: %s" % (t, c.message.strip()))
        for net in ("node", "edge"):
            if c.status != "skip" and not c.have[net]:
                print("%s: no %s model (%s)" % (t, net, c.model_files[net]))
    failures = [r for r in runs if r["rc"] != "0"]
    for r in failures:
        print("%s %s (%s): sam-read exit %s" % (r["type"], r["map"], r["run"], r["rc"]))

    repo = os.path.dirname(os.path.abspath(a.models))
    md = ["# Table I reproduction", "",
          "Made by `make -C eval table1` (eval/table1.sh, eval/table1_report.py) on %s UTC, commit %s; "
          "sam-read `--threads %s`, %d CPU cores, load average %.2f at the end." % (
              datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"), git_head(repo), a.threads,
              os.cpu_count() or 0, os.getloadavg()[0]),
          "",
          "Precision / recall, counts summed over each column's maps (micro average), ours beside the "
          "paper's Table I. The paper's figures are on its held-out test set (outside this project); "
          "ours on the validation split below, so the columns compare in layout and task, not data. "
          "(A): changepoints of `sam-read --stage nodes` (the annotated destinations given), Hungarian "
          "matching within 20 px (50 px satellite). (B)/(C): the paper's protocol, edges predicted on the "
          "annotated nodes (`--nodes-from`), compared by node id (`sam-eval --edges paper`). End-to-end: "
          "the whole `sam-read` (predicted changepoints, the annotated destinations), edges carried through "
          "the node matching (`sam-eval --edges end-to-end`); the paper has no such row.", "",
          md_table(cols), ""]
    notes = []
    for t in TYPES:
        c = cols[t]
        if c.status == "skip":
            notes.append("%s: skipped: %s." % (TITLES[t], c.message))
        elif c.message and c.status == "ok":
            notes.append("%s: %s." % (TITLES[t], c.message.strip()))
        for net in ("node", "edge"):
            if c.status != "skip" and not c.have[net]:
                notes.append("%s: no %s model (`%s`)." % (TITLES[t], net, os.path.relpath(c.model_files[net], repo)))
    for r in failures:
        notes.append("%s %s (%s): sam-read failed with exit %s (log: %s/logs/%s.%s.log)." % (
            r["type"], r["map"], r["run"], r["rc"], r["type"], r["map"], r["run"]))
    # Held-out check: a reference map of the split that a model card lists among its training maps.
    for t in TYPES:
        evalmaps = {r["map"] for r in runs if r["type"] == t}
        for net in ("node", "edge"):
            if cols[t].status != "skip" and cols[t].have[net]:
                leak = sorted(set(evalmaps) & set(training_maps(read_card(cols[t].model_files[net]))))
                if leak:
                    notes.append("%s: %s %s among the %s model's training maps: its figures there are not held out."
                                 % (TITLES[t], ", ".join(leak), "is" if len(leak) == 1 else "are", net))
                val = (read_card(cols[t].model_files[net]) or {}).get("validation")
                if isinstance(val, dict) and val.get("tuned") and isinstance(val.get("maps"), list):
                    tuned = sorted(set(evalmaps) & set(map(str, val["maps"])))
                    if tuned:
                        notes.append("%s: the %s model's parameters (threshold, cluster radius) were tuned on %s "
                                     "(its card: validation \"tuned\"): the figures that depend on them are optimistic."
                                     % (TITLES[t], net, compress_names(tuned)))
    if notes:
        md += ["Notes:", ""] + ["- " + n for n in notes] + [""]

    md += ["## Split", "",
           "| column | validation maps |", "|---|---|",
           "| sketch | reference `hand_drawn/` %s (held out from the bundled sketch models) |" % split.get("sketch", "?"),
           "| floor-plan | generated, `%s` (test seeds, datasets/README.md) |" % split.get("floorplan", "?"),
           "| satellite | reference `satmap/` %s |" % split.get("satellite", "?"),
           "| floor-plan, real | the project's annotated real plans, `annotations/` %s (images from the shared data, "
           "read with `--type floorplan`) |" % split.get("floorplan-real", "?"), "",
           "Reference maps from `%s` (imported with `sam-annotate import --type TYPE`)." % a.ref, ""]

    md += ["## Models", ""]
    for t in TYPES:
        for net in ("node", "edge"):
            p = cols[t].model_files[net]
            rel = os.path.relpath(p, repo)
            if not os.path.isfile(p):
                md.append("- `%s`: absent (no model)" % rel)
                continue
            md.append("- `%s` (%.0f KB, sha256 %s)" % (rel, os.path.getsize(p) / 1024, sha256(p)[:12]))
            md += ["  - " + line for line in card_summary(read_card(p))]
    md.append("")

    md += ["## Timing", "",
           "Wall seconds per `sam-read` run (each run loads its models; the pictures and scoring are not timed).", "",
           "| column | run | maps | mean s | max s | total s |", "|---|---|---|---|---|---|"]
    for t in TYPES:
        for run in RUNS:
            sec = [float(r["seconds"]) for r in runs if r["type"] == t and r["run"] == run]
            if sec:
                md.append("| %s | %s | %d | %.2f | %.2f | %.1f |" % (
                    TITLES[t], RUNS[run], len(sec), sum(sec) / len(sec), max(sec), sum(sec)))
    md.append("")

    md += ["## Per map", ""]
    for t in TYPES:
        c = cols[t]
        if c.status in ("skip", "nomodel", "missing"):
            continue
        per = {run: c.maps(run) for run in RUNS}
        sec = {(r["map"], r["run"]): r for r in runs if r["type"] == t}
        names = sorted({r["map"] for r in runs if r["type"] == t})
        md += ["### " + TITLES[t], "",
               "| map | (A) | (B) | (C) | e2e (A) | e2e (B) | e2e (C) | pieces e2e (largest) / truth | "
               "room pairs connected e2e | s nodes | s (B) | s e2e |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        gts = {}
        if os.path.isfile(os.path.join(a.out, t, "maps.tsv")):
            with open(os.path.join(a.out, t, "maps.tsv")) as f:
                gts = {l.split("\t")[0]: l.rstrip("\n").split("\t")[2] for l in f if l.strip()}
        for n in names:
            cells = []
            for _, run, task in ROWS:
                m = per[run].get(n)
                cells.append(pr(m[task]) if m else "-")
            conn = connectivity(os.path.join(a.out, t, "pred", "%s.E.graphml" % n), gts[n]) if n in gts else None
            if conn:
                cells.append("%d (%d) / %d" % (conn["pieces"][0], conn["pieces"][1], conn["gt_pieces"][0]))
                cells.append("%d of %d (%s)" % (conn["pairs"], conn["gt_pairs"],
                                                "%.3f" % (conn["pairs"] / conn["gt_pairs"]) if conn["gt_pairs"] else "-"))
            else:
                cells += ["-", "-"]
            for run in RUNS:
                r = sec.get((n, run))
                cells.append("-" if r is None else ("%.2f" % float(r["seconds"]) if r["rc"] == "0"
                                                    else "exit " + r["rc"]))
            md.append("| %s | %s |" % (n, " | ".join(cells)))
        md.append("")
        pics = [(n, run) for n in names for run in ("B", "E")
                if os.path.isfile(os.path.join(a.out, t, "draw", "%s.%s.png" % (n, run)))]
        if pics:
            md += ["Diff overlays (`sam-annotate draw MAP PRED --diff GT`), (B) predictions then end-to-end:", ""]
            for n, run in pics:
                md.append("![%s %s](%s/draw/%s.%s.png)" % (n, "(B)" if run == "B" else "end-to-end", t, n, run))
            md.append("")

    with open(os.path.join(a.out, "table1.md"), "w") as f:
        f.write("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
