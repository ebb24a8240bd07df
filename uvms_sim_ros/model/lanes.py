# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch's lane kernel: LANES systems stepped together, one SIMD lane each (MODEL.md §9).

:func:`rk4_lanes` takes n RK4 steps of a group of LANES systems that share their switches
(``iw``) and differ in their parameters, states and inputs. Each group has one flat array:
its parameters (:func:`lane_params`), then its scratch, every quantity with the lanes last
(row r of a region at offset + r LANES). LANES is a compile-time constant, so every address
is a constant offset from that one pointer and LLVM needs no run-time alias checks; the
right-hand side :func:`rhs_lanes` is a sequence of loops over the lanes whose bodies are
straight-line arithmetic, which LLVM vectorizes (4 lanes per AVX2 instruction). The calls
into libm (cos, sin, tanh, exp, pow) are gathered into one loop of their own, which does not
vectorize (docs/BENCHMARKS.md, 'The lane kernel').

It transcribes ``kernels.rhs_into`` and ``kernels.rk4_n`` for the configurations of
:func:`lanes_supported`, with the same operations in the same order, through the same helpers
compiled again from their one source to be inlined (``spatial.joint_child``, ``xf``,
``cross_force``; ``forces.cylinder_law``, ``stribeck_factors``, ``joint_torque``; the
generated ``solve8``'s twin ``solve8_lanes``). LLVM fuses multiply-adds into FMAs otherwise
in vector code than in scalar code, so the states are rk4_n's to rounding (ROUNDING_TOL), not
bit for bit; each lane's states depend on its own system only. The helpers here that index
arrays (``_mv``, ``_block3``, ``_add_child_inertia``, ``_hydrostatic``) repeat the
arithmetic of their ``spatial``/``forces`` namesakes with a lane index: a view per lane would
hide the unit stride from the vectorizer.

What falls outside (rigid joints, full rotors, depth profiles, a current that changes, the
paper's VIV formula) is stepped by ``rk4_n``, one system at a time
(:mod:`uvms_sim_ros.model.batch`). So is a group in a call in which a lane fails: then
``rk4_n`` gives the failing system its status, index and time, and the group goes on
without it.
"""

from __future__ import annotations

import math
from typing import Any

from numba import njit
from numba.core.registry import CPUDispatcher
import numpy as np
from uvms_sim_ros.model import forces, rotations, solve8_generated, spatial
from uvms_sim_ros.model.forces import joint_torque, stribeck_factors
from uvms_sim_ros.model.jit import (
    drop_stale_cache,
    FASTMATH,
    INDEX,
    jit,
    KERNEL_SOURCES,
    Vec3,
    Vec6,
    without_runtime,
)
from uvms_sim_ros.model.kernel_layout import (
    FIXED_BASE,
    FULL,
    I_COUPLING,
    I_DRAG,
    I_E_IDENTITY,
    I_FRICTION,
    I_GEAR_PAPER,
    I_HYDRO,
    I_JOINT,
    I_N_RED,
    I_PROFILE_N,
    I_ROTOR_FULL,
    I_VIV_HULL,
    I_VIV_LINKS,
    I_VIV_PAPER,
    IA,
    IB,
    KM,
    N_PF,
    NONE,
    P_ALPHA1_0,
    P_C_ALPHA,
    P_C_BETA,
    P_C_D,
    P_C_D_AXIAL,
    P_C_L,
    P_D_LINK,
    P_D_V,
    P_HULL_DAMPING,
    P_J_SPONG,
    P_K_M,
    P_L_LINK,
    P_L_V,
    P_N,
    P_RHO,
    P_ST,
    P_THETA_0,
    RIGID,
)
from uvms_sim_ros.model.layout import (
    IU_CURRENT,
    IU_FORCE,
    IU_MOTOR,
    IU_TORQUE,
    NU_INPUT,
    NX,
    X_ALPHA,
    X_ALPHA_DOT,
    X_BETA,
    X_BETA_DOT,
    X_NU,
    X_PHASE,
    X_POS,
    X_QUAT,
    X_ZH,
)

__all__ = ['HULL_ROWS', 'LANES', 'N_LANE_GROUP', 'N_LANE_PARAMS', 'ROUNDING_TOL', 'copy_lane',
           'lane_params', 'lanes_supported', 'rhs_lanes', 'rk4_lanes']

#: systems per lane group: a compile-time constant, so that every address is a constant
#: offset from one of two arrays and LLVM needs no run-time alias checks to vectorize
LANES = 8
L = LANES
#: hydrostatic point rows of the hull: 6 with coupling 'none' or 'km' (the frozen payload's
#: points), 2 with 'full' (weight and buoyancy; the other 4 rows are zero forces)
HULL_ROWS = 6
#: the lane kernel's states against rk4_n's, relative to the state's size, after a few
#: hundred steps (tests and the batch benchmark check it): the lanes' arithmetic is rk4_n's,
#: but LLVM fuses multiply-adds into FMAs otherwise in vector code, so the last bits differ
ROUNDING_TOL = 1e-11
#: the divergence limit and phase wrap of kernels.rk4_n
STATE_LIMIT = 1.0e8
PHASE_WRAP = 1.0e4

#: the decorator of the helpers called inside the loops over lanes: inlined by numba, so that
#: no call is left in a loop body (a call stops LLVM's loop vectorizer)
inline = njit(cache=True, fastmath=FASTMATH, error_model='numpy', nogil=True, inline='always',
              **without_runtime())
#: the shared helpers, compiled again from their one source to be inlined here
add, sub, xf, cross_force, joint_child = (inline(f.py_func) for f in (
    spatial.add, spatial.sub, spatial.xf, spatial.cross_force, spatial.joint_child))
rot3, skew_left, skew_right, rot9, euler_zyx = (inline(f.py_func) for f in (
    spatial.rot3, spatial.skew_left, spatial.skew_right, rotations.rot9, rotations.euler_zyx))
cylinder_law = inline(forces.cylinder_law.py_func)
solve8_lanes = inline(solve8_generated.solve8_lanes.py_func)

_IA, _IB = INDEX[IA], INDEX[IB]
_HULL, _LINK1, _LINK2 = INDEX[0], INDEX[1], INDEX[2]

# ---- the parameter array q of a lane group: each kernel array with the lanes last ----------
#: pf (N_PF), inert (2, 5, 6, 6), jr (5, 3), hs (HULL_ROWS, 4), hsl (4, 4), times LANES
_Q_IN = N_PF * L
_Q_JR = _Q_IN + 360 * L
_Q_HS = _Q_JR + 15 * L
_Q_HSL = _Q_HS + 4 * HULL_ROWS * L
N_LANE_PARAMS = _Q_HSL + 16 * L

# ---- the work after the parameters (offsets; row r of a region is at offset + r L) ----------
# scratch rows of one right-hand side
(_C1, _S1, _C2, _S2, _COS0, _COS1, _COS2, _TAU1, _TAU2, _ZD1, _ZD2, _SIG1, _SIG2, _LEV1, _LEV2,
 _VC, _RATE, _V0, _V1, _V2, _F0, _F1, _F2, _M88, _M99, _ZERO, _PIV, _CPHI, _SPHI, _THETA) = (
    N_LANE_PARAMS + r * L for r in (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 18,
                                    21, 27, 33, 39, 45, 51, 57, 58, 59, 60, 61, 62, 63))
_W_A = N_LANE_PARAMS + 64 * L  # lower triangle of M[:8, :8], row major (8, 8)
_W_IC = _W_A + 64 * L       # composite inertias (2, 6, 6): [0] the whole arm on the hull
_W_RR = _W_IC + 72 * L      # right side Q - C, then the solution (10)
_W_XT = _W_RR + 10 * L      # the stage state (NX)
_W_XD = _W_XT + NX * L      # its derivative (NX)
_W_U = _W_XD + NX * L       # the input row (NU_INPUT)
_W_K = _W_U + NU_INPUT * L  # the four stage derivatives (4, NX)
_W_X = _W_K + 4 * NX * L    # the state (NX)
N_LANE_GROUP = _W_X + NX * L


def lane_params(kps: list, q: np.ndarray) -> None:
    """Fill q[:N_LANE_PARAMS] with the kernel arrays of up to LANES systems (``KernelArgs``).

    Lanes past the last system repeat it (their results are discarded).
    """
    for ln in range(L):
        kp = kps[min(ln, len(kps) - 1)]
        for start, arr in ((0, kp.pf), (_Q_IN, kp.inert), (_Q_JR, kp.jr), (_Q_HS, kp.hs),
                           (_Q_HSL, kp.hsl)):
            flat = np.asarray(arr, dtype=np.float64).ravel()
            q[start + ln:start + flat.size * L:L] = flat


@jit
def lanes_supported(iw: np.ndarray) -> bool:
    """Tell whether switches ``iw`` are a configuration :func:`rk4_lanes` steps (module doc).

    Flexible joints with Spong rotors on a floating base (coupling 'full', 'none' or 'km':
    the identity reduction, an 8 x 8 system) or a fixed one (the 4 joint coordinates), no
    depth profile and the 'standard' VIV formula.
    """
    c = iw[I_COUPLING]
    floating = (c == FULL or c == NONE or c == KM) and iw[I_E_IDENTITY] == 1
    return ((floating or (c == FIXED_BASE and iw[I_N_RED] == 4)) and iw[I_ROTOR_FULL] == 0
            and iw[I_JOINT] != RIGID and iw[I_PROFILE_N] == 0 and iw[I_VIV_PAPER] == 0)


@inline
def _inert(which: int, k: int) -> int:
    """Offset in g of the 6x6 inertia inert[which, k] (element (a, b) at + (6 a + b) L)."""
    return _Q_IN + (which * 5 + k) * 36 * L


@inline
def _mv(g: np.ndarray, o: int, ln: int, m: Vec6) -> Vec6:
    """``spatial.mv`` of lane ln: the 6x6 matrix at offset o of g times m."""
    m0, m1, m2, m3, m4, m5 = m
    return (
        g[o + 0 * L + ln] * m0 + g[o + 1 * L + ln] * m1 + g[o + 2 * L + ln] * m2
        + g[o + 3 * L + ln] * m3 + g[o + 4 * L + ln] * m4 + g[o + 5 * L + ln] * m5,
        g[o + 6 * L + ln] * m0 + g[o + 7 * L + ln] * m1 + g[o + 8 * L + ln] * m2
        + g[o + 9 * L + ln] * m3 + g[o + 10 * L + ln] * m4 + g[o + 11 * L + ln] * m5,
        g[o + 12 * L + ln] * m0 + g[o + 13 * L + ln] * m1 + g[o + 14 * L + ln] * m2
        + g[o + 15 * L + ln] * m3 + g[o + 16 * L + ln] * m4 + g[o + 17 * L + ln] * m5,
        g[o + 18 * L + ln] * m0 + g[o + 19 * L + ln] * m1 + g[o + 20 * L + ln] * m2
        + g[o + 21 * L + ln] * m3 + g[o + 22 * L + ln] * m4 + g[o + 23 * L + ln] * m5,
        g[o + 24 * L + ln] * m0 + g[o + 25 * L + ln] * m1 + g[o + 26 * L + ln] * m2
        + g[o + 27 * L + ln] * m3 + g[o + 28 * L + ln] * m4 + g[o + 29 * L + ln] * m5,
        g[o + 30 * L + ln] * m0 + g[o + 31 * L + ln] * m1 + g[o + 32 * L + ln] * m2
        + g[o + 33 * L + ln] * m3 + g[o + 34 * L + ln] * m4 + g[o + 35 * L + ln] * m5)


@inline
def _block3(Y: np.ndarray, o: int, i0: int, j0: int, ln: int) -> tuple[float, ...]:
    """``spatial.block3`` of lane ln: Y's 6x6 matrix at offset o, rows i0.., columns j0.."""
    return (Y[o + (6 * i0 + j0) * L + ln], Y[o + (6 * i0 + j0 + 1) * L + ln],
            Y[o + (6 * i0 + j0 + 2) * L + ln],
            Y[o + (6 * i0 + j0 + 6) * L + ln], Y[o + (6 * i0 + j0 + 7) * L + ln],
            Y[o + (6 * i0 + j0 + 8) * L + ln],
            Y[o + (6 * i0 + j0 + 12) * L + ln], Y[o + (6 * i0 + j0 + 13) * L + ln],
            Y[o + (6 * i0 + j0 + 14) * L + ln])


@inline
def _add_child_inertia(c: float, s: float, r: Vec3, Y: np.ndarray, yo: int, base: np.ndarray,
                       bo: int, out: np.ndarray, oo: int, ln: int) -> None:
    """``spatial.add_child_inertia`` of lane ln (the same blocks, sums and order).

    out's 6x6 at offset oo = base's at bo + X^T (Y's at yo) X.
    """
    A = rot3(c, s, _block3(Y, yo, 0, 0, ln))
    B = rot3(c, s, _block3(Y, yo, 0, 3, ln))
    C = rot3(c, s, _block3(Y, yo, 3, 3, ln))
    rx, ry, rz = r
    P = skew_left(rx, ry, rz, C)
    Q = skew_right(B, rx, ry, rz)
    PS = skew_right(P, rx, ry, rz)
    for i in range(3):
        for j in range(3):
            out[oo + (6 * i + j) * L + ln] = (base[bo + (6 * i + j) * L + ln] + A[3 * i + j]
                                              - Q[3 * i + j] - Q[3 * j + i] - PS[3 * i + j])
            tr = B[3 * i + j] + P[3 * i + j]
            out[oo + (6 * i + 3 + j) * L + ln] = base[bo + (6 * i + 3 + j) * L + ln] + tr
            out[oo + (6 * (3 + j) + i) * L + ln] = base[bo + (6 * (3 + j) + i) * L + ln] + tr
            k = bo + (6 * (3 + i) + 3 + j) * L + ln
            out[oo + (6 * (3 + i) + 3 + j) * L + ln] = base[k] + C[3 * i + j]


@inline
def _hydrostatic(g: np.ndarray, o: int, k0: int, k1: int, ux: float, uy: float, uz: float,
                 ln: int) -> Vec6:
    """``forces.hydrostatic`` of lane ln: rows (x, y, z, F_up) at offset o of g."""
    n0 = n1 = n2 = f0 = f1 = f2 = 0.0
    for k in range(k0, k1):
        r = o + 4 * k * L + ln
        px, py, pz, fu = g[r], g[r + L], g[r + 2 * L], g[r + 3 * L]
        fx, fy, fz = fu * ux, fu * uy, fu * uz
        n0 += py * fz - pz * fy
        n1 += pz * fx - px * fz
        n2 += px * fy - py * fx
        f0 += fx
        f1 += fy
        f2 += fz
    return (n0, n1, n2, f0, f1, f2)


@inline
def _get6(g: np.ndarray, o: int, ln: int) -> Vec6:
    return (g[o + ln], g[o + L + ln], g[o + 2 * L + ln], g[o + 3 * L + ln], g[o + 4 * L + ln],
            g[o + 5 * L + ln])


@inline
def _put6(g: np.ndarray, o: int, ln: int, v: Vec6) -> None:
    for k in range(6):
        g[o + k * L + ln] = v[k]


@inline
def _r(g: np.ndarray, body: int, ln: int) -> Vec3:
    """jr[body] of lane ln: the joint's origin in its parent."""
    o = _Q_JR + 3 * body * L + ln
    return (g[o], g[o + L], g[o + 2 * L])


@jit
def _transcendentals(g: np.ndarray, iw: np.ndarray) -> None:
    """Make the libm calls of one right-hand side, per lane (this loop does not vectorize).

    cos/sin of the link angles; cos of the VIV phases; the Stribeck factors and the joint
    torque and Bouc-Wen rate of both joints (``forces.stribeck_factors``, ``joint_torque``).
    """
    hydro = iw[I_HYDRO] == 1
    viv_hull = hydro and iw[I_VIV_HULL] == 1 and iw[I_COUPLING] != FIXED_BASE
    viv_links = hydro and iw[I_VIV_LINKS] == 1
    friction = iw[I_FRICTION] == 1
    km = iw[I_COUPLING] == KM
    x = _W_XT
    for ln in range(L):
        if km:  # rhs_into's k_m coupling: roll and pitch of the hull
            R = rot9(g[x + X_QUAT * L + ln], g[x + (X_QUAT + 1) * L + ln],
                     g[x + (X_QUAT + 2) * L + ln], g[x + (X_QUAT + 3) * L + ln])
            phi, theta, _ = euler_zyx(0.0, 0.0, R[6], R[7], R[8])
            g[_CPHI + ln], g[_SPHI + ln], g[_THETA + ln] = math.cos(phi), math.sin(phi), theta
        a1, a2 = g[x + X_ALPHA * L + ln], g[x + (X_ALPHA + 1) * L + ln]
        g[_C1 + ln], g[_S1 + ln] = math.cos(a1), math.sin(a1)
        g[_C2 + ln], g[_S2 + ln] = math.cos(a2), math.sin(a2)
        g[_COS0 + ln] = math.cos(g[x + X_PHASE * L + ln]) if viv_hull else 0.0
        g[_COS1 + ln] = math.cos(g[x + (X_PHASE + 1) * L + ln]) if viv_links else 0.0
        g[_COS2 + ln] = math.cos(g[x + (X_PHASE + 2) * L + ln]) if viv_links else 0.0
        pf = g[ln:N_PF * L:L]
        N = pf[P_N]
        for n in range(2):
            ad = g[x + (X_ALPHA_DOT + n) * L + ln]
            bd = g[x + (X_BETA_DOT + n) * L + ln]
            sig = level = 0.0
            if friction:
                sig, level = stribeck_factors(pf, bd)
            g[_SIG1 + n * L + ln] = sig
            g[_LEV1 + n * L + ln] = level
            tau, zd = joint_torque(pf, iw, g[x + (X_BETA + n) * L + ln] / N
                                   - g[x + (X_ALPHA + n) * L + ln], bd / N - ad,
                                   g[x + (X_ZH + n) * L + ln])
            g[_TAU1 + n * L + ln] = tau
            g[_ZD1 + n * L + ln] = zd


@jit
def _forward(g: np.ndarray, decoupled: bool, fixed: bool) -> None:
    """Attitude, current, twists, inertial biases, thrust and hydrostatics (rhs_into's start).

    decoupled (coupling 'none' or 'km'): the arm moves as on a fixed base, sees no current
    and has gravity along the hull's k (docs/MODEL.md §5.5, §6). fixed: the hull's attitude
    is the identity.
    """
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    x, u = _W_XT, _W_U
    for ln in range(L):
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = (
            (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0) if fixed else
            rot9(g[x + X_QUAT * L + ln], g[x + (X_QUAT + 1) * L + ln],
                 g[x + (X_QUAT + 2) * L + ln], g[x + (X_QUAT + 3) * L + ln]))
        cx = g[u + IU_CURRENT * L + ln]
        cy = g[u + (IU_CURRENT + 1) * L + ln]
        cz = g[u + (IU_CURRENT + 2) * L + ln]
        vcx = R00 * cx + R10 * cy + R20 * cz
        vcy = R01 * cx + R11 * cy + R21 * cz
        vcz = R02 * cx + R12 * cy + R22 * cz
        ux0, uy0, uz0 = R20, R21, R22
        nu = _get6(g, x + X_NU * L, ln)
        V0 = (nu[3], nu[4], nu[5], nu[0] - vcx, nu[1] - vcy, nu[2] - vcz)
        c1, s1, c2, s2 = g[_C1 + ln], g[_S1 + ln], g[_C2 + ln], g[_S2 + ln]
        r1 = _r(g, 1, ln)
        r2 = _r(g, 2, ln)
        Vb = zero if decoupled else V0
        V1, A1 = joint_child(c1, s1, r1, Vb, zero, g[x + X_ALPHA_DOT * L + ln])
        V2, A2 = joint_child(c2, s2, r2, V1, A1, g[x + (X_ALPHA_DOT + 1) * L + ln])
        ux0d, uy0d, uz0d = (0.0, 0.0, 1.0) if decoupled else (ux0, uy0, uz0)
        ux1, uy1, uz1 = c1 * ux0d - s1 * uz0d, uy0d, s1 * ux0d + c1 * uz0d
        ux2, uy2, uz2 = c2 * ux1 - s2 * uz1, uy1, s2 * ux1 + c2 * uz1
        F0 = cross_force(V0, _mv(g, _inert(_IB, _HULL), ln, V0))
        F1 = add(_mv(g, _inert(_IA, _LINK1), ln, A1),
                 cross_force(V1, _mv(g, _inert(_IB, _LINK1), ln, V1)))
        F2 = add(_mv(g, _inert(_IA, _LINK2), ln, A2),
                 cross_force(V2, _mv(g, _inert(_IB, _LINK2), ln, V2)))
        F0 = sub(F0, (g[u + IU_TORQUE * L + ln], g[u + (IU_TORQUE + 1) * L + ln],
                      g[u + (IU_TORQUE + 2) * L + ln], g[u + IU_FORCE * L + ln],
                      g[u + (IU_FORCE + 1) * L + ln], g[u + (IU_FORCE + 2) * L + ln]))
        F0 = sub(F0, _hydrostatic(g, _Q_HS, 0, HULL_ROWS, ux0, uy0, uz0, ln))
        F1 = sub(F1, _hydrostatic(g, _Q_HSL, 0, 2, ux1, uy1, uz1, ln))
        F2 = sub(F2, _hydrostatic(g, _Q_HSL, 2, 4, ux2, uy2, uz2, ln))
        g[_VC + ln], g[_VC + L + ln], g[_VC + 2 * L + ln] = vcx, vcy, vcz
        _put6(g, _V0, ln, V0)
        _put6(g, _V1, ln, V1)
        _put6(g, _V2, ln, V2)
        _put6(g, _F0, ln, F0)
        _put6(g, _F1, ln, F1)
        _put6(g, _F2, ln, F2)


@jit
def _hydrodynamics(g: np.ndarray, iw: np.ndarray) -> None:
    """Hull damping and axial drag, strip drag and VIV of hull and links (rhs_into's hydro)."""
    drag = iw[I_DRAG]
    viv_hull = iw[I_VIV_HULL]
    viv_links = iw[I_VIV_LINKS]
    if iw[I_COUPLING] == FIXED_BASE:
        _link_hydrodynamics(g, drag, viv_links)
        return
    for ln in range(L):
        V0 = _get6(g, _V0, ln)
        o, a, b = V0[0], V0[1], V0[2]
        vu, vv, vw = V0[3], V0[4], V0[5]
        d = P_HULL_DAMPING * L + ln
        dmp = (g[d + 3 * L] * o, g[d + 4 * L] * a, g[d + 5 * L] * b, g[d] * vu,
               g[d + L] * vv, g[d + 2 * L] * vw)
        F0 = add(_get6(g, _F0, ln), dmp)
        rho, d_v, l_v = g[P_RHO * L + ln], g[P_D_V * L + ln], g[P_L_V * L + ln]
        if drag == 1:
            area = 0.25 * math.pi * d_v * d_v
            ax = 0.5 * rho * g[P_C_D_AXIAL * L + ln] * area * abs(vu) * vu
            F0 = (F0[0], F0[1], F0[2], F0[3] + ax, F0[4], F0[5])
        c_d, c_l, st = g[P_C_D * L + ln], g[P_C_L * L + ln], g[P_ST * L + ln]
        w0, rate0 = cylinder_law(rho, c_d, c_l, st, drag, 0, V0, -0.5 * l_v, l_v, d_v,
                                 viv_hull, g[_COS0 + ln])
        w1, rate1 = cylinder_law(rho, c_d, c_l, st, drag, 0, _get6(g, _V1, ln), 0.0,
                                 g[P_L_LINK * L + ln], g[P_D_LINK * L + ln], viv_links,
                                 g[_COS1 + ln])
        w2, rate2 = cylinder_law(rho, c_d, c_l, st, drag, 0, _get6(g, _V2, ln), 0.0,
                                 g[(P_L_LINK + 1) * L + ln], g[(P_D_LINK + 1) * L + ln],
                                 viv_links, g[_COS2 + ln])
        _put6(g, _F0, ln, sub(F0, w0))
        _put6(g, _F1, ln, sub(_get6(g, _F1, ln), w1))
        _put6(g, _F2, ln, sub(_get6(g, _F2, ln), w2))
        g[_RATE + ln], g[_RATE + L + ln], g[_RATE + 2 * L + ln] = rate0, rate1, rate2


@jit
def _link_hydrodynamics(g: np.ndarray, drag: int, viv_links: int) -> None:
    """:func:`_hydrodynamics` of the links alone (a fixed base: the hull's water does nothing)."""
    for ln in range(L):
        rho, c_d, c_l, st = (g[P_RHO * L + ln], g[P_C_D * L + ln], g[P_C_L * L + ln],
                             g[P_ST * L + ln])
        w1, rate1 = cylinder_law(rho, c_d, c_l, st, drag, 0, _get6(g, _V1, ln), 0.0,
                                 g[P_L_LINK * L + ln], g[P_D_LINK * L + ln], viv_links,
                                 g[_COS1 + ln])
        w2, rate2 = cylinder_law(rho, c_d, c_l, st, drag, 0, _get6(g, _V2, ln), 0.0,
                                 g[(P_L_LINK + 1) * L + ln], g[(P_D_LINK + 1) * L + ln],
                                 viv_links, g[_COS2 + ln])
        _put6(g, _F1, ln, sub(_get6(g, _F1, ln), w1))
        _put6(g, _F2, ln, sub(_get6(g, _F2, ln), w2))
        g[_RATE + ln], g[_RATE + L + ln], g[_RATE + 2 * L + ln] = 0.0, rate1, rate2


@jit
def _backward(g: np.ndarray, iw: np.ndarray) -> None:
    """Backward pass and the joint, motor and friction forces: the right side Q - C."""
    friction = iw[I_FRICTION] == 1
    gear_paper = iw[I_GEAR_PAPER] == 1
    decoupled = iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM
    km = iw[I_COUPLING] == KM
    x, u, rr = _W_XT, _W_U, _W_RR
    for ln in range(L):
        c1, s1, c2, s2 = g[_C1 + ln], g[_S1 + ln], g[_C2 + ln], g[_S2 + ln]
        r1 = _r(g, 1, ln)
        r2 = _r(g, 2, ln)
        F2 = _get6(g, _F2, ln)
        C7 = F2[1]
        F1 = add(_get6(g, _F1, ln), xf(c2, s2, r2, F2))
        C6 = F1[1]
        F0 = _get6(g, _F0, ln)
        if not decoupled:
            F0 = add(F0, xf(c1, s1, r1, F1))
        N = g[P_N * L + ln]
        Q6 = Q7 = Q8 = Q9 = 0.0
        for n in range(2):
            ad = g[x + (X_ALPHA_DOT + n) * L + ln]
            bd = g[x + (X_BETA_DOT + n) * L + ln]
            qa = -g[(P_C_ALPHA + n) * L + ln] * ad
            qb = g[u + (IU_MOTOR + n) * L + ln] - g[(P_C_BETA + n) * L + ln] * bd
            if friction:
                qb -= g[_SIG1 + n * L + ln] * g[_LEV1 + n * L + ln]
            tau = g[_TAU1 + n * L + ln]
            qa += tau
            qb -= tau if gear_paper else tau / N
            if n == 0:
                Q6, Q8 = qa, qb
            else:
                Q7, Q9 = qa, qb
        zero = g[_ZERO + ln]  # rhs_into's Qq = Qr = C8 = C9 = 0.0, as values (not folded)
        Qq = Qr = zero
        if km:
            k_m = g[P_K_M * L + ln]
            eps = ((g[x + X_ALPHA * L + ln] - g[P_ALPHA1_0 * L + ln])
                   - (g[_THETA + ln] - g[P_THETA_0 * L + ln]))
            Qq = k_m * eps * g[_CPHI + ln]
            Qr = -k_m * eps * g[_SPHI + ln]
            Q6 -= k_m * eps
        g[rr + ln] = -F0[3]
        g[rr + L + ln] = -F0[4]
        g[rr + 2 * L + ln] = -F0[5]
        g[rr + 3 * L + ln] = -F0[0]
        g[rr + 4 * L + ln] = Qq - F0[1]
        g[rr + 5 * L + ln] = Qr - F0[2]
        g[rr + 6 * L + ln] = Q6 - C6
        g[rr + 7 * L + ln] = Q7 - C7
        g[rr + 8 * L + ln] = Q8 - zero
        g[rr + 9 * L + ln] = Q9 - zero


@inline
def _col1(g: np.ndarray, o: int, ln: int) -> Vec6:
    """``spatial.col1`` of lane ln: column 1 of the 6x6 matrix at offset o (In S, S = e_y)."""
    o += ln
    return (g[o + L], g[o + 7 * L], g[o + 13 * L], g[o + 19 * L], g[o + 25 * L],
            g[o + 31 * L])


@inline
def _set_row(g: np.ndarray, q: int, ln: int, h: Vec6) -> None:
    """``spatial.set_column`` of lane ln for the lower triangle: row q of M[:8, :8] = h."""
    a = _W_A + 8 * q * L + ln
    g[a], g[a + L], g[a + 2 * L] = h[3], h[4], h[5]
    g[a + 3 * L], g[a + 4 * L], g[a + 5 * L] = h[0], h[1], h[2]


@inline
def _hull_and_rotors(g: np.ndarray, hull: int, m66: float, ln: int) -> None:
    """Write M[:6, :6] of lane ln and the Spong rotors' M[6, 6], M[8, 8], M[9, 9] (eq 14).

    M[:6, :6] is the 6x6 inertia at offset ``hull`` in zeta order; m66 is M[6, 6] without
    the rotor.
    """
    a = _W_A + ln
    for i in range(3):
        for j in range(3):
            g[a + (8 * i + j) * L] = g[hull + (6 * (3 + i) + 3 + j) * L + ln]
            g[a + (8 * (3 + i) + j) * L] = g[hull + (6 * i + 3 + j) * L + ln]
            g[a + (8 * (3 + i) + 3 + j) * L] = g[hull + (6 * i + j) * L + ln]
    zero = g[_ZERO + ln]
    g[_M88 + ln] = zero + g[P_J_SPONG * L + ln]
    g[_M99 + ln] = zero + g[(P_J_SPONG + 1) * L + ln]
    g[a + 54 * L] = m66 + g[(P_J_SPONG + 1) * L + ln]


@jit
def _mass_matrix(g: np.ndarray, decoupled: bool) -> None:
    """Lower triangle of M[:8, :8] into the A region, M[8, 8] and M[9, 9] into scratch.

    decoupled: the hull block is the frozen-payload vehicle inertia inert[IA, HULL] and the
    vehicle-arm blocks are zero (rhs_into).
    """
    if decoupled:
        _mass_matrix_decoupled(g)
        return
    ic0, ic1 = _W_IC, _W_IC + 36 * L
    for ln in range(L):
        c1, s1, c2, s2 = g[_C1 + ln], g[_S1 + ln], g[_C2 + ln], g[_S2 + ln]
        r1 = _r(g, 1, ln)
        r2 = _r(g, 2, ln)
        _add_child_inertia(c2, s2, r2, g, _inert(_IA, _LINK2), g, _inert(_IA, _LINK1), g, ic1,
                           ln)
        _add_child_inertia(c1, s1, r1, g, ic1, g, _inert(_IA, _HULL), g, ic0, ln)
        f = _col1(g, _inert(_IA, _LINK2), ln)
        g[_W_A + 63 * L + ln] = f[1]
        col = xf(c2, s2, r2, f)
        g[_W_A + 62 * L + ln] = col[1]
        _set_row(g, 7, ln, xf(c1, s1, r1, col))
        f = _col1(g, ic1, ln)
        _set_row(g, 6, ln, xf(c1, s1, r1, f))
        _hull_and_rotors(g, ic0, f[1], ln)


@jit
def _mass_matrix_decoupled(g: np.ndarray) -> None:
    """:func:`_mass_matrix` with coupling 'none' or 'km'."""
    ic1 = _W_IC + 36 * L
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for ln in range(L):
        c2, s2 = g[_C2 + ln], g[_S2 + ln]
        r2 = _r(g, 2, ln)
        _add_child_inertia(c2, s2, r2, g, _inert(_IA, _LINK2), g, _inert(_IA, _LINK1), g, ic1,
                           ln)
        f = _col1(g, _inert(_IA, _LINK2), ln)
        g[_W_A + 63 * L + ln] = f[1]
        g[_W_A + 62 * L + ln] = xf(c2, s2, r2, f)[1]
        _set_row(g, 7, ln, zero)
        _set_row(g, 6, ln, zero)
        _hull_and_rotors(g, _inert(_IA, _HULL), _col1(g, ic1, ln)[1], ln)


@jit
def _solve_fixed(g: np.ndarray) -> None:
    """Solve the joint block of a fixed base: M[6:8, 6:8] (2 x 2 L D L^T), the motor diagonal.

    The solution goes to rows 6..9 of the right side, zeros to rows 0..5 (the hull does not
    move), each lane's smallest pivot to the pivot row.
    """
    rr, a = _W_RR, _W_A
    for ln in range(L):
        d0 = g[a + 54 * L + ln]
        w10 = g[a + 62 * L + ln]
        l10 = w10 / d0
        d1 = g[a + 63 * L + ln] - l10 * w10
        y1 = g[rr + 7 * L + ln] - l10 * g[rr + 6 * L + ln]
        x1 = y1 / d1
        g[rr + 6 * L + ln] = g[rr + 6 * L + ln] / d0 - l10 * x1
        g[rr + 7 * L + ln] = x1
        for k in range(6):
            g[rr + k * L + ln] = 0.0
        g[_PIV + ln] = min(min(d0, d1), min(g[_M88 + ln], g[_M99 + ln]))


@jit
def _derivative(g: np.ndarray, fixed: bool) -> None:
    """zeta_dot from the solve, the kinematics and the hysteresis and VIV rates into XD."""
    x, xd, rr = _W_XT, _W_XD, _W_RR
    for ln in range(L):
        g[rr + 8 * L + ln] = g[rr + 8 * L + ln] / g[_M88 + ln]
        g[rr + 9 * L + ln] = g[rr + 9 * L + ln] / g[_M99 + ln]
        for a in range(10):
            g[xd + (X_NU + a) * L + ln] = g[rr + a * L + ln]
        qw, qx, qy, qz = (g[x + X_QUAT * L + ln], g[x + (X_QUAT + 1) * L + ln],
                          g[x + (X_QUAT + 2) * L + ln], g[x + (X_QUAT + 3) * L + ln])
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = (
            (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0) if fixed else
            rot9(qw, qx, qy, qz))
        vx, vy, vz, wx, wy, wz = _get6(g, x + X_NU * L, ln)
        g[xd + X_POS * L + ln] = R00 * vx + R01 * vy + R02 * vz
        g[xd + (X_POS + 1) * L + ln] = R10 * vx + R11 * vy + R12 * vz
        g[xd + (X_POS + 2) * L + ln] = R20 * vx + R21 * vy + R22 * vz
        g[xd + X_QUAT * L + ln] = 0.5 * (-qx * wx - qy * wy - qz * wz)
        g[xd + (X_QUAT + 1) * L + ln] = 0.5 * (qw * wx + qy * wz - qz * wy)
        g[xd + (X_QUAT + 2) * L + ln] = 0.5 * (qw * wy + qz * wx - qx * wz)
        g[xd + (X_QUAT + 3) * L + ln] = 0.5 * (qw * wz + qx * wy - qy * wx)
        for k in range(2):
            g[xd + (X_ALPHA + k) * L + ln] = g[x + (X_ALPHA_DOT + k) * L + ln]
            g[xd + (X_BETA + k) * L + ln] = g[x + (X_BETA_DOT + k) * L + ln]
            g[xd + (X_ZH + k) * L + ln] = g[_ZD1 + k * L + ln]
        if not fixed:
            vcx, vcy, vcz = g[_VC + ln], g[_VC + L + ln], g[_VC + 2 * L + ln]
            g[xd + X_NU * L + ln] -= wy * vcz - wz * vcy
            g[xd + (X_NU + 1) * L + ln] -= wz * vcx - wx * vcz
            g[xd + (X_NU + 2) * L + ln] -= wx * vcy - wy * vcx
        for k in range(3):
            g[xd + (X_PHASE + k) * L + ln] = g[_RATE + k * L + ln]


@jit
def rhs_lanes(g: np.ndarray, iw: np.ndarray) -> bool:
    """``kernels.rhs_into`` of every lane, from the stage state and input row in g to XD.

    g: the lane group's array (N_LANE_GROUP: its parameters from :func:`lane_params`, then
    its work).
    A constant current (the input row's rates are zero) and the 'standard' VIV formula, so
    time does not enter. False if the mass matrix of a lane is not positive definite.
    """
    for ln in range(L):
        g[_ZERO + ln] = 0.0
    decoupled = iw[I_COUPLING] == NONE or iw[I_COUPLING] == KM
    fixed = iw[I_COUPLING] == FIXED_BASE
    _transcendentals(g, iw)
    _forward(g, decoupled, fixed)
    if iw[I_HYDRO] == 1:
        _hydrodynamics(g, iw)
    else:
        for ln in range(L):
            g[_RATE + ln] = g[_RATE + L + ln] = g[_RATE + 2 * L + ln] = 0.0
    _backward(g, iw)
    _mass_matrix(g, decoupled)
    if fixed:
        _solve_fixed(g)
    else:
        solve8_lanes(g, _W_A, _W_RR, _PIV, L)
    ok = True
    for ln in range(L):
        ok = ok and g[_PIV + ln] > 0.0
    if not ok:
        return False
    _derivative(g, fixed)
    return True


@jit
def _stage_state(g: np.ndarray, h: float, k: int) -> None:
    """XT = X + h K_k (k >= 0), or XT = X (k < 0)."""
    if k < 0:
        for i in range(NX * L):
            g[_W_XT + i] = g[_W_X + i]
    else:
        o = _W_K + k * NX * L
        for i in range(NX * L):
            g[_W_XT + i] = g[_W_X + i] + h * g[o + i]


@jit
def rk4_lanes(g: np.ndarray, iw: np.ndarray, x0: np.ndarray, us: np.ndarray,
              members: np.ndarray, active: np.ndarray, dt: float, n: int,
              out: np.ndarray) -> bool:
    """``kernels.rk4_n`` for a lane group: n RK4 steps of the systems ``members``.

    g: (N_LANE_GROUP,) the group's array (its parameters from :func:`lane_params`, then its
    work); iw: the members' common switches. x0, out: (B, NX) the batch's states before and
    after; us: (B, m, NU_INPUT) its input rows, step k row min(k, m - 1), whose current rates
    must be zero. Lane ln steps system members[ln], and is written to ``out`` if active[ln] is
    not 0 (an inactive lane repeats another member's data, and is discarded). Returns False,
    with ``out`` not written, if a lane's state left the finite range or its mass matrix was
    not positive definite.
    """
    for ln in range(L):
        b = members[ln]
        for k in range(NX):
            g[_W_X + k * L + ln] = x0[b, k]
    last = us.shape[1] - 1
    two_pi = 2.0 * math.pi
    for step in range(n):
        iu = min(step, last)
        for ln in range(L):
            b = members[ln]
            for k in range(NU_INPUT):
                g[_W_U + k * L + ln] = us[b, iu, k]
        for stage in range(4):
            _stage_state(g, dt if stage == 3 else 0.5 * dt, stage - 1)
            if not rhs_lanes(g, iw):
                return False
            o = _W_K + stage * NX * L
            for i in range(NX * L):
                g[o + i] = g[_W_XD + i]
        k0, k1, k2, k3 = _W_K, _W_K + NX * L, _W_K + 2 * NX * L, _W_K + 3 * NX * L
        for i in range(NX * L):
            g[_W_X + i] += dt / 6.0 * (g[k0 + i] + 2.0 * g[k1 + i] + 2.0 * g[k2 + i]
                                       + g[k3 + i])
        bad = False
        for ln in range(L):
            qo = _W_X + X_QUAT * L + ln
            qn = math.sqrt(g[qo] ** 2 + g[qo + L] ** 2 + g[qo + 2 * L] ** 2
                           + g[qo + 3 * L] ** 2)
            for k in range(4):
                g[qo + k * L] = g[qo + k * L] / qn if qn > 0.0 else g[qo + k * L]
            for k in range(3):
                v = g[_W_X + (X_PHASE + k) * L + ln]
                g[_W_X + (X_PHASE + k) * L + ln] = (v - two_pi * math.floor(v / two_pi)
                                                    if abs(v) > PHASE_WRAP else v)
            for k in range(NX):
                bad = bad or not abs(g[_W_X + k * L + ln]) < STATE_LIMIT
        if bad:
            return False
    for ln in range(L):
        if active[ln] != 0:
            b = members[ln]
            for k in range(NX):
                out[b, k] = g[_W_X + k * L + ln]
    return True


@jit
def copy_lane(g: np.ndarray, src: int, dst: int) -> None:
    """Give lane dst of a group's parameters those of lane src (:func:`lane_params` layout)."""
    for k in range(N_LANE_PARAMS // L):
        g[k * L + dst] = g[k * L + src]


def _dispatchers() -> list[Any]:
    """Return the compiled functions of this module (for :func:`drop_stale_cache`)."""
    return [obj for obj in globals().values() if isinstance(obj, CPUDispatcher)]


#: the files whose compiled code ends up in the lane kernel: the model kernels and this one
LANE_SOURCES = KERNEL_SOURCES + ('lanes.py',)
drop_stale_cache(_dispatchers(), 'uvms_sim_ros.lanes_sources.sha256', LANE_SOURCES)
