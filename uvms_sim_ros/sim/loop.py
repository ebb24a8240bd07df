# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The paced simulation loop of the node, without ROS.

:class:`SimulationLoop` owns the model state and runs the control loop in its own thread.
Once per control period ``P = n dt`` (``n`` physics steps, ``P = 1 / node.publish_rate``) a
tick

1. waits for the absolute wall-clock deadline (:class:`~uvms_sim_ros.sim.pacing.Pacer`;
   no wait at ``real_time_factor`` 0),
2. applies the pending input (:meth:`CommandIntake.apply`: the one place where the effective
   input ``u`` changes; a changed current ramps, :mod:`uvms_sim_ros.sim.current_ramp`; each
   change is recorded as an ``applied_input`` with its step index),
3. advances the model by ``n`` RK4 steps with ``u`` held (``UVMSModel.step_n``); a stream
   that samples (``sample_steps(k0, n)``, ``sample(k, x, u)``, as the sensors of
   :mod:`uvms_sim_ros.sim.sensors`) has the period split at its sample steps and is handed
   the state at each,
4. serializes the outputs at ``t = k dt`` once (:class:`~uvms_sim_ros.wire.outputs.
   OutputEncoder`), adds the messages of every extra :class:`OutputStream` registered in
   :attr:`SimulationLoop.streams`, and hands the same ``(topic, bytes)`` pairs to the publisher
   callback and to the recording.

Steps 3 and 4 (the sensors' samples included) run as one compiled call,
:class:`~uvms_sim_ros.sim.period.PeriodRunner`, whenever the samplers allow it (none, or the
sensors without an AHRS orientation) and :attr:`SimulationLoop.one_call` is true; the
step-by-step path above gives the same states and bytes and serves the rest.

The services of the node map onto :meth:`reset`, :meth:`set_paused` and :meth:`step_once`; a
tick holds ``sim_lock`` and so do they, so pause, step and reset never cut a tick. Nothing
here imports rclpy: the ROS adapter (:mod:`uvms_sim_ros.ros.node`) passes a ``publish``
callback and a ``log`` function, and tests drive the loop directly.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
import os
import threading
from typing import Any, Protocol

import numpy as np
from uvms_sim_ros.errors import DivergenceError
from uvms_sim_ros.model import INPUT_NAMES, STATE_NAMES, UVMSModel
from uvms_sim_ros.model.drive import ramped
from uvms_sim_ros.model.layout import U_CURRENT, U_CURRENT_RATE, U_MOTOR
from uvms_sim_ros.sim.affinity import choose_cpu, Pinning, realtime_pins, thread_cpu
from uvms_sim_ros.sim.commands import CommandIntake
from uvms_sim_ros.sim.config import control_steps, NodeConfig
from uvms_sim_ros.sim.current_ramp import CurrentRamp
from uvms_sim_ros.sim.demo import demo_command
from uvms_sim_ros.sim.pacing import LatenessStats, Pacer
from uvms_sim_ros.sim.period import PeriodRunner
from uvms_sim_ros.sim.recording import NodeRecording
from uvms_sim_ros.sim.sensors import SensorStream
from uvms_sim_ros.sim.status import StatusReport, StatusTracker
from uvms_sim_ros.wire import topics as tp
from uvms_sim_ros.wire.outputs import OutputEncoder

__all__ = ['OUTPUT_ORDER', 'OutputStream', 'SimulationLoop']

#: topics of the bytes :meth:`OutputEncoder.serialize` returns, in that order
OUTPUT_ORDER = (tp.CLOCK.name, tp.JOINT_STATES.name, tp.ODOM.name, tp.EE_POSE.name)

Log = Callable[[str, str], None]
#: the messages of one tick: (relative or absolute topic, CDR bytes)
Messages = Sequence[tuple[str, bytes]]
Publish = Callable[[Messages], None]


class OutputStream(Protocol):
    """An extra output of the loop besides the four of :data:`OUTPUT_ORDER`.

    ``topics`` lists ``(topic, msgtype)`` of everything the stream may emit (the ROS layer
    creates a publisher for each, the recorder learns the types); :meth:`messages` returns the
    messages due at the tick that ends at physics step ``loop.step`` (output ``row`` of
    ``loop.x``, simulation time ``t_ns``), possibly none. ``row`` (OUTPUT_COLUMNS order: a
    list, or on the compiled path the runner's array) is valid during the call only: a stream
    that keeps a value copies it.
    """

    topics: tuple[tuple[str, str], ...]

    def messages(self, loop: SimulationLoop, row: Sequence[float],
                 t_ns: int) -> Iterable[tuple[str, bytes]]:
        """Return the ``(topic, CDR bytes)`` due now."""
        ...


class SimulationLoop:
    """The model, its input, and the paced loop (module docstring).

    Args:
        model: the model to integrate (its ``params.dt`` is the physics step).
        cfg: the node settings (rate, real-time factor, frames, limits, demo, duration...).
        log: ``log(level, text)``, level in 'debug', 'info', 'warning', 'error', 'fatal'.
        publish: called every tick with the ``(topic, CDR bytes)`` pairs: the four of
            :data:`OUTPUT_ORDER`, then those of :attr:`streams`.
        recording: where to record, or None.
        on_status: called with each :class:`StatusReport` (at ``node.status_rate``).

    """

    def __init__(self, model: UVMSModel, cfg: NodeConfig, log: Log,
                 publish: Publish = lambda data: None, recording: NodeRecording | None = None,
                 on_status: Callable[[StatusReport], None] = lambda report: None) -> None:
        """Set up the state at x(0), the intake and the pacer (the thread is not started)."""
        self.model = model
        #: the model's stepping for this loop's ticks (all under ``sim_lock``: one thread)
        self.stepper = model.stepper()
        self.cfg = cfg
        self.log = log
        self.publish = publish
        self.recording = recording
        self.on_status = on_status
        self.dt = float(model.params.dt)
        self.n_steps = control_steps(self.dt, cfg.publish_rate)
        self.period = self.n_steps * self.dt
        self.x0 = model.initial_state()
        self.x = self.x0.copy()
        self.step = 0  # physics step counter k: t = k dt
        self.u = np.zeros(len(INPUT_NAMES))
        #: whether ``u`` has a current rate (then each piece of a period ramps its current)
        self.u_rate = False
        #: the commanded input (its current is the ramp's target); ``u`` is what is stepped
        self.u_cmd = np.zeros(len(INPUT_NAMES))
        self.ramp = CurrentRamp(cfg.current_ramp_time, self.period, model.params.current)
        self.mean = np.array(model.params.current, dtype=float)
        self.intake = CommandIntake(cfg.base_frame_id, cfg.world_frame,
                                    {k: getattr(cfg, k) for k in
                                     ('max_force', 'max_torque', 'max_motor_torque',
                                      'max_current')},
                                    model.params.current, log)
        self.encoder = OutputEncoder(cfg.world_frame, cfg.base_frame_id, model.params.N)
        # live settings
        self.rtf = cfg.real_time_factor
        self.timeout = cfg.command_timeout
        self.demo = cfg.demo
        self.demo_active = bool(cfg.demo)
        # run state
        self.paused = cfg.start_paused
        self.diverged: DivergenceError | None = None
        self.finished = threading.Event()
        self.failed: Exception | None = None
        self.sim_lock = threading.RLock()
        self.pacer = Pacer(self.period, self.rtf)
        self.lateness = LatenessStats()
        self.status = StatusTracker()
        self.published_ticks = 0
        #: extra outputs, asked for their messages every tick after the four main ones
        self.streams: list[OutputStream] = []
        #: topics someone subscribes to, kept by the publisher (None: all; see :meth:`wants`)
        self.subscribed: set[str] | None = None
        #: whether a tick may run as one compiled call (:mod:`uvms_sim_ros.sim.period`);
        #: False: step by step, the same states and bytes at a higher cost
        self.one_call = True
        self._runner: PeriodRunner | None = None
        self._runner_key: tuple[Any, ...] | None = None
        self._samplers: list[Any] = []
        #: called (from the loop thread) when the run is over, e.g. to wake an executor
        self.on_finished: list[Callable[[], None]] = []
        #: the loop's SCHED_FIFO also lifts every other thread of the process (set by main())
        self.process_wide_priority = False
        self._prio_active = False
        self._prio_failed = False
        self._prio_demoted = False
        #: the process's threads on the loop's CPU while it runs SCHED_FIFO (node.pin_cpu)
        self.pinning = Pinning()
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        # compile / warm the kernels before the first deadline
        model.output_row(0.0, model.step_n(self.x0, self.u, 0.0, self.dt, 1), self.u)

    # ------------------------------------------------------------------ life cycle
    @property
    def sim_time(self) -> float:
        """Return the current simulation time t = k dt (s)."""
        return self.step * self.dt

    def t_ns(self) -> int:
        """Return the current simulation time in integer ns."""
        return int(round(self.step * self.dt * 1e9))

    def wants(self, topic: str) -> bool:
        """Tell whether a message on ``topic`` goes anywhere: recorded, or subscribed to.

        :attr:`subscribed` is the publisher's set of topics someone subscribes to (None, the
        default: every topic). A stream may skip serializing a message nobody wants.
        """
        subscribed = self.subscribed
        return subscribed is None or topic in subscribed or self.recording is not None

    @property
    def priority_in_use(self) -> int:
        """Return the SCHED_FIFO priority the loop runs at now (0: normal scheduling)."""
        return self.cfg.thread_priority if self._prio_active else 0

    def start(self) -> None:
        """Publish the initial state and start the loop thread."""
        if self._thread is not None:
            return
        if self.recording is not None:
            self.recording.register_types(t for s in self.streams for t in s.topics)
        with self.sim_lock:
            self._period_runner()
            if self.demo_active:
                self._demo_update()  # the demo's first command is part of the initial input
            self._apply_pending()
            self._publish()
        self.status.restart(self.step)
        self.pacer.reanchor()
        self._thread = threading.Thread(target=self._run, name='uvms_sim_loop', daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop the loop thread (idempotent); the caller closes the recording."""
        self._stop.set()
        self._wake.set()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=timeout)

    def wake(self) -> None:
        """Wake a paused or waiting loop (after a service call or a parameter change)."""
        self._wake.set()

    # ------------------------------------------------------------------ the loop
    def _run(self) -> None:
        """Run paced ticks until stopped (the loop thread; module docstring)."""
        pacer = self.pacer
        stop = self._stop
        try:
            while not stop.is_set():
                if self.paused or self.diverged is not None or self.finished.is_set():
                    self.maybe_status()
                    self._wake.wait(0.05)
                    self._wake.clear()
                    pacer.reanchor()
                    continue
                if pacer.rtf != self.rtf:
                    pacer.set_rtf(self.rtf)
                    self._prio_demoted = False
                overruns = pacer.overruns
                self._set_priority(pacer.rtf > 0.0 and not self._prio_demoted)
                late = pacer.wait(stop.is_set)
                if pacer.overruns != overruns and self._prio_active:
                    self._prio_demoted = True  # cannot keep up: do not hog a core at RT prio
                    self._set_priority(False)
                    self.log('warning', f'the loop fell behind real_time_factor {pacer.rtf:g}: '
                                        'simulation thread back to normal scheduling')
                if stop.is_set():
                    break
                with self.sim_lock:
                    if self.paused or self.diverged is not None:
                        continue
                    if late is not None:
                        self.lateness.add(late)
                    self.tick()
                self.maybe_status()
                if late is None:
                    # as fast as possible: let the executor thread in. os.sched_yield releases
                    # the GIL and yields the core for ~0.3 us; time.sleep(0) cost ~100 us here
                    # (a timed sleep, timer slack included), a third of every control period
                    os.sched_yield()
        except Exception as exc:  # noqa: BLE001 - a dead loop must not hang the process
            if not stop.is_set():
                self.failed = exc
                self.log('fatal', f'simulation loop failed: {type(exc).__name__}: {exc}')
                self._finish()
                raise
        finally:
            self._set_priority(False)

    def tick(self) -> None:
        """One control period: input, n model steps, outputs. The caller holds ``sim_lock``."""
        if self.demo_active:
            self._demo_update()
        self._apply_pending()
        runner = self._period_runner()
        samplers = self._samplers
        if runner is not None:
            try:
                x, data, row = runner.run(self.x, self.u, self.u_rate, self.step)
            except DivergenceError as exc:
                self._on_divergence(exc)
                return
            self.ramp.advance()
            self._advanced(x, row, data)
            return
        try:
            if samplers:
                x, states = self._advance_sampled(samplers)
            else:
                x = self.stepper.step_n(self.x, self.u, self.step * self.dt, self.dt,
                                        self.n_steps)
        except DivergenceError as exc:
            self._on_divergence(exc)
            return
        self.ramp.advance()
        if samplers:
            for k, xk in states:  # the input of the step ending at k, current ramped to k
                uk = ramped(self.u, k - self.step, self.dt) if self.u_rate else self.u
                for sampler in samplers:
                    sampler.sample(k, xk, uk)
        self._advanced(x)

    def _advanced(self, x: np.ndarray, row: Sequence[float] | None = None,
                  data: Sequence[bytes] | None = None) -> None:
        """Take the state at the end of the period; publish; stop at ``node.duration``."""
        self.x = x
        self.step += self.n_steps
        self.intake.step = self.step
        self._publish(row, data)
        duration = self.cfg.duration
        if duration > 0.0 and self.step * self.dt >= duration - 0.5 * self.dt:
            self.log('info', f'node.duration = {duration:g} s of simulation time reached: '
                             'stopping')
            self._finish()

    def _period_runner(self) -> PeriodRunner | None:
        """Return the compiled period of the streams, or None for the step-by-step path.

        Also keeps :attr:`_samplers`, the streams that sample. The compiled period serves no
        sampler or one :class:`SensorStream` whose samples it can take
        (:attr:`SensorStream.one_call`), while :attr:`one_call` is true. It is built (and
        compiled) by :meth:`start`, or at the first tick after the streams changed.
        """
        key = (self.one_call, *self.streams)
        if key != self._runner_key:
            self._runner_key = key
            self._samplers = samplers = [s for s in self.streams if hasattr(s, 'sample_steps')]
            self._runner = None
            sensors = samplers[0] if samplers else None
            if self.one_call and len(samplers) <= 1 and (
                    sensors is None or (isinstance(sensors, SensorStream) and sensors.one_call)):
                self._runner = PeriodRunner(self.model, self.encoder, self.n_steps, sensors)
                self._runner.warm()
        return self._runner

    def _advance_sampled(self, samplers: list[Any]) -> tuple[np.ndarray, list[Any]]:
        """Advance one period in segments ending at the samplers' steps (docs/MODEL.md §11).

        Returns the new state and the ``(step, state)`` pairs to sample once the whole period
        has succeeded (a divergence leaves no half-sampled period behind).
        """
        k0, n, dt, u = self.step, self.n_steps, self.dt, self.u
        if len(samplers) == 1:
            steps = samplers[0].sample_steps(k0, n)  # increasing, without repeats
        else:
            steps = sorted({k for s in samplers for k in s.sample_steps(k0, n)})
        step_n, rate = self.stepper.step_n, self.u_rate
        x, k, states = self.x, k0, []
        for ks in steps:
            x = step_n(x, ramped(u, k - k0, dt) if rate else u, k * dt, dt, ks - k)
            k = ks
            states.append((k, x))
        if k < k0 + n:
            x = step_n(x, ramped(u, k - k0, dt) if rate else u, k * dt, dt, k0 + n - k)
        return x, states

    def _apply_pending(self) -> None:
        """Apply the pending input (caller holds ``sim_lock``) and record a change."""
        source = self.intake.apply(self.u_cmd, self.step, self.dt, self.timeout)
        if source is None and self.ramp.idle and self.model.current.constant:
            return  # nothing changed: u is last period's row (most periods; keeps ticks cheap)
        u = self.u_cmd.copy()
        self.ramp.fill(u)  # a changed current ramps (sim/current_ramp.py)
        if not self.model.current.constant:  # plus the model's own current (§3.5)
            d = self.model.current.deviation(self.step, self.n_steps, self.dt, self.mean)
            u[U_CURRENT] += d[:3]
            u[U_CURRENT_RATE] += d[3:]
        if source is None and not np.array_equal(u, self.u):
            source = 'current_ramp'
        self.u = u
        self.u_rate = bool(u[U_CURRENT_RATE].any())
        if source is not None and self.recording is not None:
            self.recording.applied_input(self.t_ns(), self.step, self.dt, self.u, source)

    def _publish(self, row: Sequence[float] | None = None,
                 data: Sequence[bytes] | None = None) -> None:
        """Serialize the outputs at the current step once; publish and record the bytes.

        Each message is serialized from fixed-layout CDR templates (1-2 us per message
        against ~5-15 us for rclpy's conversion), unless the period's compiled call already
        wrote them (``row`` and ``data`` given: the runner's output row, an array it reuses,
        and the four messages of :data:`OUTPUT_ORDER`).
        """
        t_ns = self.t_ns()
        if data is None or row is None:
            row = self.stepper.output_row(self.step * self.dt, self.x, self.u).tolist()
            data = self.encoder.serialize(row, self.u[U_MOTOR], t_ns)
        items = list(zip(OUTPUT_ORDER, data))
        for stream in self.streams:
            items.extend(stream.messages(self, row, t_ns))
        self.publish(items)
        self.published_ticks += 1
        if self.recording is not None:
            self.recording.write_many(items, t_ns)

    def _demo_update(self) -> None:
        """Write the demo's commands at the current simulation time into the pending input."""
        cmd = demo_command(self.demo, self.sim_time)
        self.intake.set_demo(cmd)
        if cmd is None:
            self.demo_active = False
            self.log('info', f'demo {self.demo!r} finished at t = {self.sim_time:.3f} s')

    def _on_divergence(self, exc: DivergenceError) -> None:
        self.diverged = exc
        state = ', '.join(f'{n}={v:.6g}' for n, v in zip(STATE_NAMES, self.x.tolist()))
        inputs = ', '.join(f'{n}={v:.6g}' for n, v in zip(INPUT_NAMES, self.u.tolist()))
        self.log('error', f'model diverged: {exc} (state {exc.state_name!r} = {exc.value!r} at '
                          f't = {exc.time:.6f} s). Last good state at t = {self.sim_time:.6f} s: '
                          f'{state}; input: {inputs}. Publishing stopped; call ~/reset to '
                          'recover.')
        self.publish_status()

    def _finish(self) -> None:
        """Mark the run as over and run the :attr:`on_finished` callbacks."""
        self.finished.set()
        for callback in self.on_finished:
            try:
                callback()
            except Exception:  # noqa: BLE001 - e.g. the ROS context is already shut down
                pass

    # ------------------------------------------------------------------ services
    def reset(self) -> str:
        """Back to x(0) and the initial input; simulation time continues. Returns a sentence."""
        with self.sim_lock:
            self.x = self.x0.copy()
            self.intake.reset()
            self.ramp.reset(self.intake.param_current)
            self.demo_active = False  # a reset also ends the demo
            was_diverged = self.diverged is not None
            self.diverged = None
            self._apply_pending()
            self._publish()
        self._wake.set()
        return (f'reset to the initial state at t = {self.sim_time:.6f} s (simulation time '
                'continues)' + ('; divergence cleared' if was_diverged else ''))

    def set_paused(self, paused: bool) -> str:
        """Pause or resume the loop; returns a sentence."""
        with self.sim_lock:
            self.paused = bool(paused)
        self._wake.set()
        return ('paused' if self.paused else 'running') + f' at t = {self.sim_time:.6f} s'

    def step_once(self) -> tuple[bool, str]:
        """One control period while paused: (success, sentence)."""
        with self.sim_lock:
            if not self.paused:
                return False, 'not paused: call ~/pause with data: true first'
            if self.diverged is not None:
                return False, f'model diverged ({self.diverged}); call ~/reset'
            self.tick()
            return (self.diverged is None,
                    f'stepped one control period to t = {self.sim_time:.6f} s')

    # ------------------------------------------------------------------ status
    def maybe_status(self) -> None:
        """Publish a status report when one is due (``node.status_rate``, wall clock)."""
        if self.status.due(self.cfg.status_rate):
            self.publish_status()

    def publish_status(self) -> None:
        """Build a status report now and hand it to :attr:`on_status`."""
        self.on_status(self.status.report(self))

    # ------------------------------------------------------------------ scheduling
    def _set_priority(self, on: bool) -> None:
        """Switch the calling (loop) thread to SCHED_FIFO or back to normal scheduling."""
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
                self.log('warning', f'could not give the simulation thread SCHED_FIFO priority '
                                    f'{prio} ({exc}); normal scheduling (tick lateness may '
                                    'suffer on a loaded machine). Allow it with an rtprio limit '
                                    '(/etc/security/limits.conf) or set node.thread_priority:=0 '
                                    'to silence this.')
                return
            self._prio_active = True
            # Every other thread of the process gets the priority just below: one preempted by
            # an unrelated process while it holds the GIL or a DDS lock that the loop needs
            # would otherwise block the loop (priority inversion), like `chrt -a` does.
            helpers = self._helper_tids()
            for tid in helpers:
                try:
                    os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(max(prio - 1, 1)))
                except OSError:
                    pass
            if self.cfg.pin_cpu and helpers and hasattr(os, 'sched_getaffinity'):
                # Fast DDS's threads then run after a tick, not on a core woken for them; of
                # the CPUs the process may use, the one fewest real-time processes are pinned to
                me = threading.get_native_id()
                cpu = choose_cpu(os.sched_getaffinity(0), thread_cpu(me), realtime_pins())
                self.pinning.pin([me, *helpers], cpu)
        else:
            helpers = self._helper_tids()
            for tid in (0, *helpers):
                try:
                    os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
                except OSError:  # pragma: no cover - going back is always permitted
                    pass
            self.pinning.restore([threading.get_native_id(), *helpers])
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
