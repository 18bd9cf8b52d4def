"""tubesynth.tune: the report of `tubesynth tune --report`, as a dict."""

import pytest

import tubesynth
from conftest import REPO

VEHICLE = REPO / "examples" / "vehicles" / "gao2014.ron"


def test_a_short_tuning_run_reports_before_and_after():
    r = tubesynth.tune(str(VEHICLE), budget=40, seed=3)
    assert r["vehicle"] == "gao2014" and r["evaluations"] <= 40 and r["seed"] == 3
    assert r["after"]["margin"] >= r["before"]["margin"]
    assert r["certified"] is True
    tuned = r["tuned_vehicle"]
    assert "gao2014_tuned" in tuned
    # the tuned file is a vehicle file: it synthesises
    assert tubesynth.synth(tuned).y_z > 0


def test_bad_tuning_settings_raise():
    with pytest.raises(tubesynth.TuneError) as info:
        tubesynth.tune(str(VEHICLE), budget=2)
    assert "budget" in str(info.value) and str(info.value).startswith(str(VEHICLE))
    with pytest.raises(tubesynth.InputError):
        tubesynth.tune(str(VEHICLE), optimiser="gradient")
    with pytest.raises(tubesynth.InputError):
        tubesynth.tune(str(VEHICLE), time_limit=-1.0)
