#!/usr/bin/env bash
# scripts/render_preview.sh on a small cache: a block of water in a tank, and a block of two
# liquids that mix (coloured by concentration). Checks that each chosen frame's PNG, the strip
# (as wide as its frames together) and the MP4 are written, and that the water is drawn in its
# colour where the camera looks: blue pixels for the surface, a blue-to-red spread for the
# concentrations. Exit 77 (ctest: skipped) where Blender, ffmpeg or h5py are missing.
# Usage: preview_test.sh path/to/mmsim source_dir
set -u
mmsim=$1
src=$2
for tool in blender ffmpeg; do command -v $tool >/dev/null || { echo "SKIPPED: $tool is not installed (scripts/install_deps.sh --tools)"; exit 77; }; done
/usr/bin/python3 -c "import h5py, PIL" 2>/dev/null || { echo "SKIPPED: python3-h5py or python3-pil missing"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

cat >"$work/tank.json" <<'JSON'
{
  "name": "tank",
  "simulation": {"particle_spacing": 0.01, "fps": 25, "frames": 2},
  "materials": {"water": {"kind": "fluid", "density": 1000},
                "syrup": {"kind": "fluid", "density": 1000}},
  "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.2, 0.1, 0.1], "material": "water"}],
  "boundaries": [{"shape": "box", "min": [0, 0, 0], "max": [0.2, 0.2, 0.1], "open": ["+y"]}]
}
JSON
sed -e 's/"name": "tank"/"name": "mixing"/' \
    -e 's/"material": "water"}/"material": "water", "concentration": {"water": 1}}, {"shape": "box", "min": [0, 0.1, 0], "max": [0.2, 0.15, 0.1], "material": "syrup"}/' \
    "$work/tank.json" >"$work/mixing.json"

# check NAME PIXEL_TEST: renders the cache and runs the python pixel test on the strip
check() {
  local name=$1 test=$2 dir=$work/$1
  "$mmsim" run "$work/$name.json" -o "$dir" --progress none 2>"$work/$name.log" || { echo "FAIL: $name: mmsim run"; tail -3 "$work/$name.log"; failures=$((failures + 1)); return; }
  if ! FRAMES="0 2" MOVIE_FRAMES=3 SIZE="160 90" SAMPLES=8 "$src/scripts/render_preview.sh" "$dir" "$dir/preview" >"$work/$name.render.log" 2>&1; then
    echo "FAIL: $name: render_preview.sh"; tail -5 "$work/$name.render.log"; failures=$((failures + 1)); return
  fi
  for f in "$name.0000.png" "$name.0002.png" "${name}_strip.png" "$name.mp4"; do
    [ -s "$dir/preview/$f" ] || { echo "FAIL: $name: $f not written"; failures=$((failures + 1)); }
  done
  if /usr/bin/python3 - "$dir/preview/${name}_strip.png" "$test" <<'PY'
import sys
import numpy as np
from PIL import Image
img = np.asarray(Image.open(sys.argv[1]).convert("RGB")).astype(float) / 255
h, w, _ = img.shape
assert (w, h) == (320, 90), f"strip is {w} x {h}, expected 320 x 90 (two frames of 160 x 90)"
r, g, b = img[..., 0], img[..., 1], img[..., 2]
blue = np.mean((b > r + 0.15) & (b > g + 0.05))
red = np.mean((r > b + 0.15) & (r > g + 0.05))
print(f"   blue {blue:.3f}, red {red:.3f} of the strip")
if sys.argv[2] == "surface":
    assert blue > 0.03, "the water's surface is not drawn"
else:
    assert blue + red > 0.03 and min(blue, red) > 0.002, "the concentrations are not drawn in two colours"
PY
  then echo "ok: $name: frames, strip, movie; $(grep -c 'ms$' "$work/$name.render.log") frames timed"
  else echo "FAIL: $name: pixels"; failures=$((failures + 1)); fi
}
check tank surface
check mixing concentration
[ "$failures" -eq 0 ]
