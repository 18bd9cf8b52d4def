"""Type stubs of the native module (written by hand; python/tests/test_stubs.py checks that
every public name here exists in the module and the other way round)."""

import os
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vector = Union[Sequence[float], npt.NDArray[np.float64]]
PathLike = Union[str, os.PathLike]
Obstacle = Tuple[float, float, float, float]

class Error(Exception): ...
class SchemaError(Error): ...
class CertificateError(SchemaError): ...
class SynthesisError(Error): ...
class TuneError(Error): ...
class MpcError(Error): ...
class PolytopeError(Error): ...
class InputError(Error): ...

class Certificate:
    radius_slack: float
    alpha_slack: float
    disturbance_slack: float
    matrix_difference: float
    min_slack: float

class TubeSet:
    k: npt.NDArray[np.float64]
    ad: npt.NDArray[np.float64]
    bd: npt.NDArray[np.float64]
    gamma: npt.NDArray[np.float64]
    state_a: npt.NDArray[np.float64]
    state_b: npt.NDArray[np.float64]
    state_names: list[str]
    input_lo: npt.NDArray[np.float64]
    input_hi: npt.NDArray[np.float64]
    actuator_lo: npt.NDArray[np.float64]
    actuator_hi: npt.NDArray[np.float64]
    rate: npt.NDArray[np.float64]
    s_z: float
    y_z: float
    ts: float
    v_nominal: float
    generators: list[npt.NDArray[np.float64]]
    block_states: list[list[int]]
    block_names: list[str]
    z_outer: Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
    w_generators: npt.NDArray[np.float64]
    vehicle: dict[str, Any]
    raw: dict[str, Any]
    certificate: Certificate
    def ancillary(
        self, u_bar: Vector, xi: Vector, xi_bar: Vector
    ) -> Tuple[npt.NDArray[np.float64], Tuple[bool, bool, bool]]: ...
    def contains_error(self, e: Vector) -> bool: ...
    def in_tightened_state(self, xi: Vector, tol: float = 0.0) -> bool: ...
    def step_model(self, xi: Vector, u: Vector, psi_dot_d: float = 0.0) -> npt.NDArray[np.float64]: ...
    def save(self, path: PathLike) -> None: ...

class Plan:
    inputs: npt.NDArray[np.float64]
    states: npt.NDArray[np.float64]
    slack: float
    status: str
    reason: Optional[str]
    solve_time: float
    cost: float
    sqp_iterations: int
    qp_iterations: int
    qp_resolves: int

class Mpc:
    hp: int
    def __init__(self, set: TubeSet, preset: str = "table1", **overrides: Any) -> None: ...
    def step(
        self,
        xi0: Vector,
        u_prev: Vector,
        obstacles: Optional[Sequence[Obstacle]] = None,
        preview: Optional[Vector] = None,
    ) -> Plan: ...
    def reset(self) -> None: ...
    def set_reference(self, reference: Optional[Vector] = None) -> None: ...

def load_set(path: PathLike) -> TubeSet: ...
def verify(path: PathLike) -> Certificate: ...
def synth(vehicle: Optional[Union[PathLike, str]] = None, mode: Optional[str] = None) -> TubeSet: ...
def tune(
    vehicle: Optional[Union[PathLike, str]] = None,
    budget: int = 2000,
    seed: int = 0,
    optimiser: str = "nelder-mead",
    time_limit: Optional[float] = None,
    max_y_z: Optional[float] = None,
) -> dict[str, Any]: ...
def polytope_convert(p: Any) -> Any: ...
def polytope_minkowski(p: Any, q: Any) -> Any: ...
def polytope_pontryagin(p: Any, q: Any) -> Any: ...
def polytope_support(p: Any, d: Vector) -> Tuple[float, npt.NDArray[np.float64]]: ...
