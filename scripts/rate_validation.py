#!/usr/bin/env python3
"""Tables of a rate-independence check (VALIDATION.md): a campaign whose matrix has the axes
`"sample.seed"` (replicates) and `"triaxial.rate_control" = ["fixed", "inertial"]`.

For every matrix cell (density, σ3, s) and every quantity of campaign-stats.csv, the fixed-rate and the
rate-controlled means with their 95 % half-widths, the difference of the means and the combined 95 %
half-width sqrt(h_fixed² + h_inertial²); the difference "holds" when it lies within the combined
half-width. Then the shear's steps and wall time per cell from campaign.json.

    python3 scripts/rate_validation.py CAMPAIGN_DIR > tables.md
    python3 scripts/rate_validation.py --jobs CAMPAIGN_DIR > tables.md

With `--jobs` the statistics are computed here from the finished jobs' summary.json (for a campaign that is
still running, before campaign-stats.csv exists): the same n, mean and Student-t half-width
t_0.975(n − 1)·std/√n, with the quantile from Python's statistics module (no code shared with the
program's campaign::stats).
"""

import csv
import json
import math
import statistics
import sys
from pathlib import Path

# (column stem, heading, factor to the printed unit, digits)
QUANTITIES = [
    ("peak_q", "peak q (kPa)", 1e-3, 2),
    ("peak_axial_strain", "ε_a at peak (%)", 100.0, 2),
    ("final_q", "q at the final strain (kPa)", 1e-3, 2),
    ("final_volumetric_strain", "ε_v at the final strain (%)", 100.0, 3),
    ("e0", "e at the start of shear", 1.0, 4),
    ("z_peak", "Z at peak", 1.0, 3),
    ("chi_peak", "χ at peak", 1.0, 3),
]
RATES = ("fixed", "inertial")


def rate_of(variant):
    # A variant joins the tags `<field><value>` of the extra axes with "-" (docs/campaign.md).
    for r in RATES:
        if f"rate_control{r}" in variant.split("-"):
            return r
    raise SystemExit(f"variant {variant!r} names no rate_control value")


def num(text):
    return float(text) if text not in ("", None) else None


def cells(stats_rows):
    """{(density, σ3, s): {rate: row}}."""
    out = {}
    for row in stats_rows:
        key = (row["density"], float(row["sigma3"]), float(row["suction"]))
        out.setdefault(key, {})[rate_of(row["variant"])] = row
    return out


def mean_hw(row, stem):
    mean = num(row[f"{stem}_mean"])
    lo, hi = num(row[f"{stem}_ci95_lo"]), num(row[f"{stem}_ci95_hi"])
    hw = (hi - lo) / 2.0 if lo is not None and hi is not None else None
    return mean, hw


def fmt(x, f, d):
    return "–" if x is None else f"{x * f:.{d}f}"


def quantity_table(by_cell, stem, head, f, d):
    lines = [
        f"**{head}**",
        "",
        "| density | σ3 (kPa) | s (kPa) | n | fixed: mean ± 95 % | inertial: mean ± 95 % | Δ (inertial − fixed) "
        "| combined 95 % | within |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    held = total = 0
    for (dens, s3, s), rows in sorted(by_cell.items()):
        if not all(r in rows for r in RATES):
            continue
        (mf, hf), (mi, hi) = (mean_hw(rows[r], stem) for r in RATES)
        n = f"{rows['fixed']['n']}/{rows['inertial']['n']}"
        if None in (mf, mi, hf, hi):
            verdict, delta, comb = "–", None, None
        else:
            delta, comb = mi - mf, math.hypot(hf, hi)
            ok = abs(delta) <= comb
            held, total = held + ok, total + 1
            verdict = "yes" if ok else "**no**"
        lines.append(
            f"| {dens} | {s3 / 1e3:g} | {s / 1e3:g} | {n} | {fmt(mf, f, d)} ± {fmt(hf, f, d)} "
            f"| {fmt(mi, f, d)} ± {fmt(hi, f, d)} | {fmt(delta, f, d)} | {fmt(comb, f, d)} | {verdict} |"
        )
    lines += ["", f"Within the combined interval: {held} of {total} cells.", ""]
    return lines, held, total


def time_table(campaign):
    jobs = [j for j in campaign["jobs"] if j["kind"] == "triaxial"]
    groups = {}
    for j in jobs:
        key = (j["density"], j["pressure"], j["suction"])
        g = groups.setdefault(key, {r: [] for r in RATES})
        g[rate_of(j["variant"])].append(j)
    lines = [
        "| density | σ3 (kPa) | s (kPa) | fixed: steps, wall s (mean over seeds) | inertial: steps, wall s "
        "| steps fixed / inertial |",
        "|---|---|---|---|---|---|",
    ]
    tot = {r: [0.0, 0.0] for r in RATES}
    for (dens, s3, s), g in sorted(groups.items()):
        cols = []
        means = {}
        for r in RATES:
            done = [j for j in g[r] if j["status"] == "finished"]
            if not done:
                cols.append("–")
                continue
            steps = sum(j["steps"] or 0 for j in done) / len(done)
            wall = sum(j["wall_seconds"] or 0.0 for j in done) / len(done)
            tot[r][0] += sum(j["steps"] or 0 for j in done)
            tot[r][1] += sum(j["wall_seconds"] or 0.0 for j in done)
            means[r] = steps
            cols.append(f"{steps:,.0f}, {wall:,.0f}")
        ratio = f"{means['fixed'] / means['inertial']:.2f}" if len(means) == 2 else "–"
        lines.append(f"| {dens} | {s3 / 1e3:g} | {s / 1e3:g} | {cols[0]} | {cols[1]} | {ratio} |")
    lines += [
        "",
        "All tests: fixed {:,.0f} steps, {:,.0f} s; inertial {:,.0f} steps, {:,.0f} s.".format(
            *tot["fixed"], *tot["inertial"]
        ),
        "",
    ]
    return lines


def t_975(dof):
    """The two-sided 95 % Student t quantile: bisection on the CDF, integrated from the density by
    Simpson's rule (the normal quantile brackets it from below)."""
    def cdf(t):
        # P(T <= t) for t >= 0 by Simpson's rule on the density.
        c = math.gamma((dof + 1) / 2) / (math.sqrt(dof * math.pi) * math.gamma(dof / 2))
        f = lambda x: c * (1 + x * x / dof) ** (-(dof + 1) / 2)
        n = 2000
        h = t / n
        acc = f(0) + f(t) + sum((4 if k % 2 else 2) * f(k * h) for k in range(1, n))
        return 0.5 + acc * h / 3
    lo, hi = statistics.NormalDist().inv_cdf(0.975), 20.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) < 0.975 else (lo, mid)
    return (lo + hi) / 2


def stats_from_jobs(folder):
    """campaign-stats.csv's rows, computed from the finished triaxial jobs of a campaign folder."""
    groups = {}
    for sub in sorted((folder / "jobs").iterdir()):
        job = json.loads((sub / "job.json").read_text()) if (sub / "job.json").exists() else {}
        if job.get("kind") != "triaxial" or job.get("status") != "finished":
            continue
        summary = json.loads((sub / "summary.json").read_text())
        stage = summary["scenario"]["stages"][0]
        density = sub.name.split("-")[1]
        key = (density, stage["sigma3"], stage["suction"], f"rate_control{stage['rate_control']}")
        st = summary["stages"][0]
        values = dict(st)
        values["e0"] = st["void_ratio_start_of_shear"]
        groups.setdefault(key, []).append(values)
    rows = []
    for (density, s3, s, variant), jobs in sorted(groups.items()):
        row = {"density": density, "sigma3": s3, "suction": s, "variant": variant, "n": len(jobs)}
        for stem, *_ in QUANTITIES:
            v = [j[stem] for j in jobs if j.get(stem) is not None]
            mean = sum(v) / len(v) if v else None
            row[f"{stem}_mean"] = "" if mean is None else repr(mean)
            if len(v) >= 2:
                hw = t_975(len(v) - 1) * statistics.stdev(v) / math.sqrt(len(v))
                row[f"{stem}_ci95_lo"], row[f"{stem}_ci95_hi"] = repr(mean - hw), repr(mean + hw)
            else:
                row[f"{stem}_ci95_lo"] = row[f"{stem}_ci95_hi"] = ""
        rows.append(row)
    return rows


def jobs_json(folder):
    """campaign.json's job list, from the job folders."""
    out = []
    for sub in sorted((folder / "jobs").iterdir()):
        if not (sub / "job.json").exists():
            continue
        job = json.loads((sub / "job.json").read_text())
        if job.get("kind") != "triaxial" or job.get("status") != "finished":
            continue
        stage = json.loads((sub / "summary.json").read_text())["scenario"]["stages"][0]
        out.append({
            "kind": "triaxial", "status": "finished", "density": sub.name.split("-")[1],
            "pressure": stage["sigma3"], "suction": stage["suction"],
            "variant": f"rate_control{stage['rate_control']}",
            "steps": job["steps"], "wall_seconds": job["wall_seconds"],
        })
    return {"name": folder.name, "jobs": out}


def main():
    args = sys.argv[1:]
    from_jobs = args[:1] == ["--jobs"]
    args = args[1:] if from_jobs else args
    if len(args) != 1:
        raise SystemExit(__doc__)
    folder = Path(args[0])
    if from_jobs:
        by_cell = cells(stats_from_jobs(folder))
        campaign = jobs_json(folder)
    else:
        with open(folder / "campaign-stats.csv", newline="") as fh:
            by_cell = cells(list(csv.DictReader(fh)))
        campaign = json.loads((folder / "campaign.json").read_text())
    out = [f"Campaign `{campaign.get('name', folder.name)}` ({folder}).", ""]
    held = total = 0
    for stem, head, f, d in QUANTITIES:
        lines, h, t = quantity_table(by_cell, stem, head, f, d)
        out += lines
        held, total = held + h, total + t
    out += [f"Over all quantities: {held} of {total} differences within the combined interval.", ""]
    out += ["**Shear steps and wall time per test**", ""] + time_table(campaign)
    print("\n".join(out))


if __name__ == "__main__":
    main()
