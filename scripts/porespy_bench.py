#!/usr/bin/env python3
"""Side by side: PoreSpy 3.2 `simulations.drainage` and `unsatdem pm` on the same packings, boxes, voxel
sizes, boundaries (open faces) and 18 suctions as the project's PoreSpy reference (tests/data/pore/).

PoreSpy is timed as in the reference: EDT + capillary transform + `drainage` + Sr for every suction,
starting from the voxel image (its voxelisation is not timed). unsatdem is timed as the whole command
(read, voxelise, EDT, surface samples, every suction, areas, outputs), and its own whole-curve time from
the JSON. Prints a Markdown table and the largest |ΔSr| between the two.

Usage: scripts/porespy_bench.py [--repeats 3] [--threads 2] [--bin target/release/unsatdem] [--cases ...]
Needs `pip install porespy==3.2.0` (a check tool, not a dependency of unsatdem).
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "tests", "data", "pore")
SUCTIONS = [1e3, 2e3, 5e3, 10e3, 15e3, 20e3, 25e3, 30e3, 33e3, 40e3, 50e3, 60e3, 70e3, 80e3,
            90e3, 100e3, 200e3, 500e3]
GAMMA = 0.0728
BOXES = {"dense": ("dense_box.csv", (158e-6, 158e-6, 158e-6)),
         "cluster22": ("cluster22.csv", (104e-6, 88e-6, 92e-6))}


def voxelize(spheres, box, h):
    """Pore indicator: a voxel is solid iff its centre lies in a sphere (axis 0 = x)."""
    n = [int(round(L / h)) for L in box]
    solid = np.zeros(n, dtype=bool)
    axes = [(np.arange(k) + 0.5) * h for k in n]
    for x, y, z, r in spheres:
        sl = []
        for c, ax in zip((x, y, z), axes):
            lo = np.searchsorted(ax, c - r)
            hi = np.searchsorted(ax, c + r, side="right")
            sl.append(slice(lo, hi))
        if any(s.start >= s.stop for s in sl):
            continue
        X, Y, Z = np.meshgrid(axes[0][sl[0]], axes[1][sl[1]], axes[2][sl[2]], indexing="ij")
        solid[sl[0], sl[1], sl[2]] |= (X - x) ** 2 + (Y - y) ** 2 + (Z - z) ** 2 <= r * r
    return ~solid


def six_faces(im):
    inlets = np.zeros_like(im)
    inlets[0, :, :] = inlets[-1, :, :] = True
    inlets[:, 0, :] = inlets[:, -1, :] = True
    inlets[:, :, 0] = inlets[:, :, -1] = True
    return inlets & im


def porespy_curve(im, h, mode, threads):
    import edt
    import porespy as ps
    t = time.perf_counter()
    dt = edt.edt(im, parallel=threads)
    pc = ps.filters.capillary_transform(im, dt=dt, sigma=GAMMA, theta=180, voxel_size=h)
    inlets = six_faces(im) if mode == "in6" else None
    r = ps.simulations.drainage(im, pc=pc, dt=dt, inlets=inlets, steps=SUCTIONS)
    n = im.sum()
    sr = [float((im & (r.im_pc > p)).sum() / n) for p in SUCTIONS]
    return time.perf_counter() - t, sr


def unsatdem_curve(binary, name, h, mode, threads, tmp):
    file, box = BOXES[name]
    out = os.path.join(tmp, f"{name}_{h}_{mode}.csv")
    cmd = [binary, "--threads", str(threads), "pm", "--packing", os.path.join(DATA, file),
           "--box", "0,0,0," + ",".join(repr(L) for L in box), "--voxel", repr(h),
           "--suctions", ",".join(repr(s) for s in SUCTIONS), "--walls", "open",
           "--access", "none" if mode == "noaccess" else "faces=x-,x+,y-,y+,z-,z+", "--out", out]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    with open(out.replace(".csv", ".json")) as f:
        summary = json.load(f)
    sr = [s["Sr_voxel"] for s in summary["steps"]]
    return wall, summary["seconds"], sr


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "target", "release", "unsatdem"))
    ap.add_argument("--cases", nargs="*", default=["dense:1e-6", "dense:5e-7", "cluster22:1e-6",
                                                    "cluster22:5e-7"])
    ap.add_argument("--modes", nargs="*", default=["noaccess", "in6"])
    args = ap.parse_args()
    import porespy as ps
    ps.settings.ncores = args.threads
    ps.settings.tqdm["disable"] = True
    # Warm-up: the first drainage call compiles PoreSpy's numba kernels.
    warm = np.ones((24, 24, 24), dtype=bool)
    warm[8:16, 8:16, 8:16] = False
    porespy_curve(warm, 1e-6, "in6", args.threads)
    porespy_curve(warm, 1e-6, "noaccess", args.threads)
    print(f"porespy {ps.__version__}, numpy {np.__version__}, threads {args.threads}, "
          f"repeats {args.repeats}, load {os.getloadavg()[0]:.2f}", file=sys.stderr)
    print("| case | voxels | mode | PoreSpy drainage (s) | unsatdem pm command (s) | unsatdem curve (s) "
          "| speed-up (command) | max abs dSr (r >= 1.5 voxels) |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.cases:
            name, h = case.split(":")
            h = float(h)
            file, box = BOXES[name]
            with open(os.path.join(DATA, file)) as f:
                spheres = [tuple(map(float, (r["x"], r["y"], r["z"], r["r"]))) for r in csv.DictReader(f)]
            im = voxelize(spheres, box, h)
            for mode in args.modes:
                ps_t, ud_t, ud_c = [], [], []
                for _ in range(args.repeats):
                    t, sr_ps = porespy_curve(im, h, mode, args.threads)
                    ps_t.append(t)
                    w, c, sr_ud = unsatdem_curve(args.bin, name, h, mode, args.threads, tmp)
                    ud_t.append(w)
                    ud_c.append(c)
                rv = [2 * GAMMA / s / h for s in SUCTIONS]
                d = max(abs(a - b) for a, b, r in zip(sr_ps, sr_ud, rv) if r >= 1.5)
                mp, mu, mc = (statistics.median(x) for x in (ps_t, ud_t, ud_c))
                print(f"| {name} {h * 1e6:g} µm | {im.size} | {mode} | {mp:.2f} | {mu:.2f} | {mc:.2f} "
                      f"| {mp / mu:.1f}× | {d:.4f} |", flush=True)
    print(f"load at end {os.getloadavg()[0]:.2f}", file=sys.stderr)


if __name__ == "__main__":
    main()
