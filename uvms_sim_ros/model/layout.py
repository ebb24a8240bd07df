# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Index layout of the state, input and output vectors (docs/MODEL.md §2).

The names are the one definition of every vector entry: the slices (``ALPHA``), the start
indices the compiled kernels use (``X_ALPHA``, ``O_EE``, ``IU_MOTOR``: plain ints, which numba
folds into constants) and the name tuples all come from here.

State x (NX = 26), all SI:
  p_W (3) world ENU position of O_v, m
  q (4) unit quaternion world<-body, scalar first (w, x, y, z)
  alpha (2) link angles, rad; beta (2) motor angles (motor side, relative to housing), rad
  nu (6) body twist (u, v, w, p, q, r) in FLU, m/s and rad/s
  alpha_dot (2), beta_dot (2), rad/s
  z_h (2) Bouc-Wen states, rad
  phi_vs (3) VIV phases of hull, link 1, link 2, rad  [R: the links' phases serve the optional
  link VIV; docs/MODEL.md §2]
"""

from __future__ import annotations

P = slice(0, 3)
Q = slice(3, 7)
ALPHA = slice(7, 9)
BETA = slice(9, 11)
NU = slice(11, 17)
ALPHA_DOT = slice(17, 19)
BETA_DOT = slice(19, 21)
ZH = slice(21, 23)
PHASE = slice(23, 26)
NX = 26

#: generalized velocity zeta = [nu; alpha_dot; beta_dot] is x[11:21]
ZETA = slice(11, 21)

STATE_NAMES: tuple[str, ...] = (
    'x', 'y', 'z', 'qw', 'qx', 'qy', 'qz', 'alpha1', 'alpha2', 'beta1', 'beta2',
    'u', 'v', 'w', 'p', 'q', 'r', 'alpha1_dot', 'alpha2_dot', 'beta1_dot', 'beta2_dot',
    'z_h1', 'z_h2', 'phi_vs_hull', 'phi_vs_link1', 'phi_vs_link2')

INPUT_NAMES: tuple[str, ...] = (
    'f_u', 'f_v', 'f_w', 'tau_p', 'tau_q', 'tau_r', 'tau_beta1', 'tau_beta2',
    'current_x', 'current_y', 'current_z', 'current_rate_x', 'current_rate_y',
    'current_rate_z')
NU_INPUT = 14
#: the actuator inputs (wrench and motor torques): a row of only these takes the model's current
NU_ACTUATOR = 8
U_ACTUATOR = slice(0, 8)
U_WRENCH = slice(0, 6)
U_MOTOR = slice(6, 8)
U_CURRENT = slice(8, 11)
#: dV_c/dt of the row (m/s^2, world ENU): the current is c + rate (t - t_row) (docs/MODEL.md §3.4)
U_CURRENT_RATE = slice(11, 14)
#: the inputs of bags written before the rate columns (their rate is 0)
NU_INPUT_LEGACY = 11

#: columns of :meth:`Outputs.as_row` (CSV header of offline runs)
OUTPUT_COLUMNS: tuple[str, ...] = (
    't',
    'x', 'y', 'z', 'qx', 'qy', 'qz', 'qw', 'phi', 'theta', 'psi',
    'u', 'v', 'w', 'p', 'q', 'r',
    'alpha1', 'alpha2', 'alpha1_dot', 'alpha2_dot',
    'beta1', 'beta2', 'beta1_dot', 'beta2_dot',
    'tau_joint1', 'tau_joint2', 'z_h1', 'z_h2', 'phi_vs',
    'x_e', 'y_e', 'z_e', 'ee_qx', 'ee_qy', 'ee_qz', 'ee_qw')

#: first index of each state group (the kernels address the state as ``x[X_ALPHA + n]``)
X_POS, X_QUAT, X_ALPHA, X_BETA, X_NU = P.start, Q.start, ALPHA.start, BETA.start, NU.start
X_ALPHA_DOT, X_BETA_DOT, X_ZH, X_PHASE = ALPHA_DOT.start, BETA_DOT.start, ZH.start, PHASE.start
#: first index of each input group: body wrench (6), motor torques (2), current (3), its rate
IU_FORCE, IU_TORQUE, IU_MOTOR, IU_CURRENT = 0, 3, U_MOTOR.start, U_CURRENT.start
IU_CURRENT_RATE = U_CURRENT_RATE.start
N_OUT = len(OUTPUT_COLUMNS)
#: first column of each output group in :data:`OUTPUT_COLUMNS`
(O_T, O_POS, O_QUAT, O_EULER, O_TWIST, O_ALPHA, O_ALPHA_DOT, O_BETA, O_BETA_DOT, O_TAU, O_ZH,
 O_VIV, O_EE, O_EE_QUAT) = (OUTPUT_COLUMNS.index(c) for c in (
    't', 'x', 'qx', 'phi', 'u', 'alpha1', 'alpha1_dot', 'beta1', 'beta1_dot', 'tau_joint1',
    'z_h1', 'phi_vs', 'x_e', 'ee_qx'))


def _check_layout() -> None:
    """Fail at import if the names and the index groups disagree (they are one definition)."""
    groups = {'x': X_POS, 'qw': X_QUAT, 'alpha1': X_ALPHA, 'beta1': X_BETA, 'u': X_NU,
              'alpha1_dot': X_ALPHA_DOT, 'beta1_dot': X_BETA_DOT, 'z_h1': X_ZH,
              'phi_vs_hull': X_PHASE}
    for name, index in groups.items():
        if STATE_NAMES[index] != name:  # pragma: no cover - a layout edit gone wrong
            raise AssertionError(f'state layout: {name} is not at index {index}')
    if len(STATE_NAMES) != NX or len(INPUT_NAMES) != NU_INPUT:  # pragma: no cover
        raise AssertionError('state or input names do not match NX / NU_INPUT')
    if (INPUT_NAMES[IU_MOTOR] != 'tau_beta1' or INPUT_NAMES[IU_CURRENT] != 'current_x'
            or INPUT_NAMES[IU_CURRENT_RATE] != 'current_rate_x'):
        raise AssertionError('input layout')  # pragma: no cover


_check_layout()
