#!/usr/bin/env python3
"""Chooses how scripts/render_preview.sh shows a cache: prints, one per line, the arguments of
scripts/blender_preview.py shared by all its frames, read from the particle frames given (the
scene file stored in each, the particles' extent over all of them).

    scripts/preview_view.py FRAME.h5...

- look: a volume coloured by the solid fraction where the scene has phases, by the second
  material's concentration where it mixes, else a surface painted by the first material's kind
  (darker for sand with cohesion: wet sand);
- bounds: the particles' extent (0.5th to 99.5th percentile over the frames, so a few strays
  do not shrink the view), one view for all frames;
- boxes: the scene's box boundaries, drawn as the pan, floor or tank they are.
Needs Debian's python3-h5py (run with /usr/bin/python3).
"""
import json
import sys

import h5py
import numpy as np

KIND_COLOURS = {  # what a viewer expects each kind to look like
    "fluid": (0.15, 0.35, 0.8),
    "elastic": (0.8, 0.12, 0.15),
    "plastic": (0.95, 0.8, 0.4),
    "granular": (0.76, 0.62, 0.42),
}
WET_SAND = (0.26, 0.18, 0.1)  # a granular material with cohesion: sand held by its water


def main():
    paths = sys.argv[1:]
    xs, scene, fields = [], None, set()
    for path in paths:
        with h5py.File(path, "r") as f:
            xs.append(f["position"][:])
            scene = json.loads(f.attrs["scene_json"])
            fields |= set(f.keys())
            if "concentration" in f:
                names = f["concentration"].attrs["material_names"]
                names = (names.decode() if isinstance(names, bytes) else names).split(",")
    x = np.concatenate(xs)
    lo, hi = np.percentile(x, 0.5, axis=0), np.percentile(x, 99.5, axis=0)
    materials = list(scene["materials"].values())
    args = ["--bounds", *(f"{v:.4f}" for v in (*lo, *hi)),
            "--rest-density", f"{min(m['density'] for m in materials):g}"]
    if "phase" in fields:
        args += ["--look", "volume", "--colour", "phase_solid"]
    elif "concentration" in fields and len(names) > 1:
        args += ["--look", "volume", "--colour", f"concentration_{names[1].strip()}"]
    else:
        first = materials[0]
        colour = KIND_COLOURS.get(first["kind"], (0.5, 0.5, 0.5))
        if first["kind"] == "granular" and first.get("cohesion", 0) > 0:
            colour = WET_SAND
        args += ["--look", "surface", "--surface-colour", *(f"{c:g}" for c in colour)]
    for b in scene.get("boundaries", []):
        if b.get("shape") == "box":
            args += ["--box", *(f"{v:g}" for v in (*b["min"], *b["max"])), b.get("mode", "container")]
    print("\n".join(args))


main()
