# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""MuJoCo stand-in of the rigid UVMS, built from the same parameters (speed anchor only).

The speed target is relative to MuJoCo's RK4 ``mj_step`` of the rigid equivalent of
the UVMS.  :func:`standin_mjcf` writes that equivalent as MJCF from a :class:`UVMSParams`:

* hull: a free body (``freejoint``) with a cylinder geom along the body x axis (length
  ``l_v``, diameter ``d_v``); its inertial is ``m_v`` at ``r_g`` with principal moments
  ``J_G`` plus the actuator point mass ``m_a[0]`` at joint 1 ``O1 = (s_u, s_v, s_w)``
  (combined with the parallel-axis theorem into one ``fullinertia``);
* links 1 and 2: hinges about the body +y axis at O1 and at ``(l_link[0], 0, 0)`` of link 1,
  cylinder geoms from the joint along the link x axis (``l_link``, ``d_link``), mass
  ``m_link`` at ``(l_c, 0, 0)`` with inertia ``diag(m r^2 / 2, I_link, I_link)`` about the CG
  (the meaning the model gives ``I_link``, uvms_sim_ros/model/model.py), plus ``m_a[1]`` at the
  end of link 1; the geared rotor of the rigid joint enters as hinge ``armature = N^2 J_a`` and
  the viscous terms as hinge ``damping = c_alpha + N^2 c_beta``;
* MuJoCo's hinge about +y turns by ``R_y(q)``, the same rotation as the model's link angle,
  so hinge qpos == alpha; the initial configuration (``alpha0``: link 1 pointing along body
  -z) is a keyframe, not a change of qpos0;
* water: ``option density = rho``, ``viscosity = 1e-3`` Pa s and ``wind = current`` with
  ``fluidshape="ellipsoid"`` on every geom (MuJoCo's ellipsoid fluid model: added-mass,
  viscous, drag and lift terms; it has no buoyancy);
* buoyancy: neutral, ``gravcomp="1"`` on every body (an upward m g at each body's CG); gravity
  stays on.  The model's default (``vehicle_buoyancy: trim``, ``link_buoyancy: neutral``) is
  neutral too, but its hull buoyancy acts at ``r_b`` (a restoring moment MuJoCo's gravcomp
  does not have);
* contacts disabled (the model has none); integrator RK4, ``timestep = dt``.

Not represented (the stand-in is a cost anchor, not a validation model): joint elasticity,
hysteresis and friction, the hull linear damping and strip-theory drag, VIV.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from uvms_sim_ros.model.kernel_data import combine_inertials, rigid_bodies
from uvms_sim_ros.model.model import end_effector_body
from uvms_sim_ros.model.params import UVMSParams
from uvms_sim_ros.model.rotations import euler_to_quat

__all__ = ['apply_inputs', 'make_standin', 'mujoco_version', 'standin_mjcf']

VISCOSITY = 1.0e-3  # Pa s, water at about 20 C


def mujoco_version() -> str | None:
    """Return the installed MuJoCo version, or None if ``mujoco`` is not importable."""
    try:
        import mujoco
    except ImportError:
        return None
    return str(mujoco.__version__)


def _inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    full = (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
            inertia[1, 2])
    return (f'<inertial pos="{_v(com)}" mass="{mass:.10g}" '
            f'fullinertia="{" ".join(f"{v:.10g}" for v in full)}"/>')


def _v(a: Any) -> str:
    return ' '.join(f'{float(v):.10g}' for v in a)


def standin_mjcf(p: UVMSParams) -> str:
    """MJCF text of the rigid stand-in (see the module docstring for every choice)."""
    o1 = np.array([p.s_u, p.s_v, p.s_w])
    hull_parts, link_parts = rigid_bodies(p)
    hull = combine_inertials(hull_parts)
    links = [combine_inertials(parts) for parts in link_parts]
    arm = [p.N * p.N * p.J_a[n] for n in range(2)]
    damp = [p.c_alpha[n] + p.N * p.N * p.c_beta[n] for n in range(2)]
    quat = euler_to_quat(*p.euler0)
    key = [*p.position0, *quat, *p.alpha0]
    half = p.l_v / 2
    fluid = 'fluidshape="ellipsoid"'
    return f"""<mujoco model="uvms_rigid_standin">
  <option timestep="{p.dt:.10g}" integrator="RK4" gravity="0 0 {-p.g:.10g}"
          density="{p.rho:.10g}" viscosity="{VISCOSITY:g}" wind="{_v(p.current)}">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="hull" gravcomp="1">
      <freejoint name="hull"/>
      {_inertial(*hull)}
      <geom name="hull" type="cylinder" fromto="{-half:.10g} 0 0 {half:.10g} 0 0"
            size="{p.d_v / 2:.10g}" {fluid}/>
      <body name="link1" pos="{_v(o1)}" gravcomp="1">
        <joint name="alpha1" type="hinge" axis="0 1 0" armature="{arm[0]:.10g}"
               damping="{damp[0]:.10g}"/>
        {_inertial(*links[0])}
        <geom name="link1" type="cylinder" fromto="0 0 0 {p.l_link[0]:.10g} 0 0"
              size="{p.d_link[0] / 2:.10g}" {fluid}/>
        <body name="link2" pos="{p.l_link[0]:.10g} 0 0" gravcomp="1">
          <joint name="alpha2" type="hinge" axis="0 1 0" armature="{arm[1]:.10g}"
                 damping="{damp[1]:.10g}"/>
          {_inertial(*links[1])}
          <geom name="link2" type="cylinder" fromto="0 0 0 {p.l_link[1]:.10g} 0 0"
                size="{p.d_link[1] / 2:.10g}" {fluid}/>
        </body>
      </body>
    </body>
  </worldbody>
  <keyframe>
    <key name="initial" qpos="{_v(key)}"/>
  </keyframe>
</mujoco>
"""


def apply_inputs(model: Any, data: Any, u: np.ndarray, gear: float = 1.0) -> None:
    """Hold the model's input vector on the stand-in.

    ``u[0:6]`` (body-frame wrench at O_v) is applied as a world-frame wrench at the hull CG
    (``xfrc_applied``; the same numbers, an approximation while the hull is level),
    ``u[6:8]`` (motor torques) as hinge torques ``gear * u`` (``qfrc_applied``; gear = N);
    ``u[8:11]``, the current, is the ``wind`` option (set from the parameters at build time).
    """
    import mujoco
    hull = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, 'hull')
    data.xfrc_applied[hull, :3] = u[0:3]
    data.xfrc_applied[hull, 3:] = u[3:6]
    for n, name in enumerate(('alpha1', 'alpha2')):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        data.qfrc_applied[model.jnt_dofadr[jid]] = gear * u[6 + n]
    if any(u[8:11]):
        model.opt.wind[:] = u[8:11]


def make_standin(p: UVMSParams, u: np.ndarray | None = None) -> tuple[Any, Any]:
    """Build (MjModel, MjData) of the stand-in at the keyframe ``initial`` with inputs ``u``.

    Raises ImportError if ``mujoco`` is not installed (``pip install .[bench]``).
    """
    import mujoco
    model = mujoco.MjModel.from_xml_string(standin_mjcf(p))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    if u is not None:
        apply_inputs(model, data, np.asarray(u, dtype=float), p.N)
    mujoco.mj_forward(model, data)
    if not all(math.isfinite(v) for v in data.qacc):
        raise RuntimeError('MuJoCo stand-in: non-finite acceleration at the initial state')
    # the stand-in's end effector must sit where the model puts it (same alpha convention)
    link2 = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, 'link2')
    hull = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, 'hull')
    tip = data.xpos[link2] + data.xmat[link2].reshape(3, 3) @ np.array([p.l_link[1], 0, 0])
    hull_r = data.xmat[hull].reshape(3, 3)
    expected = data.xpos[hull] + hull_r @ end_effector_body(p, np.array(p.alpha0))
    if not np.allclose(tip, expected, atol=1e-9):
        raise RuntimeError(f'MuJoCo stand-in: end effector at {tip} m, the model has '
                           f'{expected} m at alpha0 = {p.alpha0} rad')
    return model, data
