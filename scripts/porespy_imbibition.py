#!/usr/bin/env python3
"""Wetting (imbibition) reference for `unsatdem pm --path wetting`: PoreSpy 3.2 `simulations.imbibition` and
a textbook Hilpert–Miller imbibition built from PoreSpy's primitives, on the packings, boxes, voxel sizes,
open faces and 18 suctions of the drainage reference (tests/data/pore/README.md).

Modes (the liquid is the invading phase, entering through `inlets`; Sr = wetted void / all void):
- `ps_imbibition_in6` / `ps_imbibition_in1`: `ps.simulations.imbibition(im, pc, dt, inlets=..., steps=Pc)`,
  inlets the void voxels of the six faces / of the x = 0 face; pc = 2γ/(EDT·h). Its air (non-wetting)
  configuration at P is the union of the *maximal* balls B(v, EDT(v)) of the voxels with pc ≤ P
  (`smooth=False`: |u − v| ≤ EDT(v)); the liquid is the void outside it, connected to the inlets,
  cumulative over the descending pressures. Sr(P) = void voxels with im_pc ≥ P / void voxels.
- `ps_imbibition_in1_trap`: the same with `outlets=` the x = L face (air escapes there; clusters of air
  cut off from it stay, found by PoreSpy's post-processing `find_trapped_clusters`).
- `ref_hmi_in6` / `ref_hmi_in1` / `ref_hmi_in1_trap`: textbook H&M imbibition from PoreSpy primitives,
  as `unsatdem pm --path wetting --opening balls`: for each P descending, seeds = void & (EDT ≥ r),
  air = void & (edt(~seeds) < r), liquid candidate = void & ~air & ~trapped, kept if 6-connected to the
  inlets (`trim_disconnected_voxels`), liquid ∪= kept; with trapping, before each step the air clusters
  not 6-connected to the outlet voxels are trapped (they never fill).

Writes tests/data/pore/porespy_imbibition.csv (packing, voxel_m, mode, suction_Pa, Sr, n_liquid, n_void,
seconds) and prints the whole-curve time of each mode (from the voxel image: EDT + pc + the call + Sr).

Usage: scripts/porespy_imbibition.py [--cases dense:1e-6,...] [--threads 2] [--out FILE]
Needs `pip install porespy==3.2.0` (a check tool, not a dependency of unsatdem).
"""
import argparse
import csv
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from porespy_bench import BOXES, DATA, GAMMA, SUCTIONS, voxelize  # noqa: E402


def faces(im, which):
    inl = np.zeros_like(im)
    if which == "in6":
        inl[0, :, :] = inl[-1, :, :] = True
        inl[:, 0, :] = inl[:, -1, :] = True
        inl[:, :, 0] = inl[:, :, -1] = True
    elif which == "in1":
        inl[0, :, :] = True
    elif which == "out1":
        inl[-1, :, :] = True
    return inl & im


def ps_imbibition(im, h, inlets, outlets):
    import edt
    import porespy as ps
    t = time.perf_counter()
    dt = edt.edt(im)
    pc = 2.0 * GAMMA / (dt.astype(np.float64) * h)
    pc[~im] = 0
    r = ps.simulations.imbibition(im, pc=pc, dt=dt, inlets=inlets, outlets=outlets,
                                  steps=list(SUCTIONS))
    n_void = int(im.sum())
    rows = []
    for s in SUCTIONS:
        n = int(((r.im_pc >= s) & im).sum())
        rows.append((s, n / n_void, n, n_void))
    return rows, time.perf_counter() - t


def ref_hmi(im, h, inlets, outlets):
    import edt
    import porespy as ps
    t = time.perf_counter()
    dt = edt.edt(im)
    liquid = np.zeros_like(im)
    trapped = np.zeros_like(im)
    n_void = int(im.sum())
    rows = []
    for s in sorted(SUCTIONS, reverse=True):
        r = 2.0 * GAMMA / s / h
        seeds = im & (dt >= r)
        air = im & (edt.edt(~seeds) < r) if seeds.any() else np.zeros_like(im)
        if outlets is not None:
            gas = im & ~liquid
            free = ps.filters.trim_disconnected_voxels(gas, inlets=outlets, conn="min")
            trapped = gas & ~free
        cand = im & ~air & ~trapped
        if inlets is not None:
            cand = ps.filters.trim_disconnected_voxels(cand, inlets=inlets, conn="min")
        liquid |= cand
        n = int(liquid.sum())
        rows.append((s, n / n_void, n, n_void))
    rows.sort()
    return rows, time.perf_counter() - t


MODES = {
    "ps_imbibition_in6": (ps_imbibition, "in6", None),
    "ps_imbibition_in1": (ps_imbibition, "in1", None),
    "ps_imbibition_in1_trap": (ps_imbibition, "in1", "out1"),
    "ref_hmi_in6": (ref_hmi, "in6", None),
    "ref_hmi_in1": (ref_hmi, "in1", None),
    "ref_hmi_in1_trap": (ref_hmi, "in1", "out1"),
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="cluster22:1e-6,dense:1e-6,cluster22:5e-7,dense:5e-7")
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(DATA, "porespy_imbibition.csv"))
    a = ap.parse_args()
    import porespy as ps
    ps.settings.ncores = a.threads
    ps.settings.tqdm["disable"] = True
    print(f"porespy {ps.__version__}, numpy {np.__version__}", file=sys.stderr)
    out = []
    for case in a.cases.split(","):
        packing, h = case.split(":")
        h = float(h)
        fname, box = BOXES[packing]
        spheres = np.loadtxt(os.path.join(DATA, fname), delimiter=",", skiprows=1)
        im = voxelize(spheres, box, h)
        for mode in a.modes.split(","):
            fn, inl, outl = MODES[mode]
            rows, secs = fn(im, h, faces(im, inl), faces(im, outl) if outl else None)
            print(f"{packing} {h:g} {mode}: {secs:.2f} s", file=sys.stderr, flush=True)
            for s, sr, n, nv in rows:
                out.append((packing, f"{h:g}", mode, f"{s:g}", f"{sr:.9f}", n, nv, f"{secs:.3f}"))
            with open(a.out, "w", newline="") as f:
                w = csv.writer(f, lineterminator="\n")
                w.writerow(["packing", "voxel_m", "mode", "suction_Pa", "Sr", "n_liquid", "n_void",
                            "curve_seconds"])
                w.writerows(out)


if __name__ == "__main__":
    main()
