# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The UVMS model: parameters -> kernel data, and the Python API around the compiled kernels.

``UVMSModel`` is what the node, the offline runner and the tests use (docs/ARCHITECTURE.md).
Everything physical is in :mod:`uvms_sim_ros.model.kernels`; this module only turns the
validated :class:`UVMSParams` into constant arrays (inertias, hydrostatic points, velocity
reduction) and wraps the kernels with validation and errors.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np
from uvms_sim_ros.errors import ConfigError, DivergenceError
from uvms_sim_ros.model import kernels as K
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model.params import UVMSParams

_COUPLING = {'fixed_base': K.FIXED_BASE, 'none': K.NONE, 'km': K.KM, 'full': K.FULL}
_JOINT = {'rigid': K.RIGID, 'torsional': K.TORSIONAL, 'hysteretic': K.HYSTERETIC}


# ---- rotations (numpy, for set-up and outputs) ------------------------------------------

def rot_y(gamma: float) -> np.ndarray:
    """R_y(gamma): link frame -> parent frame; e(gamma) = R_y(gamma) e_x (MODEL.md §1)."""
    c, s = math.cos(gamma), math.sin(gamma)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """Return the unit quaternion (w, x, y, z) of R = R_z(psi) R_y(theta) R_x(phi) (eq 5)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrix world<-body of q = (w, x, y, z)."""
    R = np.empty((3, 3))
    K.quat_to_rot(np.ascontiguousarray(q, dtype=float), R)
    return R


def rot_to_euler(R: np.ndarray) -> np.ndarray:
    """(phi, theta, psi) with theta = -asin R31, phi = atan2(R32, R33), psi = atan2(R21, R11)."""
    theta = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    return np.array([math.atan2(R[2, 1], R[2, 2]), theta, math.atan2(R[1, 0], R[0, 0])])


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def spatial_inertia(mass: float, com: np.ndarray, I_com: np.ndarray) -> np.ndarray:
    """Rigid-body inertia at the frame origin, [angular; linear] order (Featherstone 2.63)."""
    S = _skew(com)
    out = np.zeros((6, 6))
    out[:3, :3] = I_com + mass * S @ S.T
    out[:3, 3:] = mass * S
    out[3:, :3] = mass * S.T
    out[3:, 3:] = mass * np.eye(3)
    return out


def shift_inertia(I_b: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Express a 6x6 inertia given at point b (same axes) at the origin: X^T I_b X."""
    X = np.eye(6)
    X[3:, :3] = -_skew(b)
    return X.T @ I_b @ X


# ---- parameters -> kernel data ----------------------------------------------------------

@dataclass(frozen=True)
class Geometry:
    """Derived geometric and hydrostatic numbers (MODEL.md §5, §7 derived table)."""

    hull_volume: float       # m^3
    weight: float            # W = m_v g, N
    buoyancy: float          # hull B, N
    hull_added_mass: tuple[float, ...]   # Fossen order X Y Z K M N (positive numbers)
    link_volume: tuple[float, ...]


def geometry(p: UVMSParams) -> Geometry:
    """Volumes, weights and added masses (Antonelli's cylinder, eqs 24-25)."""
    r = p.d_v / 2
    V = math.pi * r * r * p.l_v
    W = p.m_v * p.g
    B = W if p.vehicle_buoyancy == 'trim' else p.rho * p.g * V
    lat = p.rho * math.pi * r * r * p.l_v
    rot = lat * p.l_v ** 2 / 12.0
    ma = (p.added_mass_axial_factor * p.rho * V, lat, lat, 0.0, rot, rot)
    vl = tuple(math.pi * (d / 2) ** 2 * ln for d, ln in zip(p.d_link, p.l_link, strict=True))
    return Geometry(V, W, B, ma, vl)


def _link_hydrostatics(p: UVMSParams) -> np.ndarray:
    """(2, 2, 4): weight at the CG and buoyancy at the centroid per link, link coordinates."""
    hs = np.zeros((2, 2, 4))
    geo = geometry(p)
    for n in range(2):
        W = p.m_link[n] * p.g
        B = W if p.link_buoyancy == 'neutral' else p.rho * p.g * geo.link_volume[n]
        hs[n, 0] = [p.l_c[n], 0.0, 0.0, -W]
        hs[n, 1] = [p.l_link[n] / 2, 0.0, 0.0, B]
    return hs


def _body_inertias(p: UVMSParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inertias of hull, links and rotors at their frame origins; hull added mass alone."""
    geo = geometry(p)
    inert = np.zeros((5, 6, 6))
    o1 = np.array([p.s_u, p.s_v, p.s_w])
    inert[0] = spatial_inertia(p.m_v, np.array(p.r_g), np.diag(p.J_G))
    inert[0] += spatial_inertia(p.m_a[0], o1, np.zeros((3, 3)))
    ma_hull = np.zeros((6, 6))
    if p.hydrodynamics:
        X, Y, Z, Kp, Mq, Nr = geo.hull_added_mass
        ma_hull = np.diag([Kp, Mq, Nr, X, Y, Z])
    inert[0] += ma_hull
    for n in range(2):
        rl = p.d_link[n] / 2
        Ic = np.diag([p.m_link[n] * rl * rl / 2, p.I_link[n], p.I_link[n]])
        inert[1 + n] = spatial_inertia(p.m_link[n], np.array([p.l_c[n], 0.0, 0.0]), Ic)
        if p.hydrodynamics:
            lat = p.rho * geo.link_volume[n]
            rot = lat * p.l_link[n] ** 2 / 12.0
            A_b = np.diag([0.0, rot, rot, p.added_mass_axial_factor * lat, lat, lat])
            inert[1 + n] += shift_inertia(A_b, np.array([p.l_link[n] / 2, 0.0, 0.0]))
    inert[1] += spatial_inertia(p.m_a[1], np.array([p.l_link[0], 0.0, 0.0]), np.zeros((3, 3)))
    if p.rotor == 'full':
        for n in range(2):
            Ja = p.J_a[n]
            Jt = p.J_t_ratio * Ja
            inert[3 + n, :3, :3] = np.diag([Jt, Ja, Jt])
    return inert, ma_hull, o1


def reduction_matrix(p: UVMSParams) -> np.ndarray:
    """Velocity reduction E (10, n_red) with zeta = E zeta_red (MODEL.md §4.1, §6 fixed_base)."""
    cols = []
    if p.coupling != 'fixed_base':
        for k in range(6):
            e = np.zeros(10)
            e[k] = 1.0
            cols.append(e)
    for n in range(2):
        e = np.zeros(10)
        e[6 + n] = 1.0
        if p.joint == 'rigid':
            e[8 + n] = p.N
        cols.append(e)
    if p.joint != 'rigid':
        for n in range(2):
            e = np.zeros(10)
            e[8 + n] = 1.0
            cols.append(e)
    return np.ascontiguousarray(np.array(cols).T)


class KernelArgs(NamedTuple):
    """The constant arrays every kernel takes first (see kernels.py for their layout)."""

    pf: np.ndarray      # float parameters, kernels.P_* indices
    iw: np.ndarray      # integer switches, kernels.I_* indices
    inert: np.ndarray   # (2, 5, 6, 6): [0] inertia at each body origin, [1] the same for the
    #                     velocity-product term (hull without C_A when it is switched off)
    jr: np.ndarray      # (5, 3) body origins in parent coordinates
    hs: np.ndarray      # (n, 4) hull hydrostatic point forces: x, y, z (body), F_up (N)
    hsl: np.ndarray     # (4, 4) the same per link, link coordinates: rows 2n, 2n + 1 link n


def build_kernel_params(p: UVMSParams) -> KernelArgs:
    """Turn validated parameters into the kernels' constant data."""
    geo = geometry(p)
    inert1, ma_hull, o1 = _body_inertias(p)
    inert = np.stack((inert1, inert1))
    if not p.hull_added_mass_coriolis:
        inert[1, 0] -= ma_hull
    jr = np.zeros((5, 3))
    jr[1] = o1
    jr[2] = [p.l_link[0], 0.0, 0.0]
    jr[3] = o1
    jr[4] = [p.l_link[0], 0.0, 0.0]
    hs_rows = [[*p.r_g, -geo.weight], [*p.r_b, geo.buoyancy]]
    hsl3 = _link_hydrostatics(p)
    hsl = np.ascontiguousarray(hsl3.reshape(4, 4))
    E = reduction_matrix(p)  # the kernels write its structure out (rhs_into); they take n_red
    ints = {
        'coupling': _COUPLING[p.coupling], 'joint': _JOINT[p.joint],
        'rotor_full': int(p.rotor == 'full'), 'gear_paper': int(p.gear == 'paper'),
        'hydro': int(p.hydrodynamics), 'drag': int(p.quadratic_drag and p.hydrodynamics),
        'viv_hull': int(p.viv_hull), 'viv_links': int(p.viv_links),
        'viv_paper': int(p.viv_formula == 'paper'), 'friction': int(p.friction),
        'bw_abs': int(p.bw_variant == 'paper_abs'), 'n_red': E.shape[1],
        'e_identity': int(E.shape[1] == 10)}
    iw = np.array([ints[n] for n in K.INT_NAMES], dtype=np.int64)
    values = dict(p.to_dict())
    values.update(alpha1_0=p.alpha0[0], theta_0=p.euler0[1],
                  J_spong=p.J_a if p.rotor == 'spong' else (0.0, 0.0))
    pf = np.zeros(K.N_PF)
    for name in K.FLOAT_NAMES:
        pf[getattr(K, 'P_' + name.upper()) if name != 'bw_A' else K.P_BW_AMP] = values[name]
    for name, n in K.ARRAY_NAMES:
        start = getattr(K, 'P_' + name.upper())
        pf[start:start + n] = values[name]
    if p.coupling not in ('none', 'km'):
        return KernelArgs(pf, iw, inert, jr, np.array(hs_rows), hsl)
    # decoupled modes (MODEL.md §6): vehicle block = hull + arm payload frozen at alpha(0);
    # the kernels use inert[:, 0] as that block, so compute it with the coupled model
    iw_full = iw.copy()
    iw_full[K.I_COUPLING] = K.FULL
    iw_full[K.I_N_RED] = 10
    iw_full[K.I_E_IDENTITY] = 1
    x0 = initial_state(p)
    M = np.zeros((10, 10))
    K.rhs_eval(pf, iw_full, inert, jr, np.array(hs_rows), hsl, 0.0, x0, np.zeros(L.NU_INPUT),
               np.zeros(L.NX), M, np.zeros(12), np.empty(K.N_WORK))
    perm = [3, 4, 5, 0, 1, 2]
    mv0 = M[:6, :6][np.ix_(perm, perm)]
    inert[0, 0] = mv0
    inert[1, 0] = mv0 - (0.0 if p.hull_added_mass_coriolis else ma_hull)
    # frozen payload hydrostatics in hull coordinates
    for n, gamma in enumerate((p.alpha0[0], p.alpha0[0] + p.alpha0[1])):
        origin = o1 if n == 0 else o1 + p.l_link[0] * rot_y(p.alpha0[0])[:, 0]
        Rn = rot_y(gamma)
        for k in range(2):
            pt = origin + Rn @ hsl3[n, k, :3]
            hs_rows.append([*pt, hsl3[n, k, 3]])
    return KernelArgs(pf, iw, inert, jr, np.array(hs_rows), hsl)


def initial_state(p: UVMSParams) -> np.ndarray:
    """x(0): MODEL.md §7 (eta = (p0, euler0, alpha0, N alpha0), zeta = 0, z_h = 0)."""
    x = np.zeros(L.NX)
    if p.coupling != 'fixed_base':
        x[L.P] = p.position0
        x[L.Q] = euler_to_quat(*p.euler0)
    else:
        x[L.Q] = (1.0, 0.0, 0.0, 0.0)
    x[L.ALPHA] = p.alpha0
    x[L.BETA] = np.array(p.alpha0) * p.N
    x[L.PHASE] = p.viv_phase0
    return x


# ---- outputs ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Outputs:
    """Everything the model reports at one instant (SI units; frames per MODEL.md §1)."""

    t: float
    position: np.ndarray       # (3,) world ENU, m
    quaternion: np.ndarray     # (4,) x, y, z, w; world <- base_link
    euler: np.ndarray          # (3,) phi, theta, psi, rad
    twist: np.ndarray          # (6,) u v w p q r in base_link (FLU)
    alpha: np.ndarray
    alpha_dot: np.ndarray
    beta: np.ndarray           # motor side, rad
    beta_dot: np.ndarray
    tau_joint: np.ndarray      # transmitted joint torque tau_n, N m
    z_h: np.ndarray
    viv_phase: float
    ee_position: np.ndarray    # (3,) world, m
    ee_quaternion: np.ndarray  # (4,) x, y, z, w; world <- end effector

    def as_row(self) -> np.ndarray:
        """1-D array in :data:`OUTPUT_COLUMNS` order."""
        return np.concatenate((
            [self.t], self.position, self.quaternion, self.euler, self.twist, self.alpha,
            self.alpha_dot, self.beta, self.beta_dot, self.tau_joint, self.z_h,
            [self.viv_phase], self.ee_position, self.ee_quaternion))


def end_effector_body(p: UVMSParams, alpha: np.ndarray) -> np.ndarray:
    """r_e^b(alpha) = O1 + l1 e(alpha1) + l2 e(alpha1 + alpha2), body coordinates (m).

    Evaluated by the compiled output kernel at the identity pose (one source of truth).
    """
    model = UVMSModel(p.replace(coupling='fixed_base'))
    x = model.initial_state()
    x[L.ALPHA] = alpha
    return model.output_row(0.0, x, np.zeros(L.NU_INPUT))[30:33]


def _raise_on_status(status: int, t: float) -> None:
    """Raise the exception of a nonzero kernel status at time t (rk4_n's 1 is handled first).

    3: the kernel refused its arrays (wrong sizes: a bug); any other nonzero status: the mass
    matrix is not positive definite (rk4_n's 2, rhs_eval's and output_row's -1).
    """
    if status == 3:
        raise RuntimeError('a model kernel refused its arrays (wrong size): a bug')
    if status != 0:
        raise DivergenceError(state_name='M(alpha)', time=t,
                              message=f'mass matrix not positive definite at t = {t:g} s')


class UVMSModel:
    """The UVMS of MODEL.md with one parameter set: right-hand side, RK4, outputs, energy.

    Immutable after construction and re-entrant: every call allocates its own scratch (the
    kernels' ``work`` buffer, ~8 KB), so one model may be used from several threads.
    """

    def __init__(self, params: UVMSParams) -> None:
        """Build the kernel data from validated ``params`` (compiles the kernels on first use)."""
        if not isinstance(params, UVMSParams):
            raise ConfigError(f'UVMSModel needs UVMSParams, got {type(params).__name__}')
        self.params = params
        self.kp = build_kernel_params(params)
        self.dt_default = params.dt

    # -- state ---------------------------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """x(0) per MODEL.md §7 and the initial-state parameters."""
        return initial_state(self.params)

    def _check_inputs(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        if x.shape != (L.NX,):
            raise ValueError(f'state must have shape ({L.NX},), got {x.shape}')
        if u.shape != (L.NU_INPUT,):
            raise ValueError(f'input must have shape ({L.NU_INPUT},) {L.INPUT_NAMES}, '
                             f'got {u.shape}')
        # fast path (called every control period): the sum of finite inputs is finite unless
        # it overflows, and then the exact check below accepts them
        if not math.isfinite(sum(u.tolist())):
            finite = np.isfinite(u)
            if not finite.all():
                k = int(np.argmin(finite))
                raise ValueError(f'input {L.INPUT_NAMES[k]} = {u[k]!r} is not finite')
        return x, u

    # -- dynamics ------------------------------------------------------------------------
    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """dx/dt = f(t, x, u) (MODEL.md §2-§6)."""
        return self._rhs_and_mass(t, x, u)[0]

    def _rhs_and_mass(self, t: float, x: np.ndarray,
                      u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, u = self._check_inputs(x, u)
        xd = np.empty(L.NX)
        mass = np.empty((10, 10))
        _raise_on_status(K.rhs_eval(*self.kp, float(t), x, u, xd, mass, np.empty(12),
                                    np.empty(K.N_WORK)), float(t))
        return xd, mass

    def step_n(self, x: np.ndarray, u: np.ndarray, t: float, dt: float | None = None,
               n: int = 1) -> np.ndarray:
        """Advance n RK4 steps of ``dt`` (default params.dt) with u held; returns a new state.

        Raises DivergenceError naming the first bad state component and the time.
        """
        x, u = self._check_inputs(x, u)
        return self._advance(x, u.reshape(1, L.NU_INPUT), t, dt, int(n))

    def step_seq(self, x: np.ndarray, us: np.ndarray, t: float,
                 dt: float | None = None) -> np.ndarray:
        """Advance len(us) RK4 steps, step k holding input row us[k] (shape (n, 11)).

        One call for a whole sampled input profile (for example a sine evaluated at the start
        of every step): the same result as calling :meth:`step` per row, without the per-call
        overhead.
        """
        us = np.ascontiguousarray(us, dtype=float)
        if us.ndim != 2 or us.shape[1] != L.NU_INPUT or us.shape[0] == 0:
            raise ValueError(f'inputs must have shape (n, {L.NU_INPUT}), got {us.shape}')
        bad = np.argwhere(~np.isfinite(us))
        if bad.size:
            k, j = (int(v) for v in bad[0])
            raise ValueError(f'input {L.INPUT_NAMES[j]} at row {k} = {us[k, j]!r} is not finite')
        x, _ = self._check_inputs(x, us[0])
        return self._advance(x, us, t, dt, us.shape[0])

    def _advance(self, x: np.ndarray, us: np.ndarray, t: float, dt: float | None,
                 n: int) -> np.ndarray:
        h = self.dt_default if dt is None else float(dt)
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f'step dt = {dt!r} s must be positive and finite')
        if n < 0:
            raise ValueError(f'number of steps n = {n} must be >= 0')
        out = np.empty(L.NX)
        status, idx, tf = K.rk4_n(*self.kp, x, us, float(t), h, n, out, np.empty(K.N_WORK))
        if status == 1:
            raise DivergenceError(state_name=L.STATE_NAMES[idx], time=tf, value=float(out[idx]))
        _raise_on_status(status, tf)
        return out

    def step(self, x: np.ndarray, u: np.ndarray, t: float, dt: float | None = None) -> np.ndarray:
        """One RK4 step."""
        return self.step_n(x, u, t, dt, 1)

    # -- reporting -----------------------------------------------------------------------
    def mass_matrix(self, x: np.ndarray) -> np.ndarray:
        """M(alpha), 10x10 in zeta order [u v w p q r a1d a2d b1d b2d] (MODEL.md §3.1)."""
        return self._rhs_and_mass(0.0, x, np.zeros(L.NU_INPUT))[1]

    def output_row(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """All reported quantities at (t, x) under u as one row in OUTPUT_COLUMNS order.

        Computed by the compiled ``kernels.output_row`` (a few microseconds).
        """
        x, u = self._check_inputs(x, u)
        row = np.empty(len(L.OUTPUT_COLUMNS))
        _raise_on_status(K.output_row(*self.kp, float(t), x, u, row, np.empty(K.N_WORK)),
                         float(t))
        return row

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> Outputs:
        """All reported quantities at (t, x) under input u (views into one output row)."""
        r = self.output_row(t, x, u)
        return Outputs(
            t=float(r[0]), position=r[1:4], quaternion=r[4:8], euler=r[8:11], twist=r[11:17],
            alpha=r[17:19], alpha_dot=r[19:21], beta=r[21:23], beta_dot=r[23:25],
            tau_joint=r[25:27], z_h=r[27:29], viv_phase=float(r[29]), ee_position=r[30:33],
            ee_quaternion=r[33:37])

    def energy(self, x: np.ndarray) -> float:
        """Return the mechanical energy in J: kinetic, joint storage, k_m and hydrostatic.

        Kinetic energy 1/2 zeta^T M zeta.

        Joint storage: torsional 1/2 k delta^2; Bouc-Wen 1/2 sigma K delta^2 +
        (1 - sigma) K z^2 / (2A) (constant K, MODEL.md §4.3).  Hydrostatic potential
        V = sum(W z_G - B z_B) over hull and links (MODEL.md §5.1).  Meaningful for modes
        full and fixed_base in still water.
        """
        p = self.params
        M = self.mass_matrix(x)
        zeta = x[L.ZETA]
        e = 0.5 * float(zeta @ M @ zeta)
        delta = x[L.BETA] / p.N - x[L.ALPHA]
        if p.joint == 'torsional':
            e += 0.5 * p.k_l * float(delta @ delta)
        elif p.joint == 'hysteretic':
            zh = x[L.ZH]
            e += 0.5 * p.bw_sigma * p.k_l * float(delta @ delta)
            e += (1 - p.bw_sigma) * p.k_l * float(zh @ zh) / (2 * p.bw_A)
        R = quat_to_rot(x[L.Q]) if p.coupling != 'fixed_base' else np.eye(3)
        pos = x[L.P] if p.coupling != 'fixed_base' else np.zeros(3)
        if p.coupling == 'km':
            theta = self.output_row(0.0, x, np.zeros(L.NU_INPUT))[9]  # pitch, as the kernels
            eps = (x[7] - p.alpha0[0]) - (theta - p.euler0[1])
            e += 0.5 * p.k_m * eps * eps
        for row in self.kp.hs[:2]:
            e -= row[3] * float((pos + R @ row[:3])[2])
        o1 = np.array([p.s_u, p.s_v, p.s_w])
        a1, a2 = x[7], x[8]
        origins = (o1, o1 + p.l_link[0] * rot_y(a1)[:, 0])
        for n, gamma in enumerate((a1, a1 + a2)):
            for k in range(2):
                pt = origins[n] + rot_y(gamma) @ self.kp.hsl[2 * n + k, :3]
                e -= self.kp.hsl[2 * n + k, 3] * float((pos + R @ pt)[2])
        return e
