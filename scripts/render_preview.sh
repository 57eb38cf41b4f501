#!/usr/bin/env bash
# Renders previews of an mmsim cache with Blender (Cycles on the CPU, headless) from its VDB
# grids: one PNG per chosen frame, a contact strip of them, and an MP4 of the whole run.
#   scripts/render_preview.sh CACHE_DIR [OUT_DIR]
# Environment: FRAMES (the strip's frames, default five spread over the run), MOVIE_FRAMES
# (frames the MP4 samples evenly, default 24; 0: no MP4), SIZE ("640 360"), SAMPLES (64; the
# MP4's frames take a quarter), BLENDER (blender).
# The view comes from scripts/preview_view.py: the scene's stored settings choose the look
# (solid fraction or concentration as colour, else a surface in the material's colour), the
# particles' extent over the chosen frames the camera. Needs Debian's blender, ffmpeg and
# python3-h5py (scripts/install_deps.sh --tools).
set -euo pipefail
cache=${1:?usage: render_preview.sh CACHE_DIR [OUT_DIR]}
out=${2:-$cache/preview}
here=$(cd "$(dirname "$0")" && pwd)
blender=${BLENDER:-blender}
size=${SIZE:-640 360}
samples=${SAMPLES:-64}
mkdir -p "$out"

mapfile -t vdbs < <(ls "$cache"/*.[0-9][0-9][0-9][0-9].vdb 2>/dev/null | sort)
[ ${#vdbs[@]} -gt 0 ] || { echo "render_preview: no <name>.NNNN.vdb frames in $cache" >&2; exit 66; }
name=$(basename "${vdbs[0]}" | sed -E 's/\.[0-9]{4}\.vdb$//')
frame_of() { basename "$1" | sed -E 's/.*\.([0-9]{4})\.vdb$/\1/'; }
last=$((10#$(frame_of "${vdbs[-1]}")))
first=$((10#$(frame_of "${vdbs[0]}")))
if [ -z "${FRAMES:-}" ]; then
  FRAMES=$(for k in 0 1 2 3 4; do echo $((first + (last - first) * k / 4)); done | uniq | tr '\n' ' ')
fi
h5s=()
for f in $FRAMES; do h5s+=("$cache/$name.$(printf %04d "$f").h5"); done
mapfile -t view < <(/usr/bin/python3 "$here/preview_view.py" "${h5s[@]}")

render() {  # render FRAME PNG SAMPLES
  local t0=$(date +%s%N)
  "$blender" -b --factory-startup --python "$here/blender_preview.py" -- \
    "$cache/$name.$(printf %04d "$1").vdb" "$2" "${view[@]}" --size $size --samples "$3" \
    >"$out/blender.log" 2>&1 || { echo "render_preview: blender failed on frame $1 (log: $out/blender.log)" >&2; return 1; }
  echo "frame $1: $(( ($(date +%s%N) - t0) / 1000000 )) ms"
}

font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
strip_inputs=()
for f in $FRAMES; do
  png=$out/$name.$(printf %04d "$f").png
  render "$f" "$png" "$samples"
  t=$(/usr/bin/python3 -c 'import h5py, sys; print("%.2f" % h5py.File(sys.argv[1], "r").attrs["time"])' "$cache/$name.$(printf %04d "$f").h5")
  ffmpeg -loglevel error -y -i "$png" -vf "drawtext=fontfile=$font:text='t = $t s':x=12:y=12:fontsize=22:fontcolor=black" "$png.label.png"
  strip_inputs+=(-i "$png.label.png")
done
n=$(echo $FRAMES | wc -w)
if [ "$n" -gt 1 ]; then
  ffmpeg -loglevel error -y "${strip_inputs[@]}" -filter_complex "hstack=inputs=$n" "$out/${name}_strip.png"
else
  cp "$png.label.png" "$out/${name}_strip.png"
fi
rm -f "$out"/*.label.png
echo "strip: $out/${name}_strip.png"

movie=${MOVIE_FRAMES:-24}
if [ "$movie" -gt 0 ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  for k in $(seq 0 $((movie - 1))); do
    f=$((first + (last - first) * k / (movie > 1 ? movie - 1 : 1)))
    render "$f" "$tmp/$(printf %04d "$k").png" $(( (samples + 3) / 4 )) >/dev/null
  done
  fps=$(( movie >= 24 ? 12 : 6 ))
  ffmpeg -loglevel error -y -framerate "$fps" -i "$tmp/%04d.png" -c:v libx264 -pix_fmt yuv420p \
    -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" "$out/$name.mp4"
  echo "movie: $out/$name.mp4 ($movie frames)"
fi
