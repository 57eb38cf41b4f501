#!/usr/bin/env python3
"""Renders one particle cache frame (OUT/<name>.NNNN.h5) to a PNG: particles seen from the
side (or from above), coloured by material or by a scalar field.

    scripts/render_frame.py out/jelly/jelly.0090.h5 jelly.png [--field pressure] [--view front|top]
                            [--xlim -0.4 0.4] [--ylim 0 0.25]

Needs Debian's python3-h5py and python3-matplotlib (run with /usr/bin/python3).
"""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def text(value):
    """HDF5 string attributes arrive as bytes or str, depending on how they were written."""
    return value.decode() if isinstance(value, bytes) else str(value)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frame")
    ap.add_argument("png")
    ap.add_argument("--field", default="material", help="material, or a dataset: density, pressure, speed ...")
    ap.add_argument("--view", default="front", choices=["front", "top"])
    ap.add_argument("--size", type=float, default=2.0, help="marker size")
    ap.add_argument("--xlim", type=float, nargs=2, help="horizontal axis range (m)")
    ap.add_argument("--ylim", type=float, nargs=2, help="vertical axis range (m)")
    args = ap.parse_args()

    with h5py.File(args.frame, "r") as f:
        x = f["position"][:]
        if args.field == "speed":
            values, label = np.linalg.norm(f["velocity"][:], axis=1), "speed (m/s)"
        else:
            values = f[args.field][:]
            label = f"{args.field} ({text(f[args.field].attrs.get('units', ''))})"
        names = text(f["material"].attrs.get("material_names", "")).split(",")
        title = f"{text(f.attrs['scene'])}  frame {int(f.attrs['frame'])}  t = {float(f.attrs['time']):.3f} s"

    # Front view: x right, y up, sorted by depth so near particles are drawn last.
    a, b, depth = (0, 1, 2) if args.view == "front" else (0, 2, 1)
    order = np.argsort(-x[:, depth] if args.view == "front" else x[:, depth])
    fig, ax = plt.subplots(figsize=(8, 5), dpi=150)
    if args.field == "material":
        cmap = plt.get_cmap("tab10")
        for k, name in enumerate(names):
            sel = order[values[order] == k]
            ax.scatter(x[sel, a], x[sel, b], s=args.size, color=cmap(k % 10), label=name, linewidths=0)
        ax.legend(loc="upper right", markerscale=4, fontsize=8)
    else:
        sc = ax.scatter(x[order, a], x[order, b], s=args.size, c=values[order], cmap="viridis", linewidths=0)
        fig.colorbar(sc, ax=ax, label=label)
    ax.set_aspect("equal")
    if args.xlim:
        ax.set_xlim(*args.xlim)
    if args.ylim:
        ax.set_ylim(*args.ylim)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)" if args.view == "front" else "z (m)")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(args.png)


if __name__ == "__main__":
    main()
