# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The real-time UVMS simulation node (console script ``uvms_sim``; README, ROS interface).

Threads: the rclpy executor (main thread) runs the command subscriptions, the services and the
parameter callbacks; the simulation thread runs the control loop. Once per control period
``P = n dt`` (``n = model.dt``-steps, ``P = 1 / node.publish_rate``) the loop

1. waits for the absolute wall-clock deadline of the tick (:class:`~uvms_sim_ros.ros.pacing.Pacer`,
   skipped at ``real_time_factor`` 0),
2. applies the pending input (:meth:`UVMSSimNode._apply_pending`, the ONE place where the
   effective input vector ``u`` changes: command messages, command timeout, demo, reset,
   ``model.current``; each change is recorded as an ``applied_input`` with its step index),
3. advances the model by ``n`` RK4 steps with ``u`` held (``UVMSModel.step_n``),
4. publishes ``joint_states``, ``odom``, ``end_effector/pose`` and ``/clock`` stamped with the
   simulation time ``t = k dt`` (k = physics step counter), and records them if asked to.

Command callbacks only validate and write into the pending input under a small lock. A tick
holds ``_sim_lock``; the services take it too, so pause, step and reset never cut a tick.
"""

from __future__ import annotations

import math
import os
import resource
import sys
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger
from uvms_sim_ros.errors import BagError, ConfigError, DivergenceError
from uvms_sim_ros.model import INPUT_NAMES, load_params, STATE_NAMES, UVMSModel
from uvms_sim_ros.ros.convert import (
    check_current,
    check_motor_torque,
    check_wrench,
    OutputMessages,
    REJECT_KINDS,
    Rejection,
)
from uvms_sim_ros.ros.declare import (
    check_live_parameter,
    declare_all,
    read_model_params,
    read_node_config,
)
from uvms_sim_ros.ros.demo import demo_command
from uvms_sim_ros.ros.node_params import control_steps, load_node_defaults
from uvms_sim_ros.ros.pacing import LATE_THRESHOLD, LatenessStats, Pacer

__all__ = ['COMMAND_TOPICS', 'UVMSSimNode', 'main']

U_WRENCH = slice(0, 6)
U_MOTOR = slice(6, 8)
U_CURRENT = slice(8, 11)

TOPIC_WRENCH = 'cmd/wrench'
TOPIC_MOTOR = 'cmd/motor_torque'
TOPIC_CURRENT = 'cmd/current'
COMMAND_TOPICS = (TOPIC_WRENCH, TOPIC_MOTOR, TOPIC_CURRENT)

#: wall-clock seconds between two warnings about the same (topic, problem)
WARN_THROTTLE = 2.0

assert len(INPUT_NAMES) == 11 and INPUT_NAMES[8] == 'current_x'


class UVMSSimNode(Node):
    """The simulator node; see the module docstring and README.md, section ROS interface.

    Construct, then :meth:`start` the simulation thread; :meth:`stop` (also called by
    :meth:`destroy_node`) ends it and finalizes the bag. Raises ConfigError for invalid
    parameters (the message names the parameter, the value and what is expected).
    """

    def __init__(self, node_name: str = 'uvms_sim', **kwargs: Any) -> None:
        """Declare the parameters, build the model and the ROS interface (not yet running)."""
        super().__init__(node_name, **kwargs)
        self._stopped = True  # nothing to stop until the set-up is complete
        self._thread: threading.Thread | None = None
        self.recorder: Any = None
        self.record_error = ''
        try:
            self._setup()
        except BaseException:
            self._close_recorder()
            super().destroy_node()
            raise
        self._stopped = False

    def _setup(self) -> None:
        declare_all(self, load_params(), load_node_defaults())
        self.params = read_model_params(self)
        self.cfg = cfg = read_node_config(self)
        self.dt = float(self.params.dt)
        self.n_steps = control_steps(self.dt, cfg.publish_rate)
        self.period = self.n_steps * self.dt
        self.model = UVMSModel(self.params)
        self.x0 = self.model.initial_state()
        self.x = self.x0.copy()
        self.step = 0  # physics step counter k: t = k dt
        # effective input (what the model uses) and pending input (what the callbacks write)
        self._param_current = np.array(self.params.current, dtype=float)
        self.u = np.zeros(len(INPUT_NAMES))
        self.u[U_CURRENT] = self._param_current
        self._pending = self.u.copy()
        self._sources: list[str] = ['initial']
        self._force_record = True
        self._last_cmd: dict[str, int | None] = {TOPIC_WRENCH: None, TOPIC_MOTOR: None}
        self._in_lock = threading.Lock()
        self._sim_lock = threading.RLock()
        self._rec_lock = threading.Lock()
        # live settings
        self._rtf = cfg.real_time_factor
        self._timeout = cfg.command_timeout
        self._limits = {k: getattr(cfg, k)
                        for k in ('max_force', 'max_torque', 'max_motor_torque', 'max_current')}
        self._demo = cfg.demo
        self._demo_active = bool(cfg.demo)
        # run state
        self.paused = False
        self.diverged: DivergenceError | None = None
        self.finished = threading.Event()
        self.failed: Exception | None = None
        self._prio_active = False  # simulation thread at SCHED_FIFO node.thread_priority
        self._prio_failed = False
        self._prio_demoted = False
        #: the loop's SCHED_FIFO also lifts every other thread of the process (set by main())
        self.process_wide_priority = False
        self._stop_evt = threading.Event()
        self._wake = threading.Event()
        # statistics
        self.rejected: dict[tuple[str, str], int] = {
            (t, k): 0 for t in COMMAND_TOPICS for k in REJECT_KINDS}
        self.accepted: dict[str, int] = dict.fromkeys(COMMAND_TOPICS, 0)
        self._warned: dict[tuple[str, str], tuple[float, int]] = {}
        self.lateness = LatenessStats()
        self.published_ticks = 0
        self._pacer = Pacer(self.period, self._rtf)
        self._status_wall = time.monotonic()
        self._status_sim = 0
        self._status_cpu = _cpu_seconds()
        self._status_rejected = 0
        self.last_status: dict[str, str] = {}
        # buffers for command parsing (executor thread only)
        self._buf6 = [0.0] * 6
        self._buf2 = [0.0] * 2
        self._buf3 = [0.0] * 3
        # ROS interface
        self._msgs = OutputMessages(cfg.world_frame, cfg.base_frame_id, self.params.N)
        qos = QoSProfile(depth=10)
        self._pub_js = self.create_publisher(JointState, 'joint_states', qos)
        self._pub_odom = self.create_publisher(Odometry, 'odom', qos)
        self._pub_ee = self.create_publisher(PoseStamped, 'end_effector/pose', qos)
        self._pub_clock = self.create_publisher(Clock, '/clock', qos)
        #: (publisher, bag topic) in the order of OutputMessages.serialize
        self._out_topics = ((self._pub_clock, '/clock'), (self._pub_js, 'joint_states'),
                            (self._pub_odom, 'odom'), (self._pub_ee, 'end_effector/pose'))
        self._pub_status = self.create_publisher(DiagnosticStatus, '~/status', qos)
        self.create_subscription(WrenchStamped, TOPIC_WRENCH, self._on_wrench, qos)
        self.create_subscription(Float64MultiArray, TOPIC_MOTOR, self._on_motor, qos)
        self.create_subscription(Vector3Stamped, TOPIC_CURRENT, self._on_current, qos)
        self.create_service(Trigger, '~/reset', self._srv_reset)
        self.create_service(SetBool, '~/pause', self._srv_pause)
        self.create_service(Trigger, '~/step', self._srv_step)
        #: called (from the simulation thread) when the run is over, e.g. to wake an executor
        self.on_finished: list[Any] = []
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        # recording (issue 5)
        if cfg.record_path:
            self._open_recorder()
        # compile / warm the kernels before the first deadline
        self.model.outputs(0.0, self.model.step_n(self.x0, self.u, 0.0, self.dt, 1), self.u)
        self.get_logger().info(
            f'UVMS simulation ready: dt = {self.dt * 1e3:g} ms, control period '
            f'{self.period * 1e3:g} ms ({self.n_steps} steps), real_time_factor {self._rtf:g}, '
            f'coupling {self.params.coupling}, joint {self.params.joint}'
            + (f', demo {self._demo!r}' if self._demo else '')
            + (f', recording to {cfg.record_path} ({cfg.record_storage})'
               if cfg.record_path else ''))

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Publish the initial state and start the simulation thread."""
        if self._thread is not None:
            return
        with self._sim_lock:
            if self._demo_active:
                self._demo_update()  # the demo's first command is part of the initial input
            self._apply_pending()
            self._publish()
        self._status_wall = time.monotonic()
        self._pacer.reanchor()
        self._thread = threading.Thread(target=self._run, name='uvms_sim_loop', daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the simulation thread and finalize the bag (idempotent)."""
        if self._stopped:
            return
        self._stopped = True
        self._stop_evt.set()
        self._wake.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=10.0)
        self._close_recorder()

    def destroy_node(self) -> None:
        """Stop the loop, then destroy the node."""
        self.stop()
        super().destroy_node()

    @property
    def sim_time(self) -> float:
        """Return the current simulation time t = k dt (s)."""
        return self.step * self.dt

    def _t_ns(self) -> int:
        return int(round(self.step * self.dt * 1e9))

    # ------------------------------------------------------------------ loop
    def _run(self) -> None:
        """Run paced ticks until stopped (the simulation thread; see the module docstring)."""
        pacer = self._pacer
        stop = self._stop_evt
        try:
            while not stop.is_set():
                if self.paused or self.diverged is not None or self.finished.is_set():
                    self._maybe_status()
                    self._wake.wait(0.05)
                    self._wake.clear()
                    pacer.reanchor()
                    continue
                if pacer.rtf != self._rtf:
                    pacer.set_rtf(self._rtf)
                    self._prio_demoted = False
                overruns = pacer.overruns
                self._set_priority(pacer.rtf > 0.0 and not self._prio_demoted)
                late = pacer.wait(stop.is_set)
                if pacer.overruns != overruns and self._prio_active:
                    self._prio_demoted = True  # cannot keep up: do not hog a core at RT prio
                    self._set_priority(False)
                    self.get_logger().warning(
                        f'the loop fell behind real_time_factor {pacer.rtf:g}: simulation '
                        'thread back to normal scheduling')
                if stop.is_set():
                    break
                with self._sim_lock:
                    if self.paused or self.diverged is not None:
                        continue
                    if late is not None:
                        self.lateness.add(late)
                    self._tick()
                self._maybe_status()
                if late is None:
                    # as fast as possible: let the executor thread in. os.sched_yield releases
                    # the GIL and yields the core for ~0.3 us; time.sleep(0) cost ~100 us here
                    # (a timed sleep, timer slack included), a third of every control period
                    os.sched_yield()
        except Exception as exc:  # noqa: BLE001 - a dead loop must not hang the process
            if rclpy.ok(context=self.context) and not stop.is_set():
                self.failed = exc
                self.get_logger().fatal(f'simulation loop failed: {type(exc).__name__}: {exc}')
                self._finish()
                raise
        finally:
            self._set_priority(False)

    def _finish(self) -> None:
        """Mark the run as over and wake the executor (main() then shuts down)."""
        self.finished.set()
        for callback in self.on_finished:
            try:
                callback()
            except Exception:  # noqa: BLE001 - context already shut down
                pass

    def _set_priority(self, on: bool) -> None:
        """Switch the calling (simulation) thread to SCHED_FIFO or back to normal scheduling."""
        if on == self._prio_active:
            return
        prio = self.cfg.thread_priority
        if on:
            if prio <= 0 or self._prio_failed:
                return
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
            except (OSError, AttributeError) as exc:
                self._prio_failed = True
                self.get_logger().warning(
                    f'could not give the simulation thread SCHED_FIFO priority {prio} ({exc}); '
                    'normal scheduling (tick lateness may suffer on a loaded machine). Allow it '
                    'with an rtprio limit (/etc/security/limits.conf) or set '
                    'node.thread_priority:=0 to silence this.')
                return
            self._prio_active = True
            # Every other thread of the process gets the priority just below: one preempted by
            # an unrelated process while it holds the GIL or a DDS lock that the loop needs
            # would otherwise block the loop (priority inversion), like `chrt -a` does.
            for tid in self._helper_tids():
                try:
                    os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(max(prio - 1, 1)))
                except OSError:
                    pass
        else:
            for tid in (0, *self._helper_tids()):
                try:
                    os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
                except OSError:  # pragma: no cover - going back is always permitted
                    pass
            self._prio_active = False

    def _helper_tids(self) -> list[int]:
        """Native ids of the other threads of this process (executor, bag writer, DDS).

        Only when the node owns its process (``process_wide_priority``, set by ``main()``);
        a node embedded in another program changes the priority of its loop thread only.
        """
        if not self.process_wide_priority:
            return []
        me = threading.get_native_id()
        try:
            return [int(t) for t in os.listdir('/proc/self/task') if int(t) != me]
        except OSError:  # not Linux
            return []

    def _tick(self) -> None:
        """One control period: input, n model steps, outputs. Caller holds ``_sim_lock``."""
        if self._demo_active:
            self._demo_update()
        self._apply_pending()
        try:
            x = self.model.step_n(self.x, self.u, self.step * self.dt, self.dt, self.n_steps)
        except DivergenceError as exc:
            self._on_divergence(exc)
            return
        self.x = x
        self.step += self.n_steps
        self._publish()
        duration = self.cfg.duration
        if duration > 0.0 and self.step * self.dt >= duration - 0.5 * self.dt:
            self.get_logger().info(f'node.duration = {duration:g} s of simulation time '
                                   'reached: stopping')
            self._finish()

    def _apply_pending(self) -> None:
        """Apply the pending input: the one place where the effective ``u`` changes.

        The caller holds ``_sim_lock``. Applies command timeouts, copies the pending input
        into ``u`` when it differs, and records an ``applied_input`` naming the step from which
        ``u`` holds and the cause.
        """
        timeout = self._timeout
        with self._in_lock:
            if timeout > 0.0:
                limit = timeout - 0.5 * self.dt
                for topic, sl in ((TOPIC_WRENCH, U_WRENCH), (TOPIC_MOTOR, U_MOTOR)):
                    k = self._last_cmd[topic]
                    if k is not None and (self.step - k) * self.dt >= limit:
                        self._last_cmd[topic] = None
                        if self._pending[sl].any():
                            self._pending[sl] = 0.0
                            self._sources.append('timeout')
            if not self._sources:
                return
            sources, self._sources = self._sources, []
            changed = not np.array_equal(self._pending, self.u)
            if changed:
                self.u[:] = self._pending
        if changed or self._force_record:
            self._force_record = False
            if self.recorder is not None:
                source = ','.join(dict.fromkeys(sources))
                with self._rec_lock:
                    try:
                        self.recorder.write_applied_input(self._t_ns(), self.step, self.dt,
                                                          self.u, source)
                    except BagError as exc:
                        self._recording_failed(exc)

    def _publish(self) -> None:
        """Serialize and publish the outputs at the current step (caller holds _sim_lock).

        Each message is serialized once, from fixed-layout CDR templates
        (``OutputMessages.serialize``: 1-2 us per message against ~5-15 us for rclpy's
        conversion), and the same bytes go to the publisher (a serialized publish) and to the
        bag. A topic nobody subscribes to costs a count (~1 us).
        """
        t_ns = self._t_ns()
        row = self.model.output_row(self.step * self.dt, self.x, self.u).tolist()
        data = self._msgs.serialize(row, self.u[6:8], t_ns)
        for (pub, _), cdr in zip(self._out_topics, data):
            if pub.get_subscription_count():
                pub.publish(cdr)
        self.published_ticks += 1
        rec = self.recorder
        if rec is not None:
            with self._rec_lock:
                try:
                    for (_, topic), cdr in zip(self._out_topics, data):
                        rec.write(topic, cdr, t_ns)
                except BagError as exc:
                    self._recording_failed(exc)

    def _demo_update(self) -> None:
        """Write the demo's commands at the current simulation time into the pending input."""
        cmd = demo_command(self._demo, self.step * self.dt)
        with self._in_lock:
            if cmd is None:
                self._demo_active = False
                self._pending[U_WRENCH] = 0.0
                self._pending[U_MOTOR] = 0.0
                self._pending[U_CURRENT] = self._param_current
                self._sources.append('demo')
                self.get_logger().info(f'demo {self._demo!r} finished at t = '
                                       f'{self.sim_time:.3f} s')
                return
            self._pending[U_WRENCH] = cmd.wrench
            self._pending[U_MOTOR] = cmd.motor
            self._pending[U_CURRENT] = (cmd.current if cmd.current is not None
                                        else self._param_current)
            self._sources.append('demo')

    def _on_divergence(self, exc: DivergenceError) -> None:
        self.diverged = exc
        state = ', '.join(f'{n}={v:.6g}' for n, v in zip(STATE_NAMES, self.x.tolist()))
        inputs = ', '.join(f'{n}={v:.6g}' for n, v in zip(INPUT_NAMES, self.u.tolist()))
        self.get_logger().error(
            f'model diverged: {exc} (state {exc.state_name!r} = {exc.value!r} at t = '
            f'{exc.time:.6f} s). Last good state at t = {self.sim_time:.6f} s: {state}; '
            f'input: {inputs}. Publishing stopped; call ~/reset to recover.')
        self._publish_status()

    # ------------------------------------------------------------------ commands
    def _record_command(self, topic: str, msg: Any) -> None:
        rec = self.recorder
        if rec is not None:
            with self._rec_lock:
                try:
                    rec.write(topic, msg, self._t_ns())
                except BagError as exc:
                    self._recording_failed(exc)

    def _reject(self, topic: str, rej: Rejection) -> None:
        key = (topic, rej.kind)
        self.rejected[key] += 1
        now = time.monotonic()
        last, suppressed = self._warned.get(key, (-math.inf, 0))
        if now - last >= WARN_THROTTLE:
            extra = f' ({suppressed} more suppressed)' if suppressed else ''
            self.get_logger().warning(f'rejected {rej.text}; not applied{extra}')
            self._warned[key] = (now, 0)
        else:
            self._warned[key] = (last, suppressed + 1)

    def _accept(self, topic: str, sl: slice, values: list[float]) -> None:
        with self._in_lock:
            self._pending[sl] = values
            self._sources.append(topic)
            if topic in self._last_cmd:
                self._last_cmd[topic] = self.step
        self.accepted[topic] += 1

    def _on_wrench(self, msg: WrenchStamped) -> None:
        self._record_command(TOPIC_WRENCH, msg)
        lim = self._limits
        rej = check_wrench(msg, self.cfg.base_frame_id, lim['max_force'], lim['max_torque'],
                           self._buf6, TOPIC_WRENCH)
        if rej is not None:
            self._reject(TOPIC_WRENCH, rej)
        else:
            self._accept(TOPIC_WRENCH, U_WRENCH, self._buf6)

    def _on_motor(self, msg: Float64MultiArray) -> None:
        self._record_command(TOPIC_MOTOR, msg)
        rej = check_motor_torque(msg, self._limits['max_motor_torque'], self._buf2, TOPIC_MOTOR)
        if rej is not None:
            self._reject(TOPIC_MOTOR, rej)
        else:
            self._accept(TOPIC_MOTOR, U_MOTOR, self._buf2)

    def _on_current(self, msg: Vector3Stamped) -> None:
        self._record_command(TOPIC_CURRENT, msg)
        rej = check_current(msg, self.cfg.world_frame, self._limits['max_current'],
                            self._buf3, TOPIC_CURRENT)
        if rej is not None:
            self._reject(TOPIC_CURRENT, rej)
        else:
            self._accept(TOPIC_CURRENT, U_CURRENT, self._buf3)

    # ------------------------------------------------------------------ services
    def _srv_reset(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        with self._sim_lock:
            self.x = self.x0.copy()
            with self._in_lock:
                self._pending[:] = 0.0
                self._pending[U_CURRENT] = self._param_current
                self._last_cmd = dict.fromkeys(self._last_cmd)
                self._sources.append('reset')
                self._force_record = True
            self._demo_active = False  # a reset also ends the demo
            was_diverged = self.diverged is not None
            self.diverged = None
            self._apply_pending()
            self._publish()
        self._wake.set()
        response.success = True
        response.message = (f'reset to the initial state at t = {self.sim_time:.6f} s '
                            '(simulation time continues)'
                            + ('; divergence cleared' if was_diverged else ''))
        self.get_logger().info(response.message)
        return response

    def _srv_pause(self, request: SetBool.Request, response: SetBool.Response) -> Any:
        with self._sim_lock:
            self.paused = bool(request.data)
        self._wake.set()
        response.success = True
        response.message = ('paused' if self.paused else 'running') + \
            f' at t = {self.sim_time:.6f} s'
        return response

    def _srv_step(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        with self._sim_lock:
            if not self.paused:
                response.success = False
                response.message = 'not paused: call ~/pause with data: true first'
            elif self.diverged is not None:
                response.success = False
                response.message = f'model diverged ({self.diverged}); call ~/reset'
            else:
                self._tick()
                response.success = self.diverged is None
                response.message = f'stepped one control period to t = {self.sim_time:.6f} s'
        return response

    # ------------------------------------------------------------------ parameters
    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        for p in params:
            reason = check_live_parameter(p.name, p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _after_set_parameters(self, params: list[Any]) -> None:
        for p in params:
            name = p.name
            if name == 'node.real_time_factor':
                self._rtf = float(p.value)
                self._wake.set()
            elif name == 'node.command_timeout':
                self._timeout = float(p.value)
            elif name.startswith('node.max_'):
                self._limits[name[len('node.'):]] = float(p.value)
            elif name == 'model.current':
                value = np.array([float(v) for v in p.value])
                with self._in_lock:
                    self._param_current = value
                    self._pending[U_CURRENT] = value
                    self._sources.append('param:model.current')

    # ------------------------------------------------------------------ recording
    def _open_recorder(self) -> None:
        from uvms_sim_ros.bag.runinfo import RunInfo
        from uvms_sim_ros.bag.writer import BagRecorder

        cfg = self.cfg
        try:
            self.recorder = BagRecorder(cfg.record_path, cfg.record_storage,
                                        namespace=self.get_namespace())
        except (BagError, ValueError) as exc:
            raise ConfigError(f"parameter 'node.record_path' = {cfg.record_path!r}: {exc}") \
                from exc
        info = RunInfo(params=self.params.to_dict(), initial_state=tuple(self.x0.tolist()),
                       dt=self.dt, steps_per_control=self.n_steps, t0=0.0,
                       namespace=self.get_namespace(), source='node',
                       extra={'node': self.cfg.to_dict(), 'node_name': self.get_name()})
        self.recorder.write_run_info(info)

    def _recording_failed(self, exc: BagError) -> None:
        """Stop recording after a writer failure (disk full, ...); the simulation goes on.

        The caller holds ``_rec_lock``. What was flushed before stays readable; the recorder is
        closed (finalized if the writer still can) and the reason is kept in ``~/status``.
        """
        rec, self.recorder = self.recorder, None
        if rec is None:
            return
        self.record_error = str(exc)
        self.get_logger().error(f'recording stopped: {exc}; the simulation continues without it')
        try:
            rec.close()
        except BagError as close_exc:
            self.get_logger().error(f'bag not finalized cleanly: {close_exc}')

    def _close_recorder(self) -> None:
        rec, self.recorder = self.recorder, None
        if rec is None:
            return
        with self._rec_lock:
            try:
                rec.close()
                self._log('info', f'bag finalized: {rec.path} ({rec.messages_written} '
                                  'messages)')
            except BagError as exc:
                self._log('error', f'bag not finalized cleanly: {exc}')

    def _log(self, level: str, text: str) -> None:
        """Log through rclpy, or to stderr once the context is shut down (no rosout)."""
        if rclpy.ok(context=self.context):
            getattr(self.get_logger(), level)(text)
        else:
            print(f'[{level.upper()}] [{self.get_name()}]: {text}', file=sys.stderr)

    # ------------------------------------------------------------------ status
    def _maybe_status(self) -> None:
        if time.monotonic() - self._status_wall >= 1.0 / self.cfg.status_rate:
            self._publish_status()

    def _publish_status(self) -> None:
        now = time.monotonic()
        cpu = _cpu_seconds()
        wall = max(now - self._status_wall, 1e-9)
        rtf = (self.step - self._status_sim) * self.dt / wall
        cpu_share = (cpu - self._status_cpu) / wall
        lat = self.lateness
        rejected_total = sum(self.rejected.values())
        if self.diverged is not None:
            level, message = DiagnosticStatus.ERROR, f'diverged: {self.diverged}; call ~/reset'
        elif self.finished.is_set():
            level, message = DiagnosticStatus.OK, 'finished (node.duration reached)'
        elif self.paused:
            level, message = DiagnosticStatus.OK, 'paused'
        elif rejected_total > self._status_rejected or lat.window_max > LATE_THRESHOLD:
            level, message = DiagnosticStatus.WARN, 'running; late ticks or rejected commands'
        else:
            level, message = DiagnosticStatus.OK, 'running'
        values = {
            'sim_time': f'{self.sim_time:.6f}',
            'physics_steps': str(self.step),
            'dt': f'{self.dt:g}',
            'control_period': f'{self.period:g}',
            'real_time_factor_target': f'{self._rtf:g}',
            'real_time_factor': f'{rtf:.4f}',
            'cpu_share': f'{cpu_share:.4f}',
            'ticks': str(self.published_ticks),
            'lateness_p50_ms': f'{lat.window_percentile(50) * 1e3:.3f}',
            'lateness_p99_ms': f'{lat.window_percentile(99) * 1e3:.3f}',
            'lateness_max_ms': f'{lat.window_max * 1e3:.3f}',
            'lateness_p50_ms_total': f'{lat.percentile(50) * 1e3:.3f}',
            'lateness_p99_ms_total': f'{lat.percentile(99) * 1e3:.3f}',
            'lateness_max_ms_total': f'{lat.max * 1e3:.3f}',
            'paced_ticks_total': str(lat.count),
            'lateness_histogram_10us_total': lat.histogram_text(),
            'late_ticks_total': str(lat.late),
            'overruns_total': str(self._pacer.overruns),
            'thread_priority': str(self.cfg.thread_priority if self._prio_active else 0),
            'paused': str(self.paused).lower(),
            'diverged': str(self.diverged is not None).lower(),
            'rejected_total': str(rejected_total),
        }
        for (topic, kind), count in self.rejected.items():
            values[f'rejected.{topic}.{kind}'] = str(count)
        for topic, count in self.accepted.items():
            values[f'accepted.{topic}'] = str(count)
        for name, v in zip(INPUT_NAMES, self.u.tolist()):
            values[f'u.{name}'] = f'{v:.6g}'
        if self.recorder is not None:
            values['record_messages'] = str(self.recorder.messages_written)
            values['record_dropped'] = str(self.recorder.dropped)
        if self.record_error:
            values['record_error'] = self.record_error
        msg = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(),
                               message=message, hardware_id='uvms_sim',
                               values=[KeyValue(key=k, value=v) for k, v in values.items()])
        self.last_status = values
        try:
            self._pub_status.publish(msg)
        except Exception:  # noqa: BLE001 - context already shut down
            if rclpy.ok(context=self.context):
                raise
        self._status_wall = now
        self._status_sim = self.step
        self._status_cpu = cpu
        self._status_rejected = rejected_total
        lat.new_window()


def _cpu_seconds() -> float:
    """User + system CPU time of this process (s)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _make_executor() -> Any:
    """Return rclpy's EventsExecutor (C++, far less overhead per callback) when it exists.

    ``UVMS_SIM_EXECUTOR=single`` forces the SingleThreadedExecutor.
    """
    if os.environ.get('UVMS_SIM_EXECUTOR', 'events') != 'single':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor()
        except ImportError:
            pass
    return SingleThreadedExecutor()


def main(args: list[str] | None = None) -> int:
    """Console script ``uvms_sim``: run the node until Ctrl-C, SIGTERM or ``node.duration``."""
    # A thread that wants the GIL waits up to the switch interval (5 ms by default) for a
    # busy holder (the bag writer, a burst of callbacks) to let go: keep that short.
    sys.setswitchinterval(float(os.environ.get('UVMS_SIM_SWITCH_INTERVAL', '0.0005')))
    rclpy.init(args=args)
    try:
        node = UVMSSimNode()
    except ConfigError as exc:
        print(f'uvms_sim: invalid configuration: {exc}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        rclpy.try_shutdown()
        return 0
    executor = _make_executor()
    executor.add_node(node)
    node.process_wide_priority = True
    if isinstance(executor, SingleThreadedExecutor):
        # no timeout below: the executor thread wakes only for work (commands, services,
        # parameters, this guard), so it rarely competes with the loop for the GIL
        guard = node.create_guard_condition(lambda: None)
        node.on_finished.append(guard.trigger)
        timeout = None
    else:
        timeout = 0.5  # the EventsExecutor (C++) has no guard conditions; a cheap wake-up
    try:
        node.start()
        while rclpy.ok() and not node.finished.is_set():
            executor.spin_once(timeout_sec=timeout)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # noqa: BLE001 - RCLError when a signal shut the context down mid-call
        if rclpy.ok():
            raise
    finally:
        node.stop()
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 1 if node.failed is not None else 0


if __name__ == '__main__':
    sys.exit(main())
