"""Packings: the CSV read into arrays of the documented shapes, written back and read again bitwise."""

import numpy as np
import pytest

import unsatdem
from conftest import DATA, bits, csv_columns


def test_read_shapes_dtypes_and_values(packing400):
    p = unsatdem.read_packing(packing400)
    assert len(p) == 404
    assert p.centres.shape == (404, 3) and p.centres.dtype == np.float64
    assert p.radii.shape == (404,) and p.radii.dtype == np.float64
    assert p.box is None
    cols = csv_columns(packing400)
    # Python's float() is correctly rounded, so the library's reader must give the same doubles.
    assert bits(p.centres[:, 0]) == bits([float(v) for v in cols["x"]])
    assert bits(p.radii) == bits([float(v) for v in cols["radius"]])


def test_box_line_is_read(tmp_path):
    p = unsatdem.read_packing(DATA / "analysis" / "packing10k.csv")
    assert len(p) == 10000 and p.centres.shape == (10000, 3) and p.box is None
    f = tmp_path / "boxed.csv"
    f.write_text("# box 0,0,0,1e-4,2e-4,3.5e-4\nx,y,z,radius\n5e-5,5e-5,5e-5,1e-5\n")
    q = unsatdem.read_packing(f)
    assert q.box is not None and q.box.shape == (2, 3) and q.box.dtype == np.float64
    assert q.box.tolist() == [[0.0, 0.0, 0.0], [1e-4, 2e-4, 3.5e-4]]


def test_round_trip_bitwise(tmp_path):
    rng = np.random.default_rng(7)
    c = rng.uniform(0, 1e-3, size=(50, 3)) / 3.0
    r = rng.uniform(1e-5, 2e-5, size=50) / 7.0
    # Spread the centres so that no sphere lies inside another.
    c[:, 0] = np.arange(50) * 1e-4 + 1.0 / 3.0
    box = np.array([[-1.0, -1.0, -1.0], [10.0, 1.0 / 3.0, 2.0]])
    p = unsatdem.Packing(c, r, box)
    f = tmp_path / "p.csv"
    p.write(f)
    q = unsatdem.read_packing(f)
    assert bits(q.centres) == bits(c) and bits(q.radii) == bits(r) and bits(q.box) == bits(box)
    q.write(tmp_path / "q.csv")
    assert (tmp_path / "q.csv").read_bytes() == f.read_bytes()


def test_refused_arrays_name_the_field():
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Packing(np.zeros((3, 2)), np.ones(3))
    assert e.value.field == "centres" and "shape" in str(e.value)
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Packing(np.zeros((3, 3)), np.ones(2))
    assert e.value.field == "radii"
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Packing(np.zeros((2, 3)), [1.0, -1.0])
    assert e.value.field == "radii" and "-1.0" in str(e.value)
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Packing(np.zeros((1, 3)), [1.0], box=[[0, 0, 0], [1, -1, 1]])
    assert e.value.field == "box"
    assert issubclass(unsatdem.InputError, ValueError)


def test_refused_file_names_the_line(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("x,y,z,radius\n0,0,0,1e-5\n0,0,0,abc\n")
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.read_packing(f)
    assert e.value.field == "packing" and "line 3" in str(e.value)
