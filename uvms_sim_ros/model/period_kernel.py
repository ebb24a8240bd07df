# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One control period of the node's loop as one compiled call (docs/MODEL.md §9, §11).

At real-time factor 1 the node's loop wakes 100 times a second with cold CPU caches, and what
a tick costs is then mostly the number of distinct Python and numba entry points it passes
through (each one cold: about 150 us on the 2-core VM of docs/BENCHMARKS.md), not the
arithmetic. :func:`advance_period` does in one call what the loop otherwise does in eight or
more: the RK4 segments of the period split at the sensors' sample steps (``kernels.rk4_n``,
the current ramped to each segment's start as :func:`~uvms_sim_ros.model.drive.ramped`
does), at each IMU sample the state derivative (``kernels.rhs_eval``) and the compiled IMU
and encoder measurement (:func:`~uvms_sim_ros.model.sensor_kernels.measure`, straight into
their serialized messages), the output row at the end (``kernels.output_row``) and its values
scattered into the serialized output messages with their stamp.

The same compiled functions with the same arguments as the loop's step-by-step path
(:class:`~uvms_sim_ros.model.model.Stepper`, :class:`~uvms_sim_ros.model.sensors.
SensorSuite`): the same bits (``test/test_period_kernel.py``). This function's own arithmetic
(the ramped current c + rate (k dt), the link-side motor values beta / N and N tau_beta) is
compiled WITHOUT fast-math, like the sensor kernels, so that no product is fused into an add
that the NumPy and Python path computes separately. All steps are taken first and the
sensors sample only once the whole period has succeeded, so a divergence leaves no
half-sampled period behind (the noise state is not advanced).
"""

from __future__ import annotations

import numpy as np
from uvms_sim_ros.model import kernels as K
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model.jit import drop_stale_cache, KERNEL_SOURCES
from uvms_sim_ros.model.sensor_kernels import measure, N_SCATTER, sensor_jit, write_stamp

__all__ = ['EXT_MOTOR', 'N_EXT', 'N_PLAN', 'P_FLAGS', 'P_STEP', 'P_W', 'PF_ENC', 'PF_IMU',
           'PERIOD_KERNEL_SOURCES', 'ST_MEASURE', 'ST_OUTPUT', 'ST_SAMPLE', 'advance_period']

#: plan (int64, (m, N_PLAN)): per sample step in the period, its step k, flags, and the offset
#: of the IMU's normals in ``w``
P_STEP, P_FLAGS, P_W = 0, 1, 2
N_PLAN = 3
#: flags: the IMU samples, the encoders sample (others, such as the DVL, sample in Python)
PF_IMU, PF_ENC = 1, 2
#: ``ext`` (6): beta_1 / N, beta_2 / N, beta_dot_1 / N, beta_dot_2 / N, N tau_beta1,
#: N tau_beta2: the link-side motor values of joint_states (wire/outputs.py)
EXT_MOTOR = 0
N_EXT = 6
#: status codes beyond rk4_n's (0 ok, 1 bad state, 2 mass matrix, 3 array sizes): the
#: right-hand side at a sample step failed (mass matrix), measure refused its arrays, the
#: output row failed (mass matrix)
ST_SAMPLE, ST_MEASURE, ST_OUTPUT = 4, 5, 6

_NOUT = len(L.OUTPUT_COLUMNS)
_U_C = L.U_CURRENT.start
_U_R = L.U_CURRENT_RATE.start
_U_M = L.U_MOTOR.start
_O_BETA = L.O_BETA
_O_BETA_DOT = L.O_BETA_DOT


@sensor_jit
def _segment_input(u: np.ndarray, ramp: bool, steps: int, dt: float, useg: np.ndarray) -> None:
    """Write into useg[0] the row u with its current advanced by ``steps`` steps (``ramped``)."""
    for i in range(L.NU_INPUT):
        useg[0, i] = u[i]
    if ramp:
        elapsed = float(steps) * dt
        for i in range(3):
            useg[0, _U_C + i] = u[_U_C + i] + u[_U_R + i] * elapsed


@sensor_jit
def advance_period(pf: np.ndarray, iw: np.ndarray, inert: np.ndarray, jr: np.ndarray,
                   hs: np.ndarray, hsl: np.ndarray, x: np.ndarray, u: np.ndarray, ramp: bool,
                   k0: int, n: int, dt: float, gear: float, plan: np.ndarray, m: int,
                   c: np.ndarray, s: np.ndarray, w: np.ndarray, sc: np.ndarray,
                   sens_out: np.ndarray, f64: np.ndarray, u32: np.ndarray, outs: np.ndarray,
                   stamps: np.ndarray, states: np.ndarray, xout: np.ndarray, row: np.ndarray,
                   ext: np.ndarray, useg: np.ndarray, xd: np.ndarray, mass: np.ndarray,
                   aux: np.ndarray, work: np.ndarray) -> tuple[int, int, float]:
    """Advance one control period of n steps from step k0 and fill its messages.

    Args (arrays C-contiguous float64 unless said otherwise):
        pf, iw, inert, jr, hs, hsl: the model's kernel data (``UVMSModel.kp``).
        x: (NX,) the state at step k0; u: (NU_INPUT,) the row held during the period;
        ramp: whether its current ramps (``u[U_CURRENT_RATE]`` not all zero); k0, n, dt:
            first step, number of steps, step (s); gear: the gear ratio N.
        plan: int64 (>= m, 3), the first m rows the period's sample steps in (k0, k0 + n],
            increasing (:data:`P_STEP`, :data:`P_FLAGS`, :data:`P_W`).
        c, s, w, sens_out: the sensor kernel's constants, state, normals and output
            (:func:`~uvms_sim_ros.model.sensor_kernels.measure`); sc: int64 (>= m,
            N_SCATTER), the message scatter of each sample.
        f64, u32: float64 and uint32 views of the byte buffer of the serialized messages.
        outs: int64 (q, 2): (source, f64 index): source < len(OUTPUT_COLUMNS) is that column
            of the output row, else ext[source - len(OUTPUT_COLUMNS)].
        stamps: int64: u32 indices that get the stamp of step k0 + n (sec, nanosec).
        states: (>= m, NX) out: the state at each sample step; xout: (NX,) out, the state at
            k0 + n; row: (len(OUTPUT_COLUMNS),) out, its output row; ext: (N_EXT,) out.
        useg: (1, NU_INPUT), xd: (NX,), mass: (10, 10), aux: (12,), work: (N_WORK,) scratch.

    Returns rk4_n's (status, index, time), or (ST_SAMPLE, -1, t) when the right-hand side at
    the sample step of time t failed, (ST_MEASURE, -1, t) when the sensor kernel refused its
    arrays, (ST_OUTPUT, -1, t) when the output row failed, (3, -1, t) for wrong array sizes.
    Nothing is sampled unless every step succeeded.
    """
    t_end = (k0 + n) * dt
    if (m < 0 or plan.shape[0] < m or plan.shape[1] != N_PLAN or sc.shape[0] < m
            or sc.shape[1] != N_SCATTER or states.shape[0] < m or states.shape[1] != L.NX
            or xout.shape[0] != L.NX or row.shape[0] != _NOUT or ext.shape[0] != N_EXT
            or outs.shape[1] != 2):
        return 3, -1, t_end
    for i in range(outs.shape[0]):
        src, dst = outs[i, 0], outs[i, 1]
        if src < 0 or src >= _NOUT + N_EXT or dst < 0 or dst >= f64.shape[0]:
            return 3, -1, t_end
    for i in range(stamps.shape[0]):
        if stamps[i] < 0 or stamps[i] + 1 >= u32.shape[0]:
            return 3, -1, t_end
    # 1. the steps, in segments ending at the sample steps
    k = k0
    for i in range(m):
        ks = plan[i, P_STEP]
        if ks <= k or ks > k0 + n:
            return 3, -1, k * dt
        _segment_input(u, ramp, k - k0, dt, useg)
        start = x if i == 0 else states[i - 1]
        status, idx, tf = K.rk4_n(pf, iw, inert, jr, hs, hsl, start, useg, k * dt, dt, ks - k,
                                  states[i], work)
        if status != 0:
            for j in range(L.NX):
                xout[j] = states[i, j]
            return status, idx, tf
        k = ks
    if k < k0 + n:
        _segment_input(u, ramp, k - k0, dt, useg)
        start = x if m == 0 else states[m - 1]
        status, idx, tf = K.rk4_n(pf, iw, inert, jr, hs, hsl, start, useg, k * dt, dt,
                                  k0 + n - k, xout, work)
        if status != 0:
            return status, idx, tf
    else:
        for j in range(L.NX):
            xout[j] = states[m - 1, j]
    # 2. the samples, in time order: the input of the step ending at k, current ramped to k
    for i in range(m):
        flags = plan[i, P_FLAGS]
        do_imu = (flags & PF_IMU) != 0
        do_enc = (flags & PF_ENC) != 0
        if not (do_imu or do_enc):
            continue
        ks = plan[i, P_STEP]
        if do_imu:
            _segment_input(u, ramp, ks - k0, dt, useg)
            if K.rhs_eval(pf, iw, inert, jr, hs, hsl, ks * dt, states[i], useg[0], xd, mass,
                          aux, work) != 0:
                return ST_SAMPLE, -1, ks * dt
        if measure(do_imu, do_enc, states[i], xd if do_imu else states[i], c, s, w,
                   plan[i, P_W], sens_out, ks, dt, f64, u32, sc[i]) != 0:
            return ST_MEASURE, -1, ks * dt
    # 3. the output row at k0 + n under the period's row, into the messages
    if K.output_row(pf, iw, inert, jr, hs, hsl, t_end, xout, u, row, work) != 0:
        return ST_OUTPUT, -1, t_end
    ext[EXT_MOTOR] = row[_O_BETA] / gear
    ext[EXT_MOTOR + 1] = row[_O_BETA + 1] / gear
    ext[EXT_MOTOR + 2] = row[_O_BETA_DOT] / gear
    ext[EXT_MOTOR + 3] = row[_O_BETA_DOT + 1] / gear
    ext[EXT_MOTOR + 4] = u[_U_M] * gear
    ext[EXT_MOTOR + 5] = u[_U_M + 1] * gear
    for i in range(outs.shape[0]):
        src = outs[i, 0]
        f64[outs[i, 1]] = row[src] if src < _NOUT else ext[src - _NOUT]
    for i in range(stamps.shape[0]):
        write_stamp(k0 + n, dt, u32, stamps[i])
    return 0, -1, t_end


#: the files whose compiled code ends up in :func:`advance_period`
PERIOD_KERNEL_SOURCES = KERNEL_SOURCES + ('sensor_kernels.py', 'period_kernel.py')
drop_stale_cache([_segment_input, advance_period], 'uvms_sim_ros.period_kernel_sources.sha256',
                 PERIOD_KERNEL_SOURCES)
