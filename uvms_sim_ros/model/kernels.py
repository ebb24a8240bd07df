# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Compiled right-hand side and RK4 stepper: the one source of truth for the equations.

Formulation (MODEL.md §3, [S] Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2-6):
the UVMS is a tree of up to five bodies, each with a constant 6x6 generalized inertia in
its own frame (rigid-body inertia plus added mass), joined by revolute joints about +j:

  0 hull (floating base; twist nu = [v; omega] in FLU)
  1 link 1 (parent 0, angle alpha1, joint at O1 = (s_u, s_v, s_w))
  2 link 2 (parent 1, angle alpha2, joint at O2 = (l1, 0, 0) in link-1 coordinates)
  3 rotor 1 (parent 0, angle beta1 at O1)     -- only with rotor = 'full'
  4 rotor 2 (parent 1, angle beta2 at O2)     -- only with rotor = 'full'

Spatial vectors are ordered [angular; linear] inside this module (Featherstone) and
[linear; angular] at its boundary (Fossen, the paper's zeta).  The composite-rigid-body
algorithm gives M(alpha) (= MODEL.md §3.1's sum of composite Jacobians), the recursive
Newton-Euler pass gives b - Q_ext; the bias of each body is I a + v x* (I v), i.e. Kirchhoff's
equations for any constant symmetric inertia, so the hull block reproduces Fossen's
C_RB + C_A with the Munk moment and the whole equals MODEL.md §3.2's Boltzmann-Hamel form.
Everything is evaluated in velocities relative to the constant current (MODEL.md §3.2).

The kernels take a :class:`KernelParams` named tuple built by ``model.py``; no Python objects,
no allocation in the inner loops beyond one workspace per call.  Divergence is reported by a
status code (never by returning NaN): ``step_n`` stops at the first non-finite or absurd state.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

#: fast-math without 'nnan'/'ninf': NaN and inf must survive so divergence is detected
_FASTMATH = {'reassoc', 'contract', 'arcp', 'nsz', 'afn'}
_jit = njit(cache=True, fastmath=_FASTMATH, error_model='numpy')
_jit_inline = njit(cache=True, fastmath=_FASTMATH, error_model='numpy', inline='always')

# ---- switches ---------------------------------------------------------------------------
FIXED_BASE, NONE, KM, FULL = 0, 1, 2, 3
RIGID, TORSIONAL, HYSTERETIC = 0, 1, 2

#: state limits for divergence detection: |x_i| above this is treated as diverged
STATE_LIMIT = 1.0e8

# 8-point Gauss-Legendre nodes and weights on [-1, 1] (strip-theory drag, MODEL.md §5.4)
_GL_X = np.array([-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                  -0.1834346424956498, 0.1834346424956498, 0.5255324099163290,
                  0.7966664774136267, 0.9602898564975363])
_GL_W = np.array([0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                  0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                  0.2223810344533745, 0.1012285362903763])

PARENT = (-1, 0, 1, 0, 1)
QIDX = (-1, 6, 7, 8, 9)


# ---- parameter vector layout (built by model.build_kernel_params) ----------------------
#: integer switches, index into ``iw``
I_COUPLING = 0
I_JOINT = 1
I_ROTOR_FULL = 2
I_GEAR_PAPER = 3
I_HYDRO = 4
I_DRAG = 5
I_VIV_HULL = 6
I_VIV_LINKS = 7
I_VIV_PAPER = 8
I_FRICTION = 9
I_BW_ABS = 10
I_N_RED = 11
I_E_IDENTITY = 12
N_IW = 13
#: float parameters, index into ``pf`` (SI units, names as in params.py)
P_RHO = 0
P_L_V = 1
P_D_V = 2
P_C_D = 3
P_C_D_AXIAL = 4
P_C_L = 5
P_ST = 6
P_VIV_PHASE0 = 7
P_N = 8
P_K_L = 9
P_C_J = 10
P_BW_AMP = 11  # bw_A
P_BW_A = 12
P_BW_B = 13
P_BW_N = 14
P_BW_SIGMA = 15
P_BW_KAPPA = 16
P_F_C = 17
P_F_S = 18
P_V_S = 19
P_MU_S = 20
P_LAMBDA_F = 21
P_K_M = 22
P_ALPHA1_0 = 23
P_THETA_0 = 24
P_HULL_DAMPING = 25  # 6 values
P_L_LINK = 31  # 2 values
P_D_LINK = 33  # 2 values
P_C_ALPHA = 35  # 2 values
P_C_BETA = 37  # 2 values
P_J_SPONG = 39  # 2 values
N_PF = 41

FLOAT_NAMES = ('rho', 'l_v', 'd_v', 'C_d', 'C_d_axial', 'C_l', 'St', 'viv_phase0', 'N', 'k_l', 'c_j', 'bw_A', 'bw_a', 'bw_b', 'bw_n', 'bw_sigma', 'bw_kappa', 'F_C', 'F_S', 'v_s', 'mu_s', 'lambda_f', 'k_m', 'alpha1_0', 'theta_0')
ARRAY_NAMES = (('hull_damping', 6), ('l_link', 2), ('d_link', 2), ('c_alpha', 2), ('c_beta', 2), ('J_spong', 2))
INT_NAMES = ('coupling', 'joint', 'rotor_full', 'gear_paper', 'hydro', 'drag', 'viv_hull', 'viv_links', 'viv_paper', 'friction', 'bw_abs', 'n_red', 'e_identity')


# ---- small vector helpers (3-vectors as array slices) -----------------------------------

@_jit_inline
def _cross(ax: float, ay: float, az: float, bx: float, by: float,
           bz: float) -> tuple[float, float, float]:
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@_jit
def quat_to_rot(q: np.ndarray, R: np.ndarray) -> None:
    """Rotation matrix world<-body of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@_jit_inline
def _motion_to_child(c: float, s: float, r: np.ndarray, m: np.ndarray, out: np.ndarray) -> None:
    """out = X m: motion vector from parent to child; child = parent shifted by r, rotated by
    R_y(gamma) (c = cos gamma, s = sin gamma), E = R_y^T."""
    wx, wy, wz = m[0], m[1], m[2]
    vx, vy, vz = m[3], m[4], m[5]
    # v + omega x r
    cx, cy, cz = _cross(wx, wy, wz, r[0], r[1], r[2])
    vx += cx
    vy += cy
    vz += cz
    # E = [[c, 0, -s], [0, 1, 0], [s, 0, c]]
    out[0] = c * wx - s * wz
    out[1] = wy
    out[2] = s * wx + c * wz
    out[3] = c * vx - s * vz
    out[4] = vy
    out[5] = s * vx + c * vz


@_jit_inline
def _force_to_parent_add(c: float, s: float, r: np.ndarray, f: np.ndarray,
                         out: np.ndarray) -> None:
    """out += X^T f: force [n; f] from child to parent coordinates."""
    # E^T = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    nx = c * f[0] + s * f[2]
    ny = f[1]
    nz = -s * f[0] + c * f[2]
    fx = c * f[3] + s * f[5]
    fy = f[4]
    fz = -s * f[3] + c * f[5]
    mx, my, mz = _cross(r[0], r[1], r[2], fx, fy, fz)
    out[0] += nx + mx
    out[1] += ny + my
    out[2] += nz + mz
    out[3] += fx
    out[4] += fy
    out[5] += fz


@_jit_inline
def _force_to_parent(c: float, s: float, r: np.ndarray, f: np.ndarray, out: np.ndarray) -> None:
    for k in range(6):
        out[k] = 0.0
    _force_to_parent_add(c, s, r, f, out)


@_jit_inline
def _xform_matrix(c: float, s: float, r: np.ndarray, X: np.ndarray) -> None:
    """6x6 motion transform X = [[E, 0], [-E S(r), E]]."""
    for i in range(6):
        for j in range(6):
            X[i, j] = 0.0
    E = ((c, 0.0, -s), (0.0, 1.0, 0.0), (s, 0.0, c))
    Sr = ((0.0, -r[2], r[1]), (r[2], 0.0, -r[0]), (-r[1], r[0], 0.0))
    for i in range(3):
        for j in range(3):
            X[i, j] = E[i][j]
            X[3 + i, 3 + j] = E[i][j]
            acc = 0.0
            for k in range(3):
                acc += E[i][k] * Sr[k][j]
            X[3 + i, j] = -acc


@_jit_inline
def _add_xt_i_x(X: np.ndarray, Ic: np.ndarray, out: np.ndarray, tmp: np.ndarray) -> None:
    """out += X^T Ic X."""
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += Ic[i, k] * X[k, j]
            tmp[i, j] = acc
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += X[k, i] * tmp[k, j]
            out[i, j] += acc


@_jit_inline
def _bias_force(Ia: np.ndarray, Ib: np.ndarray, V: np.ndarray, A: np.ndarray,
                out: np.ndarray, h: np.ndarray) -> None:
    """out = Ia A + V x* (Ib V)  (Kirchhoff / Euler-Poincare inertial wrench); h: scratch."""
    for i in range(6):
        acc = 0.0
        acc2 = 0.0
        for k in range(6):
            acc += Ia[i, k] * A[k]
            acc2 += Ib[i, k] * V[k]
        out[i] = acc
        h[i] = acc2
    wx, wy, wz, vx, vy, vz = V[0], V[1], V[2], V[3], V[4], V[5]
    a1, a2, a3 = _cross(wx, wy, wz, h[0], h[1], h[2])
    b1, b2, b3 = _cross(vx, vy, vz, h[3], h[4], h[5])
    c1, c2, c3 = _cross(wx, wy, wz, h[3], h[4], h[5])
    out[0] += a1 + b1
    out[1] += a2 + b2
    out[2] += a3 + b3
    out[3] += c1
    out[4] += c2
    out[5] += c3


@_jit_inline
def _add_point_force(F: np.ndarray, px: float, py: float, pz: float, fx: float, fy: float,
                     fz: float) -> None:
    """Accumulate an EXTERNAL point force (sign: subtracts from the bias wrench)."""
    mx, my, mz = _cross(px, py, pz, fx, fy, fz)
    F[0] -= mx
    F[1] -= my
    F[2] -= mz
    F[3] -= fx
    F[4] -= fy
    F[5] -= fz


@_jit_inline
def _cylinder_loads(pf: np.ndarray, iw: np.ndarray, V: np.ndarray, F: np.ndarray, s0: float, length: float,
                    diam: float, with_viv: int, phase: float, t: float) -> float:
    """Cross-flow strip drag and VIV on a cylinder along the body x axis from s0 to s0+length.

    V: body twist (relative to the water) [omega; v]; loads are subtracted from F.
    Returns the VIV phase rate 2 pi St U/D (MODEL.md §5.4, §5.6).
    """
    wx, wy, wz, vx, vy, vz = V[0], V[1], V[2], V[3], V[4], V[5]
    if iw[I_DRAG] == 1:
        half = 0.5 * length
        mid = s0 + half
        kq = 0.5 * pf[P_RHO] * pf[P_C_D] * diam
        fy = 0.0
        fz = 0.0
        my = 0.0
        mz = 0.0
        for g in range(8):
            sx = mid + half * _GL_X[g]
            # velocity of the point (sx, 0, 0): v + omega x r
            py = vy + wz * sx
            pz = vz - wy * sx
            wgt = half * _GL_W[g] * kq * math.sqrt(py * py + pz * pz)
            # force (0, -wgt py, -wgt pz) at (sx, 0, 0): moment (0, sx wgt pz, -sx wgt py)
            fy -= wgt * py
            fz -= wgt * pz
            my += sx * wgt * pz
            mz -= sx * wgt * py
        F[1] -= my
        F[2] -= mz
        F[4] -= fy
        F[5] -= fz
    rate = 0.0
    if with_viv == 1:
        cx = s0 + 0.5 * length
        py = vy + wz * cx
        pz = vz - wy * cx
        U = math.sqrt(py * py + pz * pz)
        rate = 2.0 * math.pi * pf[P_ST] * U / diam
        if iw[I_VIV_PAPER] == 1:
            amp = 0.25 * math.pi * pf[P_C_L] * pf[P_RHO] * diam * U * math.cos(rate * t + pf[P_VIV_PHASE0])
        else:
            amp = 0.5 * pf[P_RHO] * pf[P_C_L] * diam * length * U * math.cos(phase)
        # lift direction e_x x v_perp = (0, -pz, py)
        _add_point_force(F, cx, 0.0, 0.0, 0.0, -amp * pz, amp * py)
    return rate


@_jit_inline
def friction_torque(pf: np.ndarray, w: float) -> float:
    """Stribeck motor friction f(beta_dot), eqs 21-22 (MODEL.md §4.4); sig(x) = tanh(lambda x/2)."""
    return math.tanh(0.5 * pf[P_LAMBDA_F] * w) * (
        pf[P_F_C] + pf[P_F_S] * math.exp(-((abs(w) / pf[P_V_S]) ** pf[P_MU_S])))


@_jit_inline
def joint_torque(pf: np.ndarray, iw: np.ndarray, delta: float, ddelta: float, z: float) -> tuple[float, float]:
    """Transmitted joint torque tau_n and dz/dt (eqs 17-20 corrected, MODEL.md §4.2-4.3)."""
    if iw[I_JOINT] == TORSIONAL:
        return pf[P_K_L] * delta + pf[P_C_J] * ddelta, 0.0
    if iw[I_JOINT] == HYSTERETIC:
        K = pf[P_K_L] * (1.0 + pf[P_BW_KAPPA] * delta * delta)
        az = abs(z)
        zz = az if iw[I_BW_ABS] == 1 else z
        gam = pf[P_BW_SIGMA] * K * delta + (1.0 - pf[P_BW_SIGMA]) * K * zz
        azn1 = az ** (pf[P_BW_N] - 1.0)
        zdot = (pf[P_BW_AMP] * ddelta - pf[P_BW_A] * abs(ddelta) * azn1 * z
                - pf[P_BW_B] * ddelta * azn1 * az)
        return gam + pf[P_C_J] * ddelta, zdot
    return 0.0, 0.0


class Work(NamedTuple):
    """Preallocated workspace for one right-hand-side evaluation."""

    V: np.ndarray    # (5, 6) body twists
    A: np.ndarray    # (5, 6) body velocity-product accelerations
    F: np.ndarray    # (5, 6) body bias wrenches
    cs: np.ndarray   # (5, 2) cos, sin of each joint angle
    up: np.ndarray   # (5, 3) world up in body coordinates
    Ic: np.ndarray   # (5, 6, 6) composite inertias
    X: np.ndarray    # (6, 6)
    T6: np.ndarray   # (6, 6)
    M: np.ndarray    # (10, 10)
    C: np.ndarray    # (10,) b - Q_ext
    Qj: np.ndarray   # (10,) joint, motor and coupling generalized forces
    Mr: np.ndarray   # (10, 10) reduced mass matrix
    rr: np.ndarray   # (10,)
    zdd: np.ndarray  # (10,) zeta_dot (relative)
    R: np.ndarray    # (3, 3)
    f6: np.ndarray   # (6,)
    aux: np.ndarray  # (2,) transmitted joint torques
    rates: np.ndarray  # (3,) VIV phase rates
    zdot: np.ndarray  # (2,) Bouc-Wen rates
    h6: np.ndarray  # (6,) scratch
    g6: np.ndarray  # (6,) scratch
    dinv: np.ndarray  # (10,) reciprocal Cholesky pivots


@_jit
def make_work() -> Work:
    """Allocate a workspace."""
    return Work(np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 2)),
                np.zeros((5, 3)), np.zeros((5, 6, 6)), np.zeros((6, 6)), np.zeros((6, 6)),
                np.zeros((10, 10)), np.zeros(10), np.zeros(10), np.zeros((10, 10)),
                np.zeros(10), np.zeros(10), np.zeros((3, 3)), np.zeros(6), np.zeros(2), np.zeros(3),
                np.zeros(2), np.zeros(6), np.zeros(6), np.zeros(10))


@_jit
def _kinematics(pf: np.ndarray, iw: np.ndarray, jr: np.ndarray, x: np.ndarray, u: np.ndarray,
                w: Work) -> None:
    """Joint transforms, body twists (relative to the water), up vectors; fills w.V, w.A."""
    V, A, cs, up, R = w.V, w.A, w.cs, w.up, w.R
    nb = 5 if iw[I_ROTOR_FULL] == 1 else 3
    decoupled = iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM
    if iw[I_COUPLING] == FIXED_BASE:
        for i in range(3):
            for j in range(3):
                R[i, j] = 1.0 if i == j else 0.0
    else:
        quat_to_rot(x[3:7], R)
    # world up and current in body coordinates: R^T e_z, R^T V_c
    for k in range(3):
        up[0, k] = R[2, k]
    vcx = R[0, 0] * u[8] + R[1, 0] * u[9] + R[2, 0] * u[10]
    vcy = R[0, 1] * u[8] + R[1, 1] * u[9] + R[2, 1] * u[10]
    vcz = R[0, 2] * u[8] + R[1, 2] * u[9] + R[2, 2] * u[10]
    # hull twist [omega; v - R^T V_c]; fixed base: omega = 0, v = 0
    V[0, 0] = x[14]
    V[0, 1] = x[15]
    V[0, 2] = x[16]
    V[0, 3] = x[11] - vcx
    V[0, 4] = x[12] - vcy
    V[0, 5] = x[13] - vcz
    for k in range(6):
        A[0, k] = 0.0
    zero6 = w.f6
    for k in range(6):
        zero6[k] = 0.0
    for i in range(1, nb):
        p = PARENT[i]
        qi = QIDX[i]
        ang = x[qi + 1]  # alpha1, alpha2, beta1, beta2 sit at x[7..10]
        qd = x[qi + 11]
        c = math.cos(ang)
        s = math.sin(ang)
        cs[i, 0] = c
        cs[i, 1] = s
        r = jr[i]
        if p == 0 and decoupled:
            # decoupled modes: the arm moves as on a fixed base and ignores the current
            _motion_to_child(c, s, r, zero6, V[i])
            _motion_to_child(c, s, r, zero6, A[i])
            up[i, 0] = c * 0.0 - s * 1.0
            up[i, 1] = 0.0
            up[i, 2] = s * 0.0 + c * 1.0
        else:
            _motion_to_child(c, s, r, V[p], V[i])
            _motion_to_child(c, s, r, A[p], A[i])
            up[i, 0] = c * up[p, 0] - s * up[p, 2]
            up[i, 1] = up[p, 1]
            up[i, 2] = s * up[p, 0] + c * up[p, 2]
        V[i, 1] += qd
        # A += V x_m (S qd), S = e_y (angular): [w x e_y qd; v x e_y qd]
        wx, wy, wz, vx, vy, vz = V[i, 0], V[i, 1], V[i, 2], V[i, 3], V[i, 4], V[i, 5]
        A[i, 0] += -wz * qd
        A[i, 2] += wx * qd
        A[i, 3] += -vz * qd
        A[i, 5] += vx * qd


@_jit
def _bias_and_loads(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
                    hs: np.ndarray, hsl: np.ndarray, t: float, x: np.ndarray, u: np.ndarray,
                    w: Work) -> None:
    """Per-body inertial bias minus external loads, then the backward pass into w.C."""
    V, A, F, cs, up = w.V, w.A, w.F, w.cs, w.up
    nb = 5 if iw[I_ROTOR_FULL] == 1 else 3
    decoupled = iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM
    for i in range(nb):
        _bias_force(inert[0, i], inert[1, i], V[i], A[i], F[i], w.h6)
    # --- hull loads (body 0) ---
    F0 = F[0]
    # thrusters: body force and moment at O_v
    F0[0] -= u[3]
    F0[1] -= u[4]
    F0[2] -= u[5]
    F0[3] -= u[0]
    F0[4] -= u[1]
    F0[5] -= u[2]
    # hydrostatics: point forces F_up * up at listed points
    for k in range(hs.shape[0]):
        fu = hs[k, 3]
        _add_point_force(F0, hs[k, 0], hs[k, 1], hs[k, 2],
                         fu * up[0, 0], fu * up[0, 1], fu * up[0, 2])
    phase_rate = w.rates
    phase_rate[0] = 0.0
    phase_rate[1] = 0.0
    phase_rate[2] = 0.0
    if iw[I_HYDRO] == 1 and iw[I_COUPLING] != FIXED_BASE:
        V0 = V[0]
                # linear damping on the relative twist (Fossen order u v w p q r)
        F0[3] += pf[P_HULL_DAMPING + 0] * V0[3]
        F0[4] += pf[P_HULL_DAMPING + 1] * V0[4]
        F0[5] += pf[P_HULL_DAMPING + 2] * V0[5]
        F0[0] += pf[P_HULL_DAMPING + 3] * V0[0]
        F0[1] += pf[P_HULL_DAMPING + 4] * V0[1]
        F0[2] += pf[P_HULL_DAMPING + 5] * V0[2]
        if iw[I_DRAG] == 1:
            ur = V0[3]
            area = 0.25 * math.pi * pf[P_D_V] * pf[P_D_V]
            F0[3] += 0.5 * pf[P_RHO] * pf[P_C_D_AXIAL] * area * abs(ur) * ur
        phase_rate[0] = _cylinder_loads(pf, iw, V0, F0, -0.5 * pf[P_L_V], pf[P_L_V], pf[P_D_V],
                                        iw[I_VIV_HULL], x[23], t)
    # --- link loads ---
    for n in range(2):
        i = n + 1
        Fi = F[i]
        for k in range(2):
            fu = hsl[n, k, 3]
            _add_point_force(Fi, hsl[n, k, 0], hsl[n, k, 1], hsl[n, k, 2],
                             fu * up[i, 0], fu * up[i, 1], fu * up[i, 2])
        if iw[I_HYDRO] == 1:
            phase_rate[i] = _cylinder_loads(pf, iw, V[i], Fi, 0.0, pf[P_L_LINK + n], pf[P_D_LINK + n],
                                            iw[I_VIV_LINKS], x[23 + i], t)
    # --- backward pass ---
    C = w.C
    for k in range(10):
        C[k] = 0.0
    for i in range(nb - 1, 0, -1):
        p = PARENT[i]
        C[QIDX[i]] = F[i, 1]
        if p == 0 and decoupled:
            continue
        _force_to_parent_add(cs[i, 0], cs[i, 1], jr[i], F[i], F[p])
    C[0] = F0[3]
    C[1] = F0[4]
    C[2] = F0[5]
    C[3] = F0[0]
    C[4] = F0[1]
    C[5] = F0[2]


@_jit
def _joint_forces(pf: np.ndarray, iw: np.ndarray, x: np.ndarray, u: np.ndarray, w: Work) -> None:
    """Generalized joint, motor, friction and k_m forces into w.Qj (MODEL.md §4, §6)."""
    Q = w.Qj
    zdot = w.zdot
    for k in range(10):
        Q[k] = 0.0
    for n in range(2):
        ad = x[17 + n]
        bd = x[19 + n]
        Q[6 + n] -= pf[P_C_ALPHA + n] * ad
        qb = u[6 + n] - pf[P_C_BETA + n] * bd
        if iw[I_FRICTION] == 1:
            qb -= friction_torque(pf, bd)
        tau = 0.0
        zd = 0.0
        if iw[I_JOINT] != RIGID:
            delta = x[9 + n] / pf[P_N] - x[7 + n]
            ddelta = bd / pf[P_N] - ad
            tau, zd = joint_torque(pf, iw, delta, ddelta, x[21 + n])
            Q[6 + n] += tau
            if iw[I_GEAR_PAPER] == 1:
                qb -= tau
            else:
                qb -= tau / pf[P_N]
        Q[8 + n] += qb
        zdot[n] = zd
        w.aux[n] = tau
    if iw[I_COUPLING] == KM:
        R = w.R
        theta = -math.asin(min(1.0, max(-1.0, R[2, 0])))
        phi = math.atan2(R[2, 1], R[2, 2])
        eps = (x[7] - pf[P_ALPHA1_0]) - (theta - pf[P_THETA_0])
        Q[4] += pf[P_K_M] * eps * math.cos(phi)
        Q[5] -= pf[P_K_M] * eps * math.sin(phi)
        Q[6] -= pf[P_K_M] * eps


@_jit
def _mass_matrix(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
                 w: Work) -> None:
    """Composite-rigid-body algorithm: M(alpha) in zeta order into w.M (MODEL.md §3.1)."""
    nb = 5 if iw[I_ROTOR_FULL] == 1 else 3
    Ic, X, T6, M, cs = w.Ic, w.X, w.T6, w.M, w.cs
    for i in range(nb):
        for a in range(6):
            for b in range(6):
                Ic[i, a, b] = inert[0, i, a, b]
    for a in range(10):
        for b in range(10):
            M[a, b] = 0.0
    for i in range(nb - 1, 0, -1):
        _xform_matrix(cs[i, 0], cs[i, 1], jr[i], X)
        _add_xt_i_x(X, Ic[i], Ic[PARENT[i]], T6)
    f = w.h6
    g = w.g6
    for i in range(1, nb):
        qi = QIDX[i]
        for a in range(6):
            f[a] = Ic[i, a, 1]
        M[qi, qi] = f[1]
        j = i
        while PARENT[j] != 0:
            _force_to_parent(cs[j, 0], cs[j, 1], jr[j], f, g)
            for a in range(6):
                f[a] = g[a]
            j = PARENT[j]
            M[qi, QIDX[j]] = f[1]
            M[QIDX[j], qi] = f[1]
        _force_to_parent(cs[j, 0], cs[j, 1], jr[j], f, g)
        for a in range(3):
            M[a, qi] = g[3 + a]
            M[qi, a] = g[3 + a]
            M[3 + a, qi] = g[a]
            M[qi, 3 + a] = g[a]
    base = Ic[0]
    if iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM:
        base = inert[0, 0]  # frozen-payload vehicle block, see model.py
    if iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM:
        for a in range(6):
            for qi in range(6, 10):
                M[a, qi] = 0.0
                M[qi, a] = 0.0
    for a in range(3):
        for b in range(3):
            M[a, b] = base[3 + a, 3 + b]
            M[a, 3 + b] = base[3 + a, b]
            M[3 + a, b] = base[a, 3 + b]
            M[3 + a, 3 + b] = base[a, b]
    # Spong rotors (paper eq 14): J_a1 beta1_dot^2 + J_a2 (alpha1_dot^2 + beta2_dot^2)
    M[8, 8] += pf[P_J_SPONG + 0]
    M[9, 9] += pf[P_J_SPONG + 1]
    M[6, 6] += pf[P_J_SPONG + 1]


@_jit
def _cholesky_solve(A: np.ndarray, b: np.ndarray, n: int, dinv: np.ndarray) -> bool:
    """Solve A y = b in place (A's lower triangle overwritten, b becomes y); False if not SPD.

    dinv: scratch of length >= n for the reciprocal pivots.
    """
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        A[j, j] = d
        inv = 1.0 / d
        dinv[j] = inv
        for i in range(j + 1, n):
            acc = A[i, j]
            for k in range(j):
                acc -= A[i, k] * A[j, k]
            A[i, j] = acc * inv
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= A[i, k] * b[k]
        b[i] = acc * dinv[i]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for k in range(i + 1, n):
            acc -= A[k, i] * b[k]
        b[i] = acc * dinv[i]
    return True


@_jit
def rhs_into(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
             hsl: np.ndarray, er: np.ndarray, t: float, x: np.ndarray, u: np.ndarray, w: Work,
             xd: np.ndarray) -> int:
    """Continuous-time right-hand side f(t, x, u) into ``xd``; returns 0 or -1 (M not SPD).

    After the call ``w.M`` holds M(alpha), ``w.zdd`` the relative acceleration, ``w.aux[0:2]``
    the transmitted joint torques (flexible joints) -- the caller computes rigid ones.
    """
    _kinematics(pf, iw, jr, x, u, w)
    _bias_and_loads(pf, iw, inert, jr, hs, hsl, t, x, u, w)
    _joint_forces(pf, iw, x, u, w)
    _mass_matrix(pf, iw, inert, jr, w)
    phase_rate, zdot = w.rates, w.zdot
    M, Mr, rr, zdd, E = w.M, w.Mr, w.rr, w.zdd, er
    n = iw[I_N_RED]
    if iw[I_E_IDENTITY] == 1:
        # Spong rotors leave the motor rows diagonal (M_beta_beta = J_a, no cross terms):
        # solve the 8x8 vehicle+link block and the motors separately
        ns = 10 if iw[I_ROTOR_FULL] == 1 else 8
        for a in range(10):
            rr[a] = w.Qj[a] - w.C[a]
        for a in range(ns):
            for b in range(ns):
                Mr[a, b] = M[a, b]
        if not _cholesky_solve(Mr, rr, ns, w.dinv):
            return -1
        for a in range(ns, 10):
            rr[a] = rr[a] / M[a, a]
        for a in range(10):
            zdd[a] = rr[a]
    else:
        # reduced system E^T M E zr = E^T (Q - C), zeta_dot = E zr (MODEL.md §4.1)
        for a in range(n):
            acc = 0.0
            for k in range(10):
                acc += E[k, a] * (w.Qj[k] - w.C[k])
            rr[a] = acc
            for b in range(n):
                acc = 0.0
                for k in range(10):
                    ek = E[k, a]
                    if ek != 0.0:
                        for m in range(10):
                            acc += ek * M[k, m] * E[m, b]
                Mr[a, b] = acc
        if not _cholesky_solve(Mr, rr, n, w.dinv):
            return -1
        for k in range(10):
            acc = 0.0
            for a in range(n):
                acc += E[k, a] * rr[a]
            zdd[k] = acc
    R = w.R
    # kinematics: p_dot = R nu_lin; q_dot = 1/2 q (x) (0, omega)
    vx, vy, vz = x[11], x[12], x[13]
    for k in range(3):
        xd[k] = R[k, 0] * vx + R[k, 1] * vy + R[k, 2] * vz
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    wx, wy, wz = x[14], x[15], x[16]
    xd[3] = 0.5 * (-qx * wx - qy * wy - qz * wz)
    xd[4] = 0.5 * (qw * wx + qy * wz - qz * wy)
    xd[5] = 0.5 * (qw * wy + qz * wx - qx * wz)
    xd[6] = 0.5 * (qw * wz + qx * wy - qy * wx)
    xd[7] = x[17]
    xd[8] = x[18]
    xd[9] = x[19]
    xd[10] = x[20]
    # zeta_dot = zeta_r_dot - [omega x R^T V_c; 0]  (constant current, MODEL.md §3.2)
    for k in range(10):
        xd[11 + k] = zdd[k]
    if iw[I_COUPLING] != FIXED_BASE:
        vcx = vx - w.V[0, 3]
        vcy = vy - w.V[0, 4]
        vcz = vz - w.V[0, 5]
        cx, cy, cz = _cross(wx, wy, wz, vcx, vcy, vcz)
        xd[11] -= cx
        xd[12] -= cy
        xd[13] -= cz
    xd[21] = zdot[0]
    xd[22] = zdot[1]
    xd[23] = phase_rate[0]
    xd[24] = phase_rate[1]
    xd[25] = phase_rate[2]
    return 0


@njit(cache=True, error_model='numpy')
def _check(x: np.ndarray) -> int:
    """Index of the first non-finite or absurd entry of x, or -1."""
    for k in range(x.shape[0]):
        v = x[k]
        if not (abs(v) < STATE_LIMIT):
            return k
    return -1


@_jit
def rk4_n(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
          hsl: np.ndarray, er: np.ndarray, x: np.ndarray, u: np.ndarray, t0: float, dt: float,
          n: int, out: np.ndarray) -> tuple[int, int, float]:
    """n classical RK4 steps with zero-order hold on u; result in ``out``.

    Returns (status, index, time): status 0 ok, 1 non-finite/absurd state ``index`` at
    ``time``, 2 mass matrix not positive definite at ``time``.  The quaternion is
    renormalised after every step (MODEL.md §9).
    """
    w = make_work()
    nx = x.shape[0]
    ks = np.empty((4, nx))
    xt = np.empty(nx)
    for k in range(nx):
        out[k] = x[k]
    t = t0
    for step in range(n):
        # one call site for the four stages keeps the compiled code small
        for stage in range(4):
            if stage == 0:
                for k in range(nx):
                    xt[k] = out[k]
                ts = t
            else:
                h = dt if stage == 3 else 0.5 * dt
                kp = ks[stage - 1]
                for k in range(nx):
                    xt[k] = out[k] + h * kp[k]
                ts = t + h
            if rhs_into(pf, iw, inert, jr, hs, hsl, er, ts, xt, u, w, ks[stage]) != 0:
                return 2, -1, t
        for k in range(nx):
            out[k] += dt / 6.0 * (ks[0, k] + 2.0 * ks[1, k] + 2.0 * ks[2, k] + ks[3, k])
        qn = math.sqrt(out[3] ** 2 + out[4] ** 2 + out[5] ** 2 + out[6] ** 2)
        if qn > 0.0:
            for k in range(3, 7):
                out[k] /= qn
        t = t0 + (step + 1) * dt
        bad = _check(out)
        if bad >= 0:
            return 1, bad, t
    return 0, -1, t


@_jit
def rhs_eval(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
             hsl: np.ndarray, er: np.ndarray, t: float, x: np.ndarray, u: np.ndarray,
             xd: np.ndarray, mass: np.ndarray, aux: np.ndarray) -> int:
    """One right-hand side with a fresh workspace; also returns M (10x10) and aux.

    aux: [tau_joint1, tau_joint2, zeta_r_dot (10)]; for rigid joints tau_joint is the
    constraint torque N (Q_beta - C_beta - (M zeta_dot)_beta) (MODEL.md §4.1).
    """
    w = make_work()
    st = rhs_into(pf, iw, inert, jr, hs, hsl, er, t, x, u, w, xd)
    for a in range(10):
        for b in range(10):
            mass[a, b] = w.M[a, b]
        aux[2 + a] = w.zdd[a]
    aux[0] = w.aux[0]
    aux[1] = w.aux[1]
    if iw[I_JOINT] == RIGID and st == 0:
        for n in range(2):
            r = 8 + n
            acc = 0.0
            for b in range(10):
                acc += w.M[r, b] * w.zdd[b]
            aux[n] = pf[P_N] * (w.Qj[r] - w.C[r] - acc)
    return st
