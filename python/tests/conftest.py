"""Shared fixtures: the repository, its test data and the release binary the Python results are compared
with (``target/release/unsatdem``, built by ``cargo build --release``; ``UNSATDEM_BIN`` overrides it)."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"


def binary() -> Path:
    b = Path(os.environ.get("UNSATDEM_BIN", ROOT / "target" / "release" / "unsatdem"))
    if not b.is_file():
        pytest.fail(f"{b} is missing: build it with `cargo build --release` (or set UNSATDEM_BIN)")
    return b


def cli(*args, check=True, cwd=None) -> subprocess.CompletedProcess:
    """Run the release binary with ``args``; fail the test on a non-zero exit unless ``check`` is False."""
    p = subprocess.run([str(binary()), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    if check and p.returncode != 0:
        pytest.fail(f"unsatdem {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


def csv_columns(path: Path) -> dict:
    """A CSV file as a dict of lists of strings (header order), read with nothing but the standard library."""
    import csv

    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    return {h: [r[k] for r in body] for k, h in enumerate(header)}


def bits(a) -> bytes:
    """The exact bytes of a float64 array (bitwise comparison, NaN and -0.0 included)."""
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


@pytest.fixture(scope="session")
def packing400() -> Path:
    return DATA / "capillary" / "packing400.csv"
