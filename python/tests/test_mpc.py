"""tubesynth.Mpc against the Rust API's plans (fixtures/mpc_*.plans.jsonl, written by
tools/python_fixtures.sh through examples/mpc_timing; runtime/tests/python_fixtures.rs keeps
them current)."""

import json

import numpy as np
import pytest

import tubesynth
from conftest import FIXTURES, REPO


def cases(mode):
    spec = json.loads((FIXTURES / f"mpc_{mode}.json").read_text())
    plans = [json.loads(line) for line in (FIXTURES / f"mpc_{mode}.plans.jsonl").read_text().splitlines()]
    assert len(plans) == len(spec["cases"])
    return [(spec, c, p) for c, p in zip(spec["cases"], plans)]


ALL = cases("rti") + cases("converged")


@pytest.mark.parametrize("spec,case,rust", ALL, ids=[c["name"] for _, c, _ in ALL])
def test_a_step_equals_the_rust_apis_plan(spec, case, rust):
    ts = tubesynth.load_set(str(REPO / spec["set"]))
    mpc = tubesynth.Mpc(ts, "table1", hp=spec["hp"], hc=spec["hc"], hi=spec["hi"], mode=spec["mode"])
    plan = mpc.step(case["xi0"], case["u_prev"], obstacles=case["obstacles"], preview=case["preview"] or None)
    assert plan.inputs.shape == (spec["hp"], 3) and plan.states.shape == (spec["hp"] + 1, 6)
    np.testing.assert_allclose(plan.inputs, np.array(rust["inputs"]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(plan.states, np.array(rust["states"]), rtol=0, atol=1e-9)
    assert plan.slack == pytest.approx(rust["slack"], abs=1e-9)
    assert plan.cost == pytest.approx(rust["cost"], rel=1e-9)
    assert plan.status == {"RealTimeIteration": "rti", "Converged": "converged"}[rust["status"]]
    assert plan.solve_time > 0 and plan.reason is None
    assert np.abs(plan.inputs).max() > 1e-3, "a plan that does something"


def test_steps_run_on_and_settings_apply(tubeset):
    mpc = tubesynth.Mpc(tubeset, preset="table2")
    assert mpc.hp == 12
    xi = np.array([0, tubeset.v_nominal, 0, 0, 0.3, 0.0])
    u_prev = np.zeros(3)
    for _ in range(5):
        plan = mpc.step(xi, u_prev)
        xi, u_prev = plan.states[1], plan.inputs[0]
    assert abs(xi[4]) < 0.3
    mpc.set_reference([0, tubeset.v_nominal + 1.0, 0, 0, 0, 0])
    faster = mpc.step(xi, u_prev)
    assert faster.inputs[0, 0] > plan.inputs[0, 0], "a higher reference speed pushes harder"
    mpc.reset()
    assert mpc.step(xi, u_prev).status == "rti"
    clarabel = tubesynth.Mpc(tubeset, qp_solver="clarabel", warm_start="cold", **{"lambda": 1e4})
    das = tubesynth.Mpc(tubeset)
    a = clarabel.step(xi, u_prev, obstacles=[(20.0, 0.0, 4.0, 1.5)])
    b = das.step(xi, u_prev, obstacles=[(20.0, 0.0, 4.0, 1.5)])
    np.testing.assert_allclose(a.inputs, b.inputs, atol=1e-5)
