"""capillary_forces: the arrays of the documented shapes and dtypes, bitwise equal to `unsatdem capillary`
on the same input; refused inputs raise InputError naming the field; the GIL is released."""

import threading
import time

import numpy as np
import pytest

import unsatdem
from conftest import DATA, bits, cli, csv_columns

VEC = {"force": "F", "pressure_force": "Fp", "tension_force": "Ft", "torque": "T"}


def compare_with_cli(tmp_path, packing, suction, flags, **kwargs):
    out, br = tmp_path / "forces.csv", tmp_path / "bridges.csv"
    cli("capillary", "--packing", packing, "--suction", suction, "--out", out, "--bridges", br, *flags)
    res = unsatdem.capillary_forces(packing, suction, **kwargs)
    cols = csv_columns(out)
    for name, prefix in VEC.items():
        for k, axis in enumerate("xyz"):
            want = [float(v) for v in cols[prefix + axis]]
            assert bits(getattr(res, name)[:, k]) == bits(want), (name, axis)
    for name in ("area", "line_length"):
        assert bits(getattr(res, name)) == bits([float(v) for v in cols[name]]), name
    for name in ("n_caps", "n_inside", "n_line"):
        assert getattr(res, name).tolist() == [int(v) for v in cols[name]], name
    b = csv_columns(br)
    assert res.bridges["i"].tolist() == [int(v) for v in b["i"]]
    assert res.bridges["j"].tolist() == [int(v) for v in b["j"]]
    assert res.bridges["model"].tolist() == b["model"]
    assert res.bridges["isolated"].tolist() == [v == "true" for v in b["isolated"]]
    for name in ("gap", "theta_i", "theta_j", "r1", "r2"):
        assert bits(res.bridges[name]) == bits([float(v) for v in b[name]]), name
    return res


def test_bitwise_equal_to_cli_lattice(tmp_path, packing400):
    res = compare_with_cli(tmp_path, packing400, "50kPa", ["--lattice", "1001"], lattice=1001)
    assert len(res.bridges["i"]) > 100
    assert np.count_nonzero(res.n_caps) > 300


def test_bitwise_equal_to_cli_other_options(tmp_path, packing400):
    compare_with_cli(
        tmp_path, packing400, "20000", ["--gamma", "72.8 mN/m", "--no-toroidal-root", "hemisphere",
                                        "--line-cap", "nearest", "--torque", "lattice", "--lattice", "501"],
        surface_tension="72.8 mN/m", no_toroidal_root="hemisphere", line_cap="nearest", torque="lattice",
        lattice=501,
    )


def test_bitwise_equal_to_cli_exact(tmp_path, packing400):
    compare_with_cli(tmp_path, packing400, "50kPa", ["--integration", "exact"], integration="exact")


def test_shapes_dtypes_units(packing400):
    p = unsatdem.read_packing(packing400)
    res = unsatdem.capillary_forces(p, 5e4, lattice=1001)
    n = len(p)
    for name in VEC:
        a = getattr(res, name)
        assert a.shape == (n, 3) and a.dtype == np.float64, name
    for name in ("area", "line_length"):
        assert getattr(res, name).shape == (n,) and getattr(res, name).dtype == np.float64
    for name in ("n_caps", "n_inside", "n_line"):
        assert getattr(res, name).dtype == np.int64
    assert res.fully_wetted.dtype == np.bool_
    m = len(res.bridges["i"])
    assert all(len(v) == m for v in res.bridges.values())
    # SI units: a wetted area is a fraction of 4πR² (m²), a force of order 2πγR (N) for R ~ 10 µm.
    wet = res.n_caps > 0
    assert np.all(res.area[wet] <= 4 * np.pi * p.radii[wet] ** 2 * (1 + 1e-12))
    assert 1e-8 < np.median(np.linalg.norm(res.force[wet], axis=1)) < 1e-4
    # The same suction with a unit, and the same on one thread.
    same = unsatdem.capillary_forces(p, "50 kPa", lattice=1001, threads=1)
    assert bits(same.force) == bits(res.force)
    assert res.table()["Fx"] is not None and len(res.table()) == 18


def test_dry_at_zero_suction(packing400):
    res = unsatdem.capillary_forces(packing400, 0.0, lattice=1001)
    assert len(res.bridges["i"]) == 0 and not res.force.any()


@pytest.mark.parametrize(
    "kwargs, field, text",
    [
        (dict(suction=-1.0), "suction", "-1"),
        (dict(suction="5 parsecs"), "suction", "parsecs"),
        (dict(lattice=100), "lattice", "100"),
        (dict(surface_tension=0.0), "surface_tension", "0"),
        (dict(integration="simpson"), "integration", "simpson"),
        (dict(line_cap="last"), "line_cap", "last"),
        (dict(contact_angle="85deg"), "contact_angle", "deg"),
        (dict(pendular="cylinder"), "pendular", "cylinder"),
        (dict(threads=0), "threads", "0"),
    ],
)
def test_refused_inputs_name_the_field(packing400, kwargs, field, text):
    kwargs = dict(kwargs)
    suction = kwargs.pop("suction", 5e4)
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.capillary_forces(packing400, suction, **kwargs)
    assert e.value.field == field
    assert field in str(e.value) and text in str(e.value)


def test_cli_refuses_the_same(tmp_path, packing400):
    p = cli("capillary", "--packing", packing400, "--suction", "5e4", "--lattice", "100",
            "--out", tmp_path / "f.csv", check=False)
    assert p.returncode == 2
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.capillary_forces(packing400, 5e4, lattice=100)
    # The library's message, word for word.
    assert str(e.value) in p.stderr


def test_nested_spheres_refused():
    p = unsatdem.Packing([[0, 0, 0], [1e-6, 0, 0]], [1e-5, 2e-6])
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.capillary_forces(p, 5e4)
    assert e.value.field == "packing" and "inside" in str(e.value)


def test_gil_released():
    p = unsatdem.read_packing(DATA / "capillary" / "packing2k.csv")
    ticks = []
    done = threading.Event()

    def counter():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    time.sleep(0.05)
    # Calls until 0.3 s have been spent inside them, whatever the machine's speed.
    calls = []
    while sum(e - s for s, e in calls) < 0.3:
        start = time.perf_counter()
        unsatdem.capillary_forces(p, 5e4, lattice=4001, threads=1)
        calls.append((start, time.perf_counter()))
    done.set()
    t.join()
    inside = sum(e - s for s, e in calls)
    during = [x for x in ticks if any(s < x < e for s, e in calls)]
    # With the GIL held the counter could tick only in the calls' few Python statements; released, it ticks
    # about once a millisecond while Rust computes.
    assert len(during) >= 30, (len(during), inside, len(calls))
