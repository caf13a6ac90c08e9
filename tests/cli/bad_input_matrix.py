#!/usr/bin/python3
"""The bad-input matrix (issue 16): every tool, every input it takes, every kind of bad input.

Builds the bad inputs into a temporary folder (good ones from the bundled example and from the
tools themselves; nothing big is committed), runs each (tool, input, fault) case and checks what
docs/tools.md promises for bad input:

  - exit code 1 (2 for usage errors), no signal, no hang (a timeout per run);
  - stderr is one line `TOOL: error: FILE: fault` (or `FILE:LINE: fault`) naming the bad file,
    with no raw library output and no backtrace;
  - stdout is empty (no partial data);
  - no output file and no hidden `.NAME.tmp-XXXXXX` file is left behind (each run writes into an
    empty folder of its own, which must still be empty after it);
  - the secret that external entities point at appears in no output or message.

Each group ends with control runs on the good inputs (exit 0), so that a case cannot pass because
the fixture itself is broken.

Usage: bad_input_matrix.py --tools DIR --source DIR [--group NAME]... [--list] [-k SUBSTRING] [-v]
ctest runs one group per test (tests/cli/CMakeLists.txt). Exit 0 when every case behaves (or is
an expected failure, below), 1 otherwise, naming every failing case.
Needs PIL (Debian python3-pil) for the JPEG and TIFF inputs: run it with /usr/bin/python3.
"""

import argparse
import concurrent.futures
import fnmatch
import functools
import json
import os
import random
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

TIMEOUT_S = 60
MEMORY_CAP = 4 << 30  # address space per run: bad input must not need more
SECRET = "SAM-SECRET-7f3a9c1e"

# Known failures, being fixed elsewhere (the lead's files: lib/src/io/file.cpp, image.cpp,
# lib/src/nn/model_file.cpp, tools/sam-read/main.cpp, and lib/src/nodes/predict.cpp, which the lead
# has open). fnmatch patterns over case names -> why. A listed case that passes is reported as
# UNEXPECTED PASS and fails the run: remove it from here when its fix lands.
_TIFF_WARNING = ("OpenCV's own TIFF warning ('[ WARN:0@...] global ./modules/imgcodecs/...') inside the message "
                 "(io::read_image, lib/src/io/image.cpp; sam-annotate osm reads through GDAL and is not affected)")
EXPECTED_FAILURES = {
}

# ----------------------------------------------------------------------------------------------
# Inputs


class Fixtures:
    """Good and bad inputs, built on first use into one folder (shared by the cases of a run)."""

    def __init__(self, root, tools, source):
        self.root = root
        self.tools = tools
        self.source = source
        self.cross_dir = os.path.join(source, "examples", "cross")
        os.makedirs(root, exist_ok=True)

    def path(self, name):
        return os.path.join(self.root, name)

    def write(self, name, data):
        p = self.path(name)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())
        return p

    def tool(self, name):
        return os.path.join(self.tools, name, name)

    def model(self, name):
        return os.path.join(self.source, "models", name)

    # --- good inputs --------------------------------------------------------------------------

    @functools.cached_property
    def cross_png(self):
        return os.path.join(self.cross_dir, "cross.png")

    @functools.cached_property
    def cross_json(self):
        return os.path.join(self.cross_dir, "cross_graph.json")

    @functools.cached_property
    def destinations(self):
        return os.path.join(self.cross_dir, "destinations.txt")

    @functools.cached_property
    def cross_graphml(self):
        out = self.path("good/cross.graphml")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        subprocess.run([self.tool("sam-annotate"), "import", self.cross_json, "--image", self.cross_png, "--type", "sketch",
                        "-o", out, "--overwrite"], check=True)
        return out

    @functools.cached_property
    def cross_text(self):
        with open(self.cross_graphml, encoding="utf-8") as f:
            return f.read()

    @functools.cached_property
    def satellite(self):
        """A generated satellite map with mask, GeoTIFF and OSM roads (sam-synth, seed 3)."""
        out = self.path("good/sat")
        subprocess.run([self.tool("sam-synth"), "--type", "satellite", "--seed", "3", "--masks", "--georef", "--out", out,
                        "--overwrite", "-q"], check=True, stdout=subprocess.DEVNULL)
        stem = os.path.join(out, "satellite_000003")
        return {k: stem + ext for k, ext in (("png", ".png"), ("mask", "_mask.png"), ("tif", ".tif"), ("osm", ".osm"),
                                             ("graphml", ".graphml"))}

    @functools.cached_property
    def geo_graphml(self):
        """A georeferenced SAM (sam-annotate osm on the generated satellite map)."""
        out = self.path("good/geo.graphml")
        s = self.satellite
        subprocess.run([self.tool("sam-annotate"), "osm", s["osm"], s["tif"], "-o", out, "--overwrite"], check=True, stderr=subprocess.DEVNULL)
        return out

    @functools.cached_property
    def train_dir(self):
        """A reference-layout training folder: the example map and its annotation."""
        d = self.path("good/train")
        os.makedirs(d, exist_ok=True)
        for name in ("cross.png", "cross_graph.json"):
            shutil.copy(os.path.join(self.cross_dir, name), d)
        return d

    @functools.cached_property
    def eval_manifest(self):
        return self.write("good/eval.csv", f"pred,gt\n{self.cross_graphml},{self.cross_graphml},cross\n")

    # --- bad files ----------------------------------------------------------------------------

    def missing(self, ext):
        return self.path(f"missing/nothing{ext}")  # the folder is never created

    def empty(self, ext):
        return self.write(f"bad/empty{ext}", b"")

    def directory(self, ext):
        p = self.path(f"bad/dir{ext}")
        os.makedirs(p, exist_ok=True)
        return p

    def text(self, ext):
        return self.write(f"bad/text{ext}", "this is a text file, not what its name says\n")

    def random_bytes(self, ext, n=4096):
        rng = random.Random(16)
        return self.write(f"bad/random{ext}", bytes(rng.randrange(256) for _ in range(n)))

    def non_utf8_text(self, ext):
        return self.write(f"bad/non_utf8{ext}", b"\xff\xfe\x80 \xc3\x28 \xed\xa0\x80\n" * 8)

    def text_fault(self, fault, ext):
        """A bad file for a text input (a list, a manifest)."""
        return {"missing": self.missing, "empty": self.empty, "directory": self.directory, "non_utf8": self.non_utf8_text,
                "random": self.random_bytes, "words": self.text}[fault](ext)

    def truncated_copy(self, src, name, fraction=0.5):
        with open(src, "rb") as f:
            data = f.read()
        return self.write(f"bad/{name}", data[: int(len(data) * fraction)])

    # images

    @functools.cached_property
    def _cross_bytes(self):
        with open(self.cross_png, "rb") as f:
            return f.read()

    @staticmethod
    def png_bytes(width, height, row_byte=b"\xff", level=9, row_of=None):
        """A grey PNG written by hand (zlib streams the rows: 20000 x 20000 costs a second, not 400 MB);
        row_of(y) gives row y's pixels, else every pixel is row_byte."""
        def chunk(tag, data):
            return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

        c = zlib.compressobj(level)
        row = b"\x00" + row_byte * width
        idat = b"".join(c.compress(b"\x00" + row_of(y) if row_of else row) for y in range(height)) + c.flush()
        return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", idat) + chunk(b"IEND", b""))

    @functools.cached_property
    def cross_mask(self):
        """A road mask of the example map's size (600 x 400): a crossing of two 30 px roads."""
        def row(y):
            if 185 <= y < 215:
                return b"\xff" * 600
            return b"\x00" * 285 + b"\xff" * 30 + b"\x00" * 285
        return self.write("good/cross_mask.png", self.png_bytes(600, 400, row_of=row))

    @functools.cached_property
    def cross_jpeg(self):
        return self._convert(self.cross_png, "good/cross.jpeg", "JPEG")

    @functools.cached_property
    def cross_tiff(self):
        return self._convert(self.cross_png, "good/cross.tif", "TIFF")

    def _convert(self, src, name, fmt):
        """JPEG/TIFF copies through PIL (in /usr/bin/python3; the pyenv python has none)."""
        out = self.path(name)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        code = "import sys; from PIL import Image; Image.open(sys.argv[1]).convert('L').save(sys.argv[2], sys.argv[3])"
        subprocess.run([sys.executable, "-c", code, src, out, fmt], check=True)
        return out

    def image(self, fault, ext=".png"):
        """A bad image for an image input: the path, named with `ext` where the fault allows."""
        if fault == "missing":
            return self.missing(ext)
        if fault == "empty":
            return self.empty(ext)
        if fault == "directory":
            return self.directory(ext)
        if fault == "text_as_png":
            return self.text(".png")
        if fault == "truncated_png":
            return self.truncated_copy(self.cross_png, "truncated.png")
        if fault == "corrupt_png":  # IHDR intact, image data overwritten (CRC and zlib stream broken)
            data = bytearray(self._cross_bytes)
            rng = random.Random(3)
            for i in range(60, len(data) - 20):
                data[i] = rng.randrange(256)
            return self.write("bad/corrupt.png", bytes(data))
        if fault == "truncated_jpeg":
            return self.truncated_copy(self.cross_jpeg, "truncated.jpeg")
        if fault == "truncated_jpeg_eoi":  # cut in half, end-of-image marker appended
            with open(self.cross_jpeg, "rb") as f:
                data = f.read()
            return self.write("bad/truncated_eoi.jpeg", data[: len(data) // 2] + b"\xff\xd9")
        if fault == "corrupt_jpeg":  # the start-of-frame header says 0 lines
            with open(self.cross_jpeg, "rb") as f:
                data = bytearray(f.read())
            i = data.find(b"\xff\xc0")
            data[i + 5:i + 7] = b"\x00\x00"
            return self.write("bad/corrupt.jpeg", bytes(data))
        if fault == "truncated_tiff":
            return self.truncated_copy(self.cross_tiff, "truncated.tif", 0.3)
        if fault == "corrupt_tiff":  # first IFD offset beyond the end of the file
            with open(self.cross_tiff, "rb") as f:
                data = bytearray(f.read())
            fmt = "<I" if data[:2] == b"II" else ">I"
            data[4:8] = struct.pack(fmt, len(data) + 4096)
            return self.write("bad/corrupt.tif", bytes(data))
        if fault == "tiny_png":
            return self.write("bad/tiny.png", self.png_bytes(1, 1))
        if fault == "huge_png":
            p = self.path("bad/huge.png")
            if not os.path.exists(p):
                self.write("bad/huge.png", self.png_bytes(20000, 20000, level=1))
            return p
        raise KeyError(fault)

    # GraphML

    def graphml(self, fault):
        t = self.cross_text
        head = '<?xml version="1.0" encoding="UTF-8"?>\n'
        if fault == "missing":
            return self.missing(".graphml")
        if fault == "empty":
            return self.empty(".graphml")
        if fault == "directory":
            return self.directory(".graphml")
        if fault == "truncated":
            return self.write("bad/truncated.graphml", t[: len(t) // 2])
        if fault == "not_xml":
            return self.text(".graphml")
        if fault == "wrong_root":
            return self.write("bad/wrong_root.graphml", head + "<svg><graph/></svg>\n")
        if fault == "dangling_edge":
            return self.write("bad/dangling.graphml", re.sub(r'target="n\d+"', 'target="n999"', t, count=1))
        if fault == "duplicate_node":
            extra = '<node id="n0">\n      <data key="n_kind">changepoint</data>\n      <data key="n_x">10</data>\n      <data key="n_y">10</data>\n    </node>\n    <node id="n1">'
            return self.write("bad/dup_node.graphml", t.replace('<node id="n1">', extra, 1))
        if fault == "duplicate_edge":
            ids = re.findall(r'<edge id="([^"]+)"', t)
            return self.write("bad/dup_edge.graphml", t.replace(f'<edge id="{ids[1]}"', f'<edge id="{ids[0]}"', 1))
        if fault in ("nan", "inf", "huge_coordinate"):
            value = {"nan": "NaN", "inf": "inf", "huge_coordinate": "1e308"}[fault]
            return self.write(f"bad/{fault}.graphml", re.sub(r'<data key="n_x">[^<]*<', f'<data key="n_x">{value}<', t, count=1))
        if fault == "not_a_number":
            return self.write("bad/nan_text.graphml", re.sub(r'<data key="n_x">[^<]*<', '<data key="n_x">twelve<', t, count=1))
        if fault == "deep_nesting":
            n = 100000
            return self.write("bad/deep.graphml", head + "<graphml>" + "<a>" * n + "</a>" * n + "</graphml>\n")
        if fault == "entity_expansion":
            ents = '<!ENTITY l0 "lollollollollollollollollollol">' + "".join(
                f'<!ENTITY l{i} "{("&l%d;" % (i - 1)) * 10}">' for i in range(1, 10))
            return self.write("bad/laughs.graphml", head + f"<!DOCTYPE graphml [{ents}]>\n" +
                              t.split("\n", 1)[1].replace("<data key=\"g_image\">cross.png", "<data key=\"g_image\">&l9;"))
        if fault == "external_entity":
            secret = self.write("bad/secret.txt", SECRET + "\n")
            return self.write("bad/xxe.graphml", head + f'<!DOCTYPE graphml [<!ENTITY xxe SYSTEM "file://{secret}">]>\n' +
                              t.split("\n", 1)[1].replace("<data key=\"g_image\">cross.png", "<data key=\"g_image\">&xxe;"))
        if fault == "non_utf8":
            return self.write("bad/non_utf8.graphml", t.encode().replace(b'<node id="n1">', b'<node id="n\xff\xfe1">', 1))
        raise KeyError(fault)

    # reference JSON

    @functools.cached_property
    def cross_json_doc(self):
        with open(self.cross_json, encoding="utf-8") as f:
            return json.load(f)

    def reference_json(self, fault):
        doc = self.cross_json_doc
        if fault == "missing":
            return self.missing("_graph.json")
        if fault == "empty":
            return self.empty("_graph.json")
        if fault == "directory":
            return self.directory("_graph.json")
        if fault == "truncated":
            return self.truncated_copy(self.cross_json, "truncated_graph.json")
        if fault == "not_json":
            return self.text("_graph.json")
        if fault == "non_utf8":
            return self.write("bad/non_utf8_graph.json", json.dumps(doc).encode().replace(b'"cross"', b'"cr\xff\xfeoss"', 1))
        if fault == "missing_field":
            d = {k: v for k, v in doc.items() if k != "graph_node_pos"}
            return self.write("bad/missing_field_graph.json", json.dumps(d))
        if fault == "wrong_type":
            d = dict(doc, graph_node_pos="everywhere")
            return self.write("bad/wrong_type_graph.json", json.dumps(d))
        if fault == "wrong_element_type":
            d = dict(doc, graph_node_pos=[["a", "b", 1, 2, 3]] + doc["graph_node_pos"][1:])
            return self.write("bad/wrong_element_graph.json", json.dumps(d))
        if fault == "not_an_object":
            return self.write("bad/array_graph.json", "[1, 2, 3]\n")
        if fault in ("nan", "huge_number"):
            lit = {"nan": "NaN", "huge_number": "1e999"}[fault]
            text = json.dumps(doc)
            text = re.sub(r'"graph_node_pos": \[\[[-0-9.e]+', f'"graph_node_pos": [[{lit}', text, count=1)
            return self.write(f"bad/{fault}_graph.json", text)
        if fault == "deep_nesting":
            return self.write("bad/deep_graph.json", '{"graph_node_pos": ' + "[" * 200000 + "]" * 200000 + "}")
        raise KeyError(fault)

    # models

    def model_file(self, fault, good, wrong):
        """A bad model file for an input whose good model is `good` (and `wrong` is another kind)."""
        ext = os.path.splitext(good)[1]
        if fault == "missing":
            return self.missing(ext)
        if fault == "empty":
            return self.empty(ext)
        if fault == "directory":
            return self.directory(ext)
        if fault == "text":
            return self.text(ext)
        if fault == "random":
            return self.random_bytes(ext, 65536)
        if fault == "truncated":
            return self.truncated_copy(good, "truncated_" + os.path.basename(good))
        if fault == "truncated_header":
            return self.truncated_copy(good, "truncated_header_" + os.path.basename(good), 0.0001)
        if fault == "wrong_type":
            return wrong
        if fault == "flipped_weights":  # bytes near the end (weights, not the header or card) flipped
            with open(good, "rb") as f:
                data = bytearray(f.read())
            for i in range(len(data) - 5000, len(data) - 4000, 7):
                data[i] ^= 0x5A
            return self.write("bad/flipped_" + os.path.basename(good), bytes(data))
        if fault == "flipped_weight_byte":  # one bit of one byte in the middle of the weights
            data = bytearray(self._model_bytes(good))
            start = self._weights_offset(good)
            data[(start + len(data)) // 2] ^= 0x01
            return self.write("bad/flipped_byte_" + os.path.basename(good), bytes(data))
        if fault in CARD_FAULTS:
            data = self._model_bytes(good)
            nl1 = data.index(b"\n")
            nl2 = data.index(b"\n", nl1 + 1)
            card_len = int(data[nl1 + 1:nl2])
            card = data[nl2 + 1:nl2 + 1 + card_len]
            rest = data[nl2 + 1 + card_len:]
            if fault == "corrupt_card":  # the card's JSON broken (its first brace overwritten), its length kept
                card = b"#" + card[1:]
            elif fault == "card_length":  # the length line says 10 bytes more than the card has
                return self.write("bad/card_length_" + os.path.basename(good),
                                  data[:nl1 + 1] + str(card_len + 10).encode() + data[nl2:])
            elif fault == "card_not_object":  # well-formed JSON, not a card
                card = b"[1, 2, 3]"
            elif fault == "card_weights_hash":  # the card's weights hash changed, the weights kept
                card = re.sub(rb'("weights_fnv1a64": *")([0-9a-f])', lambda m: m.group(1) + (b"1" if m.group(2) != b"1" else b"2"), card, count=1)
            elif fault == "card_non_utf8":
                card = card.replace(b'"', b'"\xff\xfe', 1)
            elif fault == "card_deep_nesting":  # a valid card with one member nested 100000 deep
                card = card.rstrip()[:-1] + b', "x": ' + b"[" * 100000 + b"]" * 100000 + b"}"
            return self.write(f"bad/{fault}_" + os.path.basename(good),
                              data[:nl1 + 1] + str(len(card)).encode() + b"\n" + card + rest)
        raise KeyError(fault)

    def _model_bytes(self, path):
        with open(path, "rb") as f:
            return f.read()

    def _weights_offset(self, path):
        data = self._model_bytes(path)
        nl1 = data.index(b"\n")
        nl2 = data.index(b"\n", nl1 + 1)
        return nl2 + 1 + int(data[nl1 + 1:nl2]) + 1


# ----------------------------------------------------------------------------------------------
# Cases


class Case:
    """One run. expect: 'error' (exit 1, the message on stderr), 'usage' (exit 2), 'invalid' (sam-annotate
    validate: exit 1, the report on stdout), 'value' (input that is well-formed but odd, such as a node at
    1e308: either accepted, exit 0 with a clean stderr, or refused as an 'error'), 'ok' (control: exit 0) or
    'survive' (exit 0, no crash: bad records that a stream skips by design). bad: the file the message must
    name (ending in '/': a file in that folder)."""

    def __init__(self, group, name, tool, args, expect="error", bad=None, stdin=None, server=False):
        self.group, self.name, self.tool, self.args, self.expect = group, f"{group}.{name}", tool, args, expect
        self.bad, self.stdin, self.server = bad, stdin, server


def _one_page_pdf(width_pt=288, height_pt=144):
    """A valid one-page PDF (a filled rectangle), its xref offsets computed."""
    content = b"0 0 0 rg\n0 0 72 144 re f\n"
    objects = [b"<< /Type /Catalog /Pages 2 0 R >>", b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
               b"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %d %d] /Contents 4 0 R >>" % (width_pt, height_pt),
               b"<< /Length %d >>\nstream\n" % len(content) + content + b"endstream"]
    pdf, offsets = b"%PDF-1.4\n", []
    for i, o in enumerate(objects):
        offsets.append(len(pdf))
        pdf += b"%d 0 obj\n" % (i + 1) + o + b"\nendobj\n"
    xref = len(pdf)
    pdf += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objects) + 1) + b"".join(b"%010d 00000 n \n" % o for o in offsets)
    return pdf + b"trailer\n<< /Size %d /Root 1 0 R >>\nstartxref\n%d\n%%%%EOF\n" % (len(objects) + 1, xref)


def _archive_faults(fx):
    """(name, file, extra options) of sam-read's PDF and page faults."""
    pdf = _one_page_pdf()
    rng = random.Random(5)
    # A TIFF header declaring 20000 x 20000 of 8-bit grey, one strip, no pixel data.
    entries = [(256, 4, 20000), (257, 4, 20000), (258, 3, 8), (259, 3, 1), (262, 3, 1), (273, 4, 200), (277, 3, 1),
               (278, 4, 20000), (279, 4, 400000000)]
    tiff = b"II*\x00" + struct.pack("<I", 8) + struct.pack("<H", len(entries))
    for tag, typ, value in entries:
        tiff += struct.pack("<HHI", tag, typ, 1) + (struct.pack("<HH", value, 0) if typ == 3 else struct.pack("<I", value))
    tiff += struct.pack("<I", 0)
    return [("truncated_pdf", fx.write("bad/truncated.pdf", pdf[:len(pdf) // 2]), []),
            ("corrupt_pdf", fx.write("bad/corrupt.pdf", b"%PDF-1.4\n" + bytes(rng.randrange(256) for _ in range(2000))), []),
            ("pdf_page_missing", fx.write("good/one_page.pdf", pdf), ["--page", "2"]),
            ("pdf_page_huge", fx.write("good/a0.pdf", _one_page_pdf(2384, 3370)), ["--dpi", "1200"]),
            ("huge_tiff", fx.write("bad/huge.tif", tiff), [])]


IMAGE_FAULTS = ["missing", "empty", "directory", "text_as_png", "truncated_png", "corrupt_png", "truncated_jpeg",
                "truncated_jpeg_eoi", "corrupt_jpeg", "truncated_tiff", "corrupt_tiff", "tiny_png", "huge_png"]
# Faults every file input gets.
FILE_FAULTS = ["missing", "empty", "directory"]
GRAPHML_FAULTS = FILE_FAULTS + ["truncated", "not_xml", "wrong_root", "dangling_edge", "duplicate_node", "duplicate_edge",
                                "nan", "inf", "huge_coordinate", "not_a_number", "deep_nesting", "entity_expansion",
                                "external_entity", "non_utf8"]
# Well-formed GraphML that a tool may accept where its meaning allows (a node far outside the map is
# still a node; edge ids carry no meaning outside sam-nav): expect 'value' rather than 'error'.
GRAPHML_VALUE_FAULTS = ["huge_coordinate", "duplicate_edge"]


JSON_FAULTS = FILE_FAULTS + ["truncated", "not_json", "non_utf8", "missing_field", "wrong_type", "wrong_element_type",
                             "not_an_object", "nan", "huge_number", "deep_nesting"]
MODEL_FAULTS = FILE_FAULTS + ["text", "random", "truncated", "truncated_header", "wrong_type", "flipped_weights"]
# Damaged cards (sam-model reads nothing but the envelope and the card, so it gets these too).
CARD_FAULTS = ["corrupt_card", "card_length", "card_not_object", "card_weights_hash", "card_non_utf8", "card_deep_nesting"]
TEXT_FAULTS = FILE_FAULTS + ["non_utf8", "random"]


def graphml_expect(fault):
    return "value" if fault in GRAPHML_VALUE_FAULTS else "error"


def cases_for(group, fx):
    """The cases of one group (a tool or subcommand). Output paths are relative: each run's working
    folder is an empty folder of its own."""
    c = []
    add = lambda name, tool, args, **kw: c.append(Case(group, name, tool, args, **kw))  # noqa: E731

    if group == "sam-read":
        base = ["--type", "sketch", "-o", "out.graphml"]
        add("control", "sam-read", base + [fx.cross_png, "--destinations", fx.destinations], expect="ok")
        for f in IMAGE_FAULTS:
            p = fx.image(f)
            add(f"map.{f}", "sam-read", base + [p], bad=p)
        # The inputs archives hold (issue 12 part 2): PDF and TIFF pages through GDAL.
        for name, p, extra in _archive_faults(fx):
            add(f"map.{name}", "sam-read", base + extra + [p], bad=p)
        for opt, good, wrong in (("--model", fx.model("sketch_node.pt"), fx.model("sketch_edge.pt")),
                                 ("--edge-model", fx.model("sketch_edge.pt"), fx.model("sketch_node.pt"))):
            for f in MODEL_FAULTS:
                p = fx.model_file(f, good, wrong)
                add(f"{opt[2:]}.{f}", "sam-read", base + [opt, p, fx.cross_png], bad=p)
            p = fx.model_file("wrong_type", good, fx.model("gln_sls.gln"))
            add(f"{opt[2:]}.gln_model", "sam-read", base + [opt, p, fx.cross_png], bad=p)
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"nodes-from.{f}", "sam-read", base + ["--nodes-from", p, fx.cross_png], bad=p, expect=graphml_expect(f))
        # (an empty list of destinations is a valid, if odd, input)
        for f in ["missing", "directory", "non_utf8", "random", "nan", "huge_coordinate", "one_number", "words"]:
            if f in TEXT_FAULTS:
                p = fx.text_fault(f, ".txt")
            else:
                p = fx.write(f"bad/destinations_{f}.txt",
                             {"nan": "62 200\nnan 200\n", "huge_coordinate": "62 200\n1e308 200\n", "one_number": "62\n",
                              "words": "left of the door\n"}[f])
            add(f"destinations.{f}", "sam-read", base + ["--destinations", p, fx.cross_png], bad=p)
        # outputs that cannot be written: nothing may be left of the others
        add("output.missing_folder", "sam-read", ["--type", "sketch", "-o", "no/such/out.graphml", fx.cross_png],
            bad="no/such/out.graphml")
        add("scores.missing_folder", "sam-read", base + ["--scores", "no/such/scores.png", fx.cross_png],
            bad="no/such/scores.png")
        add("draw.missing_folder", "sam-read", base + ["--draw", "no/such/draw.png", fx.cross_png], bad="no/such/draw.png")

    elif group == "sam-annotate.import":
        base = ["import", "-o", "out.graphml", "--type", "sketch"]
        add("control", "sam-annotate", base + [fx.cross_json, "--image", fx.cross_png], expect="ok")
        for f in JSON_FAULTS:
            p = fx.reference_json(f)
            add(f"annotation.{f}", "sam-annotate", base + [p, "--image", fx.cross_png], bad=p)
        for f in IMAGE_FAULTS:
            if f == "tiny_png":
                continue  # only the height is read; nodes outside a 1 x 1 image are the validator's business
            p = fx.image(f)
            # import reads only the image's size: damage after the header, or a size no map could be read at, may pass
            expect = "value" if f in ("corrupt_png", "truncated_jpeg_eoi", "huge_png") else "error"
            add(f"image.{f}", "sam-annotate", base + [fx.cross_json, "--image", p], bad=p, expect=expect)

    elif group == "sam-annotate.export":
        base = ["export", "-o", "out.json"]
        add("control", "sam-annotate", base + [fx.cross_graphml], expect="ok")
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"sam.{f}", "sam-annotate", base + [p], bad=p, expect=graphml_expect(f))

    elif group == "sam-annotate.validate":
        # validate reports an invalid SAM on stdout (exit 1); a file it cannot read (a repeated node id
        # included: edges could not tell which node they name) is an error on stderr
        add("control", "sam-annotate", ["validate", fx.cross_graphml], expect="ok")
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            if f in ("nan", "inf", "huge_coordinate", "duplicate_edge"):
                add(f"sam.{f}", "sam-annotate", ["validate", p], expect="invalid", bad=p)
            else:
                add(f"sam.{f}", "sam-annotate", ["validate", p], bad=p)

    elif group == "sam-annotate.draw":
        base = ["draw", "-o", "out.png"]
        add("control", "sam-annotate", base + [fx.cross_png, fx.cross_graphml], expect="ok")
        add("control_svg_diff", "sam-annotate", ["draw", "-o", "out.svg", fx.cross_png, fx.cross_graphml, "--diff",
                                                 fx.cross_graphml], expect="ok")
        for f in IMAGE_FAULTS:
            p = fx.image(f)
            # a 1 x 1 map is the wrong map for the SAM, which records 600 x 400: the SAM is named
            add(f"map.{f}", "sam-annotate", base + [p, fx.cross_graphml], bad=fx.cross_graphml if f == "tiny_png" else p)
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"sam.{f}", "sam-annotate", base + [fx.cross_png, p], bad=p, expect=graphml_expect(f))
            add(f"diff.{f}", "sam-annotate", ["draw", "-o", "out.svg", fx.cross_png, fx.cross_graphml, "--diff", p], bad=p, expect=graphml_expect(f))

    elif group == "sam-annotate.edit":
        base = ["edit", "-o", "out.graphml", "--bidirectional"]
        add("control", "sam-annotate", base + [fx.cross_graphml], expect="ok")
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"sam.{f}", "sam-annotate", base + [p], bad=p, expect=graphml_expect(f))
        for f in IMAGE_FAULTS:
            p = fx.image(f)
            if f == "tiny_png":
                continue  # a 1 x 1 map with no SAM is a valid start (from nothing)
            add(f"serve_map.{f}", "sam-annotate", ["edit", "--serve", "-o", "out.graphml", p], bad=p, server=True)
        for f in ("missing", "empty", "directory", "truncated", "dangling_edge", "external_entity"):
            p = fx.graphml(f)
            add(f"serve_sam.{f}", "sam-annotate", ["edit", "--serve", "-o", "out.graphml", fx.cross_png, p], bad=p, server=True)

    elif group == "sam-annotate.osm":
        s = fx.satellite
        base = ["osm", "-o", "out.graphml"]
        add("control", "sam-annotate", base + [s["osm"], s["tif"]], expect="ok")
        with open(s["osm"], encoding="utf-8") as f:
            osm = f.read()
        osm_bad = {
            "missing": fx.missing(".osm"), "empty": fx.empty(".osm"), "directory": fx.directory(".osm"),
            "truncated": fx.write("bad/truncated.osm", osm[: len(osm) // 2]),
            "not_xml": fx.text(".osm"),
            "non_utf8": fx.write("bad/non_utf8.osm", osm.encode().replace(b"<way ", b"<way \xff\xfe ", 1)),
            "deep_nesting": fx.write("bad/deep.osm", '<?xml version="1.0"?>\n<osm version="0.6">' + "<a>" * 100000 +
                                     "</a>" * 100000 + "</osm>\n"),
            "corrupt_bz2": fx.write("bad/corrupt.osm.bz2", b"BZh91AY&SY" + bytes(random.Random(5).randrange(256)
                                                                                  for _ in range(2000))),
            "corrupt_pbf": fx.random_bytes(".osm.pbf", 3000),
            "nan_coordinate": fx.write("bad/nan.osm", re.sub(r'lat="[^"]*"', 'lat="nan"', osm, count=1)),
        }
        decl, rest = osm.split("\n", 1) if osm.startswith("<?xml") else ('<?xml version="1.0"?>', osm)
        ents = '<!ENTITY l0 "lollollollollollollollollollol">' + "".join(
            f'<!ENTITY l{i} "{("&l%d;" % (i - 1)) * 10}">' for i in range(1, 10))
        osm_bad["entity_expansion"] = fx.write("bad/laughs.osm", decl + f"\n<!DOCTYPE osm [{ents}]>\n" +
                                               re.sub(r'(<tag k="highway" v=")[^"]*', r"\1&l9;", rest, count=1))
        secret = fx.write("bad/secret.txt", SECRET + "\n")
        osm_bad["external_entity"] = fx.write("bad/xxe.osm", decl + f'\n<!DOCTYPE osm [<!ENTITY xxe SYSTEM "file://{secret}">]>\n' +
                                              re.sub(r'(<tag k="highway" v=")[^"]*', r"\1&xxe;", rest, count=1))
        for f, p in osm_bad.items():
            add(f"osm.{f}", "sam-annotate", base + [p, s["tif"]], bad=p)
        for f in IMAGE_FAULTS:
            if f in ("tiny_png",):
                continue
            p = fx.image(f, ".tif")
            add(f"image.{f}", "sam-annotate", base + [s["osm"], p], bad=p)
        add("image.no_georeference", "sam-annotate", base + [s["osm"], s["png"]], bad=s["png"])
        for f in TEXT_FAULTS + ["words"]:
            p = fx.text_fault(f, ".wld")
            add(f"world-file.{f}", "sam-annotate", base + [s["osm"], s["png"], "--world-file", p, "--crs", "EPSG:32648"],
                bad=p)
        for f in ["missing", "directory", "non_utf8", "random", "words", "nan"]:
            p = fx.write("bad/nan_dest.txt", "nan,1.3\n") if f == "nan" else fx.text_fault(f, ".txt")
            add(f"destinations.{f}", "sam-annotate", base + [s["osm"], s["tif"], "--destinations", p], bad=p)
        add("junctions.missing_folder", "sam-annotate", base + [s["osm"], s["tif"], "--junctions", "no/such/j.csv"],
            bad="no/such/j.csv")

    elif group == "sam-annotate.from-mask":
        s = fx.satellite
        base = ["from-mask", "-o", "out.graphml"]
        add("control", "sam-annotate", base + [s["png"], s["mask"]], expect="ok")
        add("control_cross", "sam-annotate", base + [fx.cross_png, fx.cross_mask], expect="ok")
        for f in IMAGE_FAULTS:
            p = fx.image(f)
            # the image gives only its name and size: damage after the header may pass; 1 x 1 and 20000 x 20000
            # are the wrong size for the mask, which is named
            expect = "value" if f in ("corrupt_png", "truncated_jpeg_eoi") else "error"
            add(f"image.{f}", "sam-annotate", base + [p, fx.cross_mask],
                bad=fx.cross_mask if f in ("tiny_png", "huge_png") else p, expect=expect)
            add(f"mask.{f}", "sam-annotate", base + [fx.cross_png, p], bad=p)
        add("mask.other_size", "sam-annotate", base + [s["png"], fx.cross_mask], bad=fx.cross_mask)
        blank = fx.write("bad/blank_mask.png", fx.png_bytes(600, 400, row_byte=b"\x00"))
        add("mask.no_road", "sam-annotate", base + [fx.cross_png, blank], bad=blank)

    elif group == "sam-annotate.export-geo":
        base = ["export-geo", "-o", "out.geojson"]
        add("control", "sam-annotate", base + [fx.geo_graphml], expect="ok")
        add("sam.not_georeferenced", "sam-annotate", base + [fx.cross_graphml], bad=fx.cross_graphml)
        geo = open(fx.geo_graphml, encoding="utf-8").read()
        for name, repl in (("bad_crs", (r'(<data key="g_crs">)[^<]*', r"\1EPSG:999999")),
                           ("bad_geotransform", (r'(<data key="g_geotransform">)[^<]*', r"\1one,two")),
                           ("nan_geotransform", (r'(<data key="g_geotransform">)[^<]*', r"\1nan,1,0,nan,0,-1"))):
            p = fx.write(f"bad/geo_{name}.graphml", re.sub(repl[0], repl[1], geo, count=1))
            add(f"sam.{name}", "sam-annotate", base + [p], bad=p)
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"sam.{f}", "sam-annotate", base + [p], bad=p, expect=graphml_expect(f))

    elif group == "sam-eval":
        g = fx.cross_graphml
        add("control", "sam-eval", [g, g], expect="ok")
        add("control_manifest", "sam-eval", ["--manifest", fx.eval_manifest], expect="ok")
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"pred.{f}", "sam-eval", [p, g], bad=p, expect=graphml_expect(f))
            add(f"gt.{f}", "sam-eval", [g, p], bad=p, expect=graphml_expect(f))
        for f in TEXT_FAULTS:
            p = fx.text_fault(f, ".csv")
            # a line of garbage bytes is taken for a path, and that path is named
            add(f"manifest.{f}", "sam-eval", ["--manifest", p], bad=os.path.dirname(p) + "/" if f == "non_utf8" else p)
        p = fx.write("bad/manifest_one_field.csv", f"{g}\n")
        add("manifest.one_field", "sam-eval", ["--manifest", p], bad=p)
        p = fx.write("bad/manifest_missing_pair.csv", f"{fx.missing('.graphml')},{g}\n")
        add("manifest.missing_pair_file", "sam-eval", ["--manifest", p], bad=fx.missing(".graphml"))
        p = fx.write("bad/manifest_bad_pair.csv", f"{fx.graphml('dangling_edge')},{g}\n")
        add("manifest.bad_pair_file", "sam-eval", ["--manifest", p], bad=fx.graphml("dangling_edge"))
        add("stdin.not_xml", "sam-eval", ["-", g], stdin=b"not a graph\n", bad="<stdin>")
        add("stdin.zero_bytes", "sam-eval", ["-", g], stdin=b"\0" * 100000, bad="<stdin>")

    elif group == "sam-synth":
        base = ["--type", "sketch", "--seed", "1", "-q"]
        add("control", "sam-synth", base + ["--out", "out"], expect="ok")
        f = fx.write("bad/a_file", "x\n")
        add("out.is_a_file", "sam-synth", base + ["--out", f], bad=f)
        add("out.under_a_file", "sam-synth", base + ["--out", f + "/sub"], bad=f + "/sub")
        add("out.dev_null", "sam-synth", base + ["--out", "/dev/null/x"], bad="/dev/null/x")
        d = fx.path("bad/synth_existing")
        os.makedirs(d, exist_ok=True)
        fx.write("bad/synth_existing/manifest.csv", "image\n")
        add("out.existing_manifest", "sam-synth", base + ["--out", d], bad=os.path.join(d, "manifest.csv"))

    elif group == "sam-train-export":
        sk_node, sk_edge, gln = fx.model("sketch_node.pt"), fx.model("sketch_edge.pt"), fx.model("gln_sls.gln")
        node = ["node", "--type", "sketch", "--no-pretrain", "--finetune-steps", "1", "--batch", "2", "--positives", "2",
                "--no-tune", "-o", "out.pt"]
        edge = ["edge", "--type", "sketch", "--no-supcon", "--steps", "1", "--batch", "2", "--windows", "200", "-o", "out.pt"]
        tune = ["tune", "--no-tune", "-o", "out.pt"]
        add("control_node", "sam-train-export", node + ["--data", fx.train_dir], expect="ok")
        add("control_tune", "sam-train-export", tune + [sk_node, "--val", fx.train_dir], expect="ok")
        bad_dirs = {}
        bad_dirs["missing"] = fx.missing("")
        bad_dirs["empty_folder"] = fx.path("bad/train_empty")
        os.makedirs(bad_dirs["empty_folder"], exist_ok=True)
        bad_dirs["empty_file"] = fx.empty(".csv")
        for name, (img, js) in {"text_image": (b"not a picture\n", None), "truncated_image": ("trunc", None),
                                "bad_json": (None, b'{"graph_node_pos": "x"}'), "non_utf8_json": (None, b"\xff\xfe{")}.items():
            d = fx.path(f"bad/train_{name}")
            os.makedirs(d, exist_ok=True)
            shutil.copy(fx.cross_png, d)
            shutil.copy(fx.cross_json, d)
            if img == "trunc":
                fx.truncated_copy(fx.cross_png, f"train_{name}/cross.png")
            elif img is not None:
                fx.write(f"bad/train_{name}/cross.png", img)
            if js is not None:
                fx.write(f"bad/train_{name}/cross_graph.json", js)
            bad_dirs[name] = (d, os.path.join(d, "cross.png" if img is not None else "cross_graph.json"))
        bad_dirs["manifest_missing_files"] = (fx.write("bad/train_manifest.csv", "image,graph\nnothing.png,nothing.graphml\n"),
                                              fx.path("bad/nothing.png"))
        bad_dirs["manifest_json_wrong_type"] = fx.write("bad/train_manifest.json", '{"maps": 3}')
        bad_dirs["manifest_non_utf8"] = fx.write("bad/train_manifest_u.csv", b"image,graph\n\xff\xfe,\xc3\x28\n")
        # Every fault on node --data; the other map-set inputs go through the same loaders (train::load_maps,
        # edges::load_edge_maps), so they get the faults that tell whether the loader is called before any work.
        for name, v in bad_dirs.items():
            given, named = v if isinstance(v, tuple) else (v, v)
            if name == "manifest_non_utf8":
                named = fx.path("bad") + "/"  # a garbage line is taken for a path, and that path is named
            for slot, args in (("node_data", node + ["--data", given]),
                               ("node_val", node + ["--data", fx.train_dir, "--val", given]),
                               ("edge_data", edge + ["--data", given]),
                               ("edge_val", edge + ["--data", fx.train_dir, "--val", given]),
                               ("tune_val", tune + [sk_node, "--val", given])):
                if slot != "node_data" and name not in ("missing", "empty_folder", "text_image", "bad_json"):
                    continue
                add(f"{slot}.{name}", "sam-train-export", args, bad=named)
        for f in MODEL_FAULTS:
            if f == "flipped_weights":
                continue  # tune keeps the weights; nothing to check them against but the integrity check
            p = fx.model_file(f, sk_node, sk_edge)
            add(f"tune_model.{f}", "sam-train-export", tune + [p, "--val", fx.train_dir], bad=p)
        p = fx.model_file("wrong_type", sk_node, gln)
        add("tune_model.gln_model", "sam-train-export", tune + [p, "--val", fx.train_dir], bad=p)
        add("node_output.missing_folder", "sam-train-export",
            node[:-1] + ["no/such/out.pt", "--data", fx.train_dir], bad="no/such/out.pt")
        add("gln_output.missing_folder", "sam-train-export",
            ["gln", "--worlds", "1", "--val-worlds", "0", "--epochs", "1", "-o", "no/such/out.gln"], bad="no/such/out.gln")

    elif group == "sam-model":
        # Any model type is a good input for sam-model (it prints the card of each), so no wrong_type;
        # a .pt and a .gln, whose weights are in different encodings behind the same envelope.
        recard_patch = fx.write("good/patch.json", '{"licence": "CC-BY-4.0"}\n')
        for good in (fx.model("sketch_node.pt"), fx.model("gln_sls.gln")):
            kind = os.path.splitext(good)[1][1:]
            recard = ["recard", "--patch", recard_patch, "-o", "out." + kind]
            add(f"control_info_{kind}", "sam-model", ["info", good], expect="ok")
            add(f"control_info_json_{kind}", "sam-model", ["info", "--json", good], expect="ok")
            add(f"control_recard_{kind}", "sam-model", recard + [good], expect="ok")
            for f in [x for x in MODEL_FAULTS if x != "wrong_type"] + ["flipped_weight_byte"] + CARD_FAULTS:
                p = fx.model_file(f, good, None)
                add(f"info_{kind}.{f}", "sam-model", ["info", p], bad=p)
                add(f"info_json_{kind}.{f}", "sam-model", ["info", "--json", p], bad=p)
                add(f"recard_{kind}.{f}", "sam-model", recard + [p], bad=p)
        # the model on stdin: the message names it "<stdin>" (io::display_name)
        good = fx.model("sketch_node.pt")
        for f in ("empty", "truncated", "corrupt_card", "flipped_weight_byte"):
            with open(fx.model_file(f, good, None), "rb") as fh:
                data = fh.read()
            add(f"info_stdin.{f}", "sam-model", ["info", "-"], stdin=data, bad="<stdin>")
        # the patch: a text input
        recard = ["recard", good, "-o", "out.pt"]
        for f in TEXT_FAULTS + ["words"]:
            p = fx.text_fault(f, ".json")
            add(f"recard_patch.{f}", "sam-model", recard + ["--patch", p], bad=p)
        for name, text in (("not_an_object", "[1, 2]\n"), ("weights_key", '{"weights_fnv1a64": "0"}\n'),
                           ("deep_nesting", '{"a": ' + "[" * 200000 + "]" * 200000 + "}")):
            p = fx.write(f"bad/patch_{name}.json", text)
            add(f"recard_patch.{name}", "sam-model", recard + ["--patch", p], bad=p)
        add("recard_output.missing_folder", "sam-model", ["recard", good, "--patch", recard_patch, "-o", "no/such/out.pt"],
            bad="no/such/out.pt")

    elif group == "sam-nav":
        g = fx.cross_graphml
        gln, heu, node = fx.model("gln_sls.gln"), fx.model("gln_heu.gln"), fx.model("sketch_node.pt")
        plan = ["plan", "--from", "n4", "--to", "n5"]
        run = ["run", "--from", "n4", "--goal", "n5"]
        sim = ["sim", "--episodes", "1", "--localiser", "sls"]
        add("control_plan", "sam-nav", plan + [g], expect="ok")
        add("control_run", "sam-nav", run + ["--sam", g], stdin=b"", expect="ok")
        add("control_sim", "sam-nav", sim, expect="ok")
        for f in GRAPHML_FAULTS:
            p = fx.graphml(f)
            add(f"plan_sam.{f}", "sam-nav", plan + [p], bad=p, expect=graphml_expect(f))
            add(f"run_sam.{f}", "sam-nav", run + ["--sam", p], stdin=b"", bad=p, expect=graphml_expect(f))
        for f in MODEL_FAULTS:
            p = fx.model_file(f, gln, node)
            add(f"run_model.{f}", "sam-nav", run + ["--sam", g, "--model", p], stdin=b"", bad=p)
            add(f"sim_model.{f}", "sam-nav", sim + ["--model", p], bad=p)
        # documented as a usage error: the sls localiser needs the proximity head gln-heu models lack
        add("run_model.no_proximity_head", "sam-nav", run + ["--sam", g, "--model", heu], stdin=b"", expect="usage")
        add("run_input.missing", "sam-nav", run + ["--sam", g, "--input", fx.missing(".jsonl")], bad=fx.missing(".jsonl"))
        add("run_input.directory", "sam-nav", run + ["--sam", g, "--input", fx.directory(".jsonl")],
            bad=fx.directory(".jsonl"))
        # bad frames are dropped with a warning, by design (docs/nav-protocol.md): exit 0, no crash
        for f, data in (("random", bytes(random.Random(7).randrange(256) for _ in range(20000))),
                        ("non_utf8", b"\xff\xfe\x80\n" * 50), ("json_wrong_types", b'{"t": "x", "depth": 5}\n' * 20),
                        ("deep_json", b"[" * 100000 + b"\n"), ("nan", b'{"t": NaN, "depth": [[1e999]]}\n')):
            add(f"run_stream.{f}", "sam-nav", run + ["--sam", g], stdin=data, expect="survive")
        add("sim_predicted.missing", "sam-nav", ["sim", "--episodes", "1", "--localiser", "oracle", "--sam", "floorplan",
                                                 "--predicted", fx.missing("")], bad=fx.missing("") + "/")
        f = fx.write("bad/a_file", "x\n")
        add("sim_pictures.under_a_file", "sam-nav", ["sim", "--episodes", "1", "--localiser", "oracle", "--pictures", f + "/pics"],
            bad=f + "/pics")
    else:
        raise KeyError(group)
    return c


GROUPS = ["sam-read", "sam-annotate.import", "sam-annotate.export", "sam-annotate.validate", "sam-annotate.draw",
          "sam-annotate.edit", "sam-annotate.osm", "sam-annotate.from-mask", "sam-annotate.export-geo", "sam-eval",
          "sam-synth", "sam-train-export", "sam-nav", "sam-model"]


# ----------------------------------------------------------------------------------------------
# Running and checking

# Raw output of libraries and backtraces. A decoder's complaint may come inside the one message
# that names the file ("FILE: corrupt JPEG image data: Corrupt JPEG data: ..."); raw lines of their own
# fail the one-line check. These markers fail anywhere: OpenCV's internal messages and source
# paths, LibTorch's and the C++ runtime's backtraces.
RAW_LEAKS = ["OpenCV(", "./modules/", "[ WARN:", "Exception raised from", "frame #", "terminate called", "what():",
             "Traceback", "c10::"]


def _cap_memory():
    if MEMORY_CAP:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _run_server(cmd, wd):
    """Runs `sam-annotate edit --serve`: once its address comes on stdout it serves (rc None, stopped
    at once) instead of refusing the input; else (rc, stdout, stderr) after it exits."""
    with subprocess.Popen(cmd, cwd=wd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          preexec_fn=_cap_memory) as p:
        first = p.stdout.readline()  # the address line, or b"" at exit
        if first:
            p.terminate()
            out, err = p.communicate(timeout=TIMEOUT_S)
            return None, first + out, err
        try:
            out, err = p.communicate(timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            return None, out, err
        return p.returncode, out, err


def run_case(case, fx, work):
    """Runs one case; returns a list of problems (empty = the case passed)."""
    wd = os.path.join(work, re.sub(r"[^A-Za-z0-9_.-]", "_", case.name))
    os.makedirs(wd)
    cmd = [fx.tool(case.tool)] + case.args
    if case.server:
        rc, out, err = _run_server(cmd, wd)
        if rc is None:
            shutil.rmtree(wd, ignore_errors=True)
            return ["the editor started serving a bad input (its address came on stdout)"], out, err
    else:
        try:
            p = subprocess.run(cmd, cwd=wd, input=case.stdin if case.stdin is not None else b"", capture_output=True,
                               timeout=TIMEOUT_S, preexec_fn=_cap_memory)
        except subprocess.TimeoutExpired as e:
            shutil.rmtree(wd, ignore_errors=True)
            return [f"hang: no exit within {TIMEOUT_S} s"], (e.stdout or b""), (e.stderr or b"")
        rc, out, err = p.returncode, p.stdout, p.stderr
    problems = []
    left = sorted(os.path.relpath(os.path.join(r, n), wd) for r, ds, fs in os.walk(wd) for n in fs + ds)
    errtext = err.decode("utf-8", "replace")
    lines = [ln for ln in errtext.split("\n") if ln.strip()]
    tool = case.tool
    if rc < 0:
        problems.append(f"crash: killed by signal {-rc}")
    if SECRET.encode() in out or SECRET.encode() in err:
        problems.append("leak: the external entity's file content is in the output")
    expect = case.expect
    if expect == "value":
        expect = "error" if rc != 0 else "survive"
    if expect in ("ok", "survive"):
        if rc != 0:
            problems.append(f"exit {rc}, expected 0")
        if expect == "survive":  # warnings only, each one line starting with the tool's name
            bad = [ln for ln in lines if not ln.startswith(f"{tool}") or f"{tool}: error" in ln]
            if bad:
                problems.append(f"stderr line not a '{tool}...' warning: {bad[0][:200]!r}")
            leaks = [w for w in RAW_LEAKS if w in errtext]
            if leaks:
                problems.append(f"raw library output or backtrace on stderr ({', '.join(leaks)})")
    elif expect == "usage":
        if rc != 2:
            problems.append(f"exit {rc}, expected 2 (usage)")
        if not lines or not lines[0].startswith(f"{tool}: usage error: "):
            problems.append(f"stderr does not start with '{tool}: usage error: ': {errtext[:200]!r}")
        if out:
            problems.append(f"stdout not empty ({len(out)} bytes)")
        if left:
            problems.append(f"left behind: {', '.join(left)}")
    else:  # error, invalid
        if rc != 1:
            problems.append(f"exit {rc}, expected 1")
        if expect == "error":
            if out:
                problems.append(f"stdout not empty ({len(out)} bytes): {out[:80]!r}")
            if len(lines) != 1:
                problems.append(f"stderr has {len(lines)} lines, expected 1: {errtext[:300]!r}")
            first = lines[-1] if lines else ""
            prefix = f"{tool}: error: "
            if not first.startswith(prefix):
                problems.append(f"message not in the form '{tool}: error: FILE: fault': {first[:200]!r}")
            else:
                rest = first[len(prefix):]
                if case.bad is not None:
                    named = re.escape(case.bad) + (r"[^:]*" if case.bad.endswith("/") else "")
                    m = re.match(named + r"(:\d+)*: (.+)$", rest)
                    if not m:
                        problems.append(f"message does not start with the file {case.bad!r} then ': fault': {first[:240]!r}")
                    elif len(m.group(2).strip()) < 4:
                        problems.append(f"message names no fault: {first!r}")
        else:  # invalid: the report is on stdout and names the file; nothing on stderr but warnings
            if b"INVALID" not in out:
                problems.append(f"no INVALID in the report: {out[:200]!r}")
            if any(not ln.startswith(f"{tool}: warning: ") for ln in lines):
                problems.append(f"stderr: {errtext[:200]!r}")
        leaks = [w for w in RAW_LEAKS if w in errtext]
        if leaks:
            problems.append(f"raw library output or backtrace on stderr ({', '.join(leaks)})")
        if left:
            problems.append(f"left behind: {', '.join(left)}")
    shutil.rmtree(wd, ignore_errors=True)
    return problems, out, err


def main():
    global MEMORY_CAP
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tools", required=True, help="folder with <tool>/<tool> binaries (build/tools)")
    ap.add_argument("--source", required=True, help="source tree (for examples/ and models/)")
    ap.add_argument("--group", action="append", choices=GROUPS, help="run only this group (repeatable)")
    ap.add_argument("-k", dest="select", help="run only cases whose name contains this")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--memory-cap-mb", type=int, default=MEMORY_CAP >> 20,
                    help="address space per run in MiB, 0: none (a sanitizer build reserves terabytes of shadow "
                         "memory at start, so no address-space cap fits it; the plain build keeps the check)")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every case and the stderr of failures")
    a = ap.parse_args()
    MEMORY_CAP = a.memory_cap_mb << 20
    try:
        import PIL  # noqa: F401  (for the JPEG and TIFF inputs, made from the example map)
    except ImportError:
        print("skipped: needs PIL (Debian python3-pil) for the JPEG and TIFF inputs; run with /usr/bin/python3")
        return 77
    missing = [t for t in ("sam-annotate", "sam-synth") if not os.access(os.path.join(a.tools, t, t), os.X_OK)]
    if missing:
        print(f"skipped: {', '.join(missing)} not built in {a.tools}")
        return 77

    tmp = tempfile.mkdtemp(prefix="sam-bad-input-")
    try:
        fx = Fixtures(os.path.join(tmp, "in"), os.path.abspath(a.tools), os.path.abspath(a.source))
        cases = [c for g in (a.group or GROUPS) for c in cases_for(g, fx) if c is not None]
        if a.select:
            cases = [c for c in cases if a.select in c.name]
        if a.list:
            for c in cases:
                print(c.name)
            return 0
        before = _snapshot(fx.root)
        work = os.path.join(tmp, "runs")
        os.makedirs(work)
        results = {}
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
            futures = {pool.submit(run_case, c, fx, work): c for c in cases}
            for fut in concurrent.futures.as_completed(futures):
                results[futures[fut].name] = fut.result()
        failed, xfail, xpass = [], [], []
        for c in cases:
            problems, out, err = results[c.name]
            why = next((w for pat, w in EXPECTED_FAILURES.items() if fnmatch.fnmatchcase(c.name, pat)), None)
            if problems and why:
                xfail.append(c.name)
                if a.verbose:
                    print(f"XFAIL {c.name}: {problems[0]} (known: {why})")
            elif problems:
                failed.append(c.name)
                print(f"FAIL  {c.name}: " + "; ".join(problems))
                print(f"      $ {c.tool} {' '.join(c.args)}".replace(fx.root, "$IN"))
                if a.verbose:
                    print("      stderr: " + err.decode("utf-8", "replace")[-600:].replace("\n", "\n              "))
            elif why:
                xpass.append(c.name)
                print(f"UNEXPECTED PASS {c.name}: remove it from EXPECTED_FAILURES ({why})")
            elif a.verbose:
                print(f"ok    {c.name}")
        after = _snapshot(fx.root)
        new = sorted(set(after) - set(before))
        if new:
            failed.append("inputs")
            print("FAIL  files appeared among the inputs: " + ", ".join(new))
        print(f"{len(cases)} cases: {len(cases) - len(failed) - len(xfail) - len(xpass)} passed, {len(failed)} failed, "
              f"{len(xfail)} expected failures, {len(xpass)} unexpected passes")
        return 1 if failed or xpass else 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _snapshot(root):
    return [os.path.relpath(os.path.join(r, n), root) for r, ds, fs in os.walk(root) for n in fs + ds]


if __name__ == "__main__":
    sys.exit(main())
