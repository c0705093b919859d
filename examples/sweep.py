"""A custom parameter sweep with a process pool: the capillary forces of a packing over a grid of suctions
and surface tensions (a sweep no campaign axis names), one capillary update per process, summarised as a
table of the number of bridges, the wetted area and the mean capillary force.

    python examples/sweep.py                        # the 10,000-sphere reference packing, 8 x 3 points
    python examples/sweep.py --packing tests/data/capillary/packing400.csv --suctions 1e4,5e4 --lattice 1001

Each worker runs one update on one thread (the result does not depend on the thread count), so the pool
scales with the cores; the arrays never leave the workers, only the summary numbers do.
"""

import argparse
import csv
import sys
from concurrent.futures import ProcessPoolExecutor
from itertools import product
from pathlib import Path

import numpy as np

import unsatdem

ROOT = Path(__file__).resolve().parents[1]


def one_point(job):
    """Capillary forces at one (suction Pa, surface tension N/m); returns the summary row."""
    packing_path, suction, gamma, lattice = job
    p = unsatdem.read_packing(packing_path)
    f = unsatdem.capillary_forces(p, suction, surface_tension=gamma, lattice=lattice, threads=1)
    magnitude = np.linalg.norm(f.force, axis=1)
    wet = f.n_caps > 0
    return {
        "suction_Pa": suction,
        "surface_tension_N_per_m": gamma,
        "bridges": int(len(f.bridges["i"])),
        "toroidal": int(np.count_nonzero(f.bridges["model"] == "toroidal")),
        "wetted_fraction": float(np.sum(f.area) / np.sum(4 * np.pi * p.radii**2)),
        "mean_force_N": float(magnitude[wet].mean()) if wet.any() else 0.0,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packing", default=str(ROOT / "tests" / "data" / "analysis" / "packing10k.csv"))
    ap.add_argument("--suctions", default="5e3,1e4,2e4,5e4,1e5,2e5,5e5,1e6", help="Pa, comma-separated")
    ap.add_argument("--gammas", default="0.0728,0.0500,0.0300", help="N/m, comma-separated")
    ap.add_argument("--lattice", type=int, default=4001)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default=None, help="CSV file for the table (default: print it)")
    a = ap.parse_args(argv)
    suctions = [float(s) for s in a.suctions.split(",")]
    gammas = [float(g) for g in a.gammas.split(",")]
    jobs = [(a.packing, s, g, a.lattice) for s, g in product(suctions, gammas)]
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        rows = list(pool.map(one_point, jobs))
    out = open(a.out, "w", newline="") if a.out else sys.stdout
    w = csv.DictWriter(out, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    if a.out:
        out.close()
    return rows


if __name__ == "__main__":
    main()
