"""Type stubs of the extension module (the Rust crates through pyo3).

Conventions: pairs are ``(arm 1, arm 2)``; arm 1 is the 6-axis robot, arm 2 the 7-axis one.
Wrenches ``[f; mu]`` are what an end effector exerts on the object, moment about its origin.
Planar quantities use the planar frame ``x = +y_W``, ``y = +z_W`` (normal ``+x_W``);
cooperative variables are ``[x_a, y_a, theta_a, x_r, y_r, theta_r]`` (thesis eq. 6.1).
``h_int = V† h``: compression negative.
"""

from collections.abc import Callable, Sequence
from os import PathLike
from typing import Any, Protocol, final

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_Array = npt.NDArray[np.float64]

__all__ = [
    "__version__",
    "AnalysisError",
    "CONTROL_PERIOD",
    "ControllerError",
    "DivergedError",
    "Grasp",
    "InputError",
    "Measurement",
    "Model",
    "PlanarCell",
    "PlanarKinematics",
    "RunResult",
    "Scenario",
    "cooperative_variables",
    "sweep",
]

__version__: str
CONTROL_PERIOD: float
"""The control period, s (2 ms: the thesis' two C3G controllers synchronised by one PC)."""

class InputError(ValueError):
    """Bad input: an unknown name, a bad key or value, a wrong shape. The message names the
    file or argument, the field and the reason (the CLI's exit code 2)."""

class DivergedError(RuntimeError):
    """The simulation diverged (the CLI's exit code 3)."""

    time: float
    """Simulated time of the divergence, s."""
    cause: str
    result: RunResult
    """The run up to the divergence: ``summary`` is the CLI's diverged entry."""

class ControllerError(RuntimeError):
    """The control law refused a state or failed. For a Python law that raised, ``__cause__``
    is its exception, with its traceback."""

class AnalysisError(RuntimeError):
    """An output (a log, a sweep table) could not be written or read."""

@final
class Model:
    """A robot model: a URDF generated from the thesis' DH tables, or any URDF, or an arm file
    (a URDF and the chain of it that moves). The same algorithms and conventions as
    ``run-scenario model``. ``q`` in chain order (rad; m for a slide)."""

    @staticmethod
    def load(robot: str) -> Model:
        """``"smart3s_6ax"``, ``"smart3s_7ax"`` (``models/<name>.urdf``), ``"panda"``, ``"ur5"``,
        ``"xarm7"`` (``models/<name>/arm.toml``), or a path to a URDF or an arm file."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def frames(self) -> list[str]: ...
    @property
    def path(self) -> str:
        """The file the model was read from: a URDF, or an arm file."""
    @property
    def urdf(self) -> str:
        """The URDF of the model (an arm file's ``urdf``)."""
    @property
    def default_frame(self) -> str:
        """The frame ``fk`` and ``jacobian`` use by default: ``ee``, or the arm file's tip."""
    def fk(self, q: _ArrayLike, frame: str | None = None) -> _Array:
        """The 4×4 homogeneous pose of ``frame`` in the base frame."""
    def jacobian(self, q: _ArrayLike, frame: str | None = None) -> _Array:
        """The 6×n geometric Jacobian: world-aligned, linear rows first."""
    def gravity(self, q: _ArrayLike) -> _Array:
        """Gravity torques g(q), (n,), N·m (N for a slide)."""
    def mass_matrix(self, q: _ArrayLike) -> _Array:
        """M(q), (n, n), reflected motor inertia included."""
    def rnea(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _Array:
        """Inverse dynamics M(q) q̈ + C(q, q̇) q̇ + g(q), (n,); no friction."""

@final
class Grasp:
    """The grasp of both end effectors on the object: W, W†, V, V† in closed form (thesis
    eqs. 2.9, 2.13–2.15) and the kinetostatic filter (4.5)/(5.20). Spatial (M = 6) from
    3-vectors, planar (M = 3, wrenches ``[f_x, f_y, mu_z]``) from 2-vectors. Stacked inputs are
    ``[arm 1; arm 2]``: 2M numbers, or two rows of M (answered in the same layout)."""

    def __new__(cls, r1: _ArrayLike, r2: _ArrayLike) -> Grasp:
        """``r_i`` from the object point C to end effector i."""
    @staticmethod
    def from_positions(p1: _ArrayLike, p2: _ArrayLike, c: _ArrayLike | None = None) -> Grasp:
        """Spatial grasp of end effectors at ``p1``, ``p2``; ``c`` defaults to their midpoint."""
    @property
    def dim(self) -> int:
        """M: 6 spatial, 3 planar."""
    @property
    def W(self) -> _Array:
        """(M, 2M)."""
    @property
    def W_pinv(self) -> _Array:
        """(2M, M): ½ [W_1⁻¹; W_2⁻¹]."""
    @property
    def V(self) -> _Array:
        """(2M, M): [−W_1⁻¹; W_2⁻¹], the internal directions."""
    @property
    def V_pinv(self) -> _Array:
        """(M, 2M): ½ [−W_1, W_2]."""
    def external(self, h: _ArrayLike) -> _Array:
        """h_ext = W h, (M,)."""
    def internal(self, h: _ArrayLike) -> _Array:
        """h_int = V† h, (M,), compression negative."""
    def share_external(self, h_ext: _ArrayLike) -> _Array:
        """W† h_ext as two rows (2, M)."""
    def spread_internal(self, h_int: _ArrayLike) -> _Array:
        """V h_int as two rows (2, M)."""
    def filter(self, alpha: float, x: _ArrayLike) -> _Array:
        """(W†W + α V V†) x: the external part kept, the internal part scaled by α ∈ [0, 1]."""

def cooperative_variables(x1: _ArrayLike, x2: _ArrayLike) -> dict[str, _Array]:
    """Absolute and relative variables of two 4×4 end-effector poses (eqs. 2.26–2.30): keys
    ``p_a``, ``R_a``, ``p_r`` (= p_2 − p_1, base frame), ``p_r1``, ``R_r1`` (in frame 1)."""

@final
class PlanarKinematics:
    """Planar kinematics of both arms at one configuration (``PlanarCell.kinematics``)."""

    @property
    def pose(self) -> _Array:
        """(2, 3): ``[x, y, theta]`` of each end effector."""
    @property
    def jacobian(self) -> _Array:
        """(2, 3, 3): planar Jacobians, rows ẋ, ẏ, θ̇."""
    @property
    def gravity(self) -> _Array:
        """(2, 3): the controller's gravity torques ĝ_i(q_i)."""
    @property
    def rotation(self) -> _Array:
        """(2, 3, 3): end-effector orientations in W."""
    @property
    def cooperative(self) -> _Array:
        """(6,): cooperative variables (6.1)."""
    @property
    def grasp(self) -> Grasp:
        """The planar grasp maps (C at the end effectors' midpoint)."""

@final
class PlanarCell:
    """The controller's model of the planar cell of one variant (joints 2, 3, 5 of each arm),
    with the controller's estimates of the arms' dynamics and of the object's weight."""

    def kinematics(self, q: _ArrayLike) -> PlanarKinematics:
        """At ``q``: two rows of 3 joints, or 6 numbers (arm 1 first)."""
    def planar_wrenches(self, kinematics: PlanarKinematics, wrench: _ArrayLike) -> _Array:
        """Sensor wrenches (two 6-vectors, end-effector frames, as ``Measurement.wrench``) as
        planar wrenches (2, 3)."""
    def inverse_kinematics(self, reference: _ArrayLike) -> _Array:
        """Joint positions (2, 3) reaching cooperative variables ``reference`` (analytic, the
        cell's elbow branch). Raises ``ControllerError`` when out of reach."""
    def task_error(self, actual: _ArrayLike, desired: _ArrayLike) -> _Array:
        """e_t = [e_a; e_r] (2, 3) of cooperative variables, eqs. (6.1)–(6.3)."""
    @property
    def object_gravity(self) -> _Array:
        """(3,): the controller's ĝ_e = [−m̂_e g; 0] at C (planar)."""

@final
class Measurement:
    """What a Python law sees every 2 ms: the measurement the Rust laws get and the task's
    reference."""

    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def q(self) -> tuple[_Array, _Array]:
        """Free joints of each arm (planar runs: joints 2, 3, 5), rad, as sampled."""
    @property
    def qd(self) -> tuple[_Array, _Array]:
        """Joint velocities, rad/s (the variant's velocity source)."""
    @property
    def wrench(self) -> tuple[_Array, _Array]:
        """F/T sensor ``[f; mu]`` of each arm in its end-effector frame."""
    @property
    def wrench_saturated(self) -> tuple[bool, bool]: ...
    @property
    def reference(self) -> _Array:
        """(6,): the desired cooperative variables at this instant."""

class _Law(Protocol):
    """A control law: ``reset()`` (optional) before the run, then called every period."""

    def __call__(self, m: Measurement, /) -> Sequence[_ArrayLike]: ...

@final
class RunResult:
    @property
    def summary(self) -> dict[str, Any]:
        """The variant's entry of ``summary.json``: the same dict (wall-clock fields vary)."""
    @property
    def signals(self) -> dict[str, Any]:
        """NumPy arrays over the T control ticks; per-arm signals are pairs ``(arm 1, arm 2)``
        of (T, n_i) arrays. Keys: ``t`` (T,); ``q``, ``qd`` (true state); ``q_measured``,
        ``qd_measured`` (as sampled); ``tau`` (torques applied over the period ending at t,
        after saturation); ``tau_command`` (the law's torques at t, or the position references
        of a position-commanded arm); ``wrench_sensed`` (sensor frames), ``wrench_true`` (W);
        ``h_int_world`` (T, 6) and ``h_int_planar`` (T, 3) from the true wrenches;
        ``h_int_measured`` (from the sensors, the law's space); ``task_error`` (T, 6 or 12);
        ``joint_error`` (q_d − q); ``reference`` (T, 6); ``closure_residual`` (T, 2: m, rad).
        A cell of K > 2 arms: per-arm signals are K-tuples, ``h_int_world`` and
        ``h_int_measured`` (T, 6(K − 1)) (arm 2's excess, then arm 3's, …), ``task_error``
        (T, 6K); no ``h_int_planar`` and no ``reference`` (no plane)."""
    @property
    def variant(self) -> str: ...
    @property
    def plant(self) -> str: ...
    @property
    def log(self) -> str | None:
        """The MCAP log written, if any."""

@final
class Scenario:
    """A scenario file and the overrides set on it (immutable: ``set`` answers a new one)."""

    @staticmethod
    def load(scenario: str) -> Scenario:
        """A name (``scenarios/<name>.toml``, see ``run-scenario list``) or a path."""
    def set(self, overrides: dict[str, Any], variants: list[str] | None = None) -> Scenario:
        """The scenario with ``{"controller.alpha": 0.25, ...}`` on every variant kept
        (``variants`` keeps only those, as ``--variant``). Raises ``InputError`` now for a bad
        key or value."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def variants(self) -> list[str]: ...
    @property
    def overrides(self) -> list[str]:
        """The overrides so far, ``key=value`` in TOML syntax."""
    def gains(self, variant: str) -> dict[str, Any]:
        """The resolved controller (the ``gains`` of ``summary.json``)."""
    def planar_cell(self, variant: str) -> PlanarCell:
        """The controller's model of the planar cell, for a law written in Python."""
    def predict(self, variant: str) -> dict[str, list[float]]:
        """The steady-state predictor's equilibrium at the goal (``summary["predicted"]``)."""
    def run(
        self,
        variant: str,
        plant: str | None = None,
        duration: float | None = None,
        logs: bool | str | PathLike[str] | None = None,
        controller: _Law | Callable[[Measurement], Sequence[_ArrayLike]] | None = None,
    ) -> RunResult:
        """Runs ``variant`` with the GIL released (threads run variants with Rust laws in
        parallel; a Python ``controller`` takes the GIL every tick: run those in processes).
        ``plant``: ``"rapier"`` or ``"reference"``; ``duration``: simulated s (the
        steady-state window follows, as ``--duration``); ``logs``: ``True`` writes
        ``out/<scenario>/<variant>.mcap``, a path another folder; ``controller``: a Python law
        driving the plant instead of the variant's law (planar variants). Raises
        ``InputError``, ``ControllerError`` or ``DivergedError``."""

def sweep(
    sweep: str,
    jobs: int | None = None,
    out: str | PathLike[str] | None = None,
    shard: str | None = None,
    keep_logs: bool = False,
) -> dict[str, Any]:
    """Runs a sweep (``sweeps/<name>.toml`` or a path) as ``run-scenario sweep`` does,
    resumably (``out`` defaults to ``out/sweeps``), and returns its table: a NumPy array per numeric column, else a list of str."""
