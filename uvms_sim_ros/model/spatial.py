# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Spatial algebra of the kernels (compiled): 6-vectors [angular; linear] as tuples.

[S] Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2: motion and force transforms
between a parent body and a child rotated about +j (every joint of the UVMS), the inertial
bias (Kirchhoff / Euler-Poincare), and composite inertias by 3x3 blocks held in registers.
Helpers take whole arrays plus indices (never slices), so no array view is created in the hot
path; index arguments are np.intp constants (:data:`uvms_sim_ros.model.jit.INDEX`).
"""

from __future__ import annotations

import numpy as np
from uvms_sim_ros.model.jit import INDEX, jit, Mat3, Vec3, Vec6
from uvms_sim_ros.model.kernel_layout import IA, IB

#: np.intp copies of the inertia selectors (module docstring)
_IA, _IB = INDEX[IA], INDEX[IB]


@jit
def xm(c: float, s: float, r: Vec3, m: Vec6) -> Vec6:
    """Motion vector from parent to child coordinates (Featherstone X m).

    The child frame is the parent's shifted by r and rotated by R_y(gamma), c = cos gamma,
    s = sin gamma; parent-to-child rotation E = R_y^T = [[c, 0, -s], [0, 1, 0], [s, 0, c]].
    """
    wx, wy, wz, vx, vy, vz = m
    vx += wy * r[2] - wz * r[1]
    vy += wz * r[0] - wx * r[2]
    vz += wx * r[1] - wy * r[0]
    return (c * wx - s * wz, wy, s * wx + c * wz, c * vx - s * vz, vy, s * vx + c * vz)


@jit
def xf(c: float, s: float, r: Vec3, f: Vec6) -> Vec6:
    """Force [n; f] from child to parent coordinates (X^T f)."""
    n0 = c * f[0] + s * f[2]
    n1 = f[1]
    n2 = -s * f[0] + c * f[2]
    fx = c * f[3] + s * f[5]
    fy = f[4]
    fz = -s * f[3] + c * f[5]
    return (n0 + r[1] * fz - r[2] * fy, n1 + r[2] * fx - r[0] * fz,
            n2 + r[0] * fy - r[1] * fx, fx, fy, fz)


@jit
def add(a: Vec6, b: Vec6) -> Vec6:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5])


@jit
def sub(a: Vec6, b: Vec6) -> Vec6:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3], a[4] - b[4], a[5] - b[5])


@jit
def mv(In: np.ndarray, w: int, k: int, m: Vec6) -> Vec6:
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


@jit
def bias(inert: np.ndarray, k: int, V: Vec6, A: Vec6) -> Vec6:
    """Inertial wrench Ia A + V x* (Ib V) of body k (Kirchhoff / Euler-Poincare, [S] 2.67).

    Ia = inert[0, k] (the inertia), Ib = inert[1, k] (the one of the velocity products).
    """
    return add(mv(inert, _IA, k, A), vel_bias(inert, k, V))


@jit
def vel_bias(inert: np.ndarray, k: int, V: Vec6) -> Vec6:
    """Velocity-product wrench V x* (Ib V) of body k: :func:`bias` for zero acceleration."""
    return cross_force(V, mv(inert, _IB, k, V))


@jit
def cross_force(V: Vec6, h: Vec6) -> Vec6:
    """Spatial force cross product V x* h ([S] 2.31), h = [n; f] (a momentum)."""
    h0, h1, h2, h3, h4, h5 = h
    wx, wy, wz, vx, vy, vz = V
    return (wy * h2 - wz * h1 + vy * h5 - vz * h4,
            wz * h0 - wx * h2 + vz * h3 - vx * h5,
            wx * h1 - wy * h0 + vx * h4 - vy * h3,
            wy * h5 - wz * h4,
            wz * h3 - wx * h5,
            wx * h4 - wy * h3)


@jit
def joint_child(c: float, s: float, r: Vec3, Vp: Vec6, Ap: Vec6,
                qd: float) -> tuple[Vec6, Vec6]:
    """Child twist V = X Vp + S qd and bias acceleration A = X Ap + V x (S qd), S = [e_y; 0]."""
    V = xm(c, s, r, Vp)
    V = (V[0], V[1] + qd, V[2], V[3], V[4], V[5])
    A = xm(c, s, r, Ap)
    # V x_m [e_y qd; 0] = [omega x e_y qd; v x e_y qd]
    A = (A[0] - V[2] * qd, A[1], A[2] + V[0] * qd, A[3] - V[5] * qd, A[4], A[5] + V[3] * qd)
    return V, A


@jit
def block3(Y: np.ndarray, yw: int, yk: int, i0: int, j0: int) -> Mat3:
    """Return the 3x3 block Y[yw, yk, i0:i0+3, j0:j0+3] as a row-major 9-tuple."""
    return (Y[yw, yk, i0, j0], Y[yw, yk, i0, j0 + 1], Y[yw, yk, i0, j0 + 2],
            Y[yw, yk, i0 + 1, j0], Y[yw, yk, i0 + 1, j0 + 1], Y[yw, yk, i0 + 1, j0 + 2],
            Y[yw, yk, i0 + 2, j0], Y[yw, yk, i0 + 2, j0 + 1], Y[yw, yk, i0 + 2, j0 + 2])


@jit
def rot3(c: float, s: float, Y: Mat3) -> Mat3:
    """Return R Y R^T for R = R_y(gamma) = [[c, 0, s], [0, 1, 0], [-s, 0, c]] (child -> parent)."""
    y00, y01, y02, y10, y11, y12, y20, y21, y22 = Y
    # Z = R Y (rows), then Z R^T (columns)
    z00, z01, z02 = c * y00 + s * y20, c * y01 + s * y21, c * y02 + s * y22
    z20, z21, z22 = c * y20 - s * y00, c * y21 - s * y01, c * y22 - s * y02
    return (c * z00 + s * z02, z01, c * z02 - s * z00,
            c * y10 + s * y12, y11, c * y12 - s * y10,
            c * z20 + s * z22, z21, c * z22 - s * z20)


@jit
def skew_left(rx: float, ry: float, rz: float, X: Mat3) -> Mat3:
    """Return S(r) X, S(r) = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]."""
    x00, x01, x02, x10, x11, x12, x20, x21, x22 = X
    return (ry * x20 - rz * x10, ry * x21 - rz * x11, ry * x22 - rz * x12,
            rz * x00 - rx * x20, rz * x01 - rx * x21, rz * x02 - rx * x22,
            rx * x10 - ry * x00, rx * x11 - ry * x01, rx * x12 - ry * x02)


@jit
def skew_right(X: Mat3, rx: float, ry: float, rz: float) -> Mat3:
    """Return X S(r)."""
    x00, x01, x02, x10, x11, x12, x20, x21, x22 = X
    return (rz * x01 - ry * x02, rx * x02 - rz * x00, ry * x00 - rx * x01,
            rz * x11 - ry * x12, rx * x12 - rz * x10, ry * x10 - rx * x11,
            rz * x21 - ry * x22, rx * x22 - rz * x20, ry * x20 - rx * x21)


@jit
def add_child_inertia(c: float, s: float, r: Vec3, Ic: np.ndarray, iw_: int, ik: int,
                      base: np.ndarray, bw: int, bk: int, out: np.ndarray, ow: int,
                      ok: int) -> None:
    """Set out[ow, ok] = base[bw, bk] + X^T Ic[iw_, ik] X, X = rot(R_y(gamma)^T) xlt(r) ([S] 2.66).

    Ic, base and out are (., ., 6, 6) arrays (the body inertias or the composite workspace),
    indexed rather than sliced (no array views in the hot path); base may be out itself (then
    the child is added in place).  By 3x3 blocks held in registers
    (9-tuples): rotate each block, then shift by r: with S = S(r) and the rotated blocks
    A, B, C: [[A - B S - (B S)^T - S C S, B + S C], [(B + S C)^T, C]].
    """
    k0, k3 = INDEX[0], INDEX[3]
    A = rot3(c, s, block3(Ic, iw_, ik, k0, k0))
    B = rot3(c, s, block3(Ic, iw_, ik, k0, k3))
    C = rot3(c, s, block3(Ic, iw_, ik, k3, k3))
    rx, ry, rz = r
    P = skew_left(rx, ry, rz, C)      # S C
    Q = skew_right(B, rx, ry, rz)     # B S
    PS = skew_right(P, rx, ry, rz)    # S C S
    for i in range(3):
        for j in range(3):
            out[ow, ok, i, j] = (base[bw, bk, i, j] + A[3 * i + j] - Q[3 * i + j]
                                 - Q[3 * j + i] - PS[3 * i + j])
            tr = B[3 * i + j] + P[3 * i + j]
            out[ow, ok, i, 3 + j] = base[bw, bk, i, 3 + j] + tr
            out[ow, ok, 3 + j, i] = base[bw, bk, 3 + j, i] + tr
            out[ow, ok, 3 + i, 3 + j] = base[bw, bk, 3 + i, 3 + j] + C[3 * i + j]


@jit
def set_column(M: np.ndarray, q: int, g: Vec6) -> None:
    """Write a base-coordinate force g = [n; f] as column and row q of M (zeta order)."""
    M[0, q] = M[q, 0] = g[3]
    M[1, q] = M[q, 1] = g[4]
    M[2, q] = M[q, 2] = g[5]
    M[3, q] = M[q, 3] = g[0]
    M[4, q] = M[q, 4] = g[1]
    M[5, q] = M[q, 5] = g[2]


@jit
def col1(In: np.ndarray, w: int, k: int) -> Vec6:
    """Return column 1 of the 6x6 inertia In[w, k]: In S for the joint axis S = [e_y; 0]."""
    return (In[w, k, 0, 1], In[w, k, 1, 1], In[w, k, 2, 1], In[w, k, 3, 1], In[w, k, 4, 1],
            In[w, k, 5, 1])
