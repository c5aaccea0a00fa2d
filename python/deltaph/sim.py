"""MuJoCo physics check of the lumped dynamics (needs mujoco: ``pip install mujoco``,
or ``pip install ".[sim]"`` from a checkout).

The seed paper checked its plans on a real robot (Figs. 12-13); this module checks them, and the
lumped torque model of ``DeltaDynamics``, on a rigid-body simulation that does not lump anything:

- three upper arms on hinge joints at the motor axes (real geometry: motor i at ``R·d_i``, axis
  along the tangent ``t_i``), each with ``arm_mass`` at ``arm_com`` and the rest of ``arm_inertia``
  (rotor and gearbox reflected) as the hinge's armature, so the inertia about the axis is exactly
  ``arm_inertia``; ``elbow_mass`` as a point body at each elbow;
- each leg's parallelogram as **one uniform rod** of mass ``forearm_mass`` and length ``r_e``
  (inertia ``m·r_e²/12`` about its centre), on a universal joint at the platform and closed at the
  elbow by a site-to-site ``connect`` equality constraint. One centre-line rod is exact for the
  parallelogram's two rods: the elbow and platform bars stay parallel to the motor axis, so both
  rods are translated copies of the centre line and their kinetic energy is the centre rod's with
  the summed mass and inertia (their spin about their own axes, free on ball joints, carries
  nothing); the universal joint differs from ball joints only by that spin, whose inertia
  (``m·rod_radius²/2``) is negligible;
- the platform on three slide joints (the parallelograms' job: it never rotates), with
  ``platform_mass`` and the ``payload`` on it;
- gravity along −z, no friction, no contacts. ``forearm_split`` is not used: the rods carry the
  forearm mass where it really is, which is what the split approximates.

``track`` plays a planned trajectory on this model with the lumped model's torques as
feed-forward plus joint PD at the servo rate, and compares the lumped torques with the simulator's
inverse dynamics along the planned motion (:func:`inverse_dynamics`: the exact closed-chain
rigid-body torques, from ``mj_inverse`` without constraints and the ``connect`` constraint
Jacobian, solved for the three motor torques and the nine constraint forces).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from deltaph._core import DeltaDynamics, DeltaRobot, Trajectory, cycle_of

F64 = NDArray[np.float64]

#: The smallest mass (kg) and inertia (kg·m²) given to a body that moves, so that MuJoCo's mass
#: matrix stays positive definite when a parameter is zero (a massless forearm, say).
MIN_MASS = 1e-6
MIN_INERTIA = 1e-9


def _leg_axes(phi: float) -> tuple[F64, F64, F64]:
    """The leg frame of arm i: radial d_i, tangent t_i (the motor axis), and z."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([c, s, 0.0]), np.array([-s, c, 0.0]), np.array([0.0, 0.0, 1.0])


def _quat(phi: float) -> str:
    """The leg frame's orientation (a rotation by φ about z) as a MuJoCo quaternion string."""
    return f"{math.cos(phi / 2)!r} 0 0 {math.sin(phi / 2)!r}"


def _v(*xs: float) -> str:
    return " ".join(repr(float(x)) for x in xs)


def build_model(
    robot: DeltaRobot,
    dyn: DeltaDynamics,
    *,
    timestep: float = 1e-4,
    rod_radius: float = 0.006,
    integrator: str = "RK4",
    solref: tuple[float, float] = (0.0005, 1.0),
    solimp: tuple[float, float, float] = (0.9999, 0.9999, 0.001),
) -> mujoco.MjModel:
    """A MuJoCo model of ``robot`` with the masses of ``dyn`` (see the module docs for what is
    modelled). Joint names: ``arm{i}`` (θ_i, the motor hinges, i = 0, 1, 2), ``rod{i}_a`` and
    ``rod{i}_b`` (the forearm's universal joint), ``platform_x/y/z`` (p); actuators ``motor{i}``
    apply N·m at the hinges, positive driving θ (arm down). ``qpos`` of the hinges and slides is θ
    and p directly, so :func:`plan_state` maps a planned state to the model's.

    Raises ``ValueError`` when ``arm_inertia < arm_mass·arm_com²`` (the arm's mass alone has more
    inertia about the axis than the total given)."""
    if not (timestep > 0 and math.isfinite(timestep)):
        raise ValueError(f"timestep must be a finite number > 0, got {timestep}")
    rf, re, big_r, r = robot.upper_arm, robot.lower_arm, robot.base_radius, robot.platform_radius
    point_inertia = dyn.arm_mass * dyn.arm_com**2
    armature = dyn.arm_inertia - point_inertia - MIN_INERTIA
    if armature < 0:
        raise ValueError(
            f"arm_inertia = {dyn.arm_inertia} kg·m² is less than arm_mass·arm_com² = {point_inertia} kg·m²: "
            "the arm's mass alone has more inertia about the motor axis; raise arm_inertia or move arm_com in"
        )
    tiny = _v(MIN_INERTIA, MIN_INERTIA, MIN_INERTIA)
    mf = max(dyn.forearm_mass, MIN_MASS)
    rod_t = mf * (re**2 / 12 + rod_radius**2 / 4)
    rod_a = max(mf * rod_radius**2 / 2, MIN_INERTIA)
    eq = f'solref="{_v(*solref)}" solimp="{_v(*solimp)}"'
    arms, rods, eqs, motors = [], [], [], []
    for i, phi in enumerate(robot.arm_angles):
        d, _, _ = _leg_axes(phi)
        elbow_body = (
            f'<body name="elbow{i}" pos="{_v(rf, 0, 0)}"><inertial pos="0 0 0" mass="{dyn.elbow_mass!r}" diaginertia="{tiny}"/></body>'
            if dyn.elbow_mass > 0
            else ""
        )
        arms.append(
            f'<body name="arm{i}" pos="{_v(*(big_r * d))}" quat="{_quat(phi)}">'
            f'<joint name="arm{i}" type="hinge" axis="0 1 0" armature="{armature!r}"/>'
            f'<inertial pos="{_v(dyn.arm_com, 0, 0)}" mass="{max(dyn.arm_mass, MIN_MASS)!r}" diaginertia="{tiny}"/>'
            f'<geom type="capsule" fromto="{_v(0, 0, 0, rf, 0, 0)}" size="0.012" rgba="0.3 0.4 0.8 1"/>'
            f'<site name="elbow{i}" pos="{_v(rf, 0, 0)}"/>{elbow_body}</body>'
        )
        rods.append(
            f'<body name="rod{i}" pos="{_v(*(r * d))}" quat="{_quat(phi)}">'
            f'<joint name="rod{i}_a" type="hinge" axis="0 1 0"/><joint name="rod{i}_b" type="hinge" axis="1 0 0"/>'
            f'<inertial pos="{_v(0, 0, re / 2)}" mass="{mf!r}" diaginertia="{_v(rod_t, rod_t, rod_a)}"/>'
            f'<geom type="capsule" fromto="{_v(0, 0, 0, 0, 0, re)}" size="{rod_radius!r}" rgba="0.7 0.7 0.7 1"/>'
            f'<site name="rod_end{i}" pos="{_v(0, 0, re)}"/></body>'
        )
        eqs.append(f'<connect name="loop{i}" site1="rod_end{i}" site2="elbow{i}" {eq}/>')
        motors.append(f'<motor name="motor{i}" joint="arm{i}"/>')
    payload = f'<body name="payload"><inertial pos="0 0 0" mass="{dyn.payload!r}" diaginertia="{tiny}"/></body>' if dyn.payload > 0 else ""
    xml = f"""<mujoco model="deltaph">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{timestep!r}" gravity="0 0 {-dyn.gravity!r}" integrator="{integrator}"><flag contact="disable"/></option>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    {"".join(arms)}
    <body name="platform" pos="0 0 0">
      <joint name="platform_x" type="slide" axis="1 0 0"/>
      <joint name="platform_y" type="slide" axis="0 1 0"/>
      <joint name="platform_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{max(dyn.platform_mass, MIN_MASS)!r}" diaginertia="{_v(1e-4, 1e-4, 1e-4)}"/>
      <geom type="cylinder" size="{_v(max(r, 0.01), 0.005)}" rgba="0.8 0.5 0.2 1"/>
      {payload}
      {"".join(rods)}
    </body>
  </worldbody>
  <equality>{"".join(eqs)}</equality>
  <actuator>{"".join(motors)}</actuator>
</mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


@dataclass(frozen=True)
class _Index:
    """qpos/qvel addresses of the model's joints."""

    arm: NDArray[np.intp]
    rod_a: NDArray[np.intp]
    rod_b: NDArray[np.intp]
    platform: NDArray[np.intp]
    arm_dof: NDArray[np.intp]
    rod_a_dof: NDArray[np.intp]
    rod_b_dof: NDArray[np.intp]
    platform_dof: NDArray[np.intp]


def _index(model: mujoco.MjModel) -> _Index:
    def q(names: list[str]) -> NDArray[np.intp]:
        return np.array([model.joint(n).qposadr[0] for n in names], dtype=np.intp)

    def v(names: list[str]) -> NDArray[np.intp]:
        return np.array([model.joint(n).dofadr[0] for n in names], dtype=np.intp)

    arm, ra, rb = [f"arm{i}" for i in range(3)], [f"rod{i}_a" for i in range(3)], [f"rod{i}_b" for i in range(3)]
    pl = ["platform_x", "platform_y", "platform_z"]
    return _Index(q(arm), q(ra), q(rb), q(pl), v(arm), v(ra), v(rb), v(pl))


@dataclass(frozen=True)
class PlanState:
    """The model's joint positions, velocities and accelerations along a planned motion: (N, nq),
    (N, nv), (N, nv) (nq = nv = 12: no ball or free joints)."""

    qpos: F64
    qvel: F64
    qacc: F64


def plan_state(model: mujoco.MjModel, robot: DeltaRobot, p: F64, v: F64, a: F64) -> PlanState:
    """Maps platform states (p, v, a), each (N, 3), to the model's (qpos, qvel, qacc): θ from the
    robot's kinematics, p on the slides, and the rods' universal-joint angles α = atan2(w_x, w_z),
    β = asin(−w_y) of the unit rod vector w = (elbow − platform joint)/r_e in the leg frame
    (d_i, t_i, z), differentiated twice analytically."""
    p, v, a = (np.atleast_2d(np.asarray(x, dtype=np.float64)) for x in (p, v, a))
    ix = _index(model)
    th, om, al = robot.joint_motion(p, v, a)
    th, om, al = np.atleast_2d(th), np.atleast_2d(om), np.atleast_2d(al)
    n = p.shape[0]
    qpos, qvel, qacc = np.zeros((n, model.nq)), np.zeros((n, model.nv)), np.zeros((n, model.nv))
    qpos[:, ix.arm], qvel[:, ix.arm_dof], qacc[:, ix.arm_dof] = th, om, al
    qpos[:, ix.platform], qvel[:, ix.platform_dof], qacc[:, ix.platform_dof] = p, v, a
    rf, re, big_r, r = robot.upper_arm, robot.lower_arm, robot.base_radius, robot.platform_radius
    for i, phi in enumerate(robot.arm_angles):
        d, t, z = _leg_axes(phi)
        c, s = np.cos(th[:, i]), np.sin(th[:, i])
        u = np.outer(c, d) - np.outer(s, z)
        psi = -np.outer(s, d) - np.outer(c, z)
        w = ((big_r - r) * d + rf * u - p) / re
        wd = (rf * psi * om[:, i : i + 1] - v) / re
        wdd = (rf * (psi * al[:, i : i + 1] - u * om[:, i : i + 1] ** 2) - a) / re
        x, y, zz = w @ d, w @ t, w @ z
        xd, yd, zd = wd @ d, wd @ t, wd @ z
        xdd, ydd, zdd = wdd @ d, wdd @ t, wdd @ z
        # α = atan2(x, z): α̇ = N/D with N = z ẋ − x ż, D = x² + z².
        num, den = zz * xd - x * zd, x * x + zz * zz
        numd, dend = zz * xdd - x * zdd, 2 * (x * xd + zz * zd)
        alpha, alpha_d, alpha_dd = np.arctan2(x, zz), num / den, (numd * den - num * dend) / den**2
        # β = asin(−y): β̇ = −ẏ/c, β̈ = −ÿ/c − ẏ²·y/c³ with c = √(1 − y²).
        cb = np.sqrt(1 - y * y)
        beta, beta_d, beta_dd = np.arcsin(-y), -yd / cb, -ydd / cb - yd * yd * y / cb**3
        qpos[:, ix.rod_a[i]], qvel[:, ix.rod_a_dof[i]], qacc[:, ix.rod_a_dof[i]] = alpha, alpha_d, alpha_dd
        qpos[:, ix.rod_b[i]], qvel[:, ix.rod_b_dof[i]], qacc[:, ix.rod_b_dof[i]] = beta, beta_d, beta_dd
    return PlanState(qpos, qvel, qacc)


def loop_violation(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """The largest distance (m) between a rod's end and its elbow at ``data``'s current kinematics."""
    return max(float(np.linalg.norm(data.site(f"rod_end{i}").xpos - data.site(f"elbow{i}").xpos)) for i in range(3))


def inverse_dynamics(model: mujoco.MjModel, robot: DeltaRobot, p: F64, v: F64, a: F64) -> F64:
    """The motor torques (N, 3) the simulated rigid-body model needs to follow (p, v, a) exactly.

    For each sample: the generalized forces of the open tree, ``M·q̈ + c(q, q̇)`` (``mj_inverse``
    with constraints disabled), must equal ``S·τ + J_cᵀ·λ`` with S selecting the three hinges and
    J_c (9 × 12) the ``connect`` constraints' Jacobian (rod end minus elbow, from ``mj_jacSite``):
    12 equations for the 3 torques and 9 constraint forces, solved exactly."""
    state = plan_state(model, robot, p, v, a)
    ix = _index(model)
    data = mujoco.MjData(model)
    saved = model.opt.disableflags
    model.opt.disableflags = saved | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    n, nv = state.qpos.shape[0], model.nv
    out = np.zeros((n, 3))
    sel = np.zeros((nv, 3))
    sel[ix.arm_dof, range(3)] = 1.0
    jp1, jp2 = np.zeros((3, nv)), np.zeros((3, nv))
    try:
        for k in range(n):
            data.qpos[:], data.qvel[:], data.qacc[:] = state.qpos[k], state.qvel[k], state.qacc[k]
            mujoco.mj_inverse(model, data)
            cols = [sel]
            for i in range(3):
                mujoco.mj_jacSite(model, data, jp1, None, model.site(f"rod_end{i}").id)
                mujoco.mj_jacSite(model, data, jp2, None, model.site(f"elbow{i}").id)
                cols.append((jp1 - jp2).T)
            out[k] = np.linalg.solve(np.hstack(cols), data.qfrc_inverse)[:3]
    finally:
        model.opt.disableflags = saved
    return out


@dataclass(frozen=True)
class TorqueAgreement:
    """The lumped model's torques against the simulator's inverse dynamics along one motion."""

    t: F64
    tau_model: F64
    tau_sim: F64
    #: max |τ_sim| over joints and samples (N·m), the scale of the shares below.
    peak_torque: float
    #: RMS of τ_model − τ_sim over joints and samples, as a share of peak_torque.
    rms_error: float
    #: max |τ_model − τ_sim|, as a share of peak_torque.
    peak_error: float


def _agreement(t: F64, tau_model: F64, tau_sim: F64) -> TorqueAgreement:
    peak = float(np.abs(tau_sim).max())
    err = tau_model - tau_sim
    return TorqueAgreement(t, tau_model, tau_sim, peak, float(np.sqrt(np.mean(err**2)) / peak), float(np.abs(err).max() / peak))


def torque_agreement(
    traj: Trajectory, robot: DeltaRobot, dyn: DeltaDynamics, rate_hz: float = 1000.0, model: mujoco.MjModel | None = None
) -> TorqueAgreement:
    """``dyn.torques`` against :func:`inverse_dynamics` of the rod model at every tick of ``traj``."""
    model = model if model is not None else build_model(robot, dyn)
    t = traj.joint_trajectory(robot, rate_hz).t
    p, v, a = traj.sample(t)
    return _agreement(t, dyn.torques(robot, p, v, a), inverse_dynamics(model, robot, p, v, a))


@dataclass(frozen=True)
class TrackResult:
    """A planned trajectory played on the MuJoCo model (see :func:`track`). Arrays are per servo
    tick: t (N,), the others (N, 3); errors in m and rad, torques in N·m."""

    t: F64
    p_plan: F64
    p_sim: F64
    theta_plan: F64
    theta_sim: F64
    #: |p_sim − p_plan| per tick.
    tcp_error: F64
    tcp_error_max: float
    tcp_error_rms: float
    joint_error_max: F64
    joint_error_rms: F64
    #: the lumped model's torques at the ticks (the feed-forward, sampled at the ticks).
    tau_model: F64
    #: the simulator's inverse dynamics along the planned motion.
    tau_sim: F64
    #: what the controller applied over each tick (feed-forward + PD).
    tau_applied: F64
    agreement: TorqueAgreement
    #: the largest rod-end-to-elbow distance seen at the ticks (m): how well the closed chain held.
    loop_violation_max: float
    feedforward: bool
    kp: F64
    kd: F64
    rate_hz: float

    def errors(self) -> dict[str, Any]:
        """The tracking errors as plain data (m, rad): TCP max and RMS, per-joint max and RMS, the
        largest loop-closure gap."""
        return {
            "tcp_error_max": self.tcp_error_max,
            "tcp_error_rms": self.tcp_error_rms,
            "joint_error_max": [float(x) for x in self.joint_error_max],
            "joint_error_rms": [float(x) for x in self.joint_error_rms],
            "loop_violation_max": self.loop_violation_max,
        }


def track(
    traj: Trajectory,
    robot: DeltaRobot,
    dyn: DeltaDynamics,
    kp: float | F64,
    kd: float | F64,
    rate_hz: float = 1000.0,
    feedforward: bool = True,
    *,
    substeps: int = 10,
    sim_dyn: DeltaDynamics | None = None,
    feedforward_torque: F64 | None = None,
) -> TrackResult:
    """Plays ``traj`` on the rod model of ``sim_dyn`` (default ``dyn``): at each servo tick k the
    drive applies ``τ = τ_ff + kp·(θ_ref − θ) + kd·(θ̇_ref − θ̇)`` held for one tick (``substeps``
    simulator steps), with θ_ref, θ̇_ref from ``traj.joint_trajectory(robot, rate_hz)`` at tick k and
    the feed-forward τ_ff = ``dyn.torques`` at the middle of the tick (what a drive with half a
    tick's lead applies; zero with ``feedforward=False``). The simulation starts at the planned
    start at rest; the TCP error is measured at every tick against ``traj.sample``.

    ``feedforward_torque`` (N − 1, 3), if given, replaces the lumped model's feed-forward over the
    N − 1 tick intervals (e.g. :func:`inverse_dynamics` at the interval midpoints, to check the
    simulator against itself)."""
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise ValueError(f"rate_hz must be a finite number > 0, got {rate_hz}")
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    kp_a, kd_a = (
        np.broadcast_to(np.asarray(kp, dtype=np.float64), (3,)).copy(),
        np.broadcast_to(np.asarray(kd, dtype=np.float64), (3,)).copy(),
    )
    dt = 1.0 / rate_hz
    model = build_model(robot, sim_dyn if sim_dyn is not None else dyn, timestep=dt / substeps)
    ix = _index(model)
    js = traj.joint_trajectory(robot, rate_hz)
    t = np.asarray(js.t)
    n = t.size
    p, v, a = traj.sample(t)
    tau_model = dyn.torques(robot, p, v, a)
    pm, vm, am = traj.sample(t[:-1] + dt / 2)
    if feedforward_torque is not None:
        tau_ff = np.asarray(feedforward_torque, dtype=np.float64)
        if tau_ff.shape != (n - 1, 3):
            raise ValueError(f"feedforward_torque must have shape ({n - 1}, 3), one row per tick interval; got {tau_ff.shape}")
    elif feedforward:
        tau_ff = dyn.torques(robot, pm, vm, am)
    else:
        tau_ff = np.zeros((n - 1, 3))
    data = mujoco.MjData(model)
    start = plan_state(model, robot, p[:1], np.zeros((1, 3)), np.zeros((1, 3)))
    data.qpos[:] = start.qpos[0]
    mujoco.mj_forward(model, data)
    p_sim, th_sim, applied = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    worst = 0.0
    for k in range(n):
        p_sim[k], th_sim[k] = data.qpos[ix.platform], data.qpos[ix.arm]
        worst = max(worst, loop_violation(model, data))
        if k == n - 1:
            break
        u = tau_ff[k] + kp_a * (js.theta[k] - data.qpos[ix.arm]) + kd_a * (js.omega[k] - data.qvel[ix.arm_dof])
        data.ctrl[:] = u
        applied[k] = u
        mujoco.mj_step(model, data, nstep=substeps)
    applied[-1] = applied[-2]
    tcp = np.linalg.norm(p_sim - p, axis=1)
    jerr = np.abs(th_sim - np.asarray(js.theta))
    agreement = _agreement(t, tau_model, inverse_dynamics(model, robot, p, v, a))
    return TrackResult(
        t=t,
        p_plan=p,
        p_sim=p_sim,
        theta_plan=np.asarray(js.theta),
        theta_sim=th_sim,
        tcp_error=tcp,
        tcp_error_max=float(tcp.max()),
        tcp_error_rms=float(np.sqrt(np.mean(tcp**2))),
        joint_error_max=jerr.max(axis=0),
        joint_error_rms=np.sqrt(np.mean(jerr**2, axis=0)),
        tau_model=tau_model,
        tau_sim=agreement.tau_sim,
        tau_applied=applied,
        agreement=agreement,
        loop_violation_max=worst,
        feedforward=feedforward,
        kp=kp_a,
        kd=kd_a,
        rate_hz=rate_hz,
    )


def summary(traj: Trajectory, ff: TrackResult, pd: TrackResult) -> dict[str, Any]:
    """The physics check as plain data (what ``deltaph sim --json`` writes after the config's path):
    the plan, the gains, the errors of ``ff`` (feed-forward + PD) and ``pd`` (PD only, the same
    gains), their TCP error ratio and the torque agreement of ``ff``."""
    ag = ff.agreement
    return {
        "planner": traj.kind,
        "p1": traj.p1,
        "duration": traj.duration,
        "rate_hz": ff.rate_hz,
        "kp": [float(x) for x in ff.kp],
        "kd": [float(x) for x in ff.kd],
        "feedforward": ff.errors(),
        "pd_only": pd.errors(),
        "tcp_error_ratio": pd.tcp_error_max / ff.tcp_error_max if ff.tcp_error_max > 0 else None,
        "torque_agreement": {"peak_torque": ag.peak_torque, "rms_error": ag.rms_error, "peak_error": ag.peak_error},
        "units": "m, rad, N·m; rms_error and peak_error are shares of peak_torque",
    }


#: How long the plots of ``deltaph sim`` follow the robot after the plan's end T (s): the plan held
#: at its end point (:func:`held`), long enough to see the tracking error of a 10-50 Hz loop settle.
SETTLE_TIME = 0.1


def held(traj: Trajectory, settle: float = SETTLE_TIME) -> Trajectory:
    """``traj`` followed by ``settle`` s at rest at its end point (``cycle_of`` with a closing
    dwell): :func:`track` of it shows the robot settling after the plan's end T; up to T its ticks
    and the simulation are those of ``traj``."""
    return cycle_of([traj], settle, 0.0)


def plot_tracking(
    result: TrackResult, path: str | Path, title: str = "", *, end_time: float | None = None, torque_limit: Any = None
) -> Path:
    """Writes the PNG of :func:`tracking_figure` (same arguments) and returns the path written."""
    import matplotlib.pyplot as plt

    fig = tracking_figure(result, title, end_time=end_time, torque_limit=torque_limit)
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def tracking_figure(result: TrackResult, title: str = "", *, end_time: float | None = None, torque_limit: Any = None) -> Any:
    """The figure of a tracking run: TCP tracking error, joint errors, and per joint the lumped
    model's torque, the simulator's inverse dynamics and the applied torque, against time.
    ``end_time`` (s), the plan's end T when ``result`` tracked it :func:`held` past T, is drawn as a
    vertical line (what follows is the settling); ``torque_limit``, per joint a (min, max) pair in
    N·m (``JointLimits.torque``), is drawn as horizontal lines on each torque panel. Returns the
    matplotlib figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    t = result.t
    ax[0].plot(t, result.tcp_error * 1e3)
    ax[0].set_ylabel("TCP error (mm)")
    ax[0].set_title(title or _tracking_title(result, end_time))
    for j, ls in enumerate(("-", "--", "-.")):
        ax[1].plot(t, (result.theta_sim[:, j] - result.theta_plan[:, j]) * 1e3, ls=ls, label=f"joint {j + 1}")
    ax[1].set_ylabel("joint error (mrad)")
    for j in range(3):
        a: Any = ax[2 + j]
        a.plot(t, result.tau_sim[:, j], "k", lw=2, label="simulator (inverse dynamics)")
        a.plot(t, result.tau_model[:, j], "r--", label="lumped model")
        a.plot(t, result.tau_applied[:, j], "b:", label="applied")
        if torque_limit is not None:
            for k, val in enumerate(sorted(set(torque_limit[j]))):
                a.axhline(val, color="m", ls="-.", lw=1.0, label="torque limit" if k == 0 else None)
        a.set_ylabel(f"τ{j + 1} (N·m)")
    for a in ax:
        if end_time is not None:
            a.axvline(end_time, color="0.3", ls="--", lw=1.0, label="end of the plan T")
        a.grid(alpha=0.3)
    ax[1].legend(loc="upper left", fontsize=8)
    ax[2].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax[-1].set_xlabel("t (s)")
    ax[-1].set_xlim(float(t[0]), float(t[-1]))
    fig.tight_layout()
    return fig


def _tracking_title(result: TrackResult, end_time: float | None) -> str:
    """The default title of :func:`tracking_figure`: the controller, the TCP error and the torque
    agreement, and the settling time shown after T."""
    head = "feed-forward + PD" if result.feedforward else "PD alone"
    tcp, settle = result.tcp_error_max, ""
    if end_time is not None:
        tcp = float(result.tcp_error[result.t <= end_time + 1e-9].max())
        settle = f" up to T, {float(result.t[-1]) - end_time:.2g} s of settling after it"
    ag = result.agreement
    return (
        f"{head}: TCP error max {tcp * 1e3:.3f} mm{settle}\ntorque error rms {ag.rms_error:.1%} / peak "
        f"{ag.peak_error:.1%} of {ag.peak_torque:.2f} N·m"
    )
