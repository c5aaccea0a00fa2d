"""An independent second implementation of what deltaph's limit guarantees rest on (numpy only).

Nothing here calls deltaph's kinematics, extremes or dynamics: the joint angles come from this
module's own closed-form inverse kinematics of the platform positions, every derivative from finite
differences of those positions, the torques from this module's own implementation of Codourey's
lumped model. The only things read from deltaph are positions (``traj.sample(times)[0]``; its
velocities and accelerations are ignored), attributes (robot dimensions, limits, masses) and, in
``position_and_rest_feasible``, the door path's geometry (``deltaph.plan(task, 0.5)``: the path is
the same for every planner). The self-test at the bottom (``python tests/oracle.py``) cross-checks
the kinematics and torques against deltaph's.

Conventions (deltaph's, docs/conventions.md): base frame with z up, the workspace below the base
plane (z < 0); arm i turns in the vertical plane through φ_i = ``arm_angles[i]``; θ_i = 0 is the
upper arm horizontal pointing outwards and θ_i > 0 turns it down: the upper arm's direction is
u_i = (cos φ_i cos θ_i, sin φ_i cos θ_i, −sin θ_i); the elbow-out solution (larger cos θ_i).

Finite differences (``resample``). Every stencil is a *mean-value* stencil: its Peano kernel is
non-negative with unit integral, so the difference is a weighted average of the true derivative
over the stencil's span (h = 1/rate = 10 µs, H = m·h):

- θ̇_k ≈ (θ_{k+1} − θ_{k−1})/(2h): the average of θ̇ over [t_{k−1}, t_{k+1}] (box kernel);
- θ̈_k ≈ (θ_{k+1} − 2θ_k + θ_{k−1})/h²: an average of θ̈ with the hat kernel on [t_{k−1}, t_{k+1}];
- θ⃛(t_k + H/2) ≈ (θ(t_k + 2H) − 3θ(t_k + H) + 3θ(t_k) − θ(t_k − H))/H³, the first difference
  of the second difference: an average of θ⃛ with the quadratic B-spline kernel on
  [t_k − H, t_k + 2H], evaluated at every 100 kHz tick for m = 1, 2 and 4.

So, for exact samples, no value is larger in magnitude than the true derivative somewhere in its
span: near a jerk jump (the door path's jerk jumps at piece boundaries) the jerk is a smeared value
between the two sides, never an overshoot; for vectors the norm of the average is at most the
average of the norms, so the same holds for the TCP speed, acceleration and jerk. Higher-order
central stencils have negative weights and overshoot at jumps, which would report violations that
are not there. These stencils are second-order accurate: a smooth velocity or acceleration peak is
underestimated by about h²/6·|f'''|/|f'| (1e-7 of the peak for a Delta's motions); a jerk peak
right at a jump by 1e-3 to 5e-3 of it (the kernel cannot sit on the jump; the self-test measures it).

Sampling noise. The samples are not exact: the positions deltaph returns carry round-off, normally
about 1 ulp, but up to ~40 ulp (5e-15 m) in some phases of long time-optimal motions (measured on
tiny corners near the end of a 96 s motion). A third difference amplifies noise e by Σ|c_i| = 8 over
H³: at H = 10 µs, 40 rad/s³ of spurious joint jerk there, 20 m/s³ of TCP jerk, 5 % of an
800 rad/s³ limit, which would be false alarms. So the jerk channels are *noise-corrected lower
bounds*: the local noise σ is estimated robustly from the sixth differences of the samples
(``_local_sigma``), each stencil's value is moved towards zero by NOISE_SIGMAS·√20·σ/H³ (√20 the
norm of its coefficients; 6 standard deviations), and the largest of the three steps' bounds is
kept. Where the noise is at round-off, m = 1 or 2 wins (best resolution at jumps); where it is
large, m = 4 does (64 times less noise, a kernel 120 µs wide). ``Extremes.noise`` records the
estimates. θ̇ and θ̈ need no correction (their noise is at most 2e-10 rad/s and 4e-5 rad/s²).

The ends are handled by sampling 2·4 + 2 ticks outside [0, T], where deltaph's motions are at rest
at the pick and the place.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

TWO_PI = 2.0 * math.pi
RATE_HZ = 100_000.0
CHUNK = 200_000  # samples per chunk of `resample` (about 60 MB of temporaries at most)
JERK_STRIDES = (1, 2, 4)  # the jerk stencil's steps in 100 kHz ticks (module docstring: "Sampling noise")
NOISE_SIGMAS = 6.0  # the noise bound subtracted from the jerk stencils, in estimated standard deviations
NOISE_WINDOW = 64  # samples per window of the local noise estimate
QUANTITIES = ("position", "velocity", "acceleration", "jerk")  # JointLimits attribute names …
CHANNEL_OF = {"position": "theta", "velocity": "omega", "acceleration": "alpha", "jerk": "jerk", "torque": "torque"}  # … → channels
ORDER = {"velocity": 1, "acceleration": 2, "jerk": 3}  # time-stretch exponent of each rate quantity
TCP_CHANNELS = {"speed": ("tcp_speed", 1), "acceleration": ("tcp_accel", 2), "jerk": ("tcp_jerk", 3)}


# --- parameters read from deltaph objects (attributes only) ---------------------------------------


@dataclass(frozen=True)
class RobotDims:
    """R, r, r_f, r_e (m) and the arm directions φ_i (rad)."""

    base_radius: float
    platform_radius: float
    upper_arm: float
    lower_arm: float
    arm_angles: tuple[float, float, float] = (0.0, TWO_PI / 3.0, 2.0 * TWO_PI / 3.0)

    @classmethod
    def of(cls, robot: Any) -> RobotDims:
        """From a ``RobotDims`` or anything with the same attributes (a ``deltaph.DeltaRobot``)."""
        if isinstance(robot, RobotDims):
            return robot
        return cls(
            float(robot.base_radius),
            float(robot.platform_radius),
            float(robot.upper_arm),
            float(robot.lower_arm),
            tuple(float(a) for a in robot.arm_angles),  # type: ignore[arg-type]
        )


@dataclass(frozen=True)
class DynParams:
    """Codourey's lumped model's parameters (kg, kg·m², m, m/s²), as the Rust core's dynamics module
    docs (rust/robot/dynamics.rs) describe them."""

    arm_inertia: float
    arm_mass: float
    arm_com: float
    elbow_mass: float
    forearm_mass: float
    platform_mass: float
    payload: float = 0.0
    forearm_split: float = 2.0 / 3.0
    gravity: float = 9.81

    @classmethod
    def of(cls, dyn: Any) -> DynParams:
        """From a ``DynParams`` or anything with the same attributes (a ``deltaph.DeltaDynamics``)."""
        if isinstance(dyn, DynParams):
            return dyn
        return cls(*(float(getattr(dyn, f.name)) for f in dataclasses.fields(cls)))

    @property
    def moving_mass(self) -> float:
        """m = platform + payload + 3·(1 − split)·forearm, the point mass at the TCP."""
        return self.platform_mass + self.payload + 3.0 * (1.0 - self.forearm_split) * self.forearm_mass

    def lumped_inertia(self, upper_arm: float) -> float:
        """I_b = arm_inertia + (elbow_mass + split·forearm_mass)·r_f²."""
        return self.arm_inertia + (self.elbow_mass + self.forearm_split * self.forearm_mass) * upper_arm**2

    def arm_moment(self, upper_arm: float) -> float:
        """arm_mass·arm_com + (elbow_mass + split·forearm_mass)·r_f (kg·m): U_arms = −g·moment·Σ sin θ_i."""
        return self.arm_mass * self.arm_com + (self.elbow_mass + self.forearm_split * self.forearm_mass) * upper_arm


def limit_pairs(spec: Any) -> np.ndarray | None:
    """A limits attribute (``((lo, hi), (lo, hi), (lo, hi))`` or None) as a (3, 2) array or None."""
    if spec is None:
        return None
    arr = np.asarray(spec, dtype=np.float64)
    if arr.shape != (3, 2):
        raise ValueError(f"expected ((lo, hi),)*3 limit pairs, got shape {arr.shape}")
    return arr


# --- kinematics -----------------------------------------------------------------------------------


def _as_points(p: Any) -> np.ndarray:
    pts = np.asarray(p, dtype=np.float64)
    return pts.reshape(1, 3) if pts.shape == (3,) else pts


def _arm_frames(dims: RobotDims) -> tuple[np.ndarray, np.ndarray]:
    phi = np.asarray(dims.arm_angles, dtype=np.float64)
    return np.cos(phi), np.sin(phi)


def inverse_kinematics(robot_dims: Any, p: Any, unreachable: str = "nan") -> np.ndarray:
    """Joint angles θ (N, 3) (rad) of platform positions p (N, 3) or (3,) (m), elbow out.

    In arm i's vertical plane, with ρ = p·(cos φ, sin φ, 0), σ = p·(−sin φ, cos φ, 0) and
    d = ρ − (R − r), the elbow-to-platform-joint vector is (d − r_f cos θ, σ, z + r_f sin θ) and
    its length r_e gives A cos θ + B sin θ = K with A = 2 r_f d, B = −2 r_f z, K = d² + σ² + z² +
    r_f² − r_e². With M = √(A² + B²) and β = atan2(B, A), θ = β ± atan2(√(M² − K²), K); for z < 0
    (B > 0) the minus sign has the larger cos θ (the elbow farther out). A point with M² < K² or
    z ≥ 0 is unreachable: its row is NaN (``unreachable="nan"``) or a ValueError is raised
    (``unreachable="raise"``).
    """
    d = RobotDims.of(robot_dims)
    pts = _as_points(p)
    c, s = _arm_frames(d)
    x, y, z = pts[:, 0:1], pts[:, 1:2], pts[:, 2:3]
    rho = x * c + y * s
    sig = -x * s + y * c
    dd = rho - (d.base_radius - d.platform_radius)
    rf, re = d.upper_arm, d.lower_arm
    a = 2.0 * rf * dd
    b = -2.0 * rf * np.broadcast_to(z, dd.shape)
    k = dd * dd + sig * sig + z * z + rf * rf - re * re
    disc = a * a + b * b - k * k
    bad = ~(disc >= 0.0) | ~(z < 0.0)
    with np.errstate(invalid="ignore"):
        theta = np.arctan2(b, a) - np.arctan2(np.sqrt(np.where(bad, 0.0, disc)), k)
    theta = np.where(bad, np.nan, theta)
    if unreachable == "raise" and bool(np.isnan(theta).any()):
        row = int(np.argwhere(np.isnan(theta).any(axis=1))[0, 0])
        raise ValueError(f"point {pts[row].tolist()} m is outside the workspace (or not below the base plane)")
    return theta


def _arm_vectors(d: RobotDims, pts: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_i = p − (R − r) n_i − r_f u_i (elbow to platform joint), u_i and u_i' = ∂u_i/∂θ_i, each (N, 3 arms, 3)."""
    c, s = _arm_frames(d)
    ct, st = np.cos(theta), np.sin(theta)
    u = np.stack([c * ct, s * ct, -st], axis=-1)
    du = np.stack([-c * st, -s * st, -ct], axis=-1)
    n = np.stack([c, s, np.zeros(3)], axis=-1)  # (3 arms, 3)
    q = pts[:, None, :] - (d.base_radius - d.platform_radius) * n[None] - d.upper_arm * u
    return q, u, du


def _arm_q(d: RobotDims, pts: np.ndarray, theta: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``_arm_vectors``' q_i as three (N, 3 arms) component arrays, and q_i·u_i' (N, 3), with fewer
    temporaries (the resample's inner loop)."""
    c, s = _arm_frames(d)
    ct, st = np.cos(theta), np.sin(theta)
    off, rf = d.base_radius - d.platform_radius, d.upper_arm
    radial = off + rf * ct
    qx = pts[:, 0:1] - c * radial
    qy = pts[:, 1:2] - s * radial
    qz = pts[:, 2:3] + rf * st
    return (qx, qy, qz), -st * (c * qx + s * qy) - ct * qz


def jacobian(robot_dims: Any, p: Any, theta: np.ndarray | None = None) -> np.ndarray:
    """J (N, 3, 3) with θ̇ = J ṗ: from |q_i|² = r_e², θ̇_i = q_i·ṗ / (r_f q_i·u_i')."""
    d = RobotDims.of(robot_dims)
    pts = _as_points(p)
    th = inverse_kinematics(d, pts) if theta is None else np.asarray(theta, dtype=np.float64).reshape(-1, 3)
    q, _, du = _arm_vectors(d, pts, th)
    den = d.upper_arm * np.einsum("nij,nij->ni", q, du)
    return q / den[..., None]


def arm_singularity(robot_dims: Any, p: Any, theta: np.ndarray | None = None) -> np.ndarray:
    """|q̂_i·u_i'| (N, 3): 0 when upper and lower arm i are collinear (deltaph's ``SINGULARITY_TOL`` measure)."""
    d = RobotDims.of(robot_dims)
    pts = _as_points(p)
    th = inverse_kinematics(d, pts) if theta is None else np.asarray(theta, dtype=np.float64).reshape(-1, 3)
    q, _, du = _arm_vectors(d, pts, th)
    return np.abs(np.einsum("nij,nij->ni", q, du)) / np.linalg.norm(q, axis=-1)


def joint_motion(robot_dims: Any, p: Any, v: Any, a: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ, θ̇, θ̈) analytically (used by the self-test only; ``resample`` differentiates numerically).

    Differentiating |q_i|² = r_e² twice, with q̇ = ṗ − r_f u' θ̇ and u'' = −u:
    θ̈_i = (q·p̈ + r_f θ̇² q·u + |q̇|²)/(r_f q·u').
    """
    d = RobotDims.of(robot_dims)
    pts, vel, acc = _as_points(p), _as_points(v), _as_points(a)
    th = inverse_kinematics(d, pts)
    q, u, du = _arm_vectors(d, pts, th)
    den = d.upper_arm * np.einsum("nij,nij->ni", q, du)
    om = np.einsum("nij,nj->ni", q, vel) / den
    qd = vel[:, None, :] - d.upper_arm * du * om[..., None]
    num = np.einsum("nij,nj->ni", q, acc) + d.upper_arm * om**2 * np.einsum("nij,nij->ni", q, u) + np.einsum("nij,nij->ni", qd, qd)
    return th, om, num / den


# --- dynamics (Codourey's lumped model, as the Rust core's dynamics module docs describe it) ------


def jp_transpose_apply(jac: np.ndarray, f: np.ndarray) -> np.ndarray:
    """J_pᵀ f = (J⁻¹)ᵀ f = the solution x of Jᵀ x = f, per row, by Cramer's rule on the rows J_i
    of J: x = (f·(J_1×J_2), f·(J_2×J_0), f·(J_0×J_1)) / (J_0·(J_1×J_2)). Inf/NaN at a singular J."""
    j0, j1, j2 = jac[:, 0, :], jac[:, 1, :], jac[:, 2, :]
    c0, c1, c2 = np.cross(j1, j2), np.cross(j2, j0), np.cross(j0, j1)
    det = np.einsum("ni,ni->n", j0, c0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([np.einsum("ni,ni->n", f, c) for c in (c0, c1, c2)], axis=1) / det[:, None]


def torques(
    dyn_params: Any,
    robot_dims: Any,
    p: Any,
    a: Any,
    theta: np.ndarray,
    omega: np.ndarray | None = None,
    alpha: Any = None,
    jac: np.ndarray | None = None,
) -> np.ndarray:
    """Motor torques (N, 3) (N·m, positive turning the arm down): τ = I_b·θ̈ + ∂U_arms/∂θ + J_pᵀ·m·(p̈ − g).

    ``U_arms = −g·moment·Σ sin θ_i`` so ∂U_arms/∂θ_i = −g·moment·cos θ_i; g = (0, 0, −g);
    J_p = ∂p/∂θ = J⁻¹ with this module's own J (``jac`` if given), so J_pᵀ f solves Jᵀ x = f.
    ``omega`` is accepted for symmetry and unused: the lumped model has no velocity term beyond
    what θ̈ and p̈ carry. ``a`` None means p̈ = 0 and ``alpha`` None θ̈ = 0 (both: the static,
    gravity torque).
    """
    del omega
    d, m = RobotDims.of(robot_dims), DynParams.of(dyn_params)
    pts = _as_points(p)
    acc = np.zeros_like(pts) if a is None else _as_points(a)
    th = np.asarray(theta, dtype=np.float64).reshape(-1, 3)
    al = np.zeros_like(th) if alpha is None else np.asarray(alpha, dtype=np.float64).reshape(-1, 3)
    force = m.moving_mass * (acc - np.array([0.0, 0.0, -m.gravity]))
    jp_t_f = jp_transpose_apply(jacobian(d, pts, th) if jac is None else jac, force)
    gravity_arms = -m.gravity * m.arm_moment(d.upper_arm) * np.cos(th)
    return m.lumped_inertia(d.upper_arm) * al + gravity_arms + jp_t_f


def static_torques(dyn_params: Any, robot_dims: Any, p: Any, theta: np.ndarray | None = None) -> np.ndarray:
    """The torque holding the robot at rest at p: ∂U_arms/∂θ − J_pᵀ·m·g."""
    pts = _as_points(p)
    th = inverse_kinematics(robot_dims, pts) if theta is None else theta
    return torques(dyn_params, robot_dims, pts, None, th, None, None)


# --- the 100 kHz resample -------------------------------------------------------------------------


@dataclass
class Channel:
    """Running extremes of one channel: ``max``/``min`` and the times ``t_max``/``t_min`` where they
    occur, (3,) arrays for joint channels, 0-d for the TCP's norms."""

    max: np.ndarray
    min: np.ndarray
    t_max: np.ndarray
    t_min: np.ndarray

    @classmethod
    def empty(cls, width: int) -> Channel:
        shape = (width,) if width > 1 else ()
        return cls(np.full(shape, -np.inf), np.full(shape, np.inf), np.full(shape, np.nan), np.full(shape, np.nan))

    def update(self, values: np.ndarray, times: np.ndarray) -> None:
        if values.shape[0] == 0:
            return
        vals = values if values.ndim == 2 else values[:, None]
        if bool(np.isnan(vals).any()):
            if bool(np.isnan(vals).all(axis=0).any()):
                return
            i_hi, i_lo = np.nanargmax(vals, axis=0), np.nanargmin(vals, axis=0)
        else:
            i_hi, i_lo = np.argmax(vals, axis=0), np.argmin(vals, axis=0)
        cols = np.arange(vals.shape[1])
        hi, lo = vals[i_hi, cols], vals[i_lo, cols]
        mx, mn = np.atleast_1d(self.max), np.atleast_1d(self.min)
        tmx, tmn = np.atleast_1d(self.t_max), np.atleast_1d(self.t_min)
        up, down = hi > mx, lo < mn
        mx, tmx = np.where(up, hi, mx), np.where(up, times[i_hi], tmx)
        mn, tmn = np.where(down, lo, mn), np.where(down, times[i_lo], tmn)
        shape = self.max.shape
        self.max, self.min, self.t_max, self.t_min = mx.reshape(shape), mn.reshape(shape), tmx.reshape(shape), tmn.reshape(shape)

    def update_sides(self, hi: np.ndarray, t_hi: np.ndarray, lo: np.ndarray, t_lo: np.ndarray) -> None:
        """Like ``update`` with separate candidates (and times) for the max and the min side."""
        if hi.shape[0] == 0:
            return
        cols = np.arange(hi.shape[1])
        i_hi, i_lo = np.argmax(hi, axis=0), np.argmin(lo, axis=0)
        v_hi, v_lo = hi[i_hi, cols], lo[i_lo, cols]
        up, down = v_hi > self.max, v_lo < self.min
        self.max, self.t_max = np.where(up, v_hi, self.max), np.where(up, t_hi[i_hi, cols], self.t_max)
        self.min, self.t_min = np.where(down, v_lo, self.min), np.where(down, t_lo[i_lo, cols], self.t_min)

    def peak(self) -> np.ndarray:
        """max(|max|, |min|)."""
        return np.maximum(np.abs(self.max), np.abs(self.min))


@dataclass
class Extremes:
    """What ``resample`` found: per-channel running extremes (``channels``: theta, omega, alpha,
    jerk, tcp_speed, tcp_accel, tcp_jerk, and with dynamics torque and torque_static), the sample
    count, the first time of an unreachable sample (NaN if none), and, with dynamics and torque
    limits, ``torque_x`` (3, 2): per joint and side (lo, hi) the largest x = 1/k² at which the
    motion slowed k times keeps τ_static + τ_dyn·x inside the range at every sample (+inf when
    nothing binds, ≤ 0 when the static torque alone reaches the limit)."""

    duration: float
    rate_hz: float
    samples: int = 0
    channels: dict[str, Channel] = field(default_factory=dict)
    unreachable_at: float = float("nan")
    torque_limits: np.ndarray | None = None
    torque_x: np.ndarray | None = None
    min_arm_measure: float = float("inf")
    jerk_strides: tuple[int, ...] = JERK_STRIDES
    noise: dict[str, Any] = field(default_factory=lambda: {"theta": np.zeros(3), "p": 0.0})

    def __getitem__(self, name: str) -> Channel:
        return self.channels[name]

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"duration": self.duration, "rate_hz": self.rate_hz, "samples": self.samples}
        for k, ch in self.channels.items():
            out[k] = {"max": np.asarray(ch.max).tolist(), "min": np.asarray(ch.min).tolist(), "t_max": np.asarray(ch.t_max).tolist()}
        out["unreachable_at"] = None if math.isnan(self.unreachable_at) else self.unreachable_at
        out["min_arm_measure"] = self.min_arm_measure
        out["jerk_strides"] = list(self.jerk_strides)
        out["noise"] = {k: np.asarray(v).tolist() for k, v in self.noise.items()}
        return out


def _torque_x_bound(ts: np.ndarray, td: np.ndarray, lims: np.ndarray) -> np.ndarray:
    """(3, 2): per joint and side, min over samples of the largest x with lo ≤ τ_s + τ_d·x ≤ hi."""
    out = np.full((3, 2), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for j in range(3):
            lo, hi = lims[j]
            s, dd = ts[:, j], td[:, j]
            for side, bound, push in ((0, lo, dd < 0.0), (1, hi, dd > 0.0)):
                outside = (s > hi) | (s < lo) if side == 1 else (s < lo) | (s > hi)
                if bool(outside.any()):
                    out[j, side] = -np.inf
                    continue
                x = np.where(push, (bound - s) / np.where(push, dd, 1.0), np.inf)
                out[j, side] = min(out[j, side], float(np.min(x))) if x.size else out[j, side]
    return out


def resample(
    traj: Any,
    robot_dims: Any,
    rate_hz: float = RATE_HZ,
    dynamics: Any = None,
    torque_limits: Any = None,
    chunk: int = CHUNK,
    jerk_strides: tuple[int, ...] = JERK_STRIDES,
) -> Extremes:
    """The extremes of ``traj`` on a uniform grid t_k = k/rate: every tick of
    ``np.arange(0, T, 1/rate)`` and ``2·max(jerk_strides) + 2`` more at rest on either side, plus θ
    at T itself.

    Positions come only from ``traj.sample(times)[0]``; θ from ``inverse_kinematics``; θ̇, θ̈ and
    the TCP's |ṗ|, |p̈| from the 100 kHz mean-value stencils of the module docstring; θ⃛ and |p⃛|
    from the third-difference stencil at each step H = m/rate of ``jerk_strides``, evaluated at every
    tick, less the local noise bound, the largest of these lower bounds kept (module docstring:
    "Sampling noise"). With ``dynamics`` the torques of ``torques`` at every tick, split into the
    static part and the rest (which scales 1/k² under a k-fold time stretch); with
    ``torque_limits`` (a limits attribute, ``((lo, hi),)*3``) also the stretch bound ``torque_x``.
    The grid is processed in chunks of ``chunk`` samples keeping running extremes only, so a 300 s
    motion at 100 kHz (3e7 samples) needs the memory of one chunk.
    """
    dims = RobotDims.of(robot_dims)
    dyn = None if dynamics is None else DynParams.of(dynamics)
    lims = limit_pairs(torque_limits)
    strides = tuple(int(m) for m in jerk_strides)
    if not strides or min(strides) < 1:
        raise ValueError(f"jerk_strides must be positive tick counts, got {jerk_strides}")
    big_m = max(strides)
    t_end = float(traj.duration)
    h = 1.0 / float(rate_hz)
    k_lo, k_hi = -(2 * big_m + 2), int(math.ceil(t_end * rate_hz)) + 2 * big_m + 2
    ex = Extremes(t_end, float(rate_hz), jerk_strides=strides)
    names = ["theta", "omega", "alpha", "jerk", "tcp_speed", "tcp_accel", "tcp_jerk"] + (["torque", "torque_static"] if dyn else [])
    for n in names:
        ex.channels[n] = Channel.empty(1 if n.startswith("tcp") else 3)
    if dyn is not None and lims is not None:
        ex.torque_limits, ex.torque_x = lims, np.full((3, 2), np.inf)
    # Centres c run over [k_lo + M, k_hi − 2M] (M the largest stride); a chunk of centres
    # [c0, c1) needs the samples [c0 − M, c1 + 2M).
    c0, c_end = k_lo + big_m, k_hi - 2 * big_m + 1
    while c0 < c_end:
        c1 = min(c0 + chunk, c_end)
        ts = np.arange(c0 - big_m, c1 + 2 * big_m) * h
        p = np.asarray(traj.sample(ts)[0], dtype=np.float64)
        th = inverse_kinematics(dims, p)
        _accumulate(ex, dims, dyn, lims, ts, p, th, h, c1 - c0)
        c0 = c1
    ex.samples = k_hi - k_lo + 1
    p_end = np.asarray(traj.sample(np.array([t_end]))[0], dtype=np.float64)
    ex.channels["theta"].update(inverse_kinematics(dims, p_end), np.array([t_end]))
    return ex


def _local_sigma(x: np.ndarray) -> np.ndarray:
    """Per sample and column, a robust estimate of the standard deviation of the sampling noise e
    of x = f + e: median|Δ⁶x|/(0.6745·√924) over windows of ``NOISE_WINDOW`` samples, the largest
    of each window and its two neighbours. The sixth difference of a Delta's motion at 100 kHz is
    far below round-off, and a jerk jump touches only 7 consecutive values, which the median
    ignores (a jump-dense window only inflates the estimate: the safe side)."""
    n, cols = x.shape
    d6 = np.abs(np.diff(x, 6, axis=0))
    if d6.shape[0] < 1:
        return np.zeros((n, cols))
    w = NOISE_WINDOW
    nw = max(1, -(-d6.shape[0] // w))
    # The last window is filled up with its own last values (a median of mostly real samples).
    full = np.concatenate([d6, np.repeat(d6[-1:], nw * w - d6.shape[0], axis=0)])
    med = np.median(full.reshape(nw, w, cols), axis=1)
    wide = np.maximum(med, np.maximum(np.vstack([med[:1], med[:-1]]), np.vstack([med[1:], med[-1:]])))
    idx = np.minimum(np.maximum(np.arange(n) - 3, 0) // w, nw - 1)
    return wide[idx] / (0.6745 * math.sqrt(924.0))


def _accumulate(
    ex: Extremes,
    dims: RobotDims,
    dyn: DynParams | None,
    lims: np.ndarray | None,
    ts: np.ndarray,
    p: np.ndarray,
    th: np.ndarray,
    h: float,
    n: int,
) -> None:
    """One chunk: samples ts[0 .. n + 3M), centres ts[M .. M + n); updates the running extremes."""
    big_m = max(ex.jerk_strides)
    bad = np.isnan(th).any(axis=1)
    if bool(bad.any()) and math.isnan(ex.unreachable_at):
        ex.unreachable_at = float(ts[np.argmax(bad)])
    i = slice(big_m, big_m + n)
    lo1, hi1 = slice(big_m - 1, big_m + n - 1), slice(big_m + 1, big_m + n + 1)
    tc = ts[i]
    ex.channels["theta"].update(th[i], tc)
    om = (th[hi1] - th[lo1]) / (2.0 * h)
    al = (th[hi1] - 2.0 * th[i] + th[lo1]) / (h * h)
    vel = (p[hi1] - p[lo1]) / (2.0 * h)
    acc = (p[hi1] - 2.0 * p[i] + p[lo1]) / (h * h)
    ex.channels["omega"].update(om, tc)
    ex.channels["alpha"].update(al, tc)
    ex.channels["tcp_speed"].update(np.linalg.norm(vel, axis=1), tc)
    ex.channels["tcp_accel"].update(np.linalg.norm(acc, axis=1), tc)
    sig_th = _local_sigma(np.where(np.isnan(th), 0.0, th))
    sig_p = np.max(_local_sigma(p), axis=1)
    ex.noise["theta"] = np.maximum(ex.noise["theta"], np.max(sig_th, axis=0))
    ex.noise["p"] = max(ex.noise["p"], float(np.max(sig_p)))
    jerk_hi = np.full((n, 3), -np.inf)
    jerk_lo = np.full((n, 3), np.inf)
    tcp_j = np.full(n, -np.inf)
    t_hi, t_lo, t_tcp = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    for m in ex.jerk_strides:
        # θ(t+2H) − 3θ(t+H) + 3θ(t) − θ(t−H) over H³ with H = m·h, the centre t the left point.
        a, b, c, d = slice(big_m - m, big_m - m + n), i, slice(big_m + m, big_m + m + n), slice(big_m + 2 * m, big_m + 2 * m + n)
        big_h3 = (m * h) ** 3
        je = (th[d] - 3.0 * th[c] + 3.0 * th[b] - th[a]) / big_h3
        jp = np.linalg.norm((p[d] - 3.0 * p[c] + 3.0 * p[b] - p[a]) / big_h3, axis=1)
        # The noise of the stencil: Σ|c_i|·|e_i| ≤ 8·max|e| ≤ NOISE_SIGMAS·√20 σ (Gaussian model).
        bound_th = NOISE_SIGMAS * math.sqrt(20.0) * np.maximum(sig_th[a], sig_th[d]) / big_h3
        bound_p = NOISE_SIGMAS * math.sqrt(20.0 * 3.0) * np.maximum(sig_p[a], sig_p[d]) / big_h3
        t_m = tc + 0.5 * m * h
        cand_hi, cand_lo, cand_p = je - bound_th, je + bound_th, jp - bound_p
        up, down, upp = cand_hi > jerk_hi, cand_lo < jerk_lo, cand_p > tcp_j
        jerk_hi, t_hi = np.where(up, cand_hi, jerk_hi), np.where(up, t_m[:, None], t_hi)
        jerk_lo, t_lo = np.where(down, cand_lo, jerk_lo), np.where(down, t_m[:, None], t_lo)
        tcp_j, t_tcp = np.where(upp, cand_p, tcp_j), np.where(upp, t_m, t_tcp)
        if m == 1:
            ex.noise["jerk_bound_stride1"] = np.maximum(ex.noise.get("jerk_bound_stride1", np.zeros(3)), np.max(bound_th, axis=0))
            ex.noise["tcp_jerk_bound_stride1"] = max(ex.noise.get("tcp_jerk_bound_stride1", 0.0), float(np.max(bound_p)))
    # A lower bound of the max may sit below a lower bound of the min near zero jerk: that is fine,
    # both are bounds on the true extremes of their own side.
    ch = ex.channels["jerk"]
    ch.update_sides(jerk_hi, t_hi, jerk_lo, t_lo)
    ex.channels["tcp_jerk"].update(np.maximum(tcp_j, 0.0), t_tcp)
    q, qdu = _arm_q(dims, p[i], th[i])
    with np.errstate(invalid="ignore"):
        measure = np.abs(qdu) / np.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)
    ok = ~bad[i]
    if bool(ok.any()):
        ex.min_arm_measure = min(ex.min_arm_measure, float(np.min(measure[ok])))
    if dyn is None:
        return
    jac = np.stack(q, axis=-1) / (dims.upper_arm * qdu)[..., None]
    tau_s = torques(dyn, dims, p[i], None, th[i], None, None, jac=jac)
    tau = torques(dyn, dims, p[i], acc, th[i], om, al, jac=jac)
    ex.channels["torque"].update(tau, tc)
    ex.channels["torque_static"].update(tau_s, tc)
    if lims is not None and ex.torque_x is not None:
        fin = np.isfinite(tau).all(axis=1)
        ex.torque_x = np.minimum(ex.torque_x, _torque_x_bound(tau_s[fin], (tau - tau_s)[fin], lims))


# --- limit use and the stretch a motion needs -----------------------------------------------------


def _used(vmax: float, vmin: float, lo: float, hi: float) -> tuple[float, float]:
    """(used on side lo, used on side hi). With lo < 0 < hi the use from zero (the physical sense:
    a peak of −2 against the range (−2, 5) is 100 % used): max(vmax, 0)/hi and min(vmin, 0)/lo. A
    range that does not contain 0 (a position range (0.1, 1.5), never a rate's) by its middle:
    (v − mid)/(limit − mid), ≤ 1 exactly when the value is in the range."""
    if lo < 0.0 < hi:
        return min(vmin, 0.0) / lo, max(vmax, 0.0) / hi
    mid = 0.5 * (lo + hi)
    return (vmin - mid) / (lo - mid), (vmax - mid) / (hi - mid)


def usage(extremes: Extremes, limits: Any, tcp: Any = None, torque: bool = True) -> dict[str, float]:
    """Every limit's used fraction, keyed ``"<quantity>[<joint 1-3>].<lo|hi>"`` (joint limits, and
    torque with ``torque`` and a resample with dynamics) and ``"tcp_<speed|acceleration|jerk>"``.
    ``limits`` is JointLimits-like (``position``, ``velocity``, ``acceleration``, ``jerk``,
    ``torque`` attributes, each ``((lo, hi),)*3`` or None); ``tcp`` has ``speed``,
    ``acceleration``, ``jerk`` (each a norm bound or None). An unreachable sample is +inf on every
    position limit."""
    out: dict[str, float] = {}
    quantities = [*QUANTITIES, "torque"] if torque else list(QUANTITIES)
    for q in quantities:
        pairs = limit_pairs(getattr(limits, q, None))
        ch = extremes.channels.get(CHANNEL_OF[q])
        if pairs is None or ch is None:
            continue
        for j in range(3):
            u_lo, u_hi = _used(float(ch.max[j]), float(ch.min[j]), float(pairs[j, 0]), float(pairs[j, 1]))
            if q == "position" and not math.isnan(extremes.unreachable_at):
                u_lo = u_hi = math.inf
            out[f"{q}[{j + 1}].lo"], out[f"{q}[{j + 1}].hi"] = u_lo, u_hi
    if tcp is not None:
        for name, (chan, _) in TCP_CHANNELS.items():
            lim = getattr(tcp, name, None)
            if lim is not None:
                out[f"tcp_{name}"] = float(extremes.channels[chan].max) / float(lim)
    return out


def worst(used: dict[str, float]) -> tuple[str, float]:
    """The most-used limit of a ``usage`` dict, ("", 0.0) when empty."""
    if not used:
        return "", 0.0
    key = max(used, key=lambda k: used[k])
    return key, used[key]


def stretch_needed(extremes: Extremes, limits: Any, tcp: Any = None, torque: bool = True) -> float:
    """The smallest k ≥ 1 such that the motion run k times slower meets every limit: velocity
    use scales 1/k, acceleration 1/k², jerk 1/k³ (joint and TCP alike); the torque
    τ_static + τ_dyn/k² from ``extremes.torque_x`` (the resample must have had ``dynamics`` and
    the same ``limits.torque``). +inf when no k does: a position limit broken, an unreachable
    sample, or a static torque at or past its limit where the motion pushes towards it."""
    used = usage(extremes, limits, tcp, torque=False)
    k = 1.0
    for key, u in used.items():
        if key.startswith("position"):
            if u > 1.0:
                return math.inf
            continue
        order = TCP_CHANNELS[key[4:]][1] if key.startswith("tcp_") else ORDER[key.split("[")[0]]
        if u > 1.0:
            k = max(k, u ** (1.0 / order))
    if torque and limit_pairs(getattr(limits, "torque", None)) is not None:
        if extremes.torque_x is None:
            raise ValueError("stretch_needed: limits.torque is set but the resample had no dynamics/torque limits")
        if not np.array_equal(extremes.torque_limits, limit_pairs(limits.torque)):
            raise ValueError("stretch_needed: the resample's torque limits differ from limits.torque")
        x = float(np.min(extremes.torque_x))
        if not x > 0.0:
            return math.inf
        if x < 1.0:
            k = max(k, 1.0 / math.sqrt(x))
    return k


# --- feasibility at rest --------------------------------------------------------------------------


@dataclass
class RestFeasibility:
    """Whether some motion along the task's path meets the limits when slow enough: every point
    reachable, the joint positions inside their limits and (with torque limits and dynamics) the
    static torque strictly inside the torque limits everywhere on the path."""

    feasible: bool
    reachable: bool
    position_ok: bool
    static_torque_ok: bool
    reason: str = ""
    worst_position_use: float = float("nan")
    worst_static_torque_use: float = float("nan")
    min_arm_measure: float = float("nan")
    path_source: str = "plan(task, 0.5)"

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def _path_trajectory(task: Any) -> tuple[Any, str]:
    """A deltaph plan of the task's door path. The geometry does not depend on the accelerations,
    so when ``plan(task, 0.5)`` refuses the speeds (a Case 1 top too short for the speed change at
    ``horizontal_accel``), a copy with a larger ``horizontal_accel`` gives the same path."""
    import deltaph

    try:
        return deltaph.plan(task, 0.5), "plan(task, 0.5)"
    except deltaph.DeltaphError as first:
        spec = task.to_dict()
        for factor in (10.0, 100.0, 1000.0):
            try:
                alt = deltaph.PickPlace(**(spec | {"horizontal_accel": spec["horizontal_accel"] * factor}))
                return deltaph.plan(alt, 0.5), f"plan(task with horizontal_accel×{factor:g}, 0.5)"
            except deltaph.DeltaphError:
                continue
        raise first


def position_and_rest_feasible(task: Any, robot: Any, limits: Any, dynamics: Any = None, rate_hz: float = RATE_HZ) -> RestFeasibility:
    """Samples the task's door path densely (``deltaph.plan(task, 0.5)`` at ``rate_hz``, positions
    only) and checks reachability, the joint position limits and, with ``limits.torque`` and
    ``dynamics``, the static torque (strictly inside: at a limit no motion can start)."""
    tr, source = _path_trajectory(task)
    dims = RobotDims.of(robot)
    pos = limit_pairs(limits.position)
    tq = limit_pairs(getattr(limits, "torque", None)) if dynamics is not None else None
    dyn = None if dynamics is None else DynParams.of(dynamics)
    t_end = float(tr.duration)
    times_all = np.append(np.arange(0.0, t_end, 1.0 / rate_hz), t_end)
    worst_pos, worst_tq, arm = 0.0, 0.0, math.inf
    reason, reachable = "", True
    for start in range(0, len(times_all), CHUNK):
        ts = times_all[start : start + CHUNK]
        p = np.asarray(tr.sample(ts)[0], dtype=np.float64)
        th = inverse_kinematics(dims, p)
        bad = np.isnan(th).any(axis=1)
        if bool(bad.any()):
            i = int(np.argmax(bad))
            reachable, reason = False, f"unreachable at t = {ts[i]:.6f} s of the 0.5 plan, p = {p[i].round(6).tolist()}"
            break
        arm = min(arm, float(np.min(arm_singularity(dims, p, th))))
        for j in range(3):
            lo, hi = pos[j]
            u = max(_used(float(th[:, j].max()), float(th[:, j].min()), lo, hi))
            if u > worst_pos:
                worst_pos = u
                if u > 1.0 and not reason:
                    reason = f"joint {j + 1} position {th[:, j].min():.4f}..{th[:, j].max():.4f} rad outside [{lo:g}, {hi:g}]"
        if tq is not None and dyn is not None:
            ts_tau = static_torques(dyn, dims, p, th)
            for j in range(3):
                lo, hi = tq[j]
                u = max(_used(float(np.max(ts_tau[:, j])), float(np.min(ts_tau[:, j])), lo, hi))
                if not np.isfinite(ts_tau[:, j]).all():
                    u = math.inf
                if u > worst_tq:
                    worst_tq = u
                    if u >= 1.0 and not reason:
                        reason = (
                            f"joint {j + 1} static torque {ts_tau[:, j].min():.4f}..{ts_tau[:, j].max():.4f} N·m reaches [{lo:g}, {hi:g}]"
                        )
    position_ok = bool(reachable and worst_pos <= 1.0)
    static_ok = bool(reachable and (tq is None or worst_tq < 1.0))
    return RestFeasibility(
        feasible=reachable and position_ok and static_ok,
        reachable=reachable,
        position_ok=position_ok,
        static_torque_ok=static_ok,
        reason=reason,
        worst_position_use=worst_pos,
        worst_static_torque_use=worst_tq if tq is not None else float("nan"),
        min_arm_measure=arm,
        path_source=source,
    )


# --- self-test: cross-checks against deltaph ------------------------------------------------------


def _random_reachable(robot: Any, rng: np.random.Generator, n: int) -> np.ndarray:
    d = RobotDims.of(robot)
    reach = d.upper_arm + d.lower_arm
    out: list[np.ndarray] = []
    while len(out) < n:
        p = np.array([rng.uniform(-0.6, 0.6) * reach, rng.uniform(-0.6, 0.6) * reach, -rng.uniform(0.05, 1.0) * reach])
        th = inverse_kinematics(d, p)[0]
        if np.isfinite(th).all() and np.all(np.abs(th) < 1.4) and float(arm_singularity(d, p)[0].min()) > 1e-2:
            out.append(p)
    return np.array(out)


def _self_test() -> None:  # noqa: C901  (a list of independent checks)
    import deltaph

    rng = np.random.default_rng(20240611)
    worst_ik, worst_tau, worst_alpha = 0.0, 0.0, 0.0
    for trial in range(20):
        mount = rng.uniform(0.0, TWO_PI)
        angles = tuple(float((mount + k * TWO_PI / 3.0) % TWO_PI) for k in range(3))
        robot = deltaph.DeltaRobot(rng.uniform(0.1, 0.25), rng.uniform(0.03, 0.08), rng.uniform(0.2, 0.45), rng.uniform(0.6, 1.1), angles)
        dyn = deltaph.DeltaDynamics(
            rng.uniform(0.005, 0.05), rng.uniform(0.1, 0.6), rng.uniform(0.1, 0.2), rng.uniform(0.01, 0.1),
            rng.uniform(0.05, 0.3), rng.uniform(0.1, 0.5), rng.uniform(0.0, 1.0),
        )  # fmt: skip
        pts = _random_reachable(robot, rng, 200)
        mine = inverse_kinematics(robot, pts)
        theirs = np.array(robot.inverse(pts))
        worst_ik = max(worst_ik, float(np.max(np.abs(mine - theirs))))
        v, a = rng.normal(0, 2.0, pts.shape), rng.normal(0, 30.0, pts.shape)
        _, om, al = joint_motion(robot, pts, v, a)
        _, om_d, al_d = robot.joint_motion(pts, v, a)
        worst_alpha = max(worst_alpha, float(np.max(np.abs(al - al_d) / (1.0 + np.abs(al_d)))))
        tau = torques(dyn, robot, pts, a, mine, om, al)
        tau_d = np.array(dyn.torques(robot, pts, v, a))
        worst_tau = max(worst_tau, float(np.max(np.abs(tau - tau_d) / np.maximum(np.abs(tau_d), 1e-3 * np.abs(tau_d).max()))))
        if trial == 0:
            far = np.array([[0.0, 0.0, -3.0], [0.0, 0.0, 0.1]])
            assert np.isnan(inverse_kinematics(robot, far)).all(), "unreachable points must be NaN"
            try:
                inverse_kinematics(robot, far, unreachable="raise")
                raise AssertionError("unreachable='raise' did not raise")
            except ValueError:
                pass
    print(f"IK vs robot.inverse: max |Δθ| = {worst_ik:.2e} rad over 4000 random reachable points (need ≤ 1e-9)")
    print(f"θ̈ vs robot.joint_motion: max relative = {worst_alpha:.2e}")
    print(f"torques vs DeltaDynamics.torques: max relative = {worst_tau:.2e} (need ≤ 1e-6)")
    assert worst_ik <= 1e-9 and worst_tau <= 1e-6 and worst_alpha <= 1e-8

    # The 100 kHz finite differences against deltaph's exact extremes on a paper plan.
    robot = deltaph.DeltaRobot.paper()
    task = deltaph.PickPlace(
        pick=(-0.140, 0.0, -0.780),
        place=(0.140, 0.0, -0.775),
        clearance_z=-0.750,
        transition=0.020,
        vertical_accel=15.0,
        horizontal_accel=30.0,
    )
    dyn = deltaph.DeltaDynamics(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1)
    traj = deltaph.plan(task, 0.5)
    ex = resample(traj, robot, dynamics=dyn, torque_limits=((-30.0, 30.0),) * 3, chunk=7919)  # an odd chunk: the seams are exercised
    exact = traj.joint_extremes(robot, 1000.0, dyn, True)
    for q, row in (("theta", 0), ("omega", 1), ("alpha", 2), ("jerk", 3), ("torque", 4)):
        peak_fd = ex[q].peak()
        peak_exact = np.maximum(np.abs(exact.max[row]), np.abs(exact.min[row]))
        rel = (peak_fd - peak_exact) / peak_exact
        print(f"{q:6s} 100 kHz peak / exact peak − 1 per joint: " + ", ".join(f"{r:+.2e}" for r in rel))
        assert np.all(rel <= 1e-6) and np.all(rel >= -(5e-3 if q == "jerk" else 1e-5)), q
    # Chunking does not change anything.
    ex2 = resample(traj, robot, dynamics=dyn, torque_limits=((-30.0, 30.0),) * 3)
    for q in ex.channels:
        # The jerk channels' noise correction depends on the windows of the noise estimate, which
        # the chunk seams move: equal to within the stride-1 noise bound.
        tol = (
            float(np.max(ex.noise["jerk_bound_stride1"]))
            if q == "jerk"
            else ex.noise["tcp_jerk_bound_stride1"]
            if q == "tcp_jerk"
            else 1e-9
        )
        assert np.allclose(ex[q].max, ex2[q].max, rtol=1e-12, atol=tol) and np.allclose(ex[q].min, ex2[q].min, rtol=1e-12, atol=tol), q
    # The stretch: a motion run k times slower (both accelerations / k²) has its rates / k^order.
    lim = deltaph.JointLimits(position=1.5, velocity=(-2.0, 5.0), acceleration=60.0, jerk=2000.0, torque=8.0)
    ex_t = resample(traj, robot, dynamics=dyn, torque_limits=lim.torque)
    k = stretch_needed(ex_t, lim, deltaph.CartesianLimits(speed=1.0))
    slow = deltaph.plan(deltaph.PickPlace(**(task.to_dict() | {"vertical_accel": 15.0 / k**2, "horizontal_accel": 30.0 / k**2})), 0.5)
    ex_s = resample(slow, robot, dynamics=dyn, torque_limits=lim.torque)
    key, u = worst(usage(ex_s, lim, deltaph.CartesianLimits(speed=1.0)))
    ratio = slow.duration / (k * traj.duration)
    print(f"stretch_needed = {k:.6f}; the slowed plan's most-used limit: {key} at {u:.6f}; slowed duration / k·T = {ratio:.12f}")
    assert abs(slow.duration / (k * traj.duration) - 1.0) < 1e-9 and 0.999 < u <= 1.0 + 1e-5
    feas = position_and_rest_feasible(task, robot, lim, dyn)
    pos_use, tq_use = feas.worst_position_use, feas.worst_static_torque_use
    print(f"feasible at rest: {feas.feasible} (position use {pos_use:.3f}, static torque use {tq_use:.3f})")
    assert feas.feasible
    assert not position_and_rest_feasible(task, robot, lim.replace(position=0.3), dyn).feasible
    assert not position_and_rest_feasible(task, robot, lim.replace(torque=0.5), dyn).static_torque_ok
    print("oracle self-test: ok")


if __name__ == "__main__":
    _self_test()
