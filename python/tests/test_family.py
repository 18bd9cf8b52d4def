"""tubesynth.family, load_family and Scheduler: a two-member family (v̄ 12.5 and 15 m/s, μ 0.5)
built at test time, as `tubesynth family` builds it, loaded through the runtime's check, and
scheduled in a closed loop whose monitor holds."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import tubesynth
from conftest import REPO

VEHICLE = REPO / "examples" / "vehicles" / "gao2014.ron"
FILES = [
    "gao2014.family.json",
    "gao2014.family.ron",
    "gao2014.family.svg",
    "members/gao2014_v12p5_mu0p5.tube.json",
    "members/gao2014_v12p5_mu0p5.tube.ron",
    "members/gao2014_v15_mu0p5.tube.json",
    "members/gao2014_v15_mu0p5.tube.ron",
]


def files(d):
    return sorted(str(p.relative_to(d)) for p in pathlib.Path(d).rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def family_path(tmp_path_factory):
    out = tmp_path_factory.mktemp("family")
    return tubesynth.family(str(VEHICLE), speeds=[12.5, 15.0], mu=[0.5], out_dir=out)


@pytest.fixture(scope="module")
def fam(family_path):
    return tubesynth.load_family(family_path)


def state(vx, e_y=0.0):
    return np.array([0.0, vx, 0.0, 0.0, e_y, 0.0])


def test_family_writes_the_clis_files(family_path, tmp_path):
    assert isinstance(family_path, pathlib.Path) and family_path.name == "gao2014.family.ron"
    assert files(family_path.parent) == FILES
    # "LO:HI:STEP", as the CLI reads it, and a comma list of μ give the same files
    again = tubesynth.family(VEHICLE.read_text(), speeds="12.5:15:2.5", mu="0.5", out_dir=tmp_path)
    for f in FILES:
        assert (again.parent / f).read_bytes() == (family_path.parent / f).read_bytes(), f
    raw = json.loads(family_path.with_suffix(".json").read_text())
    assert raw["grid"] == {"speeds": [12.5, 15.0], "mu": [0.5]}
    assert [m["vx_range"] for m in raw["members"]] == [[10.75, 14.25], [13.25, 16.75]]


def cli():
    exe = os.environ.get("TUBESYNTH_BIN") or shutil.which("tubesynth")
    for candidate in [exe, REPO / "target" / "release" / "tubesynth"]:
        if candidate and pathlib.Path(candidate).is_file():
            return str(candidate)
    return None


@pytest.mark.skipif(cli() is None, reason="no tubesynth binary (cargo build --release, or TUBESYNTH_BIN)")
def test_family_equals_the_cli_byte_for_byte(family_path, tmp_path):
    out = tmp_path / "cli"
    cmd = [cli(), "family", str(VEHICLE), "--speeds", "12.5:15:2.5", "--mu", "0.5", "-o", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    assert files(out) == FILES
    for f in FILES:
        assert (out / f).read_bytes() == (family_path.parent / f).read_bytes(), f


def test_the_family_loads_with_its_members_checked(fam, family_path):
    assert len(fam) == 2 and fam.vehicle == "gao2014"
    assert fam.cells == [(12.5, 0.5), (15.0, 0.5)]
    assert fam.speeds == [12.5, 15.0] and fam.mu == [0.5] and fam.failed == []
    assert fam.vx_ranges == [(10.75, 14.25), (13.25, 16.75)]
    assert fam.raw["format"] == "tubesynth-family"
    members = fam.members
    assert all(isinstance(m, tubesynth.TubeSet) for m in members)
    assert [m.v_nominal for m in members] == [12.5, 15.0]
    assert fam.members[0] is members[0], "the same objects each time"
    # a member equals its set file loaded alone
    alone = tubesynth.load_set(family_path.parent / "members" / "gao2014_v15_mu0p5.tube.json")
    np.testing.assert_array_equal(members[1].k, alone.k)
    assert members[1].y_z == alone.y_z


def test_selection_follows_the_rule(fam):
    assert fam.select(state(12.5), 0.5) == 0
    assert fam.select(state(15.0), 0.5) == 1
    # 13.8 m/s: member 1 is nearer, but not by the hysteresis, so member 0 is kept
    assert fam.select(state(13.8), 0.5) == 1
    assert fam.select(state(13.8), 0.5, current=0) == 0
    assert fam.select(state(14.0), 0.5, current=0) == 1
    # μ̂ below every member's μ: nothing applies; nearest still names a member to plan with
    assert fam.select(state(12.5), 0.3) is None
    assert fam.mu_for(0.3) is None and fam.mu_for(0.9) == 0.5
    assert fam.nearest(state(14.9), 0.3) == 1
    for call, message in [
        (lambda: fam.select([0.0] * 5, 0.5), "xi must have 6 entries, has 5"),
        (lambda: fam.select(state(12.5), float("nan")), "mu_hat is NaN (must be finite)"),
        (lambda: fam.select(state(12.5), 0.5, current=2), "current is 2, the family has 2 members"),
        (lambda: fam.nearest(state(np.nan), 0.5), "xi[1] is NaN (must be finite)"),
    ]:
        with pytest.raises(tubesynth.InputError) as e:
            call()
        assert str(e.value) == message


def test_bad_grids_are_refused(tmp_path):
    for kwargs, cls, message in [
        (dict(speeds=[12.5, 13.0, 15.0], mu=[0.5]), tubesynth.InputError, "are not evenly spaced"),
        (dict(speeds="12.5:15", mu=[0.5]), tubesynth.InputError, "expected LO:HI:STEP with three numbers"),
        (dict(speeds=[12.5], mu=[0.5]), tubesynth.InputError, "a single speed needs step="),
        (dict(speeds=[12.5, 15.0], mu=[0.5], step=1.0), tubesynth.InputError, "step is 1, the speeds are spaced by 2.5"),
        (dict(speeds=[12.5, 15.0], mu=[2.0]), tubesynth.InputError, "every μ must lie in (0, 1.5]"),
        (dict(speeds=[12.5, 15.0], mu=[0.5], overlap=-1.0), tubesynth.InputError, "--overlap must be a non-negative"),
    ]:
        with pytest.raises(cls) as e:
            tubesynth.family(str(VEHICLE), out_dir=tmp_path / "bad", **kwargs)
        assert message in str(e.value) and "\n" not in str(e.value)
    assert not (tmp_path / "bad").exists(), "nothing written for a bad grid"


def test_a_family_without_a_certified_member_raises_and_lists_why(tmp_path):
    # at 10 m/s with Δ = 1.75 m/s no μ certifies (docs/families.md)
    with pytest.raises(tubesynth.SynthesisError, match="no member of the 1 cells certified"):
        tubesynth.family(str(VEHICLE), speeds=[10.0], step=2.5, mu=[0.5], out_dir=tmp_path)
    raw = json.loads((tmp_path / "gao2014.family.json").read_text())
    assert raw["members"][0]["status"] == "failed" and raw["members"][0]["reason"]
    with pytest.raises(tubesynth.SchemaError, match="no member is certified"):
        tubesynth.load_family(tmp_path / "gao2014.family.ron")


def test_a_tampered_member_is_refused_by_name(family_path, tmp_path):
    shutil.copytree(family_path.parent, tmp_path / "f")
    member = tmp_path / "f" / "members" / "gao2014_v15_mu0p5.tube.json"
    t = json.loads(member.read_text())
    t["tube"]["y_z"] *= 0.5
    member.write_text(json.dumps(t))
    with pytest.raises(tubesynth.SchemaError) as e:
        tubesynth.load_family(tmp_path / "f" / "gao2014.family.json")
    message = str(e.value)
    assert "members[1] (members/gao2014_v15_mu0p5.tube.json)" in message and "y_z" in message
    assert "\n" not in message


def closed_loop(sched, fam, xi, steps, mu_hat=0.5, seed=0):
    """Scheduled steps on each member's model plus w inside half of W; returns (schedule,
    verdict, measured ξ) per step and the last ξ."""
    rng = np.random.default_rng(seed)
    xi_bar, u_prev, out = xi.copy(), np.zeros(3), []
    for _ in range(steps):
        sp = sched.step(xi, xi_bar, mu_hat, u_prev)
        ts = fam.members[sp.to]
        u_bar = sp.plan.inputs[0]
        u, clipped = ts.ancillary(u_bar, xi, sp.xi_bar)
        assert not any(clipped)
        xi_next = ts.step_model(xi, u) + ts.w_generators @ rng.uniform(-0.5, 0.5, 6)
        v = sched.observe(xi, u, xi_next, sp.xi_bar, u_bar, slack=sp.plan.slack)
        out.append((sp, v, xi))
        xi, xi_bar, u_prev = xi_next, sp.plan.states[1], u_bar
    return out, xi


def test_a_scheduled_loop_switches_in_and_stays_guaranteed(fam):
    sched = tubesynth.Scheduler(fam, preset="table1", hp=16, hc=16)
    assert sched.current is None and sched.switches == 0 and sched.family is fam
    xi0 = state(12.5, e_y=0.1)
    run, _ = closed_loop(sched, fam, xi0, 12)
    first, v0, _ = run[0]
    # the first step is a switch into member 0: ξ̄ re-anchored to ξ, and the monitor with it
    assert (first.kind, first.from_, first.to) == ("switched", None, 0)
    np.testing.assert_array_equal(first.xi_bar, xi0)
    assert isinstance(first.plan, tubesynth.Plan) and first.plan.inputs.shape == (16, 3)
    assert v0.step == 0 and v0.guaranteed and v0.in_z
    assert [(sp.kind, sp.from_, sp.to) for sp, _, _ in run[1:]] == [("kept", 0, 0)] * 11
    assert all(v.guaranteed and v.in_z and not any(v.failed.values()) for _, v, _ in run)
    assert sched.current == 0 and sched.switches == 0 and sched.status.guaranteed
    s = sched.monitor_stats()
    assert (s["steps"], s["guaranteed_steps"], s["guaranteed_in_z"], s["reanchors"], s["soundness_failures"]) == (12, 12, 12, 1, 0)


def test_a_speed_change_switches_members(fam):
    sched = tubesynth.Scheduler(fam, hp=16, hc=16)
    sched.set_reference([0.0, 15.0, 0.0, 0.0, 0.0, 0.0])
    run, xi = closed_loop(sched, fam, state(12.5), 60)
    changes = [(sp.kind, sp.from_, sp.to) for sp, _, _ in run if sp.kind != "kept"]
    assert changes == [("switched", None, 0), ("switched", 0, 1)]
    sp, v, xi_k = next(r for r in run if r[0].from_ == 0 and r[0].to == 1)
    np.testing.assert_array_equal(sp.xi_bar, xi_k)
    assert v.guaranteed and v.in_z, "the switch re-anchored member 1's monitor"
    assert all(v.guaranteed for _, v, _ in run)
    assert sched.switches == 1 and sched.current == 1 and xi[1] > 14.0
    assert sched.monitor_stats()["reanchors"] == 2


def test_no_member_voids_the_monitor_and_a_fallback_plans(fam):
    sched = tubesynth.Scheduler(fam, hp=16, hc=16)
    run, xi = closed_loop(sched, fam, state(12.5), 3)
    sp = sched.step(xi, run[-1][0].plan.states[1], 0.3, np.zeros(3))
    assert (sp.kind, sp.from_, sp.to, sp.plan) == ("no_member", 0, None, None)
    assert sched.current is None
    j, plan = sched.plan_without_member(xi, 0.3, np.zeros(3))
    assert j == 0 and isinstance(plan, tubesynth.Plan)
    ts = fam.members[j]
    u, _ = ts.ancillary(plan.inputs[0], xi, xi)
    v = sched.observe(xi, u, ts.step_model(xi, u), xi, plan.inputs[0], reanchored=True)
    assert not v.guaranteed and (v.status.reason, v.status.text) == ("no_member", "no family member applies")
    assert sched.status == v.status
    # the rule applies again: entered by a switch
    sp = sched.step(xi, xi, 0.5, np.zeros(3))
    assert (sp.kind, sp.from_, sp.to) == ("switched", None, 0)


def test_scheduler_settings_and_input_are_checked(fam):
    with pytest.raises(tubesynth.MpcError, match='unknown MPC setting "horizon"'):
        tubesynth.Scheduler(fam, horizon=3)
    with pytest.raises(tubesynth.MpcError, match="preset must be"):
        tubesynth.Scheduler(fam, preset="table3")
    sched = tubesynth.Scheduler(fam, hp=8, hc=8)
    for call, message in [
        (lambda: sched.step(state(np.nan), state(12.5), 0.5, np.zeros(3)), "xi[1] is NaN (must be finite)"),
        (lambda: sched.step(state(12.5), state(12.5)[:4], 0.5, np.zeros(3)), "xi_bar must have 6 entries, has 4"),
        (lambda: sched.step(state(12.5), state(12.5), float("inf"), np.zeros(3)), "mu_hat is inf (must be finite)"),
        (lambda: sched.step(state(12.5), state(12.5), 0.5, np.zeros(3), obstacles=[(1.0, 2.0)]), "obstacles[0] (s_o, y_o, a_o, b_o) must have 4 entries, has 2"),
        (lambda: sched.set_reference([0.0] * 5), "reference must have 6 entries, has 5"),
    ]:
        with pytest.raises(tubesynth.MpcError) as e:
            call()
        assert str(e.value) == message
    with pytest.raises(tubesynth.MonitorError, match="^window must be an integer ≥ 1"):
        sched.set_monitor_settings(window=0)
    with pytest.raises(tubesynth.MonitorError, match=r"^xi\[0\] is NaN"):
        sched.observe([np.nan] * 6, np.zeros(3), state(12.5), state(12.5), np.zeros(3))
    sched.set_monitor_settings(window=10, restart_on_containment=True)
    assert sched.monitor_stats()["steps"] == 0
