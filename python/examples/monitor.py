"""The tube's guarantee watched at run time: tubesynth.Monitor and, over a family, tubesynth.Scheduler.

Part 1 drives the shipped set's car in a closed loop: tubesynth.Mpc plans from the nominal
state, u = u_bar + K (xi - xi_bar) is applied, and the plant is the set's own model f_d plus a
disturbance w = G c drawn inside W_d = G [-1, 1]^m. At every step the monitor is told what
happened (xi_k, u_k, xi_k+1, the plan's xi_bar_k, u_bar_k and slack) and checks every condition
the guarantee e = xi - xi_bar in Z rests on (docs/python.md, "Watching the guarantee"):

* while w stays in W_d the status is "guaranteed", and e is in Z at every step;
* a gust of 1.6 times W_d in e_y voids it: "void since step k", reason "disturbance_outside",
  naming the state and the gauge;
* a re-plan from the measured state (xi_bar := xi, reanchored=True) restores it.

Part 2 builds a two-member family (v_bar 12.5 and 15 m/s, mu 0.5) into a temporary directory,
as `tubesynth family` does, and lets a tubesynth.Scheduler take the car from 12.5 to 15 m/s:
it enters member 0 (a switch, which re-anchors), keeps it, switches to member 1 on the way, and
feeds each member's monitor.

Usage: python python/examples/monitor.py [SET] [VEHICLE]
(defaults: sets/gao2014.tube.json and examples/vehicles/gao2014.ron)
"""

import pathlib
import sys
import tempfile

import numpy as np

import tubesynth

REPO = pathlib.Path(__file__).resolve().parents[2]


def closed_loop(ts, steps=80, gust_at=30, replan_at=45, seed=0):
    """Part 1: the monitor over a closed loop; returns the verdicts and the monitor."""
    rng = np.random.default_rng(seed)
    g = ts.w_generators
    mpc = tubesynth.Mpc(ts, preset="table1", hp=16, hc=16)
    monitor = tubesynth.Monitor(ts)
    xi = np.array([0.0, ts.v_nominal, 0.0, 0.0, 0.1, 0.0])
    xi_bar, u_prev, reanchored = xi.copy(), np.zeros(3), True
    verdicts = []
    for k in range(steps):
        if k == replan_at:  # plan from the measured state: e = 0, in Z
            xi_bar, reanchored = xi.copy(), True
        plan = mpc.step(xi_bar, u_prev)
        u_bar = plan.inputs[0]
        u, _ = ts.ancillary(u_bar, xi, xi_bar)
        c = rng.uniform(-1.0, 1.0, g.shape[1])
        if k == gust_at:
            c[:] = 0.0
            c[4] = 1.6  # the generator of e_y, 1.6 times its extent
        xi_next = ts.step_model(xi, u) + g @ c
        v = monitor.observe(xi, u, xi_next, xi_bar, u_bar, slack=plan.slack, reanchored=reanchored)
        verdicts.append(v)
        xi, xi_bar, u_prev, reanchored = xi_next, plan.states[1], u_bar, False
    return verdicts, monitor


def report(verdicts):
    """One line per change of status."""
    last = None
    for v in verdicts:
        s = v.status
        line = "guaranteed" if s.guaranteed else f"void since step {s.since}: {s.text}"
        if line != last:
            print(f"  step {v.step:3d}: w gauge {v.gauge:5.3f} ({v.gauge_state:8s}), e in Z: {v.in_z!s:5s} -> {line}")
            last = line


def scheduled(vehicle, out_dir, steps=120, seed=0):
    """Part 2: a family and its scheduler over a speed change; returns the steps' schedules
    and the scheduler."""
    rng = np.random.default_rng(seed)
    path = tubesynth.family(vehicle, speeds=[12.5, 15.0], mu=[0.5], out_dir=out_dir)
    fam = tubesynth.load_family(path)
    sched = tubesynth.Scheduler(fam, preset="table1", hp=16, hc=16)
    sched.set_reference([0.0, 15.0, 0.0, 0.0, 0.0, 0.0])
    xi = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
    xi_bar, u_prev, kinds = xi.copy(), np.zeros(3), []
    for _ in range(steps):
        sp = sched.step(xi, xi_bar, 0.5, u_prev)
        ts = fam.members[sp.to]
        xi_bar, u_bar = sp.xi_bar, sp.plan.inputs[0]
        u, _ = ts.ancillary(u_bar, xi, xi_bar)
        xi_next = ts.step_model(xi, u) + ts.w_generators @ rng.uniform(-0.5, 0.5, 6)
        v = sched.observe(xi, u, xi_next, xi_bar, u_bar, slack=sp.plan.slack)
        kinds.append((sp.kind, sp.from_, sp.to, v.guaranteed, xi[1]))
        xi, xi_bar, u_prev = xi_next, sp.plan.states[1], u_bar
    return kinds, sched


def main(set_path=REPO / "sets" / "gao2014.tube.json", vehicle=REPO / "examples" / "vehicles" / "gao2014.ron"):
    ts = tubesynth.load_set(str(set_path))
    print(f"part 1: {set_path.name}, a closed loop with w in W_d, a gust at step 30, a re-plan at 45")
    verdicts, monitor = closed_loop(ts)
    report(verdicts)
    stats = monitor.stats()
    voids = {k: n for k, n in stats["reason_counts"].items() if n}
    print(f"  {stats['guaranteed_steps']} of {stats['steps']} steps guaranteed, {stats['in_z']} with e in Z, "
          f"{stats['soundness_failures']} soundness failures; failed conditions: {voids}")
    with tempfile.TemporaryDirectory() as out_dir:
        print("part 2: a family (v_bar 12.5, 15 m/s; mu 0.5) and its scheduler, 12.5 -> 15 m/s")
        kinds, sched = scheduled(str(vehicle), out_dir)
        for k, (kind, from_, to, guaranteed, vx) in enumerate(kinds):
            if kind != "kept":
                print(f"  step {k:3d}: vx_p {vx:6.3f} m/s, {kind} {from_} -> {to}, guaranteed: {guaranteed}")
        s = sched.monitor_stats()
        print(f"  {sched.switches} switch(es); {s['guaranteed_steps']} of {s['steps']} steps guaranteed, "
              f"{s['reanchors']} re-anchorings, {s['soundness_failures']} soundness failures")
    return verdicts, monitor, kinds, sched


if __name__ == "__main__":
    args = [pathlib.Path(a) for a in sys.argv[1:]]
    main(*args)
