"""Type stubs of unsatdem (SI units everywhere; arrays are numpy float64 unless noted)."""

import os
from pathlib import Path
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
Bool = npt.NDArray[np.bool_]

__version__: str

class InputError(ValueError):
    """A refused input; the message names the field, the value and the reason."""

    field: Optional[str]

class Packing:
    centres: F64  # (N, 3) m
    radii: F64  # (N,) m
    box: Optional[F64]  # (2, 3) m: lower and upper corner, or None
    def __init__(self, centres: Any, radii: Any, box: Any = ...) -> None: ...
    def __len__(self) -> int: ...
    def write(self, path: PathLike, comment: str = ...) -> None: ...

def read_packing(path: PathLike) -> Packing: ...

class CapillaryForces:
    force: F64  # (N, 3) N
    pressure_force: F64  # (N, 3) N
    tension_force: F64  # (N, 3) N
    torque: F64  # (N, 3) N·m
    area: F64  # (N,) m²
    line_length: F64  # (N,) m
    n_caps: I64  # (N,)
    n_inside: I64  # (N,)
    n_line: I64  # (N,)
    fully_wetted: Bool  # (N,)
    bridges: Dict[str, np.ndarray]  # i, j (int64), gap (m), isolated (bool), model (str), theta_i, theta_j (rad), r1, r2 (m)
    suction: Union[float, str]
    options: Dict[str, Any]
    seconds: float  # s, the library's model setup and update
    def __len__(self) -> int: ...
    def table(self) -> Dict[str, np.ndarray]: ...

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
) -> CapillaryForces: ...

class PmCurve:
    COLUMNS: tuple
    suction_Pa: F64  # (S,) Pa
    Sr: F64  # (S,)
    interface_area_m2: F64  # (S,) m²
    interface_area_faces_m2: F64  # (S,) m²
    seconds: F64  # (S,) s
    extrapolated: Bool  # (S,)
    radius_m: F64  # (S,) m
    Sr_voxel: F64  # (S,)
    liquid_voxels: I64  # (S,)
    particle_area: F64  # (S, N) m²
    fit: Optional[Dict[str, float]]
    fit_error: Optional[str]
    summary: Dict[str, Any]
    def __len__(self) -> int: ...
    def table(self) -> Dict[str, np.ndarray]: ...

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
) -> PmCurve: ...

class Scenario:
    text: str
    origin: str
    base: Path
    def __init__(self, text: str, origin: str = ..., base: Optional[PathLike] = ...) -> None: ...
    @classmethod
    def from_file(cls, path: PathLike) -> Scenario: ...
    @classmethod
    def from_toml(cls, text: str, base: Optional[PathLike] = ...) -> Scenario: ...
    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base: Optional[PathLike] = ...) -> Scenario: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def check(self) -> str: ...

def run(
    scenario: Union[Scenario, Mapping[str, Any], PathLike],
    out: PathLike,
    *,
    threads: Optional[int] = None,
    progress: bool = True,
    force: bool = False,
) -> RunDir: ...
def resume(out: PathLike, *, threads: Optional[int] = None, progress: bool = True) -> RunDir: ...
def read_table(path: PathLike) -> Dict[str, np.ndarray]: ...

class Snapshot:
    path: Path
    label: str
    @property
    def analysis(self) -> Dict[str, Any]: ...
    @property
    def contacts(self) -> Dict[str, np.ndarray]: ...
    @property
    def wall_contacts(self) -> Dict[str, np.ndarray]: ...
    @property
    def bridges(self) -> Dict[str, np.ndarray]: ...

class RunDir:
    path: Path
    def __init__(self, path: PathLike) -> None: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def finished(self) -> bool: ...
    @property
    def series(self) -> Dict[str, np.ndarray]: ...
    @property
    def desaturation(self) -> Dict[str, np.ndarray]: ...
    def series_frame(self) -> Any: ...
    def desaturation_frame(self) -> Any: ...
    @property
    def packing(self) -> Packing: ...
    @property
    def snapshots(self) -> Mapping[str, Snapshot]: ...
    def report(self) -> Path: ...

class Campaign:
    path: Optional[Path]
    failed: list
    estimate: Optional[Dict[str, Any]]
    @property
    def table(self) -> Dict[str, np.ndarray]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    def job(self, name: str) -> RunDir: ...
    def report(self) -> Path: ...

def campaign(
    file: PathLike,
    out: Optional[PathLike] = None,
    *,
    jobs: Optional[int] = None,
    estimate: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
) -> Campaign: ...
