"""python/examples/casadi_tube_mpc.py: the set's constraints in a CasADi NLP give the same first
plan as tubesynth.Mpc, to 1e-4. Skipped, with the reason, when casadi is not installed (CI
installs it)."""

import importlib.util

import numpy as np
import pytest

from conftest import REPO

ca = pytest.importorskip("casadi", reason="casadi is not installed: pip install casadi")


def test_the_casadi_nlp_plans_as_the_runtime_does():
    spec = importlib.util.spec_from_file_location("casadi_tube_mpc", REPO / "python" / "examples" / "casadi_tube_mpc.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    ours, plan, diff = example.main()
    assert diff <= 1e-4
    assert plan.status == "converged"
    assert np.abs(ours).max() > 1e-2, "the obstacle makes the plan steer"
