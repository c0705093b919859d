"""campaign: the estimate of a campaign file, refusals of bad campaign files."""

import pytest

import unsatdem
from conftest import DATA

TINY = DATA / "campaign" / "tiny.toml"


def test_estimate():
    c = unsatdem.campaign(TINY, estimate=True, threads=1)
    e = c.estimate
    assert [j["name"] for j in e["jobs"]]
    assert len(e["jobs"]) == 4  # 1 preparation, 1 consolidation, 2 triaxial tests
    assert e["particle_steps"] > 0 and e["projected_seconds"] > 0
    assert c.table == {}


def test_refused_campaign(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('name = "bad"\n[matrix]\nsuction = ["-5 kPa"]\n')
    with pytest.raises(unsatdem.InputError):
        unsatdem.campaign(f, tmp_path / "out")
    with pytest.raises(unsatdem.InputError) as e:
        unsatdem.campaign(TINY, tmp_path / "out", jobs=0)
    assert e.value.field == "jobs"
