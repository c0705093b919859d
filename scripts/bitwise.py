#!/usr/bin/env python3
"""Bitwise manifests of run and campaign folders, for refactors that must not change any result.

    scripts/bitwise.py manifest DIR > manifest.txt     # one line per output file: sha256 and path
    scripts/bitwise.py compare manifest.txt DIR        # exit 1 and list the files that differ

Every output file counts, byte for byte, except what records the machine rather than the physics:
checkpoints (the program's internal state, whose encoding may change), report.html (prose), and in JSON
files the keys that hold wall-clock times, throughputs, timed estimates, the commit and the build profile, which are removed
before hashing (the rest of the JSON is hashed as written, re-serialised with sorted keys).
"""
import hashlib
import json
import os
import sys

SKIP_FILES = {"checkpoint.bin", "report.html", "campaign.log"}
VOLATILE_KEYS = {
    "commit",
    "profile",
    "wall_seconds",
    "seconds",
    "compute_seconds",
    "serial_seconds",
    "shear_seconds",
    "capillary_update_seconds",
    "particle_steps_per_second",
    "seconds_per_particle_step",
    "seconds_per_particle_update",
    "seconds_per_voxel",
    "projected_seconds",
    "calibration",
    "threads",
    # Campaign estimates come from a timed calibration.
    "estimate",
    "estimate_check",
    "estimated_seconds",
}


def scrub(value):
    if isinstance(value, dict):
        return {k: scrub(v) for k, v in value.items() if k not in VOLATILE_KEYS}
    if isinstance(value, list):
        return [scrub(v) for v in value]
    return value


def digest(path):
    data = open(path, "rb").read()
    if path.endswith(".json"):
        data = json.dumps(scrub(json.loads(data)), sort_keys=True).encode()
    elif path.endswith(".csv") and os.path.basename(path) == "campaign.csv":
        # campaign.csv carries no timing columns; hashed as written.
        pass
    return hashlib.sha256(data).hexdigest()


def manifest(root):
    rows = []
    for folder, dirs, files in os.walk(root):
        dirs.sort()
        for name in sorted(files):
            if name in SKIP_FILES or name.endswith(".tmp") or name.startswith("."):
                continue
            path = os.path.join(folder, name)
            rows.append((os.path.relpath(path, root), digest(path)))
    return rows


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "manifest":
        for rel, h in manifest(sys.argv[2]):
            print(f"{h}  {rel}")
        return 0
    if len(sys.argv) == 4 and sys.argv[1] == "compare":
        want = {}
        for line in open(sys.argv[2]):
            h, rel = line.rstrip("\n").split("  ", 1)
            want[rel] = h
        have = dict(manifest(sys.argv[3]))
        bad = sorted(
            [f"differs: {r}" for r in want if r in have and have[r] != want[r]]
            + [f"missing: {r}" for r in want if r not in have]
            + [f"new:     {r}" for r in have if r not in want]
        )
        for line in bad:
            print(line)
        print(f"{len(want) - len([b for b in bad if not b.startswith('new')])} of {len(want)} files identical")
        return 1 if bad else 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main())
