"""Bad input raises the module's exception type with the CLI's one-line message."""

import numpy as np
import pytest

import tubesynth
from conftest import REPO


def one_line(info):
    message = str(info.value)
    assert message and "\n" not in message
    assert isinstance(info.value, tubesynth.Error)
    return message


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(tubesynth.SchemaError) as info:
        tubesynth.load_set(str(tmp_path / "none.tube.json"))
    assert "none.tube.json: cannot read" in one_line(info)
    junk = tmp_path / "junk.tube.json"
    junk.write_text("{ not json")
    with pytest.raises(tubesynth.SchemaError) as info:
        tubesynth.load_set(str(junk))
    assert "malformed JSON" in one_line(info)
    assert not isinstance(info.value, tubesynth.CertificateError)
    with pytest.raises(tubesynth.SchemaError) as info:
        tubesynth.verify(str(tmp_path / "none.tube.ron"))
    one_line(info)


def test_bad_vehicles_and_modes():
    with pytest.raises(tubesynth.SchemaError) as info:
        tubesynth.synth("(name: \"x\")")
    assert info.value.args[0].startswith("vehicle RON string:")
    one_line(info)
    with pytest.raises(tubesynth.InputError) as info:
        tubesynth.synth(None, mode="exact")
    assert "componentwise" in one_line(info)
    with pytest.raises(tubesynth.SchemaError):
        tubesynth.synth("no/such/vehicle.ron")
    vehicle = (REPO / "examples" / "vehicles" / "gao2014.ron").read_text()
    negative = vehicle.replace("mass: 2050.0", "mass: -2050.0", 1)
    assert negative != vehicle
    with pytest.raises(tubesynth.SchemaError) as info:
        tubesynth.synth(negative)
    assert "mass" in one_line(info)


def test_bad_mpc_settings_and_steps(tubeset):
    for kwargs, words in [
        ({"hp": 0}, "horizons"),
        ({"hc": 40}, "Hc"),
        ({"preset": "table3"}, "preset"),
        ({"mode": "fast"}, "mode"),
        ({"q": [1, 2, 3]}, "q must have 6"),
        ({"r": [1, float("nan"), 1]}, "r[1]"),
        ({"horizon": 3}, "unknown MPC setting"),
        ({"lambda": -1.0}, "λ"),
    ]:
        with pytest.raises(tubesynth.MpcError) as info:
            tubesynth.Mpc(tubeset, **kwargs)
        assert words in one_line(info), kwargs
    mpc = tubesynth.Mpc(tubeset)
    xi = [0, tubeset.v_nominal, 0, 0, 0, 0]
    for args, words in [
        ((xi[:5], [0, 0, 0]), "xi0 must have 6"),
        (([0, np.nan, 0, 0, 0, 0], [0, 0, 0]), "xi0[1]"),
        ((xi, [0, 0, 0, 0]), "u_prev must have 3"),
    ]:
        with pytest.raises(tubesynth.MpcError) as info:
            mpc.step(*args)
        assert words in one_line(info)
    with pytest.raises(tubesynth.MpcError) as info:
        mpc.step(xi, [0, 0, 0], obstacles=[(20, 0, 4)])
    assert "obstacles[0]" in one_line(info)
    with pytest.raises(tubesynth.MpcError) as info:
        mpc.step(xi, [0, 0, 0], obstacles=[(20, 0, -4, 1.5)])
    one_line(info)
    with pytest.raises(tubesynth.MpcError):
        mpc.step(xi, [0, 0, 0], preview=[0.1, float("inf")])


def test_bad_set_method_arguments(tubeset):
    with pytest.raises(tubesynth.InputError) as info:
        tubeset.ancillary([0, 0], [0] * 6, [0] * 6)
    assert "u_bar must have 3" in one_line(info)
    with pytest.raises(tubesynth.InputError):
        tubeset.contains_error([0, 0, np.inf, 0, 0, 0])
    with pytest.raises(tubesynth.InputError):
        tubeset.in_tightened_state([0] * 6, tol=-1)
    with pytest.raises(tubesynth.SchemaError):
        tubeset.save("/tmp/out.tube.txt")


def test_bad_polytopes():
    with pytest.raises(tubesynth.PolytopeError) as info:
        tubesynth.polytope.convert(([[1, 0], [0, 1]], [1, 1, 1]))
    assert "A has 2 rows, b has 3" in one_line(info)
    with pytest.raises(tubesynth.PolytopeError):
        tubesynth.polytope.convert([[0, 0], [1, np.nan]])
    with pytest.raises(tubesynth.PolytopeError):
        tubesynth.polytope.support([[0, 0], [1, 1]], [1, 0, 0])
    with pytest.raises(tubesynth.PolytopeError):
        tubesynth.polytope.minkowski(([[1.0, 0.0]], [1.0, 2.0]), [[0, 0]])
