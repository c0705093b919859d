#!/usr/bin/env python3
"""Python call against the CLI for one capillary update of a packing (BENCHMARKS.md, issue 21).

    python scripts/bench_python.py [--packing tests/data/analysis/packing10k.csv] [--rounds 7] [--threads 2]

Each round, alternately: `unsatdem --threads T capillary --packing P --suction 50kPa --out F` (the whole
process: start, read, update, write the table), `unsatdem.read_packing(P)` + `unsatdem.capillary_forces`
(read and update, arrays out), and `capillary_forces` alone on the packing already read, whose `.seconds` is
the library's update inside the same call: their ratio is the cost of calling from Python (copies in, GIL
release, arrays out), measured call by call and so immune to the load of the machine. Prints the medians.
"""

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import unsatdem

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--packing", default=str(ROOT / "tests/data/analysis/packing10k.csv"))
    ap.add_argument("--suction", default="50kPa")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--bin", default=str(ROOT / "target/release/unsatdem"))
    a = ap.parse_args()
    out = Path(tempfile.mkdtemp()) / "forces.csv"
    cli, py_file, py_call, inside = [], [], [], []
    p = unsatdem.read_packing(a.packing)
    unsatdem.capillary_forces(p, a.suction, threads=a.threads)  # warm the page cache and the pool
    for _ in range(a.rounds):
        t = time.perf_counter()
        subprocess.run([a.bin, "--threads", str(a.threads), "capillary", "--packing", a.packing,
                        "--suction", a.suction, "--out", str(out)], check=True, capture_output=True)
        cli.append(time.perf_counter() - t)
        t = time.perf_counter()
        q = unsatdem.read_packing(a.packing)
        unsatdem.capillary_forces(q, a.suction, threads=a.threads)
        py_file.append(time.perf_counter() - t)
        t = time.perf_counter()
        f = unsatdem.capillary_forces(p, a.suction, threads=a.threads)
        py_call.append(time.perf_counter() - t)
        inside.append(f.seconds)
    med = {k: statistics.median(v) for k, v in
           (("cli", cli), ("python_read_and_update", py_file), ("python_update", py_call))}
    print(f"packing {a.packing} ({len(p)} spheres), suction {a.suction}, {a.threads} threads, "
          f"{a.rounds} rounds, load average {os.getloadavg()[0]:.2f}")
    for k, v in med.items():
        print(f"  {k:24s} median {v * 1e3:8.1f} ms   (min {min(dict(cli=cli, python_read_and_update=py_file, python_update=py_call)[k]) * 1e3:.1f} ms)")
    print(f"  python (read + update) / cli = {med['python_read_and_update'] / med['cli']:.3f}")
    ratios = sorted(c / i for c, i in zip(py_call, inside))
    print(f"  library update inside the call: median {statistics.median(inside) * 1e3:.1f} ms; "
          f"call / update per call: median {statistics.median(ratios):.4f}, max {ratios[-1]:.4f}")


if __name__ == "__main__":
    main()
