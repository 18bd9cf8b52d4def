"""tubesynth.Monitor: the runtime's monitor (runtime/src/monitor/) on the shipped set, with
verdicts that can be stated exactly. The set's W_d = Γ box(w_max) = G [−1, 1]^6 has a basis, so
the gauge of w = G c is max_j |c_j|, attributed to state j; a plant that is the model plus G c
with c in [−1, 1]^6 keeps every condition, and e in Z."""

import importlib.util

import numpy as np
import pytest

import tubesynth
from conftest import REPO

STATES = ["vy_p", "vx_p", "yaw_rate", "e_psi", "e_y", "s"]
REASONS = [
    "not_anchored",
    "slack",
    "nominal_outside_tightened",
    "outside_envelope",
    "input_clipped",
    "disturbance_outside",
    "nominal_off_model",
    "no_member",
    "error_outside_z",
]
NO_FAILURE = dict.fromkeys(["slack", "nominal_outside", "outside_envelope", "clipped", "disturbance", "off_model"], False)


class Loop:
    """The nominal moves by f_d from ū (constant), the plant by f_d plus G c, u = ū + K e."""

    def __init__(self, ts, u_bar=(0.0, 0.0, 0.0), e0=None):
        self.ts, self.g = ts, ts.w_generators
        self.xi_bar = np.array([0.0, ts.v_nominal, 0.0, 0.0, 0.0, 0.0])
        self.xi = self.xi_bar + (np.zeros(6) if e0 is None else np.asarray(e0))
        self.u_bar = np.asarray(u_bar, dtype=float)

    def observation(self, c, reanchored=False):
        """The arguments of step k with w = G c."""
        if reanchored:
            self.xi_bar = self.xi.copy()
        u, clipped = self.ts.ancillary(self.u_bar, self.xi, self.xi_bar)
        assert not any(clipped)
        xi_next = self.ts.step_model(self.xi, u) + self.g @ np.asarray(c, dtype=float)
        return dict(xi=self.xi, u=u, xi_next=xi_next, xi_bar=self.xi_bar, u_bar=self.u_bar, reanchored=reanchored)

    def advance(self, obs):
        self.xi = obs["xi_next"]
        self.xi_bar = self.ts.step_model(self.xi_bar, self.u_bar)


def test_on_the_model_with_w_in_w_every_step_is_guaranteed(tubeset):
    assert tubesynth.Monitor(tubeset).exact_gauge
    rng = np.random.default_rng(7)
    monitor, loop = tubesynth.Monitor(tubeset), Loop(tubeset, u_bar=(0.02, 0.01, -0.01))
    for k in range(60):
        c = rng.uniform(-1.0, 1.0, 6)
        obs = loop.observation(c, reanchored=(k == 0))
        v = monitor.observe(**obs)
        assert (v.step, v.guaranteed, v.in_z, v.soundness_failure) == (k, True, True, False)
        assert v.failed == NO_FAILURE
        # the gauge of G c is max |c_j|, and state j's share is |c_j|
        assert v.gauge == pytest.approx(np.abs(c).max(), abs=1e-9)
        np.testing.assert_allclose(v.gauge_by_state, np.abs(c), rtol=0, atol=1e-9)
        assert v.gauge_state == STATES[int(np.argmax(np.abs(c)))]
        np.testing.assert_allclose(v.w, loop.g @ c, rtol=0, atol=1e-12)
        assert v.status.guaranteed and v.status.reason is None and v.status.since is None and v.status.text == ""
        assert monitor.contains(obs["xi"] - obs["xi_bar"])
        loop.advance(obs)
    s = monitor.stats()
    assert (s["steps"], s["guaranteed_steps"], s["guaranteed_in_z"], s["in_z"], s["soundness_failures"], s["reanchors"]) == (60, 60, 60, 60, 0, 1)
    assert list(s["reason_counts"]) == REASONS and not any(s["reason_counts"].values())
    assert list(s["max_gauge"]) == STATES and list(s["w_outside_by_state"]) == STATES
    assert max(s["max_gauge"].values()) <= 1.0
    assert monitor.status == tubesynth.Monitor(tubeset).observe(**Loop(tubeset).observation(np.zeros(6), True)).status


@pytest.mark.parametrize("j", range(6), ids=STATES)
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["+", "-"])
def test_one_coefficient_at_1_2_voids_until_a_reanchoring(tubeset, j, sign):
    monitor, loop = tubesynth.Monitor(tubeset), Loop(tubeset)
    c = np.full(6, 0.3)
    c[j] = 1.2 * sign
    obs = loop.observation(c, reanchored=True)
    v = monitor.observe(**obs)
    # step 0 was covered (e_0 = 0); its w voids the steps after it
    assert v.guaranteed and v.in_z and not v.soundness_failure
    assert v.failed == {**NO_FAILURE, "disturbance": True}
    assert v.gauge == pytest.approx(1.2, abs=1e-9) and v.gauge_state == STATES[j]
    s = v.status
    assert (s.guaranteed, s.since, s.reason, s.state) == (False, 0, "disturbance_outside", STATES[j])
    assert s.gauge == pytest.approx(1.2, abs=1e-9)
    assert (s.row, s.row_index, s.input) == (None, None, None)
    assert s.text == f"w left W in {STATES[j]} by 20 % (gauge 1.200)"
    assert monitor.status == s
    # void until a re-anchoring, whatever w does
    loop.advance(obs)
    obs = loop.observation(np.zeros(6))
    v = monitor.observe(**obs)
    assert not v.guaranteed and v.status == s
    loop.advance(obs)
    v = monitor.observe(**loop.observation(np.zeros(6), reanchored=True))
    assert v.guaranteed and v.status.guaranteed
    st = monitor.stats()
    assert st["reason_counts"]["disturbance_outside"] == 1 and st["w_outside_by_state"][STATES[j]] == 1
    assert (st["steps"], st["guaranteed_steps"], st["reanchors"]) == (3, 2, 2)
    assert st["max_gauge"][STATES[j]] == pytest.approx(1.2, abs=1e-9)


def test_nothing_is_guaranteed_before_a_reanchoring(tubeset):
    monitor = tubesynth.Monitor(tubeset)
    assert (monitor.status.reason, monitor.status.since, monitor.status.text) == ("not_anchored", 0, "no re-anchoring yet")
    v = monitor.observe(**Loop(tubeset).observation(np.zeros(6)))
    assert not v.guaranteed and v.in_z and v.status.reason == "not_anchored"


def test_each_condition_names_its_reason(tubeset):
    def first(**change):
        obs = {**Loop(tubeset).observation(np.zeros(6), reanchored=True), **change}
        return tubesynth.Monitor(tubeset).observe(**obs)

    v = first(slack=0.1)
    assert v.failed["slack"] and (v.status.reason, v.status.text) == ("slack", "the plan used slack")
    u = Loop(tubeset).observation(np.zeros(6), reanchored=True)["u"] + [0.0, 0.01, 0.0]
    v = first(u=u)
    assert v.failed["clipped"] and (v.status.reason, v.status.input) == ("input_clipped", "beta_yf")
    assert v.status.text == "the applied beta_yf is not ū + K e"
    # ū above Ū's upper bound in beta_xf: the row after Ξ̄'s rows
    u_bar = np.array([tubeset.input_hi[0] + 0.1, 0.0, 0.0])
    v = first(u_bar=u_bar, u=u_bar)
    n = len(tubeset.state_names)
    assert v.failed["nominal_outside"] and v.status.reason == "nominal_outside_tightened"
    assert (v.status.row, v.status.row_index) == ("beta_xf ≤", n)
    # ξ = ξ̄ above Ξ's (and Ξ̄'s) vy_p row: the first failure named is the nominal's
    xi = np.array([1.5, tubeset.v_nominal, 0.0, 0.0, 0.0, 0.0])
    obs = {**Loop(tubeset).observation(np.zeros(6), reanchored=True), "xi": xi, "xi_bar": xi, "xi_next": tubeset.step_model(xi, np.zeros(3))}
    v = tubesynth.Monitor(tubeset).observe(**obs)
    assert v.failed == {**NO_FAILURE, "nominal_outside": True, "outside_envelope": True}
    assert (v.status.reason, v.status.row, v.status.row_index) == ("nominal_outside_tightened", "vy_p ≤", 0)
    assert v.status.text == "the nominal left the tightened set (vy_p ≤)"


def test_a_nominal_off_the_model_voids_from_the_step_before(tubeset):
    monitor, loop = tubesynth.Monitor(tubeset), Loop(tubeset)
    obs = loop.observation(np.zeros(6), reanchored=True)
    monitor.observe(**obs)
    loop.advance(obs)
    loop.xi_bar = loop.xi_bar + [0.0, 1e-3, 0.0, 0.0, 0.0, 0.0]  # not f_d(ξ̄_0, ū_0)
    v = monitor.observe(**loop.observation(np.zeros(6)))
    assert v.failed["off_model"] and not v.guaranteed
    assert (v.status.reason, v.status.since) == ("nominal_off_model", 0)


def test_restart_on_containment(tubeset):
    for restart, after in [(False, False), (True, True)]:
        monitor, loop = tubesynth.Monitor(tubeset, restart_on_containment=restart), Loop(tubeset)
        c = np.zeros(6)
        c[4] = 1.2
        obs = loop.observation(c, reanchored=True)
        assert monitor.observe(**obs).status.reason == "disturbance_outside"
        loop.advance(obs)
        v = monitor.observe(**loop.observation(np.zeros(6)))
        assert v.in_z and not v.guaranteed and v.status.guaranteed is after
        assert monitor.settings["restart_on_containment"] is restart


def test_contains_is_the_exact_test(tubeset):
    monitor = tubesynth.Monitor(tubeset)
    r = np.array(tubeset.raw["tube"]["box_radius"])
    assert monitor.contains(np.zeros(6)) and not monitor.contains(2 * r)
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.0, 1.0, (200, 6)) * r
    answers = [monitor.contains(e) for e in points]
    assert answers == [tubeset.contains_error(e) for e in points]
    assert 0 < sum(answers) < len(answers), "points inside and outside Z"


def test_reset_forgets_everything(tubeset):
    monitor, loop = tubesynth.Monitor(tubeset, window=5), Loop(tubeset)
    for k in range(8):
        obs = loop.observation(np.full(6, 0.5), reanchored=(k == 0))
        monitor.observe(**obs)
        loop.advance(obs)
    assert monitor.stats()["steps"] == 8 and monitor.status.guaranteed
    monitor.reset()
    s = monitor.stats()
    assert s["steps"] == 0 and s["reanchors"] == 0 and max(s["max_gauge"].values()) == 0.0
    assert monitor.status.reason == "not_anchored"
    assert monitor.observe(**loop.observation(np.zeros(6))).step == 0


def test_the_window_keeps_the_last_steps(tubeset):
    monitor, loop = tubesynth.Monitor(tubeset, window=3), Loop(tubeset)
    for k, c4 in enumerate([0.9, 0.1, 0.2, 0.3]):
        c = np.zeros(6)
        c[4] = c4
        obs = loop.observation(c, reanchored=(k == 0))
        monitor.observe(**obs)
        loop.advance(obs)
    s = monitor.stats()
    assert s["max_gauge"]["e_y"] == pytest.approx(0.9, abs=1e-9)
    assert s["window_max_gauge"]["e_y"] == pytest.approx(0.3, abs=1e-9)
    assert monitor.settings["window"] == 3


def test_bad_input_is_refused_by_name(tubeset):
    monitor = tubesynth.Monitor(tubeset)
    good = Loop(tubeset).observation(np.zeros(6), reanchored=True)
    bad = {
        "xi": (dict(xi=[0.0, 13.0, float("nan"), 0.0, 0.0, 0.0]), "xi[2] is NaN (must be finite)"),
        "u short": (dict(u=[0.0, 0.0]), "u must have 3 entries, has 2"),
        "xi_next long": (dict(xi_next=np.zeros(7)), "xi_next must have 6 entries, has 7"),
        "xi_bar inf": (dict(xi_bar=[np.inf] * 6), "xi_bar[0] is inf (must be finite)"),
        "u_bar text": (dict(u_bar="abc"), "u_bar must be a sequence of 3 numbers, is str"),
        "slack nan": (dict(slack=float("nan")), "slack is NaN (must be finite)"),
        "psi_dot_d text": (dict(psi_dot_d="x"), "psi_dot_d must be a number, is str"),
        "reanchored int": (dict(reanchored=1), "reanchored must be True or False, is int 1"),
    }
    for name, (change, message) in bad.items():
        with pytest.raises(tubesynth.MonitorError) as e:
            monitor.observe(**{**good, **change})
        assert str(e.value) == message, name
    assert monitor.stats()["steps"] == 0, "a refused observation is not counted"
    assert monitor.observe(**{**good, "reanchored": np.bool_(True)}).guaranteed
    for change, field in [
        (dict(window=0), "window"),
        (dict(window=-3), "window"),
        (dict(window=2.5), "window"),
        (dict(window=True), "window"),
        (dict(slack_tol=-1.0), "slack_tol"),
        (dict(nominal_tol=float("nan")), "nominal_tol"),
        (dict(model_tol="tight"), "model_tol"),
        (dict(input_tol=float("inf")), "input_tol"),
        (dict(restart_on_containment="yes"), "restart_on_containment"),
    ]:
        with pytest.raises(tubesynth.MonitorError) as e:
            tubesynth.Monitor(tubeset, **change)
        message = str(e.value)
        assert message.startswith(field) and "\n" not in message, message
    with pytest.raises(tubesynth.MonitorError, match=r"^e must have 6 entries, has 5$"):
        monitor.contains(np.zeros(5))
    assert issubclass(tubesynth.MonitorError, tubesynth.Error)


def test_the_settings_default_to_the_runtimes(tubeset):
    assert tubesynth.Monitor(tubeset).settings == {
        "window": 200,
        "slack_tol": 1e-6,
        "nominal_tol": 1e-6,
        "model_tol": 1e-9,
        "input_tol": 1e-8,
        "restart_on_containment": False,
    }


def test_the_example_runs():
    spec = importlib.util.spec_from_file_location("monitor_example", REPO / "python" / "examples" / "monitor.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    verdicts, monitor, kinds, sched = example.main()
    # part 1: guaranteed but for the gust's stretch (30 to 44), e in Z throughout
    assert [v.status.guaranteed for v in verdicts] == [not (30 <= k < 45) for k in range(80)]
    assert verdicts[30].status.reason == "disturbance_outside" and verdicts[30].status.state == "e_y"
    s = monitor.stats()
    assert (s["steps"], s["guaranteed_steps"], s["in_z"], s["soundness_failures"]) == (80, 66, 80, 0)
    # part 2: entered member 0, switched to member 1, guaranteed at every step
    assert kinds[0][:3] == ("switched", None, 0)
    assert [k[:3] for k in kinds if k[0] != "kept"] == [("switched", None, 0), ("switched", 0, 1)]
    assert all(k[3] for k in kinds) and sched.switches == 1 and sched.current == 1
