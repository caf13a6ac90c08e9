#!/bin/sh
# Floor-plan drawing styles beside real plans and robot maps (issue 15 section 2): one crop per
# sam-synth style (docs/synth.md) and, where ../shared/data is present, crops of the real
# drawings it is meant to resemble, at the scale of the models (the real maps resampled to
# about 10 px/m by eye). The real images are read from the shared folder and the picture is
# written under OUT only (default out/styles): never copy it into the repository.
#   sh eval/style_pictures.sh [OUT]       (run from the repository root after building)
set -eu
OUT=${1:-out/styles}
BUILD=${BUILD:-build}
SHARED=${SHARED:-../shared/data}
mkdir -p "$OUT"
for s in filled outlined colour occupancy grey thin; do
    "$BUILD/tools/sam-synth/sam-synth" -q -t floorplan -s 100003 -n 1 --styles "$s" -o "$OUT/$s" --overwrite > /dev/null
done
/usr/bin/python3 - "$OUT" "$SHARED" <<'PY'
import os, sys
from PIL import Image, ImageDraw
out, shared = sys.argv[1], sys.argv[2]
W, H = 420, 300
tiles = []
for s in ("filled", "outlined", "colour", "occupancy", "grey", "thin"):
    im = Image.open(os.path.join(out, s, "floorplan_100003.png")).convert("RGB")
    x0, y0 = max(0, im.width // 2 - W // 2), max(0, im.height // 2 - H // 2)
    tiles.append(("generated: " + s, im.crop((x0, y0, x0 + W, y0 + H))))
# Real maps: (file under SHARED, resample factor to about the generated maps' 10 px/m, label).
real = [("floorplan-example/mlstruct_f23c_25pct.png", 0.25, "real CAD (MLSTRUCT-FP, MIT)"),
        ("floorplans-real/ipa/freiburg_building79.png", 1.0, "robot map (ipa, Freiburg 79)"),
        ("floorplans-real/ipa/office_b.png", 0.5, "robot-lab plan (ipa, office b)"),
        ("floorplans-real/stage/SRI-AIC-kwing.png", 1.0, "Stage bitmap (SRI AIC k-wing)"),
        ("floorplans-real/willow/willow-full-0.05.pgm", 0.5, "occupancy map (Willow Garage)"),
        ("floorplans-real/ipa/lab_a_scan.png", 1.0, "robot scan (ipa, lab a)")]
have_real = False
for path, f, label in real:
    p = os.path.join(shared, path)
    if not os.path.exists(p):
        continue
    im = Image.open(p)
    if im.mode in ("RGBA", "LA", "P"):
        im = im.convert("RGBA")
        bg = Image.new("RGBA", im.size, (255, 255, 255, 255))
        im = Image.alpha_composite(bg, im)
    im = im.convert("RGB")
    if f != 1.0:
        im = im.resize((max(1, round(im.width * f)), max(1, round(im.height * f))), Image.LANCZOS)
    x0, y0 = max(0, im.width // 2 - W // 2), max(0, im.height // 2 - H // 2)
    tiles.append(("real: " + label, im.crop((x0, y0, x0 + W, y0 + H))))
    have_real = True
cols = 3
rows = (len(tiles) + cols - 1) // cols
sheet = Image.new("RGB", (cols * (W + 10) + 10, rows * (H + 30) + 10), "white")
d = ImageDraw.Draw(sheet)
for i, (label, t) in enumerate(tiles):
    x, y = 10 + (i % cols) * (W + 10), 10 + (i // cols) * (H + 30)
    d.text((x, y), label, fill=(0, 0, 0))
    sheet.paste(t, (x, y + 16))
    d.rectangle((x - 1, y + 15, x + W, y + 16 + H), outline=(160, 160, 160))
sheet.save(os.path.join(out, "styles.png"))
print(os.path.join(out, "styles.png") + (" (generated and real)" if have_real else " (generated only: no real maps under " + shared + ")"))
PY
