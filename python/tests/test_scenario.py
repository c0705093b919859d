"""Scenario: from a file, TOML or a dict; check() is byte for byte `unsatdem check`; refusals name the field."""

import pytest

import unsatdem
from conftest import ROOT, cli

FILES = [ROOT / "scenarios" / "demo" / "prepare.toml", ROOT / "scenarios" / "triaxial-small.toml"]


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_check_equals_cli(path):
    s = unsatdem.Scenario.from_file(path)
    assert s.check() == cli("check", path).stdout


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_dict_round_trip(path):
    s = unsatdem.Scenario.from_file(path)
    d = s.to_dict()
    assert isinstance(d["stages"], list) and "material" in d and "capillary" in d
    again = unsatdem.Scenario.from_dict(d)
    assert again.check() == s.check()
    assert again.to_dict() == d


def test_from_dict_with_units_and_defaults():
    s = unsatdem.Scenario.from_dict(
        {"name": "d", "sample": {"n": 300}, "stages": [{"type": "prepare", "pressure": "10 kPa"}]}
    )
    d = s.to_dict()
    assert d["sample"]["n"] == 300
    assert d["stages"][0]["pressure"] == 10000.0
    # Every default is written out.
    assert d["capillary"]["lattice"] == 4001


@pytest.mark.parametrize(
    "d, field",
    [
        ({"sample": {"n": "many"}}, "sample.n"),
        ({"capillary": {"lattice": 100}}, "capillary.lattice"),
        ({"capillary": {"contact_angle": "95deg"}}, "capillary.contact_angle"),
        ({"stages": [{"type": "prepare", "pressure": "-5 kPa"}]}, "stages[0].pressure"),
    ],
)
def test_refused_fields(d, field):
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Scenario.from_dict(d)
    assert e.value.field == field, str(e.value)
    assert field in str(e.value)


def test_refusal_text_is_the_cli_s(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[capillary]\nlattice = 100\n')
    p = cli("check", f, check=False)
    assert p.returncode == 2
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.Scenario.from_file(f)
    assert str(e.value) in p.stderr
