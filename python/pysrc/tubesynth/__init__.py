"""tubesynth: certified tubes, set files and the runtime tube MPC, from numpy.

The names are the Rust crates' (docs/python.md)::

    import tubesynth
    ts = tubesynth.load_set("sets/gao2014.tube.json")   # runs the whole certificate check
    ts.y_z, ts.k, ts.state_a, ts.state_b                 # numpy arrays and floats
    u, clipped = ts.ancillary(u_bar, xi, xi_bar)         # u = u_bar + K (xi - xi_bar), clipped to U
    mpc = tubesynth.Mpc(ts, preset="table1", hp=32, hc=32)
    plan = mpc.step(xi0, u_prev, obstacles=[(25.0, 0.5, 4.0, 1.5)])
    plan.inputs, plan.states, plan.slack, plan.status, plan.solve_time

Every error is a ``tubesynth.Error`` (subclasses per module: ``SchemaError``,
``CertificateError``, ``SynthesisError``, ``TuneError``, ``MpcError``, ``PolytopeError``,
``InputError``) whose message is the one line the CLI prints.
"""

from . import polytope
from ._native import (
    Certificate,
    CertificateError,
    Error,
    InputError,
    Mpc,
    MpcError,
    Plan,
    PolytopeError,
    SchemaError,
    SynthesisError,
    TubeSet,
    TuneError,
    __version__,
    load_set,
    synth,
    tune,
    verify,
)

__all__ = [
    "Certificate",
    "CertificateError",
    "Error",
    "InputError",
    "Mpc",
    "MpcError",
    "Plan",
    "PolytopeError",
    "SchemaError",
    "SynthesisError",
    "TubeSet",
    "TuneError",
    "__version__",
    "load_set",
    "polytope",
    "synth",
    "tune",
    "verify",
]
