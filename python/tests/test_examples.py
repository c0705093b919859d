"""The examples run on small inputs: examples/sweep.py (a process pool) and examples/quickstart.ipynb
(executed with nbclient, UNSATDEM_QUICK=1)."""

import csv
import os
import subprocess
import sys

import pytest

from conftest import DATA, ROOT

EXAMPLES = ROOT / "examples"


def test_sweep_script(tmp_path):
    out = tmp_path / "sweep.csv"
    subprocess.run(
        [sys.executable, str(EXAMPLES / "sweep.py"), "--packing", str(DATA / "capillary" / "packing400.csv"),
         "--suctions", "1e4,5e4", "--gammas", "0.0728,0.05", "--lattice", "501", "--workers", "2",
         "--out", str(out)],
        check=True, timeout=300,
    )
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 4
    assert all(int(r["bridges"]) > 0 for r in rows)
    # The pool's rows are the ones computed here in-process (the workers add nothing of their own).
    sys.path.insert(0, str(EXAMPLES))
    try:
        import sweep
    finally:
        sys.path.pop(0)
    row = sweep.one_point((str(DATA / "capillary" / "packing400.csv"), 5e4, 0.05, 501))
    got = next(r for r in rows if float(r["suction_Pa"]) == 5e4 and float(r["surface_tension_N_per_m"]) == 0.05)
    assert {k: str(v) for k, v in row.items()} == got


def test_quickstart_notebook(monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("UNSATDEM_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(EXAMPLES / "quickstart.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(EXAMPLES)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
