"""simulate and merge: a campaign's shards from Python merge into the whole run's summary,
and a foreign part is refused with the CLI's message."""

import pathlib

import pytest

import tubesynth

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "examples" / "scenarios" / "campaign_7_1.ron"


def deterministic(summary):
    s = {k: dict(v) for k, v in summary.items() if k not in ("part", "table")}
    del s["run"]["wall_time_s"]
    s["run"].pop("missing_trials")
    for k, v in s.items():
        if k != "run":
            del v["solve_time_ms"]
    return s


def test_shards_merge_into_the_whole_run(tmp_path):
    whole = tubesynth.simulate(SCENARIO, out=tmp_path / "whole", trials=6, controller="robust")
    assert whole["robust"]["trials"] == 6
    parts = []
    for i in range(3):
        part = tubesynth.simulate(
            SCENARIO, shard=f"{i}/3", out=tmp_path / "parts", trials=6, controller="robust"
        )
        assert part["robust"]["trials"] == 2
        parts.append(part["part"])
    merged = tubesynth.merge([tmp_path / "parts"], out=tmp_path / "merged", require_complete=True)
    assert "3 parts, 6 of 6 trials, missing none" in merged["table"]
    assert deterministic(merged) == deterministic(whole)
    assert (tmp_path / "merged" / "trials.csv").read_text().count("\n") == 7
    rate = merged["robust"]["collision_rate"]
    assert rate["trials"] == 6 and 0 < rate["upper_95"] < rate["upper_99"] <= 1
    # the parts of two shards only: the missing one is reported, or refused
    some = tubesynth.merge(parts[:2])
    assert "missing 4..6" in some["table"] and some["robust"]["trials"] == 4
    with pytest.raises(tubesynth.CampaignError, match="missing trials 4..6"):
        tubesynth.merge(parts[:2], require_complete=True)


def test_bad_arguments_are_errors(tmp_path):
    with pytest.raises(tubesynth.CampaignError, match="needs 0 ≤ I < N"):
        tubesynth.simulate(SCENARIO, shard="5/3", out=tmp_path)
    with pytest.raises(tubesynth.InputError):
        tubesynth.simulate(SCENARIO, controller="nobody", out=tmp_path)
    with pytest.raises(tubesynth.CampaignError, match="no part files"):
        tubesynth.merge([tmp_path])
