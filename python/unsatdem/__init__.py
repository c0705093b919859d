"""unsatdem: a discrete element model of unsaturated granular soil, from Python.

Every array is a numpy array in SI units (metres, pascals, newtons, N/m, radians, seconds), float64 unless
said otherwise; nothing is made per particle in Python. The computation is the Rust library's, with the GIL
released: results are bitwise those of the ``unsatdem`` command line on the same input. A refused input
raises :class:`InputError` (a ``ValueError``) naming the field, the value and the reason.

Main entries: :class:`Packing`, :func:`read_packing`, :func:`capillary_forces`, :func:`pm_curve`,
:class:`Scenario`, :func:`run`, :func:`resume`, :class:`RunDir`, :func:`campaign`. See docs/python.md.
"""

from __future__ import annotations

import json
import os
from collections import abc
from pathlib import Path
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Union

import numpy as np

from . import _unsatdem
from ._unsatdem import InputError

__all__ = [
    "InputError",
    "Packing",
    "read_packing",
    "CapillaryForces",
    "capillary_forces",
    "PmCurve",
    "pm_curve",
    "Scenario",
    "run",
    "resume",
    "RunDir",
    "Snapshot",
    "Campaign",
    "campaign",
    "read_table",
    "__version__",
]

__version__: str = _unsatdem.VERSION

PathLike = Union[str, "os.PathLike[str]"]


def _input_error(field: str, value: Any, reason: str) -> InputError:
    err = InputError(f"{field} {value}: {reason}")
    err.field = field
    return err


def _array(name: str, a: Any, shape: tuple) -> np.ndarray:
    """``a`` as a C-contiguous float64 array of ``shape`` (-1: any length), or InputError on ``name``."""
    try:
        arr = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise _input_error(name, type(a).__name__, f"not an array of numbers ({e})") from None
    if arr.ndim != len(shape) or any(s not in (-1, n) for s, n in zip(shape, arr.shape)):
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise _input_error(name, f"of shape {arr.shape}", f"expected shape {want}")
    return arr


class Packing:
    """Spheres: ``centres`` (N, 3) m, ``radii`` (N,) m and optionally the sample ``box`` (2, 3) m, its lower
    and upper corners (the walls), as a packing CSV records it in its ``# box`` line.

    ``Packing(centres, radii, box=None)`` copies the arrays into float64; ``len(p)`` is N.
    """

    __slots__ = ("centres", "radii", "box")

    def __init__(self, centres: Any, radii: Any, box: Any = None) -> None:
        c = _array("centres", centres, (-1, 3))
        r = _array("radii", radii, (-1,))
        if len(c) != len(r):
            raise _input_error("radii", f"of length {len(r)}", f"{len(c)} centres but {len(r)} radii")
        if not np.all(np.isfinite(c)):
            raise _input_error("centres", "(not finite)", "every centre must be finite")
        if not np.all(np.isfinite(r) & (r > 0)):
            k = int(np.argmax(~(np.isfinite(r) & (r > 0))))
            raise _input_error("radii", f"[{k}] = {r[k]!r}", "radii must be positive and finite (m)")
        b = None
        if box is not None:
            b = _array("box", box, (2, 3))
            if not (np.all(np.isfinite(b)) and np.all(b[0] < b[1])):
                raise _input_error("box", b.tolist(), "needs x0 < x1, y0 < y1, z0 < z1")
        self.centres: np.ndarray = c
        self.radii: np.ndarray = r
        self.box: Optional[np.ndarray] = b

    def __len__(self) -> int:
        return len(self.radii)

    def __repr__(self) -> str:
        box = "None" if self.box is None else self.box.tolist()
        return f"Packing({len(self)} spheres, box={box})"

    def write(self, path: PathLike, comment: str = "unsatdem packing (metres)") -> None:
        """Write the packing CSV (``x,y,z,radius`` in m, the ``# box`` line, full precision) atomically;
        :func:`read_packing` reads it back bitwise."""
        _unsatdem.write_packing(self.centres, self.radii, self.box, os.fspath(path), comment)


def read_packing(path: PathLike) -> Packing:
    """Read and validate a packing CSV (header ``x,y,z,radius`` in metres, ``#`` comments, optional
    ``# box x0,y0,z0,x1,y1,z1``), as ``unsatdem capillary --packing`` does."""
    c, r, b = _unsatdem.read_packing(os.fspath(path))
    p = Packing.__new__(Packing)
    p.centres, p.radii, p.box = c, r, b
    return p


def _as_packing(packing: Any) -> Packing:
    if isinstance(packing, Packing):
        return packing
    if isinstance(packing, (str, os.PathLike)):
        return read_packing(packing)
    raise _input_error("packing", type(packing).__name__, "expected a Packing or the path of a packing CSV")


class CapillaryForces:
    """The capillary interfaces and forces of a packing at one suction (model.md §3); the arrays are the
    columns of ``unsatdem capillary``'s forces.csv, row k for sphere k:

    - ``force`` (N, 3) N: total capillary force F_c = F_s + F_γ;
    - ``pressure_force`` (N, 3) N: the pressure part F_s (columns Fpx, Fpy, Fpz);
    - ``tension_force`` (N, 3) N: the surface-tension part F_γ (Ftx, Fty, Ftz);
    - ``torque`` (N, 3) N·m: the lattice torque about the centre (a diagnostic; zero with exact integration);
    - ``area`` (N,) m²: wetted area; ``line_length`` (N,) m: contact-line length;
    - ``n_caps``, ``n_inside``, ``n_line`` (N,) int64: wetted caps, lattice points inside the interface and
      on its contact line; ``fully_wetted`` (N,) bool;
    - ``bridges``: the bridges table (bridges.csv) as a dict of arrays, one entry per bridge sorted by (i, j):
      ``i``, ``j`` (int64), ``gap`` (m), ``isolated`` (bool), ``model`` (str), ``theta_i``, ``theta_j`` (rad),
      ``r1``, ``r2`` (m);
    - ``suction`` (Pa) and ``options`` (the capillary options used); ``seconds``: wall time of the
      library's work (s): the model with its lattice and the update, without the copies in and out.
    """

    force: np.ndarray
    pressure_force: np.ndarray
    tension_force: np.ndarray
    torque: np.ndarray
    area: np.ndarray
    line_length: np.ndarray
    n_caps: np.ndarray
    n_inside: np.ndarray
    n_line: np.ndarray
    fully_wetted: np.ndarray
    bridges: Dict[str, np.ndarray]
    suction: float
    options: Dict[str, Any]
    seconds: float

    _COLUMNS = ("force", "pressure_force", "tension_force", "torque", "area", "line_length",
                "n_caps", "n_inside", "n_line", "fully_wetted")

    def __init__(self, columns: Dict[str, Any], suction: float, options: Dict[str, Any]) -> None:
        for name in self._COLUMNS:
            setattr(self, name, columns[name])
        self.bridges = dict(columns["bridges"])
        self.suction = suction
        self.options = options
        self.seconds = float(columns["seconds"])

    def __len__(self) -> int:
        return len(self.area)

    def __repr__(self) -> str:
        return (f"CapillaryForces({len(self)} particles, {len(self.bridges['i'])} bridges, "
                f"suction {self.suction} Pa)")

    def table(self) -> Dict[str, np.ndarray]:
        """The forces.csv columns by their CSV names (particle, Fx … Tz, area, line_length, n_caps …)."""
        t: Dict[str, np.ndarray] = {"particle": np.arange(len(self), dtype=np.int64)}
        for prefix, a in (("F", self.force), ("Fp", self.pressure_force), ("Ft", self.tension_force),
                          ("T", self.torque)):
            for k, axis in enumerate("xyz"):
                t[prefix + axis] = a[:, k]
        for name in ("area", "line_length", "n_caps", "n_inside", "n_line"):
            t[name] = getattr(self, name)
        return t


def capillary_forces(
    packing: Union[Packing, PathLike],
    suction: Union[float, str],
    *,
    surface_tension: Union[float, str] = 0.0728,
    lattice: int = 4001,
    integration: str = "lattice",
    no_toroidal_root: str = "drop",
    line_cap: str = "deepest",
    torque: str = "none",
    contact_angle: Union[float, str] = 0.0,
    pendular: str = "toroidal",
    threads: Optional[int] = None,
) -> CapillaryForces:
    """Capillary forces of every sphere of ``packing`` at matric suction ``suction`` (Pa, or a string with a
    unit such as ``"50kPa"``), as ``unsatdem capillary`` computes them (model.md §3), bitwise.

    Keywords (the CLI's flags): ``surface_tension`` γ (N/m), ``lattice`` Fibonacci points per particle (odd,
    ≥ 101), ``integration`` ``"lattice"`` or ``"exact"``, ``no_toroidal_root`` ``"drop"`` or
    ``"hemisphere"``, ``line_cap`` ``"deepest"``, ``"nearest"`` or ``"first"``, ``torque`` ``"none"`` or
    ``"lattice"``, ``contact_angle`` θ (rad, or ``"30deg"``; 0 ≤ θ ≤ 80°), ``pendular`` ``"toroidal"``,
    ``"young_laplace"`` or ``"hemisphere"``; ``threads`` the worker threads (default: all cores; the result
    does not depend on it). Returns a :class:`CapillaryForces`.
    """
    p = _as_packing(packing)
    cols = _unsatdem.capillary_forces(
        p.centres, p.radii, suction, surface_tension, int(lattice), integration, no_toroidal_root,
        line_cap, torque, contact_angle, pendular, threads,
    )
    options = dict(surface_tension=surface_tension, lattice=lattice, integration=integration,
                   no_toroidal_root=no_toroidal_root, line_cap=line_cap, torque=torque,
                   contact_angle=contact_angle, pendular=pendular)
    s = float(suction) if not isinstance(suction, str) else suction
    return CapillaryForces(cols, s, options)


class PmCurve:
    """A pore-morphology drainage curve (model.md §4): the columns of ``unsatdem pm``'s table, one entry per
    suction step, and its JSON summary.

    - ``suction_Pa`` (S,) Pa, ``Sr`` (S,) degree of saturation (NaN where unresolved),
      ``interface_area_m2``, ``interface_area_faces_m2`` (S,) m², ``seconds`` (S,) s, ``extrapolated`` (S,)
      bool (Sr from the van Genuchten fit where r < 2h);
    - ``radius_m`` (S,) m (the pore radius r = 2γ/s), ``Sr_voxel`` (S,), ``liquid_voxels`` (S,) int64,
      ``particle_area`` (S, N) m² the wetted area per sphere;
    - ``fit``: the van Genuchten fit {alpha (1/Pa), n, m, r2, air_entry (Pa), residual_suction (Pa),
      inflection, points} or None (``fit_error`` says why); ``summary``: every number of the JSON summary.
    """

    suction_Pa: np.ndarray
    Sr: np.ndarray
    interface_area_m2: np.ndarray
    interface_area_faces_m2: np.ndarray
    seconds: np.ndarray
    extrapolated: np.ndarray
    radius_m: np.ndarray
    Sr_voxel: np.ndarray
    liquid_voxels: np.ndarray
    particle_area: np.ndarray
    fit: Optional[Dict[str, float]]
    fit_error: Optional[str]
    summary: Dict[str, Any]

    COLUMNS = ("suction_Pa", "Sr", "interface_area_m2", "interface_area_faces_m2", "seconds", "extrapolated")

    def __init__(self, d: Dict[str, Any], fit: bool) -> None:
        for name in self.COLUMNS + ("radius_m", "Sr_voxel", "liquid_voxels", "particle_area"):
            setattr(self, name, d[name])
        self.summary = json.loads(d["summary"])
        self.fit = self.summary["fit"] if fit else None
        self.fit_error = self.summary["fit_error"]

    def __len__(self) -> int:
        return len(self.suction_Pa)

    def __repr__(self) -> str:
        return f"PmCurve({len(self)} suctions, porosity {self.summary['porosity_voxel']:.4f})"

    def table(self) -> Dict[str, np.ndarray]:
        """The swcc.csv columns by their names."""
        return {name: getattr(self, name) for name in self.COLUMNS}


def pm_curve(
    packing: Union[Packing, PathLike],
    box: Any,
    voxel: Union[float, str, None],
    suctions: Sequence[Union[float, str]],
    *,
    access: Union[None, str, Sequence[str]] = None,
    walls: str = "open",
    fit: bool = False,
    surface_tension: Union[float, str] = 0.0728,
    opening: str = "balls",
    sample_spacing: float = 1.0,
    max_memory: Optional[int] = None,
    threads: Optional[int] = None,
    contact_angle: Union[float, str] = 0.0,
) -> PmCurve:
    """The pore-morphology drainage curve of ``packing`` inside ``box`` ((2, 3) m; None: the packing's own
    box) on voxels of size ``voxel`` (m; None: R_min/6) at ``suctions`` (Pa, or strings with units), as
    ``unsatdem pm`` computes it (model.md §4), bitwise.

    ``access``: None (larger pores drain first), or the faces where gas enters (``["z+"]``, or
    ``"faces=x-,z+"``); ``walls``: ``"open"`` or ``"solid"`` box faces for the distance transform (note: the
    CLI's default is ``solid``); ``fit``: attach the van Genuchten fit as ``.fit``; ``surface_tension`` γ
    (N/m); ``opening`` ``"balls"`` or ``"thickness"``; ``sample_spacing`` of the surface samples (voxels);
    ``max_memory`` refuse grids estimated above this many bytes (default: the available memory);
    ``contact_angle`` θ (rad, or a string such as ``"30deg"``; 0 to 80°): drying interfaces have the radius
    2γ·cos θ/s (model.md §4).
    """
    p = _as_packing(packing)
    b = None if box is None else _array("box", box, (2, 3))
    if isinstance(suctions, (str, float, int)):
        suctions = [suctions]
    d = _unsatdem.pm_curve(
        p.centres, p.radii, p.box, b, voxel, list(suctions), access, walls, opening, surface_tension,
        float(sample_spacing), max_memory, threads, contact_angle,
    )
    return PmCurve(d, fit)


class Scenario:
    """A scenario (the TOML of ``unsatdem run``), checked by the library when made.

    ``Scenario.from_file(path)``, ``Scenario.from_toml(text)``, ``Scenario.from_dict(d)``; ``.to_dict()`` the
    resolved scenario (every default, SI units); ``.check()`` the resolved TOML exactly as ``unsatdem check``
    prints it. ``.text`` is the source text, ``.base`` the folder that ``sample.from`` and ``sample.packing``
    are relative to.
    """

    __slots__ = ("text", "origin", "base")

    def __init__(self, text: str, origin: str = "<scenario>", base: Optional[PathLike] = None) -> None:
        _unsatdem.scenario_check(text, origin)
        self.text: str = text
        self.origin: str = origin
        self.base: Path = Path(base) if base is not None else Path(".")

    @classmethod
    def from_file(cls, path: PathLike) -> "Scenario":
        """Read and check a scenario file (relative paths inside it are relative to its folder)."""
        path = Path(path)
        return cls(path.read_text(encoding="utf-8"), str(path), path.parent)

    @classmethod
    def from_toml(cls, text: str, base: Optional[PathLike] = None) -> "Scenario":
        """A scenario from TOML text."""
        return cls(text, "<toml>", base)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base: Optional[PathLike] = None) -> "Scenario":
        """A scenario from a dict of the TOML's tables (``{"sample": {"n": 250}, "stages": [...]}``); values
        may be numbers in SI or strings with units, as in the file."""
        text = _unsatdem.toml_from_json(json.dumps(d))
        return cls(text, "<dict>", base)

    def to_dict(self) -> Dict[str, Any]:
        """The resolved scenario as a dict (every default written out, SI units)."""
        return json.loads(_unsatdem.scenario_json(self.text, self.origin))

    def check(self) -> str:
        """The resolved scenario as TOML, byte for byte what ``unsatdem check FILE`` prints."""
        return _unsatdem.scenario_check(self.text, self.origin)

    def __repr__(self) -> str:
        return f"Scenario({self.origin})"


def _as_scenario(scenario: Any) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return Scenario.from_dict(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        return Scenario.from_file(scenario)
    raise _input_error("scenario", type(scenario).__name__, "expected a Scenario, a dict or a file path")


def run(
    scenario: Union[Scenario, Mapping[str, Any], PathLike],
    out: PathLike,
    *,
    threads: Optional[int] = None,
    progress: bool = True,
    force: bool = False,
) -> "RunDir":
    """Run ``scenario`` (a :class:`Scenario`, a dict or a file) into the folder ``out``, as
    ``unsatdem run FILE --out OUT`` does, bitwise; returns its :class:`RunDir`.

    ``threads``: worker threads (default: all cores; the results do not depend on it); ``progress``: a status
    line on stderr every second; ``force``: overwrite a folder that holds an earlier run. A Ctrl-C (or any
    ``KeyboardInterrupt`` raised by a signal) stops the run after its next step; the folder keeps its last
    checkpoint, and :func:`resume` continues bitwise.
    """
    s = _as_scenario(scenario)
    _unsatdem.run(s.text, s.origin, os.fspath(s.base), os.fspath(out), force, threads, progress)
    return RunDir(out)


def resume(out: PathLike, *, threads: Optional[int] = None, progress: bool = True) -> "RunDir":
    """Continue the interrupted run in folder ``out`` from its last checkpoint, as ``unsatdem resume``
    does (bitwise the result of an uninterrupted run); a finished run is left as it is."""
    _unsatdem.resume(os.fspath(out), threads, progress)
    return RunDir(out)


def read_table(path: PathLike) -> Dict[str, Any]:
    """A CSV table of unsatdem as a dict of columns in header order: float64 (empty cells NaN), int64 for
    index and count columns (step, i, j, particle, wall, n_*), bool, or numpy str arrays."""
    d = _unsatdem.read_table(os.fspath(path))
    return {k: (np.array(v, dtype=str) if isinstance(v, list) else v) for k, v in d.items()}


class Snapshot:
    """One snapshot of a run folder (``snapshots/<label>/``): ``.analysis`` (dict, analysis.json),
    ``.contacts``, ``.wall_contacts``, ``.bridges`` (dicts of arrays of contacts.csv, wall_contacts.csv and
    bridges.csv; empty when the run wrote no VTK snapshot files)."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        self.label = self.path.name

    def _table(self, name: str) -> Dict[str, Any]:
        f = self.path / name
        return read_table(f) if f.is_file() else {}

    @property
    def analysis(self) -> Dict[str, Any]:
        return json.loads((self.path / "analysis.json").read_text(encoding="utf-8"))

    @property
    def contacts(self) -> Dict[str, Any]:
        return self._table("contacts.csv")

    @property
    def wall_contacts(self) -> Dict[str, Any]:
        return self._table("wall_contacts.csv")

    @property
    def bridges(self) -> Dict[str, Any]:
        return self._table("bridges.csv")

    def __repr__(self) -> str:
        return f"Snapshot({self.label!r})"


class _Snapshots(abc.Mapping):
    """Label → :class:`Snapshot`, in the order of their steps."""

    def __init__(self, root: Path) -> None:
        self._root = root

    def _labels(self) -> list:
        d = self._root / "snapshots"
        if not d.is_dir():
            return []
        dirs = [p for p in d.iterdir() if (p / "analysis.json").is_file()]

        def step(p: Path) -> tuple:
            return (json.loads((p / "analysis.json").read_text(encoding="utf-8")).get("step", 0), p.name)

        return [p.name for p in sorted(dirs, key=step)]

    def __getitem__(self, label: str) -> Snapshot:
        p = self._root / "snapshots" / label
        if not (p / "analysis.json").is_file():
            raise KeyError(label)
        return Snapshot(p)

    def __iter__(self) -> Iterator[str]:
        return iter(self._labels())

    def __len__(self) -> int:
        return len(self._labels())

    def __repr__(self) -> str:
        return f"snapshots({self._labels()})"


class RunDir:
    """The folder of a run (docs/outputs.md), read back: ``.scenario`` (:class:`Scenario` of scenario.toml),
    ``.summary`` (dict, summary.json), ``.series`` and ``.desaturation`` (dicts of numpy arrays of series.csv
    and desaturation.csv, SI units; empty when absent), ``.series_frame()`` (a pandas DataFrame), ``.packing``
    (packing.csv), ``.snapshots`` (label → :class:`Snapshot`), ``.report()`` (writes report.html)."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        if not self.path.is_dir():
            raise _input_error("path", str(self.path), "not a folder")

    def __repr__(self) -> str:
        return f"RunDir({str(self.path)!r})"

    @property
    def scenario(self) -> Scenario:
        return Scenario.from_file(self.path / "scenario.toml")

    @property
    def summary(self) -> Dict[str, Any]:
        return json.loads((self.path / "summary.json").read_text(encoding="utf-8"))

    @property
    def finished(self) -> bool:
        """Whether the run has finished (from summary.json)."""
        f = self.path / "summary.json"
        return f.is_file() and bool(self.summary.get("finished"))

    def _table(self, name: str) -> Dict[str, Any]:
        f = self.path / name
        return read_table(f) if f.is_file() else {}

    @property
    def series(self) -> Dict[str, Any]:
        return self._table("series.csv")

    @property
    def desaturation(self) -> Dict[str, Any]:
        return self._table("desaturation.csv")

    def series_frame(self) -> Any:
        """series.csv as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self.series)

    def desaturation_frame(self) -> Any:
        """desaturation.csv as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self.desaturation)

    @property
    def packing(self) -> Packing:
        return read_packing(self.path / "packing.csv")

    @property
    def snapshots(self) -> Mapping[str, Snapshot]:
        return _Snapshots(self.path)

    def report(self) -> Path:
        """Write report.html (figures, tables, scenario) as ``unsatdem report DIR`` does; returns its path."""
        return Path(_unsatdem.write_report(os.fspath(self.path)))


class Campaign:
    """A campaign folder after :func:`campaign`: ``.table`` (campaign.csv as a dict of arrays: one row per
    triaxial test), ``.summary`` (campaign.json), ``.failed`` (jobs that did not finish, in words),
    ``.report()``; or, from ``campaign(..., estimate=True)``, only ``.estimate`` (dict: particle_steps,
    serial_seconds, projected_seconds, jobs)."""

    def __init__(self, path: Optional[PathLike], failed: list, estimate: Optional[Dict[str, Any]]) -> None:
        self.path = Path(path) if path is not None else None
        self.failed = failed
        self.estimate = estimate

    @property
    def table(self) -> Dict[str, Any]:
        if self.path is None:
            return {}
        return read_table(self.path / "campaign.csv")

    @property
    def summary(self) -> Dict[str, Any]:
        assert self.path is not None
        return json.loads((self.path / "campaign.json").read_text(encoding="utf-8"))

    def job(self, name: str) -> RunDir:
        """The run folder of job ``name``."""
        assert self.path is not None
        return RunDir(self.path / "jobs" / name)

    def report(self) -> Path:
        assert self.path is not None
        return Path(_unsatdem.write_report(os.fspath(self.path)))

    def __repr__(self) -> str:
        return f"Campaign({self.path}, {len(self.failed)} failed)"


def campaign(
    file: PathLike,
    out: Optional[PathLike] = None,
    *,
    jobs: Optional[int] = None,
    estimate: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
) -> Campaign:
    """Run the campaign ``file`` (docs/campaign.md) in folder ``out``, as ``unsatdem campaign FILE --out OUT
    [--jobs N]`` does (resumable: finished jobs are skipped), and collect campaign.csv, campaign.json and
    report.html; with ``estimate=True`` only calibrate and estimate the cost (``out`` unused)."""
    est, failed = _unsatdem.campaign(
        os.fspath(file), None if out is None else os.fspath(out), jobs, estimate, force, threads
    )
    if est is not None:
        return Campaign(None, [], json.loads(est))
    return Campaign(out, list(failed), None)
