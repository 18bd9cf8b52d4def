"""load_set, verify and synth against the committed set files (someone else's numbers: the
JSON file as written by `tubesynth synth`)."""

import numpy as np
import pytest

import tubesynth
from conftest import SET_JSON, SET_RON


def test_the_arrays_equal_the_json_files(tubeset, raw_json):
    t = raw_json
    np.testing.assert_array_equal(tubeset.k, np.array(t["gain"]["k"]))
    np.testing.assert_array_equal(tubeset.state_a, np.array(t["tightened"]["state"]["a"]))
    np.testing.assert_array_equal(tubeset.state_b, np.array(t["tightened"]["state"]["b"]))
    assert tubeset.state_names == t["tightened"]["state"]["names"]
    assert tubeset.s_z == t["tube"]["s_z"] and tubeset.y_z == t["tube"]["y_z"]
    # the model is recomputed from the vehicle record and checked against the file's to 1e-9
    for name in ("ad", "bd", "gamma"):
        np.testing.assert_allclose(getattr(tubeset, name), np.array(t["model"][name]), rtol=0, atol=1e-12)
    ib = np.array(t["tightened"]["input"]["b"])
    np.testing.assert_array_equal(tubeset.input_hi, ib[0::2])
    np.testing.assert_array_equal(tubeset.input_lo, -ib[1::2])
    ub = np.array(t["constraints"]["input"]["b"])
    np.testing.assert_array_equal(tubeset.actuator_hi, ub[0::2])
    np.testing.assert_array_equal(tubeset.actuator_lo, -ub[1::2])
    blocks = t["tube"]["blocks"]
    assert tubeset.block_states == [b["states"] for b in blocks]
    assert tubeset.block_names == [b["name"] for b in blocks]
    assert len(tubeset.generators) == len(blocks)
    for g, b in zip(tubeset.generators, blocks):
        np.testing.assert_array_equal(g, np.array(b["generators"]))
    np.testing.assert_array_equal(tubeset.w_generators, np.array(t["disturbance"]["generators"]))
    a, b = tubeset.z_outer
    np.testing.assert_array_equal(a, np.array(t["tube"]["h"]["a"]))
    np.testing.assert_array_equal(b, np.array(t["tube"]["h"]["b"]))
    assert tubeset.vehicle == t["vehicle"]
    assert tubeset.raw == t
    assert tubeset.k.shape == (3, 6) and tubeset.k.dtype == np.float64


def test_ron_and_json_twins_load_to_the_same_set(tubeset):
    ron = tubesynth.load_set(str(SET_RON))
    assert ron.raw == tubeset.raw


def test_the_ancillary_law_is_the_formula_clipped(tubeset):
    rng = np.random.default_rng(5)
    clipped_any = 0
    for _ in range(200):
        u_bar = rng.uniform(-0.45, 0.45, 3)
        xi_bar = np.array([0, tubeset.v_nominal, 0, 0, 0, 10.0]) + rng.uniform(-0.5, 0.5, 6)
        xi = xi_bar + rng.normal(0, 0.02, 6)
        u, clipped = tubeset.ancillary(u_bar, xi, xi_bar)
        raw = u_bar + tubeset.k @ (xi - xi_bar)
        want = np.clip(raw, tubeset.actuator_lo, tubeset.actuator_hi)
        np.testing.assert_allclose(u, want, rtol=0, atol=1e-12)
        assert clipped == tuple(bool(abs(w - r) > 1e-8) for w, r in zip(want, raw))
        clipped_any += any(clipped)
    assert 10 < clipped_any < 190, "the draws reach both sides"


def test_contains_error_is_the_exact_test(tubeset):
    assert tubeset.contains_error(np.zeros(6))
    assert not tubeset.contains_error([0, 0, 0, 0, 10.0, 0])
    # a corner of Z's box hull is outside Z (a zonotope is not its box), though the box
    # radii alone would accept it
    radius = np.array(tubeset.raw["tube"]["box_radius"])
    corner = 0.999 * radius
    a, b = tubeset.z_outer
    assert not tubeset.contains_error(corner)
    # a point of Z: a combination of generators inside [-1, 1]
    e = np.zeros(6)
    for states, g in zip(tubeset.block_states, tubeset.generators):
        e[states] += g @ np.full(g.shape[1], 0.5)
    assert tubeset.contains_error(e)
    assert np.all(a @ e <= b + 1e-9)


def test_step_model_and_tightened_state(tubeset):
    xi = np.array([0, tubeset.v_nominal, 0, 0, 0, 0.0])
    nxt = tubeset.step_model(xi, np.zeros(3))
    assert nxt[5] == pytest.approx(tubeset.v_nominal * tubeset.ts, rel=1e-9)
    assert tubeset.in_tightened_state(xi)
    assert not tubeset.in_tightened_state([0, tubeset.v_nominal, 0, 0, 50.0, 0])


def test_verify_returns_the_certificate_and_raises_on_a_tampered_file(tampered):
    c = tubesynth.verify(str(SET_RON))
    assert c.min_slack > 0 and c.radius_slack > 0 and c.matrix_difference < 1e-9
    for call in (tubesynth.verify, tubesynth.load_set):
        with pytest.raises(tubesynth.CertificateError) as info:
            call(str(tampered))
        message = str(info.value)
        assert "y_z" in message and "\n" not in message
        assert message.startswith(str(tampered))
        assert isinstance(info.value, tubesynth.SchemaError) and isinstance(info.value, tubesynth.Error)


def test_synth_of_the_default_car_equals_the_committed_set(raw_json, tmp_path):
    ts = tubesynth.synth()
    assert ts.raw == raw_json
    # and the same through a path and a RON string, saved and loaded again
    vehicle = SET_JSON.parents[1] / "examples" / "vehicles" / "gao2014.ron"
    assert tubesynth.synth(str(vehicle)).y_z == ts.y_z
    assert tubesynth.synth(vehicle.read_text()).y_z == ts.y_z
    out = tmp_path / "again.tube.json"
    ts.save(str(out))
    assert tubesynth.load_set(str(out)).raw == raw_json
