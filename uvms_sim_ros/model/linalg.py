# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Symmetric positive definite solves of the kernels (compiled; docs/MODEL.md §9)."""

from __future__ import annotations

import math

import numpy as np
from uvms_sim_ros.model.jit import jit
from uvms_sim_ros.model.solve8_generated import solve8


@jit
def cholesky_solve(A: np.ndarray, b: np.ndarray, n: int, dinv: np.ndarray) -> bool:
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


@jit
def solve_spd(A: np.ndarray, b: np.ndarray, n: int, dinv: np.ndarray) -> bool:
    """Solve the n x n SPD system A y = b in place; False if A is not positive definite.

    n = 8 (floating base with Spong rotors, or rigid joints: the default cases) takes the
    unrolled :func:`~uvms_sim_ros.model.solve8_generated.solve8`; other sizes the loop
    :func:`cholesky_solve` (dinv: scratch).
    """
    if n == 8:
        return solve8(A, b)
    return cholesky_solve(A, b, n, dinv)
