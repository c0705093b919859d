#!/usr/bin/env bash
# Copy the summary of a finished campaign folder into results/<name>/ (results/README.md): the campaign's
# tables, its report with the figures, and per job its scenario, record, summary and series — no
# checkpoints, packings, snapshots or VTK.
#
#     bash scripts/publish_results.sh CAMPAIGN_DIR NAME
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 CAMPAIGN_DIR NAME" >&2; exit 2; }
src=$1
dst="$(cd "$(dirname "$0")/.." && pwd)/results/$2"
[ -f "$src/campaign.json" ] || { echo "$src: no campaign.json (not a finished campaign folder)" >&2; exit 2; }
rm -rf "$dst"
mkdir -p "$dst/jobs"
for f in campaign.csv campaign-stats.csv campaign.json campaign.toml plan.json report.html; do
    [ -f "$src/$f" ] && cp "$src/$f" "$dst/"
done
[ -d "$src/plots" ] && cp -r "$src/plots" "$dst/"
for job in "$src"/jobs/*/; do
    name=$(basename "$job")
    mkdir -p "$dst/jobs/$name"
    for f in scenario.toml job.json summary.json series.csv desaturation.csv; do
        [ -f "$job/$f" ] && cp "$job/$f" "$dst/jobs/$name/"
    done
done
du -sh "$dst"
