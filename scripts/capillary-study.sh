#!/usr/bin/env bash
# Regenerates the study of docs/capillary.md §6 (issue 18): the force–gap curves of the three pendular models
# (hemisphere, toroidal, Young–Laplace) for R_B/R_A = 1 and 3 at 50 and 200 kPa, θ = 0 and 40°, as
# docs/img/capillary-study-*.png, and the table of the 10,000-sphere reference packing at 100 kPa (mean
# capillary force, its anisotropy, mean capillary stress, pendular liquid volume) for each model and angle,
# printed as Markdown. About a minute on 2 cores after the release build.
#   scripts/capillary-study.sh            # tables in a temporary folder
#   scripts/capillary-study.sh DIR        # keep the CSV and JSON files in DIR
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=./target/release/unsatdem
if [ $# -ge 1 ]; then
  out=$1
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p docs/img

# R_A = 10 µm; the gap ranges reach past the Young–Laplace rupture gap at θ = 0 (docs/capillary.md §4) and
# start at a small overlap.
for ratio in 1 3; do
  for s in 50 200; do
    case $s in
      50) gaps=-0.5um:2.5um:121 ;;
      200) gaps=-0.25um:1um:101 ;;
    esac
    name=capillary-study-r${ratio}-${s}kPa
    "$bin" bridge --radii "10um,$((10 * ratio))um" --suction "${s}kPa" --contact-angle 0,40deg \
      --gaps "$gaps" --pendular all --out "$out/$name.csv" --plot "docs/img/$name.png"
  done
done

packing=tests/data/analysis/packing10k.csv
for model in hemisphere toroidal young_laplace; do
  for angle in 0deg 40deg; do
    "$bin" capillary --packing "$packing" --suction 100kPa --pendular "$model" --contact-angle "$angle" \
      --out "$out/packing-$model-$angle.csv" --json "$out/packing-$model-$angle.json" >/dev/null
  done
done

python3 - "$out" <<'EOF'
import csv, json, math, sys
out = sys.argv[1]
print("| R_B/R_A | s (kPa) | θ | F(0) hemisphere (µN) | F(0) toroidal (µN) | F(0) Young–Laplace (µN) | toroidal / YL at D = 0 | V(0) toroidal / YL | last gap with a bridge: toroidal, YL (µm) |")
print("|---|---|---|---|---|---|---|---|---|")
for ratio in [1, 3]:
    for s in [50, 200]:
        rows = list(csv.DictReader(open(f"{out}/capillary-study-r{ratio}-{s}kPa.csv")))
        for theta in sorted({r["contact_angle"] for r in rows}, key=float):
            f0, v0, last = {}, {}, {}
            for m in ["hemisphere", "toroidal", "young_laplace"]:
                rs = [r for r in rows if r["pendular"] == m and r["contact_angle"] == theta]
                at0 = min(rs, key=lambda r: abs(float(r["gap"])))
                f0[m] = float(at0["force_a"])
                v0[m] = float(at0["volume"]) if at0["volume"] else math.nan
                wet = [float(r["gap"]) for r in rs if r["model"] not in ("ruptured", "none")]
                last[m] = max(wet) if wet else math.nan
            print(f"| {ratio} | {s} | {round(math.degrees(float(theta)))}° | {f0['hemisphere']*1e6:.3f} | "
                  f"{f0['toroidal']*1e6:.3f} | {f0['young_laplace']*1e6:.3f} | "
                  f"{f0['toroidal']/f0['young_laplace']:.3f} | {v0['toroidal']/v0['young_laplace']:.3f} | "
                  f"{last['toroidal']*1e6:.3f}, {last['young_laplace']*1e6:.3f} |")
print()
print("| pendular | θ | bridges (pendular, ruptured) | mean \\|F_cap\\| (µN) | a20 ± se | p^cap (kPa) | pendular volume (µm³) |")
print("|---|---|---|---|---|---|---|")
for model in ["hemisphere", "toroidal", "young_laplace"]:
    for angle in ["0deg", "40deg"]:
        j = json.load(open(f"{out}/packing-{model}-{angle}.json"))
        c = j["counts"]
        pendular = c["n_toroidal"] + c["n_young_laplace"] + c["n_pendular_hemisphere"]
        a = j["capillary_force_anisotropy"]
        print(f"| {model} | {round(math.degrees(j['contact_angle']))}° | {c['n_bridges']} ({pendular}, "
              f"{c['n_ruptured']} ruptured) | {j['capillary_force_mean'] * 1e6:.3f} | "
              f"{a['a20']:+.3f} ± {a['se_a20']:.3f} | {j['mean_capillary_stress'] * 1e-3:.2f} | "
              f"{c['pendular_volume'] * 1e18:.1f} |")
EOF
