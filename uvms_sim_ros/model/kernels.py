# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Compiled right-hand side and RK4 stepper: the one source of truth for the equations.

Formulation (MODEL.md §3; [S] Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2-6):
the UVMS is a tree of up to five bodies, each with a constant 6x6 generalized inertia in
its own frame (rigid-body inertia plus added mass), joined by revolute joints about +j:

  0 hull (floating base; twist nu = [v; omega] in FLU)
  1 link 1 (parent 0, angle alpha1, joint at O1 = (s_u, s_v, s_w))
  2 link 2 (parent 1, angle alpha2, joint at O2 = (l1, 0, 0) in link-1 coordinates)
  3 rotor 1 (parent 0, angle beta1 at O1)     -- only with rotor = 'full'
  4 rotor 2 (parent 1, angle beta2 at O2)     -- only with rotor = 'full'

Spatial vectors are ordered [angular; linear] inside this module (Featherstone) and
[linear; angular] at its boundary (Fossen, the paper's zeta).  The composite-rigid-body
algorithm gives M(alpha) (= MODEL.md §3.1's sum over composite Jacobians); the recursive
Newton-Euler pass gives b - Q_ext.  The bias of each body is I a + v x* (I v): Kirchhoff's
equations for any constant symmetric inertia, so the hull block reproduces Fossen's
C_RB + C_A with the Munk moment, and the whole equals MODEL.md §3.2's Boltzmann-Hamel form.
Everything is evaluated in velocities relative to the constant current (MODEL.md §3.2).

Speed: 6-vectors are tuples (values, kept in registers), only the 10x10 system and the
composite inertias live in arrays.  The kernels allocate nothing: the caller passes one flat
scratch buffer ``work`` of N_WORK floats, carved into named arrays by :func:`_carve`, so they
run without numba's reference-counting runtime (``_nrt=False`` where numba has it; with it,
the atomic increment/decrement of every array argument of every right-hand side took 28 % of
a step).  There are no bounds checks: every entry point checks its arrays' sizes (status 3).
Helpers take indices into whole arrays, never slices, and index arguments are np.intp
constants (:data:`_INDEX`), so each helper compiles once.  Fast-math is on without
'nnan'/'ninf', so a NaN or inf survives to the divergence check of ``rk4_n``, which stops at
the first non-finite or absurd state and reports it by status code (never by returning NaN).
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np
from uvms_sim_ros.model.layout import NU_INPUT, NX, OUTPUT_COLUMNS

#: the sizes every entry point checks (the kernels run without bounds checks)
_N_OUT = len(OUTPUT_COLUMNS)

#: fast-math without 'nnan'/'ninf': NaN and inf must survive so divergence is detected
_FASTMATH = {'reassoc', 'contract', 'arcp', 'nsz', 'afn'}


def _without_runtime() -> dict[str, bool]:
    """Return ``{'_nrt': False}`` if this numba can compile without its runtime, else ``{}``.

    ``_nrt`` is an underscore option of numba's CPU target (tested here with numba 0.68). The
    kernels allocate nothing, so they are correct either way; should a numba release drop the
    option, they only pay for numba's reference counting again (about a quarter of a step).
    """
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:  # pragma: no cover - numba reorganised
        return {}
    return {'_nrt': False} if hasattr(CPUTargetOptions, '_nrt') else {}


#: nogil: a caller's other Python threads (the node's publisher) run while the model steps;
#: no numba runtime: no reference counting (the kernels allocate nothing, module docstring)
_jit = njit(cache=True, fastmath=_FASTMATH, error_model='numpy', nogil=True,
            **_without_runtime())

Vec6 = tuple[float, float, float, float, float, float]
Vec3 = tuple[float, float, float]
Mat3 = tuple[float, float, float, float, float, float, float, float, float]

# ---- switches ---------------------------------------------------------------------------
FIXED_BASE, NONE, KM, FULL = 0, 1, 2, 3
RIGID, TORSIONAL, HYSTERETIC = 0, 1, 2

#: state limit for divergence detection: |x_i| above this is treated as diverged
STATE_LIMIT = 1.0e8
#: VIV phases beyond this (rad) are wrapped into [0, 2 pi) after a step
PHASE_WRAP = 1.0e4

#: integer constants for the helpers' index arguments, as np.intp: numba compiles a helper
#: once per argument type, and a literal 0, 1, 2 would be a type of its own (one compile of
#: the helper per literal value; a third of the cold compile time)
_INDEX = tuple(np.intp(k) for k in range(34))
#: body indices into ``inert`` (module docstring) and the two inertias of each body:
#: inert[_IA] at the body origin, inert[_IB] the one of the velocity products
_HULL, _LINK1, _LINK2, _ROTOR1, _ROTOR2 = _INDEX[:5]
_IA, _IB = _INDEX[:2]

# 8-point Gauss-Legendre nodes and weights on [-1, 1] (strip-theory drag, MODEL.md §5.4)
_GL_X = np.array([-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                  -0.1834346424956498, 0.1834346424956498, 0.5255324099163290,
                  0.7966664774136267, 0.9602898564975363])
_GL_W = np.array([0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                  0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                  0.2223810344533745, 0.1012285362903763])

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

FLOAT_NAMES = ('rho', 'l_v', 'd_v', 'C_d', 'C_d_axial', 'C_l', 'St', 'viv_phase0', 'N', 'k_l',
               'c_j', 'bw_A', 'bw_a', 'bw_b', 'bw_n', 'bw_sigma', 'bw_kappa', 'F_C', 'F_S',
               'v_s', 'mu_s', 'lambda_f', 'k_m', 'alpha1_0', 'theta_0')
ARRAY_NAMES = (('hull_damping', 6), ('l_link', 2), ('d_link', 2), ('c_alpha', 2), ('c_beta', 2),
               ('J_spong', 2))
INT_NAMES = ('coupling', 'joint', 'rotor_full', 'gear_paper', 'hydro', 'drag', 'viv_hull',
             'viv_links', 'viv_paper', 'friction', 'bw_abs', 'n_red', 'e_identity')


# ---- spatial algebra on 6-tuples [angular; linear] --------------------------------------

@_jit
def _rot9(w: float, x: float, y: float, z: float) -> tuple[float, ...]:
    """Return R00..R22 (row major) of the rotation world<-body of the quaternion (w, x, y, z)."""
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@_jit
def quat_to_rot(q: np.ndarray, R: np.ndarray) -> None:
    """Fill R with the rotation matrix world<-body of the unit quaternion q = (w, x, y, z)."""
    r = _rot9(q[0], q[1], q[2], q[3])
    for i in range(3):
        for j in range(3):
            R[i, j] = r[3 * i + j]


@_jit
def _xm(c: float, s: float, r: Vec3, m: Vec6) -> Vec6:
    """Motion vector from parent to child coordinates (Featherstone X m).

    The child frame is the parent's shifted by r and rotated by R_y(gamma), c = cos gamma,
    s = sin gamma; parent-to-child rotation E = R_y^T = [[c, 0, -s], [0, 1, 0], [s, 0, c]].
    """
    wx, wy, wz, vx, vy, vz = m
    vx += wy * r[2] - wz * r[1]
    vy += wz * r[0] - wx * r[2]
    vz += wx * r[1] - wy * r[0]
    return (c * wx - s * wz, wy, s * wx + c * wz, c * vx - s * vz, vy, s * vx + c * vz)


@_jit
def _xf(c: float, s: float, r: Vec3, f: Vec6) -> Vec6:
    """Force [n; f] from child to parent coordinates (X^T f)."""
    n0 = c * f[0] + s * f[2]
    n1 = f[1]
    n2 = -s * f[0] + c * f[2]
    fx = c * f[3] + s * f[5]
    fy = f[4]
    fz = -s * f[3] + c * f[5]
    return (n0 + r[1] * fz - r[2] * fy, n1 + r[2] * fx - r[0] * fz,
            n2 + r[0] * fy - r[1] * fx, fx, fy, fz)


@_jit
def _add(a: Vec6, b: Vec6) -> Vec6:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5])


@_jit
def _sub(a: Vec6, b: Vec6) -> Vec6:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3], a[4] - b[4], a[5] - b[5])


@_jit
def _mv(In: np.ndarray, w: int, k: int, m: Vec6) -> Vec6:
    """Return In[w, k] m for the 6x6 inertia In[w, k] of a (2, 5, 6, 6) array and a 6-tuple m.

    The 4-D array is indexed rather than sliced (a view In[w, k] would be a new array object
    per call, reference counted whenever numba's runtime is on).
    """
    m0, m1, m2, m3, m4, m5 = m
    return (
        In[w, k, 0, 0] * m0 + In[w, k, 0, 1] * m1 + In[w, k, 0, 2] * m2
        + In[w, k, 0, 3] * m3 + In[w, k, 0, 4] * m4 + In[w, k, 0, 5] * m5,
        In[w, k, 1, 0] * m0 + In[w, k, 1, 1] * m1 + In[w, k, 1, 2] * m2
        + In[w, k, 1, 3] * m3 + In[w, k, 1, 4] * m4 + In[w, k, 1, 5] * m5,
        In[w, k, 2, 0] * m0 + In[w, k, 2, 1] * m1 + In[w, k, 2, 2] * m2
        + In[w, k, 2, 3] * m3 + In[w, k, 2, 4] * m4 + In[w, k, 2, 5] * m5,
        In[w, k, 3, 0] * m0 + In[w, k, 3, 1] * m1 + In[w, k, 3, 2] * m2
        + In[w, k, 3, 3] * m3 + In[w, k, 3, 4] * m4 + In[w, k, 3, 5] * m5,
        In[w, k, 4, 0] * m0 + In[w, k, 4, 1] * m1 + In[w, k, 4, 2] * m2
        + In[w, k, 4, 3] * m3 + In[w, k, 4, 4] * m4 + In[w, k, 4, 5] * m5,
        In[w, k, 5, 0] * m0 + In[w, k, 5, 1] * m1 + In[w, k, 5, 2] * m2
        + In[w, k, 5, 3] * m3 + In[w, k, 5, 4] * m4 + In[w, k, 5, 5] * m5)


@_jit
def _bias(inert: np.ndarray, k: int, V: Vec6, A: Vec6) -> Vec6:
    """Inertial wrench Ia A + V x* (Ib V) of body k (Kirchhoff / Euler-Poincare, [S] 2.67).

    Ia = inert[0, k] (the inertia), Ib = inert[1, k] (the one of the velocity products).
    """
    return _add(_mv(inert, _IA, k, A), _vel_bias(inert, k, V))


@_jit
def _vel_bias(inert: np.ndarray, k: int, V: Vec6) -> Vec6:
    """Velocity-product wrench V x* (Ib V) of body k: :func:`_bias` for zero acceleration."""
    h0, h1, h2, h3, h4, h5 = _mv(inert, _IB, k, V)
    wx, wy, wz, vx, vy, vz = V
    return (wy * h2 - wz * h1 + vy * h5 - vz * h4,
            wz * h0 - wx * h2 + vz * h3 - vx * h5,
            wx * h1 - wy * h0 + vx * h4 - vy * h3,
            wy * h5 - wz * h4,
            wz * h3 - wx * h5,
            wx * h4 - wy * h3)


@_jit
def _joint_child(c: float, s: float, r: Vec3, Vp: Vec6, Ap: Vec6,
                 qd: float) -> tuple[Vec6, Vec6]:
    """Child twist V = X Vp + S qd and bias acceleration A = X Ap + V x (S qd), S = [e_y; 0]."""
    V = _xm(c, s, r, Vp)
    V = (V[0], V[1] + qd, V[2], V[3], V[4], V[5])
    A = _xm(c, s, r, Ap)
    # V x_m [e_y qd; 0] = [omega x e_y qd; v x e_y qd]
    A = (A[0] - V[2] * qd, A[1], A[2] + V[0] * qd, A[3] - V[5] * qd, A[4], A[5] + V[3] * qd)
    return V, A


@_jit
def _hydrostatic(rows: np.ndarray, k0: int, k1: int, ux: float, uy: float, uz: float) -> Vec6:
    """Wrench of point forces F_up * up at rows[k0:k1] = (x, y, z, F_up) (MODEL.md §5.1)."""
    n0 = n1 = n2 = f0 = f1 = f2 = 0.0
    for k in range(k0, k1):
        px, py, pz, fu = rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3]
        fx, fy, fz = fu * ux, fu * uy, fu * uz
        n0 += py * fz - pz * fy
        n1 += pz * fx - px * fz
        n2 += px * fy - py * fx
        f0 += fx
        f1 += fy
        f2 += fz
    return (n0, n1, n2, f0, f1, f2)


@_jit
def _cylinder(pf: np.ndarray, iw: np.ndarray, V: Vec6, s0: float, length: float, diam: float,
              with_viv: int, phase: float, t: float) -> tuple[Vec6, float]:
    """Cross-flow strip drag and vortex-induced lift on a cylinder along body x, s0..s0+L.

    V: body twist relative to the water.  Returns the external wrench at the body origin
    and the VIV phase rate 2 pi St U / D (MODEL.md §5.4, §5.6; eqs 27-29 corrected).
    """
    wx, wy, wz, vx, vy, vz = V
    fy = fz = my = mz = 0.0
    if iw[I_DRAG] == 1:
        half = 0.5 * length
        mid = s0 + half
        kq = 0.5 * pf[P_RHO] * pf[P_C_D] * diam * half
        for g in range(8):
            sx = mid + half * _GL_X[g]
            # velocity of the point (sx, 0, 0): v + omega x r; cross-flow part (0, py, pz)
            py = vy + wz * sx
            pz = vz - wy * sx
            wgt = _GL_W[g] * kq * math.sqrt(py * py + pz * pz)
            fy -= wgt * py
            fz -= wgt * pz
            # moment of (0, -wgt py, -wgt pz) at (sx, 0, 0)
            my += sx * wgt * pz
            mz -= sx * wgt * py
    rate = 0.0
    if with_viv == 1:
        cx = s0 + 0.5 * length
        py = vy + wz * cx
        pz = vz - wy * cx
        U = math.sqrt(py * py + pz * pz)
        rate = 2.0 * math.pi * pf[P_ST] * U / diam
        if iw[I_VIV_PAPER] == 1:
            # eq 28 literal: (pi/4) C_l rho D U^2 cos(omega_vs t + theta), per unit length
            amp = (0.25 * math.pi * pf[P_C_L] * pf[P_RHO] * diam * U
                   * math.cos(rate * t + pf[P_VIV_PHASE0]))
        else:
            amp = 0.5 * pf[P_RHO] * pf[P_C_L] * diam * length * U * math.cos(phase)
        # lift along e_x x v_perp = (0, -pz, py), applied at the centre
        ly = -amp * pz
        lz = amp * py
        fy += ly
        fz += lz
        my -= cx * lz
        mz += cx * ly
    return (0.0, my, mz, 0.0, fy, fz), rate


@_jit
def friction_torque(pf: np.ndarray, w: float) -> float:
    """Stribeck motor friction f(beta_dot), eqs 21-22; sig(x) = tanh(lambda x / 2) (§4.4)."""
    return math.tanh(0.5 * pf[P_LAMBDA_F] * w) * (
        pf[P_F_C] + pf[P_F_S] * math.exp(-((abs(w) / pf[P_V_S]) ** pf[P_MU_S])))


@_jit
def joint_torque(pf: np.ndarray, iw: np.ndarray, delta: float, ddelta: float,
                 z: float) -> tuple[float, float]:
    """Return the transmitted joint torque tau_n and dz/dt (eqs 17-20 corrected, §4.2-4.3)."""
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


@_jit
def _block3(Y: np.ndarray, yw: int, yk: int, i0: int, j0: int) -> Mat3:
    """Return the 3x3 block Y[yw, yk, i0:i0+3, j0:j0+3] as a row-major 9-tuple."""
    return (Y[yw, yk, i0, j0], Y[yw, yk, i0, j0 + 1], Y[yw, yk, i0, j0 + 2],
            Y[yw, yk, i0 + 1, j0], Y[yw, yk, i0 + 1, j0 + 1], Y[yw, yk, i0 + 1, j0 + 2],
            Y[yw, yk, i0 + 2, j0], Y[yw, yk, i0 + 2, j0 + 1], Y[yw, yk, i0 + 2, j0 + 2])


@_jit
def _rot3(c: float, s: float, Y: Mat3) -> Mat3:
    """Return R Y R^T for R = R_y(gamma) = [[c, 0, s], [0, 1, 0], [-s, 0, c]] (child -> parent)."""
    y00, y01, y02, y10, y11, y12, y20, y21, y22 = Y
    # Z = R Y (rows), then Z R^T (columns)
    z00, z01, z02 = c * y00 + s * y20, c * y01 + s * y21, c * y02 + s * y22
    z20, z21, z22 = c * y20 - s * y00, c * y21 - s * y01, c * y22 - s * y02
    return (c * z00 + s * z02, z01, c * z02 - s * z00,
            c * y10 + s * y12, y11, c * y12 - s * y10,
            c * z20 + s * z22, z21, c * z22 - s * z20)


@_jit
def _skew_left(rx: float, ry: float, rz: float, X: Mat3) -> Mat3:
    """Return S(r) X, S(r) = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]."""
    x00, x01, x02, x10, x11, x12, x20, x21, x22 = X
    return (ry * x20 - rz * x10, ry * x21 - rz * x11, ry * x22 - rz * x12,
            rz * x00 - rx * x20, rz * x01 - rx * x21, rz * x02 - rx * x22,
            rx * x10 - ry * x00, rx * x11 - ry * x01, rx * x12 - ry * x02)


@_jit
def _skew_right(X: Mat3, rx: float, ry: float, rz: float) -> Mat3:
    """Return X S(r)."""
    x00, x01, x02, x10, x11, x12, x20, x21, x22 = X
    return (rz * x01 - ry * x02, rx * x02 - rz * x00, ry * x00 - rx * x01,
            rz * x11 - ry * x12, rx * x12 - rz * x10, ry * x10 - rx * x11,
            rz * x21 - ry * x22, rx * x22 - rz * x20, ry * x20 - rx * x21)


@_jit
def _add_child_inertia(c: float, s: float, r: Vec3, Ic: np.ndarray, iw_: int, ik: int,
                       base: np.ndarray, bw: int, bk: int, out: np.ndarray, ow: int,
                       ok: int) -> None:
    """Set out[ow, ok] = base[bw, bk] + X^T Ic[iw_, ik] X, X = rot(R_y(gamma)^T) xlt(r) ([S] 2.66).

    Ic, base and out are (., ., 6, 6) arrays (the body inertias or the composite workspace),
    indexed rather than sliced (no array views in the hot path); base may be out itself (then
    the child is added in place).  By 3x3 blocks held in registers
    (9-tuples): rotate each block, then shift by r: with S = S(r) and the rotated blocks
    A, B, C: [[A - B S - (B S)^T - S C S, B + S C], [(B + S C)^T, C]].
    """
    k0, k3 = _INDEX[0], _INDEX[3]
    A = _rot3(c, s, _block3(Ic, iw_, ik, k0, k0))
    B = _rot3(c, s, _block3(Ic, iw_, ik, k0, k3))
    C = _rot3(c, s, _block3(Ic, iw_, ik, k3, k3))
    rx, ry, rz = r
    P = _skew_left(rx, ry, rz, C)      # S C
    Q = _skew_right(B, rx, ry, rz)     # B S
    PS = _skew_right(P, rx, ry, rz)    # S C S
    for i in range(3):
        for j in range(3):
            out[ow, ok, i, j] = (base[bw, bk, i, j] + A[3 * i + j] - Q[3 * i + j]
                                 - Q[3 * j + i] - PS[3 * i + j])
            tr = B[3 * i + j] + P[3 * i + j]
            out[ow, ok, i, 3 + j] = base[bw, bk, i, 3 + j] + tr
            out[ow, ok, 3 + j, i] = base[bw, bk, 3 + j, i] + tr
            out[ow, ok, 3 + i, 3 + j] = base[bw, bk, 3 + i, 3 + j] + C[3 * i + j]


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
def _solve8(A: np.ndarray, b: np.ndarray) -> bool:
    """Solve A[:8, :8] y = b[:8] in place by an unrolled L D L^T factorization.

    Reads the lower triangle of A and leaves A unchanged; False if it is not positive
    definite (a pivot d_j <= 0).  Straight-line code on scalars, generated by
    scripts/gen_unrolled_solve.py (do not edit by hand): the loop Cholesky of this size
    is latency-bound on its short loops and its square roots (3.5x slower here).
    """
    d0 = A[0, 0]
    if not d0 > 0.0:
        return False
    i0 = 1.0 / d0
    w10 = A[1, 0]
    l10 = w10 * i0
    w20 = A[2, 0]
    l20 = w20 * i0
    w30 = A[3, 0]
    l30 = w30 * i0
    w40 = A[4, 0]
    l40 = w40 * i0
    w50 = A[5, 0]
    l50 = w50 * i0
    w60 = A[6, 0]
    l60 = w60 * i0
    w70 = A[7, 0]
    l70 = w70 * i0
    d1 = A[1, 1] - l10 * w10
    if not d1 > 0.0:
        return False
    i1 = 1.0 / d1
    w21 = A[2, 1] - l20 * w10
    l21 = w21 * i1
    w31 = A[3, 1] - l30 * w10
    l31 = w31 * i1
    w41 = A[4, 1] - l40 * w10
    l41 = w41 * i1
    w51 = A[5, 1] - l50 * w10
    l51 = w51 * i1
    w61 = A[6, 1] - l60 * w10
    l61 = w61 * i1
    w71 = A[7, 1] - l70 * w10
    l71 = w71 * i1
    d2 = A[2, 2] - l20 * w20 - l21 * w21
    if not d2 > 0.0:
        return False
    i2 = 1.0 / d2
    w32 = A[3, 2] - l30 * w20 - l31 * w21
    l32 = w32 * i2
    w42 = A[4, 2] - l40 * w20 - l41 * w21
    l42 = w42 * i2
    w52 = A[5, 2] - l50 * w20 - l51 * w21
    l52 = w52 * i2
    w62 = A[6, 2] - l60 * w20 - l61 * w21
    l62 = w62 * i2
    w72 = A[7, 2] - l70 * w20 - l71 * w21
    l72 = w72 * i2
    d3 = A[3, 3] - l30 * w30 - l31 * w31 - l32 * w32
    if not d3 > 0.0:
        return False
    i3 = 1.0 / d3
    w43 = A[4, 3] - l40 * w30 - l41 * w31 - l42 * w32
    l43 = w43 * i3
    w53 = A[5, 3] - l50 * w30 - l51 * w31 - l52 * w32
    l53 = w53 * i3
    w63 = A[6, 3] - l60 * w30 - l61 * w31 - l62 * w32
    l63 = w63 * i3
    w73 = A[7, 3] - l70 * w30 - l71 * w31 - l72 * w32
    l73 = w73 * i3
    d4 = A[4, 4] - l40 * w40 - l41 * w41 - l42 * w42 - l43 * w43
    if not d4 > 0.0:
        return False
    i4 = 1.0 / d4
    w54 = A[5, 4] - l50 * w40 - l51 * w41 - l52 * w42 - l53 * w43
    l54 = w54 * i4
    w64 = A[6, 4] - l60 * w40 - l61 * w41 - l62 * w42 - l63 * w43
    l64 = w64 * i4
    w74 = A[7, 4] - l70 * w40 - l71 * w41 - l72 * w42 - l73 * w43
    l74 = w74 * i4
    d5 = A[5, 5] - l50 * w50 - l51 * w51 - l52 * w52 - l53 * w53 - l54 * w54
    if not d5 > 0.0:
        return False
    i5 = 1.0 / d5
    w65 = A[6, 5] - l60 * w50 - l61 * w51 - l62 * w52 - l63 * w53 - l64 * w54
    l65 = w65 * i5
    w75 = A[7, 5] - l70 * w50 - l71 * w51 - l72 * w52 - l73 * w53 - l74 * w54
    l75 = w75 * i5
    d6 = A[6, 6] - l60 * w60 - l61 * w61 - l62 * w62 - l63 * w63 - l64 * w64 - l65 * w65
    if not d6 > 0.0:
        return False
    i6 = 1.0 / d6
    w76 = A[7, 6] - l70 * w60 - l71 * w61 - l72 * w62 - l73 * w63 - l74 * w64 - l75 * w65
    l76 = w76 * i6
    d7 = (A[7, 7] - l70 * w70 - l71 * w71 - l72 * w72 - l73 * w73 - l74 * w74 - l75 * w75
          - l76 * w76)
    if not d7 > 0.0:
        return False
    i7 = 1.0 / d7
    y0 = b[0]
    y1 = b[1] - l10 * y0
    y2 = b[2] - l20 * y0 - l21 * y1
    y3 = b[3] - l30 * y0 - l31 * y1 - l32 * y2
    y4 = b[4] - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3
    y5 = b[5] - l50 * y0 - l51 * y1 - l52 * y2 - l53 * y3 - l54 * y4
    y6 = b[6] - l60 * y0 - l61 * y1 - l62 * y2 - l63 * y3 - l64 * y4 - l65 * y5
    y7 = b[7] - l70 * y0 - l71 * y1 - l72 * y2 - l73 * y3 - l74 * y4 - l75 * y5 - l76 * y6
    x7 = y7 * i7
    x6 = y6 * i6 - l76 * x7
    x5 = y5 * i5 - l65 * x6 - l75 * x7
    x4 = y4 * i4 - l54 * x5 - l64 * x6 - l74 * x7
    x3 = y3 * i3 - l43 * x4 - l53 * x5 - l63 * x6 - l73 * x7
    x2 = y2 * i2 - l32 * x3 - l42 * x4 - l52 * x5 - l62 * x6 - l72 * x7
    x1 = y1 * i1 - l21 * x2 - l31 * x3 - l41 * x4 - l51 * x5 - l61 * x6 - l71 * x7
    x0 = y0 * i0 - l10 * x1 - l20 * x2 - l30 * x3 - l40 * x4 - l50 * x5 - l60 * x6 - l70 * x7
    b[0] = x0
    b[1] = x1
    b[2] = x2
    b[3] = x3
    b[4] = x4
    b[5] = x5
    b[6] = x6
    b[7] = x7
    return True


@_jit
def _solve_spd(A: np.ndarray, b: np.ndarray, n: int, dinv: np.ndarray) -> bool:
    """Solve the n x n SPD system A y = b in place; False if A is not positive definite.

    n = 8 (floating base with Spong rotors, or rigid joints: the default cases) takes the
    unrolled :func:`_solve8`; other sizes the loop :func:`_cholesky_solve` (dinv: scratch).
    """
    if n == 8:
        return _solve8(A, b)
    return _cholesky_solve(A, b, n, dinv)


@_jit
def _set_column(M: np.ndarray, q: int, g: Vec6) -> None:
    """Write a base-coordinate force g = [n; f] as column and row q of M (zeta order)."""
    M[0, q] = M[q, 0] = g[3]
    M[1, q] = M[q, 1] = g[4]
    M[2, q] = M[q, 2] = g[5]
    M[3, q] = M[q, 3] = g[0]
    M[4, q] = M[q, 4] = g[1]
    M[5, q] = M[q, 5] = g[2]


@_jit
def _col1(In: np.ndarray, w: int, k: int) -> Vec6:
    """Return column 1 of the 6x6 inertia In[w, k]: In S for the joint axis S = [e_y; 0]."""
    return (In[w, k, 0, 1], In[w, k, 1, 1], In[w, k, 2, 1], In[w, k, 3, 1], In[w, k, 4, 1],
            In[w, k, 5, 1])


#: length of the ``aux`` workspace of :func:`rhs_into`: tau_joint (2), rotor bias C_beta (2),
#: current correction omega x R^T V_c (3), spare (1)
N_AUX = 8


#: the scratch of one right-hand side inside ``work`` (offsets, floats): M (10x10), Mr (10x10),
#: Ic (1, 2, 6, 6) composite inertias of the base [0, 0] and of link 1 [0, 1], dinv (10),
#: rr (10), aux (N_AUX)
_W_M, _W_MR, _W_IC, _W_DINV, _W_RR, _W_AUX = 0, 100, 200, 272, 282, 292
N_WORK_RHS = _W_AUX + N_AUX
#: floats of the ``work`` buffer every kernel entry point takes: the right-hand side scratch,
#: then the caller's own (rk4_n: 5 states; output_row: state, mass matrix and aux)
N_WORK = 1024


@_jit
def _carve(work: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                      np.ndarray, np.ndarray]:
    """Return views of work: rhs_into's scratch M, Mr, Ic, dinv, rr, aux."""
    return (work[_W_M:_W_MR].reshape((10, 10)), work[_W_MR:_W_IC].reshape((10, 10)),
            work[_W_IC:_W_DINV].reshape((1, 2, 6, 6)), work[_W_DINV:_W_RR], work[_W_RR:_W_AUX],
            work[_W_AUX:N_WORK_RHS])


@_jit
def rhs_into(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
             hsl: np.ndarray, t: float, x: np.ndarray, us: np.ndarray, iu: int,
             M: np.ndarray, Mr: np.ndarray, Ic: np.ndarray, dinv: np.ndarray, rr: np.ndarray,
             aux: np.ndarray, xd: np.ndarray, xo: int) -> int:
    """Continuous-time right-hand side f(t, x, u) into ``xd[xo:xo+NX]``, u = ``us[iu]``.

    Returns 0, or -1 if M is not SPD.  The arrays from ``M`` to ``aux`` are scratch
    (:func:`_carve`).  After the call ``M`` holds M(alpha) (10x10, zeta order) and
    ``aux`` the quantities listed at N_AUX.  Inputs and outputs are addressed by index, never
    by slicing (module docstring).  No size checks here: the entry points check.
    """
    coupling = iw[I_COUPLING]
    decoupled = coupling == NONE or coupling == KM
    fixed = coupling == FIXED_BASE
    full_rotor = iw[I_ROTOR_FULL] == 1
    hydro = iw[I_HYDRO] == 1
    # ---- attitude, up vector and current in body coordinates (MODEL.md §1-2) ----
    if fixed:
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    else:
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = _rot9(x[3], x[4], x[5], x[6])
    vcx = R00 * us[iu, 8] + R10 * us[iu, 9] + R20 * us[iu, 10]
    vcy = R01 * us[iu, 8] + R11 * us[iu, 9] + R21 * us[iu, 10]
    vcz = R02 * us[iu, 8] + R12 * us[iu, 9] + R22 * us[iu, 10]
    ux0, uy0, uz0 = R20, R21, R22  # world up (k) in hull coordinates
    # ---- forward pass: body twists relative to the water and bias accelerations ----
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    V0 = (x[14], x[15], x[16], x[11] - vcx, x[12] - vcy, x[13] - vcz)
    c1, s1 = math.cos(x[7]), math.sin(x[7])
    c2, s2 = math.cos(x[8]), math.sin(x[8])
    r1 = (jr[1, 0], jr[1, 1], jr[1, 2])
    r2 = (jr[2, 0], jr[2, 1], jr[2, 2])
    r3 = (jr[3, 0], jr[3, 1], jr[3, 2])
    r4 = (jr[4, 0], jr[4, 1], jr[4, 2])
    # decoupled modes: the arm moves as on a fixed base, sees no current, gravity along
    # the hull's k (MODEL.md §5.5, §6)
    Vb = zero if decoupled else V0
    V1, A1 = _joint_child(c1, s1, r1, Vb, zero, x[17])
    V2, A2 = _joint_child(c2, s2, r2, V1, A1, x[18])
    if decoupled:
        ux0d, uz0d = 0.0, 1.0
        uy0d = 0.0
    else:
        ux0d, uy0d, uz0d = ux0, uy0, uz0
    ux1, uy1, uz1 = c1 * ux0d - s1 * uz0d, uy0d, s1 * ux0d + c1 * uz0d
    ux2, uy2, uz2 = c2 * ux1 - s2 * uz1, uy1, s2 * ux1 + c2 * uz1
    # ---- inertial bias minus external loads per body (Newton-Euler) ----
    F0 = _vel_bias(inert, _HULL, V0)  # the hull is the base: no bias acceleration
    F1 = _bias(inert, _LINK1, V1, A1)
    F2 = _bias(inert, _LINK2, V2, A2)
    # hull: thrusters (body force and moment at O_v) and hydrostatics
    F0 = _sub(F0, (us[iu, 3], us[iu, 4], us[iu, 5], us[iu, 0], us[iu, 1], us[iu, 2]))
    F0 = _sub(F0, _hydrostatic(hs, _INDEX[0], hs.shape[0], ux0, uy0, uz0))
    rate0 = rate1 = rate2 = 0.0
    if hydro and not fixed:
        o, a, b = V0[0], V0[1], V0[2]
        vu, vv, vw = V0[3], V0[4], V0[5]
        dmp = (pf[P_HULL_DAMPING + 3] * o, pf[P_HULL_DAMPING + 4] * a,
               pf[P_HULL_DAMPING + 5] * b, pf[P_HULL_DAMPING + 0] * vu,
               pf[P_HULL_DAMPING + 1] * vv, pf[P_HULL_DAMPING + 2] * vw)
        F0 = _add(F0, dmp)  # linear damping -d nu_r is external: bias += d nu_r
        if iw[I_DRAG] == 1:
            area = 0.25 * math.pi * pf[P_D_V] * pf[P_D_V]
            ax = 0.5 * pf[P_RHO] * pf[P_C_D_AXIAL] * area * abs(vu) * vu
            F0 = (F0[0], F0[1], F0[2], F0[3] + ax, F0[4], F0[5])
        w0, rate0 = _cylinder(pf, iw, V0, -0.5 * pf[P_L_V], pf[P_L_V], pf[P_D_V],
                              iw[I_VIV_HULL], x[23], t)
        F0 = _sub(F0, w0)
    # links: hydrostatics and hydrodynamics in link coordinates
    F1 = _sub(F1, _hydrostatic(hsl, _INDEX[0], _INDEX[2], ux1, uy1, uz1))
    F2 = _sub(F2, _hydrostatic(hsl, _INDEX[2], _INDEX[4], ux2, uy2, uz2))
    if hydro:
        w1, rate1 = _cylinder(pf, iw, V1, 0.0, pf[P_L_LINK], pf[P_D_LINK], iw[I_VIV_LINKS],
                              x[24], t)
        w2, rate2 = _cylinder(pf, iw, V2, 0.0, pf[P_L_LINK + 1], pf[P_D_LINK + 1],
                              iw[I_VIV_LINKS], x[25], t)
        F1 = _sub(F1, w1)
        F2 = _sub(F2, w2)
    # ---- backward pass: C = b - Q_ext ----
    C8 = C9 = 0.0
    c3, s3, c4, s4 = 1.0, 0.0, 1.0, 0.0
    if full_rotor:
        c3, s3 = math.cos(x[9]), math.sin(x[9])
        c4, s4 = math.cos(x[10]), math.sin(x[10])
        V3, A3 = _joint_child(c3, s3, r3, Vb, zero, x[19])
        V4, A4 = _joint_child(c4, s4, r4, V1, A1, x[20])
        F3 = _bias(inert, _ROTOR1, V3, A3)
        F4 = _bias(inert, _ROTOR2, V4, A4)
        C8 = F3[1]
        C9 = F4[1]
        F1 = _add(F1, _xf(c4, s4, r4, F4))
        if not decoupled:
            F0 = _add(F0, _xf(c3, s3, r3, F3))
    C7 = F2[1]
    F1 = _add(F1, _xf(c2, s2, r2, F2))
    C6 = F1[1]
    if not decoupled:
        F0 = _add(F0, _xf(c1, s1, r1, F1))
    # ---- joint, motor, friction and k_m generalized forces (MODEL.md §4, §6) ----
    N = pf[P_N]
    Q6 = Q7 = Q8 = Q9 = 0.0
    zd1 = zd2 = 0.0
    tau1 = tau2 = 0.0
    for n in range(2):
        ad = x[17 + n]
        bd = x[19 + n]
        qa = -pf[P_C_ALPHA + n] * ad
        qb = us[iu, 6 + n] - pf[P_C_BETA + n] * bd
        if iw[I_FRICTION] == 1:
            qb -= friction_torque(pf, bd)
        tau = 0.0
        zd = 0.0
        if iw[I_JOINT] != RIGID:
            tau, zd = joint_torque(pf, iw, x[9 + n] / N - x[7 + n], bd / N - ad, x[21 + n])
            qa += tau
            qb -= tau if iw[I_GEAR_PAPER] == 1 else tau / N
        if n == 0:
            Q6, Q8, zd1, tau1 = qa, qb, zd, tau
        else:
            Q7, Q9, zd2, tau2 = qa, qb, zd, tau
    Qq = Qr = 0.0
    if coupling == KM:
        theta = -math.asin(min(1.0, max(-1.0, R20)))
        phi = math.atan2(R21, R22)
        eps = (x[7] - pf[P_ALPHA1_0]) - (theta - pf[P_THETA_0])
        Qq = pf[P_K_M] * eps * math.cos(phi)
        Qr = -pf[P_K_M] * eps * math.sin(phi)
        Q6 -= pf[P_K_M] * eps
    aux[0] = tau1
    aux[1] = tau2
    aux[2] = C8
    aux[3] = C9
    rr[0] = -F0[3]
    rr[1] = -F0[4]
    rr[2] = -F0[5]
    rr[3] = -F0[0]
    rr[4] = Qq - F0[1]
    rr[5] = Qr - F0[2]
    rr[6] = Q6 - C6
    rr[7] = Q7 - C7
    rr[8] = Q8 - C8
    rr[9] = Q9 - C9
    # ---- mass matrix by composite rigid bodies (MODEL.md §3.1) ----
    # Every entry of M below is either written or zeroed here, once: rows and columns of the
    # motors (8, 9), and the vehicle-arm coupling when the modes decouple it.
    for a in range(10):
        for b in range(8, 10):
            M[a, b] = 0.0
            M[b, a] = 0.0
    if decoupled:
        for a in range(6):
            for b in range(6, 8):
                M[a, b] = 0.0
                M[b, a] = 0.0
    # composite inertias (workspace Ic[0, 0] base, Ic[0, 1] link 1), indexed, no views
    _add_child_inertia(c2, s2, r2, inert, _IA, _LINK2, inert, _IA, _LINK1, Ic, _HULL, _LINK1)
    if full_rotor:
        _add_child_inertia(c4, s4, r4, inert, _IA, _ROTOR2, Ic, _HULL, _LINK1, Ic, _HULL,
                           _LINK1)
    if decoupled:
        # the base block is the frozen-payload vehicle inertia (model.build_kernel_params)
        for a in range(6):
            for b in range(6):
                Ic[0, 0, a, b] = inert[0, 0, a, b]
    else:
        _add_child_inertia(c1, s1, r1, Ic, _HULL, _LINK1, inert, _IA, _HULL, Ic, _HULL, _HULL)
        if full_rotor:
            _add_child_inertia(c3, s3, r3, inert, _IA, _ROTOR1, Ic, _HULL, _HULL, Ic, _HULL,
                               _HULL)
    # joint 2 (child of 1): M77, M67, base column 7
    f = _col1(inert, _IA, _LINK2)
    M[7, 7] = f[1]
    g = _xf(c2, s2, r2, f)
    M[6, 7] = M[7, 6] = g[1]
    if not decoupled:
        _set_column(M, _INDEX[7], _xf(c1, s1, r1, g))
    f = _col1(Ic, _HULL, _LINK1)
    M[6, 6] = f[1]
    if not decoupled:
        _set_column(M, _INDEX[6], _xf(c1, s1, r1, f))
    if full_rotor:
        f = _col1(inert, _IA, _ROTOR1)
        M[8, 8] = f[1]
        if not decoupled:
            _set_column(M, _INDEX[8], _xf(c3, s3, r3, f))
        f = _col1(inert, _IA, _ROTOR2)
        M[9, 9] = f[1]
        g = _xf(c4, s4, r4, f)
        M[6, 9] = M[9, 6] = g[1]
        if not decoupled:
            _set_column(M, _INDEX[9], _xf(c1, s1, r1, g))
    for a in range(3):
        for b in range(3):
            M[a, b] = Ic[0, 0, 3 + a, 3 + b]
            M[a, 3 + b] = Ic[0, 0, 3 + a, b]
            M[3 + a, b] = Ic[0, 0, a, 3 + b]
            M[3 + a, 3 + b] = Ic[0, 0, a, b]
    # Spong rotors (paper eq 14): J_a1 beta1_dot^2 + J_a2 (alpha1_dot^2 + beta2_dot^2)
    M[8, 8] += pf[P_J_SPONG]
    M[9, 9] += pf[P_J_SPONG + 1]
    M[6, 6] += pf[P_J_SPONG + 1]
    # ---- solve M zeta_r_dot = Q - C, possibly reduced (MODEL.md §4.1, §6) ----
    z0 = xo + 11  # zeta_dot starts at xd[z0]
    n_red = iw[I_N_RED]
    if iw[I_E_IDENTITY] == 1:
        # Spong rotors leave the motor rows diagonal: solve the 8x8 block, then the motors
        if full_rotor:
            for a in range(10):
                for b in range(10):
                    Mr[a, b] = M[a, b]
            ns = 10
            if not _cholesky_solve(Mr, rr, ns, dinv):
                return -1
        else:
            ns = 8
            if not _solve8(M, rr):  # reads M, leaves it intact
                return -1
        for a in range(ns, 10):
            rr[a] = rr[a] / M[a, a]
        for a in range(10):
            xd[z0 + a] = rr[a]
    else:
        # reduced system E^T M E zr = E^T (Q - C), zeta_dot = E zr, with the E of
        # model.reduction_matrix written out: the first v = n_red - 2 (rigid) or 0 (flexible
        # joints on a fixed base; flexible on a floating base is the identity case above)
        # columns are the vehicle velocities; per joint j a rigid joint ties its motor to its
        # link, e_{6+j} + N e_{8+j}, a flexible one keeps e_{6+j} and e_{8+j}.  Lower triangles.
        rigid = iw[I_JOINT] == RIGID
        N = pf[P_N]
        v = n_red - 2 if rigid else 0
        for a in range(v):
            for b in range(a + 1):
                Mr[a, b] = M[a, b]
            for j in range(2):
                Mr[v + j, a] = M[6 + j, a] + N * M[8 + j, a]
            dinv[a] = rr[a]  # E^T (Q - C), parked in dinv until rr is free
        if rigid:
            for i in range(2):
                for j in range(i + 1):
                    Mr[v + i, v + j] = (M[6 + i, 6 + j]
                                        + N * (M[6 + i, 8 + j] + M[8 + i, 6 + j])
                                        + N * N * M[8 + i, 8 + j])
                dinv[v + i] = rr[6 + i] + N * rr[8 + i]
        else:
            for i in range(4):
                for j in range(i + 1):
                    Mr[i, j] = M[6 + i, 6 + j]
                dinv[i] = rr[6 + i]
        for a in range(n_red):
            rr[a] = dinv[a]
        if not _solve_spd(Mr, rr, n_red, dinv):
            return -1
        for a in range(6):
            xd[z0 + a] = rr[a] if a < v else 0.0
        for j in range(2):
            if rigid:
                xd[z0 + 6 + j] = rr[v + j]
                xd[z0 + 8 + j] = N * rr[v + j]
            else:
                xd[z0 + 6 + j] = rr[j]
                xd[z0 + 8 + j] = rr[2 + j]
    # ---- kinematics (MODEL.md §2) ----
    vx, vy, vz = x[11], x[12], x[13]
    wx, wy, wz = x[14], x[15], x[16]
    xd[xo + 0] = R00 * vx + R01 * vy + R02 * vz
    xd[xo + 1] = R10 * vx + R11 * vy + R12 * vz
    xd[xo + 2] = R20 * vx + R21 * vy + R22 * vz
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    xd[xo + 3] = 0.5 * (-qx * wx - qy * wy - qz * wz)
    xd[xo + 4] = 0.5 * (qw * wx + qy * wz - qz * wy)
    xd[xo + 5] = 0.5 * (qw * wy + qz * wx - qx * wz)
    xd[xo + 6] = 0.5 * (qw * wz + qx * wy - qy * wx)
    xd[xo + 7] = x[17]
    xd[xo + 8] = x[18]
    xd[xo + 9] = x[19]
    xd[xo + 10] = x[20]
    # zeta_dot = zeta_r_dot - [omega x R^T V_c; 0]  (constant current, MODEL.md §3.2)
    aux[4] = aux[5] = aux[6] = 0.0
    if not fixed:
        aux[4] = wy * vcz - wz * vcy
        aux[5] = wz * vcx - wx * vcz
        aux[6] = wx * vcy - wy * vcx
        xd[xo + 11] -= aux[4]
        xd[xo + 12] -= aux[5]
        xd[xo + 13] -= aux[6]
    xd[xo + 21] = zd1
    xd[xo + 22] = zd2
    xd[xo + 23] = rate0
    xd[xo + 24] = rate1
    xd[xo + 25] = rate2
    return 0


@_jit
def _check(x: np.ndarray) -> int:
    """Return the index of the first non-finite or absurd entry of x, or -1."""
    for k in range(x.shape[0]):
        if not abs(x[k]) < STATE_LIMIT:
            return k
    return -1


@_jit
def rk4_n(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
          hsl: np.ndarray, x: np.ndarray, us: np.ndarray, t0: float, dt: float,
          n: int, out: np.ndarray, work: np.ndarray) -> tuple[int, int, float]:
    """Take n classical RK4 steps with zero-order hold on the input; the result goes to ``out``.

    work: scratch of at least N_WORK_RHS + 5 len(x) floats (N_WORK is enough).

    us: (m, 11) inputs; step k holds row min(k, m - 1), so one row holds u for all n steps
    and n rows give one input per step.

    Returns (status, index, time): status 0 ok, 1 non-finite or absurd state ``index`` at
    ``time``, 2 mass matrix not positive definite at ``time``, 3 a wrong array size (x,
    out, us) or ``work`` too small.  The
    quaternion is renormalised after every step (MODEL.md §9).
    """
    nx = x.shape[0]
    if (nx != NX or out.shape[0] != NX or us.shape[0] < 1 or us.shape[1] != NU_INPUT
            or work.shape[0] < N_WORK_RHS + 5 * nx):
        return 3, -1, t0
    M, Mr, Ic, dinv, rr, aux = _carve(work)
    # stage derivatives k1..k4 (stage j at [j nx, (j + 1) nx)) and the stage state
    ks = work[N_WORK_RHS:N_WORK_RHS + 4 * nx]
    xt = work[N_WORK_RHS + 4 * nx:N_WORK_RHS + 5 * nx]
    for k in range(nx):
        out[k] = x[k]
    t = t0
    last = us.shape[0] - 1
    for step in range(n):
        iu = min(step, last)
        # one call site for the four stages keeps the compiled code small
        for stage in range(4):
            if stage == 0:
                for k in range(nx):
                    xt[k] = out[k]
                ts = t
            else:
                h = dt if stage == 3 else 0.5 * dt
                j0 = (stage - 1) * nx
                for k in range(nx):
                    xt[k] = out[k] + h * ks[j0 + k]
                ts = t + h
            if rhs_into(pf, iw, inert, jr, hs, hsl, ts, xt, us, iu, M, Mr, Ic, dinv, rr,
                        aux, ks, stage * nx) != 0:
                return 2, -1, t
        for k in range(nx):
            out[k] += dt / 6.0 * (ks[k] + 2.0 * ks[nx + k] + 2.0 * ks[2 * nx + k]
                                  + ks[3 * nx + k])
        qn = math.sqrt(out[3] ** 2 + out[4] ** 2 + out[5] ** 2 + out[6] ** 2)
        if qn > 0.0:
            for k in range(3, 7):
                out[k] /= qn
        # VIV phases only matter modulo 2 pi: wrap them now and then so that a long run never
        # reaches the divergence limit (they grow at 2 pi St U / D, 50 rad/s at 1 m/s)
        for k in range(23, 26):
            if abs(out[k]) > PHASE_WRAP:
                out[k] -= 2.0 * math.pi * math.floor(out[k] / (2.0 * math.pi))
        t = t0 + (step + 1) * dt
        bad = _check(out)
        if bad >= 0:
            return 1, bad, t
    return 0, -1, t


@_jit
def rhs_eval(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray, hs: np.ndarray,
             hsl: np.ndarray, t: float, x: np.ndarray, u: np.ndarray,
             xd: np.ndarray, mass: np.ndarray, aux: np.ndarray, work: np.ndarray) -> int:
    """Evaluate one right-hand side and also return M (10x10) and aux.

    Returns 0, -1 if M is not positive definite, 3 if ``work`` is shorter than N_WORK_RHS (the
    kernels run without bounds checks: every entry point checks its buffers' sizes).

    aux: [tau_joint1, tau_joint2, zeta_r_dot (10)]; for rigid joints tau_joint is the
    constraint torque N (Q_beta - C_beta - (M zeta_dot)_beta) (MODEL.md §4.1), computed from
    the motor rows without the joint term.
    """
    if (x.shape[0] != NX or u.shape[0] != NU_INPUT or xd.shape[0] != NX
            or work.shape[0] < N_WORK_RHS or aux.shape[0] < 12 or mass.shape[0] < 10
            or mass.shape[1] < 10):
        return 3
    M, Mr, Ic, dinv, rr, ws = _carve(work)
    k0 = _INDEX[0]
    st = rhs_into(pf, iw, inert, jr, hs, hsl, t, x, u.reshape((1, u.shape[0])), k0, M, Mr,
                  Ic, dinv, rr, ws, xd, k0)
    for a in range(10):
        for b in range(10):
            mass[a, b] = M[a, b]
        aux[2 + a] = xd[11 + a]
    for a in range(3):
        aux[2 + a] += ws[4 + a]  # back to the relative acceleration zeta_r_dot
    aux[0] = ws[0]
    aux[1] = ws[1]
    if iw[I_JOINT] == RIGID and st == 0:
        for n in range(2):
            r = 8 + n
            bd = x[19 + n]
            qb = u[6 + n] - pf[P_C_BETA + n] * bd
            if iw[I_FRICTION] == 1:
                qb -= friction_torque(pf, bd)
            acc = ws[2 + n]  # rotor bias C_beta (full rotors), 0 for Spong rotors
            for b in range(10):
                acc += M[r, b] * aux[2 + b]
            aux[n] = pf[P_N] * (qb - acc)
    return st


@_jit
def _quat_xyzw(R00: float, R01: float, R02: float, R10: float, R11: float, R12: float,
               R20: float, R21: float, R22: float, row: np.ndarray, k: int) -> None:
    """Write the quaternion (x, y, z, w), w >= 0, of a rotation matrix to row[k:k+4]."""
    tr = R00 + R11 + R22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        qx, qy, qz, qw = (R21 - R12) / s, (R02 - R20) / s, (R10 - R01) / s, 0.25 * s
    elif R00 > R11 and R00 > R22:
        s = math.sqrt(1.0 + R00 - R11 - R22) * 2.0
        qx, qy, qz, qw = 0.25 * s, (R01 + R10) / s, (R02 + R20) / s, (R21 - R12) / s
    elif R11 > R22:
        s = math.sqrt(1.0 + R11 - R00 - R22) * 2.0
        qx, qy, qz, qw = (R01 + R10) / s, 0.25 * s, (R12 + R21) / s, (R02 - R20) / s
    else:
        s = math.sqrt(1.0 + R22 - R00 - R11) * 2.0
        qx, qy, qz, qw = (R02 + R20) / s, (R12 + R21) / s, 0.25 * s, (R10 - R01) / s
    sign = -1.0 if qw < 0.0 else 1.0
    row[k] = sign * qx
    row[k + 1] = sign * qy
    row[k + 2] = sign * qz
    row[k + 3] = sign * qw


@_jit
def output_row(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
               hs: np.ndarray, hsl: np.ndarray, t: float, x: np.ndarray,
               u: np.ndarray, row: np.ndarray, work: np.ndarray) -> int:
    """Fill ``row`` with every output in OUTPUT_COLUMNS order (layout.py); status as rhs_eval.

    work: scratch of N_WORK floats (the right-hand side of rigid joints runs in it); status 3
    for a wrong x, u or row length or a short work buffer.

    Frames per MODEL.md §1: position and quaternion world (ENU) <- base_link (FLU), Euler
    angles ZYX (theta = -asin R31, phi = atan2(R32, R33), psi = atan2(R21, R11)), the end
    effector r_e = O1 + l1 e(alpha1) + l2 e(alpha1 + alpha2) and its frame R R_y(alpha1 +
    alpha2).  Flexible joints: tau_joint from the joint element at x; rigid joints: the
    constraint torque, which needs one right-hand side (rhs_eval).
    """
    if (x.shape[0] != NX or u.shape[0] != NU_INPUT or row.shape[0] != _N_OUT
            or work.shape[0] < N_WORK):
        return 3
    st = 0
    tau1 = tau2 = 0.0
    if iw[I_JOINT] == RIGID:
        b = N_WORK_RHS
        nx = x.shape[0]
        xd = work[b:b + nx]
        mass = work[b + nx:b + nx + 100].reshape((10, 10))
        aux = work[b + nx + 100:b + nx + 112]
        st = rhs_eval(pf, iw, inert, jr, hs, hsl, t, x, u, xd, mass, aux, work)
        tau1, tau2 = aux[0], aux[1]
    else:
        N = pf[P_N]
        tau1 = joint_torque(pf, iw, x[9] / N - x[7], x[19] / N - x[17], x[21])[0]
        tau2 = joint_torque(pf, iw, x[10] / N - x[8], x[20] / N - x[18], x[22])[0]
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = _rot9(x[3], x[4], x[5], x[6])
    row[0] = t
    row[1] = x[0]
    row[2] = x[1]
    row[3] = x[2]
    _quat_xyzw(R00, R01, R02, R10, R11, R12, R20, R21, R22, row, _INDEX[4])
    row[8] = math.atan2(R21, R22)
    row[9] = -math.asin(min(1.0, max(-1.0, R20)))
    row[10] = math.atan2(R10, R00)
    for k in range(6):
        row[11 + k] = x[11 + k]
    row[17] = x[7]
    row[18] = x[8]
    row[19] = x[17]
    row[20] = x[18]
    row[21] = x[9]
    row[22] = x[10]
    row[23] = x[19]
    row[24] = x[20]
    row[25] = tau1
    row[26] = tau2
    row[27] = x[21]
    row[28] = x[22]
    row[29] = x[23]
    # end effector: O1 + l1 e(a1) + l2 e(a1 + a2), e(g) = (cos g, 0, -sin g)
    a1 = x[7]
    a12 = x[7] + x[8]
    c1, s1 = math.cos(a1), math.sin(a1)
    c12, s12 = math.cos(a12), math.sin(a12)
    l1 = pf[P_L_LINK]
    l2 = pf[P_L_LINK + 1]
    rx = jr[1, 0] + l1 * c1 + l2 * c12
    ry = jr[1, 1]
    rz = jr[1, 2] - l1 * s1 - l2 * s12
    row[30] = x[0] + R00 * rx + R01 * ry + R02 * rz
    row[31] = x[1] + R10 * rx + R11 * ry + R12 * rz
    row[32] = x[2] + R20 * rx + R21 * ry + R22 * rz
    # R R_y(a12), R_y = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    _quat_xyzw(R00 * c12 - R02 * s12, R01, R00 * s12 + R02 * c12,
               R10 * c12 - R12 * s12, R11, R10 * s12 + R12 * c12,
               R20 * c12 - R22 * s12, R21, R20 * s12 + R22 * c12, row, _INDEX[33])
    return st
