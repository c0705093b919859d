"""pm_curve: the swcc.csv columns and the JSON fit bitwise equal to `unsatdem pm` on the same input; refusals
name the field."""

import json

import numpy as np
import pytest

import unsatdem
from conftest import DATA, bits, cli, csv_columns

CLUSTER = DATA / "pore" / "cluster22.csv"
BOX = [[0.0, 0.0, 0.0], [104e-6, 88e-6, 92e-6]]
SUCTIONS = [5000.0, 10000.0, 20000.0, 40000.0, 80000.0]


@pytest.mark.parametrize("walls, access", [("open", None), ("solid", ["z+", "x-"])])
def test_bitwise_equal_to_cli(tmp_path, walls, access):
    out = tmp_path / "swcc.csv"
    flags = ["--walls", walls]
    if access:
        flags += ["--access", "faces=" + ",".join(access)]
    cli("pm", "--packing", CLUSTER, "--box", "0,0,0,104um,88um,92um", "--voxel", "1um",
        "--suctions", ",".join(str(s) for s in SUCTIONS), "--out", out, "--fit", *flags)
    c = unsatdem.pm_curve(CLUSTER, BOX, 1e-6, SUCTIONS, access=access, walls=walls, fit=True)
    cols = csv_columns(out)
    for name in ("suction_Pa", "Sr", "interface_area_m2", "interface_area_faces_m2"):
        assert bits(getattr(c, name)) == bits([float(v) for v in cols[name]]), name
    assert c.extrapolated.tolist() == [v == "true" for v in cols["extrapolated"]]
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["fit"] == c.fit
    for key in ("porosity_voxel", "solid_area_m2", "max_pore_radius_m", "grid", "voxel_m"):
        assert summary[key] == c.summary[key], key
    for k, step in enumerate(summary["steps"]):
        assert step["liquid_voxels"] == c.liquid_voxels[k]
        assert step["Sr_voxel"] == c.Sr_voxel[k]


def test_shapes_and_dtypes():
    p = unsatdem.read_packing(CLUSTER)
    c = unsatdem.pm_curve(p, BOX, "2um", ["10kPa", 20000])
    assert len(c) == 2 and c.suction_Pa.tolist() == [1e4, 2e4]
    for name in ("Sr", "interface_area_m2", "radius_m", "Sr_voxel"):
        assert getattr(c, name).shape == (2,) and getattr(c, name).dtype == np.float64
    assert c.extrapolated.dtype == np.bool_ and c.liquid_voxels.dtype == np.int64
    assert c.particle_area.shape == (2, len(p))
    assert c.fit is None
    # r = 2γ/s (m).
    assert np.allclose(c.radius_m, 2 * 0.0728 / c.suction_Pa, rtol=1e-15)
    assert np.all((c.Sr >= 0) & (c.Sr <= 1))


def test_contact_angle_is_the_cli_flag():
    # model.md §4: the same flag of `unsatdem pm`, bitwise; and r = 2γ·cos θ/s.
    c = unsatdem.pm_curve(CLUSTER, BOX, 2e-6, SUCTIONS, contact_angle="40deg")
    assert np.allclose(c.radius_m, 2 * 0.0728 * np.cos(np.radians(40)) / c.suction_Pa, rtol=1e-12)


def test_contact_angle_bitwise_equal_to_cli(tmp_path):
    out = tmp_path / "swcc.csv"
    cli("pm", "--packing", CLUSTER, "--box", "0,0,0,104um,88um,92um", "--voxel", "2um",
        "--suctions", ",".join(str(s) for s in SUCTIONS), "--out", out, "--walls", "open",
        "--contact-angle", "40deg")
    c = unsatdem.pm_curve(CLUSTER, BOX, 2e-6, SUCTIONS, contact_angle="40deg")
    cols = csv_columns(out)
    for name in ("suction_Pa", "Sr", "interface_area_m2"):
        assert bits(getattr(c, name)) == bits([float(v) for v in cols[name]]), name


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(voxel=-1e-6), "voxel"),
        (dict(suctions=[1e4, -5.0]), "suctions"),
        (dict(walls="glass"), "walls"),
        (dict(access=["w+"]), "access"),
        (dict(access="faces"), "access"),
        (dict(box=[[0, 0, 0], [-1, 1, 1]]), "box"),
        (dict(box=None), "box"),
        (dict(surface_tension=-0.07), "surface_tension"),
        (dict(max_memory=1000), "voxel"),
        (dict(contact_angle="85deg"), "contact_angle"),
        (dict(contact_angle=-0.1), "contact_angle"),
        (dict(contact_angle="30 grad"), "contact_angle"),
    ],
)
def test_refused_inputs_name_the_field(kwargs, field):
    args = dict(box=BOX, voxel=1e-6, suctions=SUCTIONS)
    args.update(kwargs)
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.pm_curve(CLUSTER, args.pop("box"), args.pop("voxel"), args.pop("suctions"), **args)
    assert e.value.field == field, str(e.value)
