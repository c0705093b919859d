"""run / resume / RunDir: a run from Python is bitwise the CLI's run; a KeyboardInterrupt stops it after the
next step with its last checkpoint kept, and resume() continues bitwise; the GIL is released meanwhile."""

import _thread
import importlib.util
import threading
import time

import numpy as np
import pytest

import unsatdem
from conftest import ROOT, cli

SCENARIO = __import__("pathlib").Path(__file__).with_name("unsaturated.toml")


def manifest(folder):
    """Digest of every output file as scripts/bitwise.py computes it (timings and checkpoints left out)."""
    spec = importlib.util.spec_from_file_location("bitwise", ROOT / "scripts" / "bitwise.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return dict(mod.manifest(str(folder)))


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    # The CLI writes report.html and plots/ at the end of a run; the Python run leaves the report to
    # unsatdem.report(), so the reference run is made without it.
    cli("--threads", "2", "run", SCENARIO, "--out", out, "--no-report")
    return out


@pytest.fixture(scope="module")
def py_run(tmp_path_factory):
    """A run from Python, with a second Python thread counting while it goes."""
    out = tmp_path_factory.mktemp("py") / "run"
    ticks = []
    done = threading.Event()

    def counter():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    start = time.perf_counter()
    rd = unsatdem.run(unsatdem.Scenario.from_file(SCENARIO), out, threads=1, progress=False)
    end = time.perf_counter()
    done.set()
    t.join()
    return rd, [x for x in ticks if start < x < end], end - start


def test_bitwise_equal_to_cli(cli_run, py_run):
    rd = py_run[0]
    want, got = manifest(cli_run), manifest(rd.path)
    assert "series.csv" in got and "desaturation.csv" in got
    assert any(k.startswith("snapshots/") for k in got)
    assert got == want


def test_gil_released_during_run(py_run):
    _, during, seconds = py_run
    assert seconds > 0.2
    # A thread that sleeps 1 ms per tick would tick ~1000 times a second; with the GIL held, never.
    assert len(during) > 0.1 * seconds / 0.001, (len(during), seconds)


def test_run_dir_reads_back(py_run):
    rd = py_run[0]
    assert rd.finished
    s = rd.series
    n = len(s["step"])
    assert n > 10 and s["step"].dtype == np.int64
    for name in ("sigma_x", "void_ratio", "q", "axial_strain", "suction"):
        assert s[name].shape == (n,) and s[name].dtype == np.float64, name
    assert s["stage"].dtype.kind == "U"
    shear = ~np.isnan(s["axial_strain"])
    assert shear.any() and np.nanmax(s["axial_strain"]) >= 0.02 - 1e-9
    d = rd.desaturation
    assert d["suction"].tolist() == [0.0, 30000.0]
    assert d["sr_extrapolated"].dtype == np.bool_
    assert rd.summary["finished"] is True
    assert rd.scenario.to_dict()["sample"]["n"] == 200
    p = rd.packing
    assert len(p) == 200 and p.box is not None
    snaps = rd.snapshots
    assert list(snaps) == ["triax-00.00pct", "triax-02.00pct"]
    snap = snaps["triax-02.00pct"]
    assert "chi" in str(snap.analysis)
    c = snap.contacts
    assert c["i"].dtype == np.int64 and c["f_n"].dtype == np.float64 and len(c["i"]) > 100
    b = snap.bridges
    assert b["model"].dtype.kind == "U" and len(b["i"]) > 0
    frame = rd.series_frame()
    assert list(frame.columns) == list(s) and len(frame) == n
    report = rd.report()
    assert report.name == "report.html" and report.stat().st_size > 10000


def test_interrupt_then_resume_bitwise(cli_run, tmp_path, capsys):
    out = tmp_path / "interrupted"
    fired = []

    def interrupt_after_a_checkpoint():
        deadline = time.time() + 120
        while not (out / "checkpoint.bin").exists() and time.time() < deadline:
            time.sleep(0.005)
        time.sleep(0.2)
        fired.append(time.time())
        _thread.interrupt_main()

    t = threading.Thread(target=interrupt_after_a_checkpoint)
    t.start()
    with pytest.raises(KeyboardInterrupt):
        unsatdem.run(SCENARIO, out, threads=2, progress=False)
    stopped = time.time()
    t.join()
    assert fired and stopped - fired[0] < 5.0, "the run did not stop soon after the interrupt"
    assert (out / "checkpoint.bin").exists()
    assert not unsatdem.RunDir(out).finished
    # A second run into the same folder is refused; resume continues it.
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.run(SCENARIO, out, progress=False)
    assert "earlier run" in str(e.value)
    started = time.time()
    rd = unsatdem.resume(out, threads=1, progress=True)
    assert rd.finished
    assert manifest(out) == manifest(cli_run)
    if time.time() - started > 1.5:
        # The progress line, rewritten every second on sys.stderr.
        assert "stage" in capsys.readouterr().err


def test_refused_scenario_writes_nothing(tmp_path):
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.run({"sample": {"n": 0}}, tmp_path / "x", progress=False)
    assert e.value.field == "sample.n"
    assert not (tmp_path / "x").exists()


def test_resume_of_a_missing_folder(tmp_path):
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.resume(tmp_path / "nothing", progress=False)
    assert e.value.field == "out"
