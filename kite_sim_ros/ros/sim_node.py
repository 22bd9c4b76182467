"""kite_sim: the simulation node (docs/design.md §2). It reads parameters, turns command messages
into Simulator inputs, steps the model on a 50 Hz wall-clock schedule (realtime), as fast as it
can (fast) or once per answer of the controllers (lockstep), publishing /clock in the last two, and
publishes the Observation's messages; nothing else."""
from __future__ import annotations

import dataclasses
import gc
import os
import sys
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from ..io.messages import (STATIC_TOPIC_TYPES, TOPIC_TYPES, frame_prefix, observation_messages,
                           static_messages)
from .. import compile_cache
from ..cli.errors import REFUSED, describe
from ..control.assisted import AssistedSettings, FlyByWire
from ..control.kite_state import KiteState
from ..io.cdr import cdr_encoder
from ..io.recorder import BagRecorder, ThreadedRecorder, info_data
from ..model.fields import Checked, setting
from ..sim.scenario import Scenario, flight_info, load_scenario
from ..sim.simulator import Simulator
from .commands import CommandState, Failsafe
from .convert import message_class, qos_profile, to_ros
from .lockstep import Lockstep, LockstepSettings
from .params import declare, settings_from
from .spin import spin_node
from .wall_clock import WallClockSchedule

TIME_MODES = ("realtime", "fast", "lockstep")
# what a set-parameters request may change while the kite flies (a trailing '.': the group);
# initial.* applies at the next ~/reset
LIVE_PARAMETERS = ("environment.", "failsafe.", "command_timeout", "lockstep.timeout",
                   "lockstep.resend", "initial.")
SERVICE_QUEUE = 1000
# what a scenario sets that the live node takes from elsewhere (its time, its commands, `record`)
NOT_PARAMETERS = ("description", "duration", "controls", "record", "autopilot")


@dataclass(frozen=True)
class SimNodeSettings(Checked):
    """kite_sim's own parameters; the kite, wind, tether, winch, start, rate and solver are a
    scenario's (Scenario's fields under the same names)."""
    scenario: str = setting("fly", "a kite_run scenario whose settings are the defaults of the "
                            "others (fly: crosswind on a taut tether, as the pumping cycles "
                            "start; \"\": the Python defaults, at rest at 60 deg)")
    time_mode: str = setting("realtime", "realtime (wall-paced), fast (as fast as it can) or "
                             "lockstep (a step per controller answer); fast and lockstep publish "
                             "/clock", choices=TIME_MODES)
    command_timeout: float = setting(0.25, "commands older than this switch to the failsafe, s",
                                     gt=0.0)
    failsafe: Failsafe = setting(Failsafe(), "what holds while commands are stale")
    assisted: AssistedSettings = setting(AssistedSettings(), "the fly-by-wire that flies "
                                         "controls/attitude and the failsafe level")
    record: str = setting("", "record what it publishes into this bag folder (\"\": none)")
    foxglove_port: int = setting(0, "serve a live 3D view (the Foxglove WebSocket protocol) on "
                                 "this port (0: none; README, Live 3D view)", ge=0, le=65535)
    foxglove_host: str = setting("127.0.0.1", "the address it listens on (0.0.0.0: every "
                                 "interface, for a viewer on another machine)")
    frame_prefix: str = setting("auto", "prefix of the kite's TF frames (<prefix>kite/base_link); "
                                "auto: the namespace's, e.g. kite2/ under /kite2")
    free_flight: bool = setting(False, "no tether (a scenario's `tether: none` sets it)")
    lockstep: LockstepSettings = setting(LockstepSettings(), "lockstep time")


class KiteSimNode(Node):
    def __init__(self, **node_options):
        super().__init__("kite_sim", **node_options)
        named = declare(self, SimNodeSettings, only=("scenario",))
        base = load_scenario(named["scenario"]) if named["scenario"] else Scenario()
        values = declare(self, Scenario, base, skip=NOT_PARAMETERS)
        node_values = {**named, **declare(self, SimNodeSettings,
                                          SimNodeSettings(free_flight=base.tether is None),
                                          skip=("scenario",))}
        node = settings_from(self, SimNodeSettings, node_values)
        scenario_settings = settings_from(self, Scenario, values)
        self.values = {"scenario": values, "node": node_values}
        if node.free_flight:
            scenario_settings = dataclasses.replace(scenario_settings, tether=None)
        self.settings, self.scenario = node, scenario_settings
        self.prefix = (frame_prefix(self.get_namespace()) if node.frame_prefix == "auto"
                       else node.frame_prefix)
        # the bag first: a folder that exists or cannot be written fails before anything starts
        info = info_data(**flight_info(scenario_settings, named["scenario"]))
        self.recorder = (ThreadedRecorder(BagRecorder(node.record, namespace=self.get_namespace(),
                                                      prefix=self.prefix, custom_data=info))
                         if node.record else None)
        self.live_view = None
        if node.foxglove_port:
            from ..io.live_view import LiveView
            try:
                self.live_view = LiveView(node.foxglove_port, node.foxglove_host,
                                          prefix=self.prefix)
            except RuntimeError as e:       # the port is taken: say so, fly without the view
                self.get_logger().error(f"no live view on {node.foxglove_host}:"
                                        f"{node.foxglove_port}: {e}")
            else:
                self.get_logger().info(f"live 3D view: Foxglove WebSocket on ws://"
                                       f"{node.foxglove_host}:{self.live_view.port}")
        self.dt, self.mode = 1.0 / scenario_settings.rate_hz, node.time_mode
        if not compile_cache.compiled_before():
            self.get_logger().info(compile_cache.COMPILING.format(
                folder=os.environ.get("NUMBA_CACHE_DIR", "")))
        start = time.perf_counter()
        s = scenario_settings
        self.sim = Simulator(s.kite, environment=s.environment, tether=s.tether, initial=s.initial,
                             solver=s.solver, winch=s.winch, ground=s.ground)
        self.sim.warm_up(self.dt)         # compiled and warm before the first real-time step
        # what exists now (modules, compiled code, the model) lives as long as the node: out of
        # the collector's sight, a full collection no longer walks it (a stall of tens of ms)
        gc.collect()
        gc.freeze()
        self.get_logger().info(f"{self.sim.kite.name} ready in {time.perf_counter() - start:.2f} s "
                               f"({self.mode}, {1.0 / self.dt:g} Hz, {s.solver.name})")
        self.commands = CommandState(self.sim.command_limits, node.command_timeout, node.failsafe,
                                     node.assisted)
        self.fly_by_wire = FlyByWire(node.assisted, kite=self.sim.kite)
        self.flying_by_wire = False
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        commands = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.pubs = self._make_publishers(TOPIC_TYPES)
        self.encoders = {topic: cdr_encoder(type_name) for topic, type_name in TOPIC_TYPES.items()}
        # latched: a viewer that starts later gets the static frames too
        static_pubs = self._make_publishers(STATIC_TOPIC_TYPES)
        for topic, message in static_messages(prefix=self.prefix).items():
            if topic in static_pubs:
                static_pubs[topic].publish(to_ros(STATIC_TOPIC_TYPES[topic], message))
        self.clock_pub = (self.create_publisher(Clock, "/clock", reliable)
                          if self.mode != "realtime" else None)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", reliable)
        self.create_subscription(JointState, "controls/surfaces", self._on_surfaces, commands)
        self.create_subscription(JointState, "controls/winch", self._on_winch, commands)
        self.create_subscription(JointState, "controls/attitude", self._on_attitude, commands)
        # a deep queue: a burst of calls is answered, none dropped (a client would wait forever)
        services = QoSProfile(depth=SERVICE_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        self.create_service(Trigger, "~/reset", self._on_reset, qos_profile=services)
        self.create_service(SetBool, "~/pause", self._on_pause, qos_profile=services)
        self.paused = False
        self.reset_requested = False
        per_second = max(1, int(round(s.rate_hz)))
        self.compute, self.lateness = deque(maxlen=per_second), deque(maxlen=per_second)
        self.overruns = self.window_overruns = 0
        self.window_skipped = 0
        self.solver_failures = 0
        self.schedule = WallClockSchedule(self.dt)
        # the real-time factor over the last diagnostics period: sim time stepped / wall time
        self.window_start, self.window_sim = time.monotonic(), 0.0
        self.reported = set()             # the events logged once: crashed, failed, recorder
        self.lockstep = (Lockstep(node.lockstep, time.monotonic(), _nanoseconds(self.dt))
                         if self.mode == "lockstep" else None)
        if self.lockstep is None:
            self.timer = self.create_timer(0.0 if self.mode == "fast" else self.dt, self._on_timer)
        else:       # commands step the model; this timer only watches the timeout
            self.create_timer(0.01, self._on_lockstep_timer)
        self.create_timer(1.0, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._publish(self.sim.observation)

    def _make_publishers(self, types: dict) -> dict:
        """A publisher of each topic whose message type is installed (tf2_msgs may not be:
        said once, the rest publishes)."""
        pubs = {}
        for topic, type_name in types.items():
            try:
                pubs[topic] = self.create_publisher(message_class(type_name), topic,
                                                    qos_profile(topic))
            except ValueError as e:
                self.get_logger().warning(f"{topic} is not published: {e} (make venv builds "
                                          "tf2_msgs)")
        return pubs

    # -- parameters at run time -----------------------------------------------------------
    def _on_set_parameters(self, parameters):
        """Apply what can change in flight (the wind, the failsafe and timeouts; the initial
        state at the next ~/reset) or refuse the whole request with the reason."""
        changes = {p.name: p.value for p in parameters}
        fixed = [name for name in changes if not name.startswith(LIVE_PARAMETERS)]
        if fixed:
            return _refused(f"{fixed[0]} is read at start only (restart kite_sim with "
                            f"-p {fixed[0]}:=...); changeable in flight: "
                            + ", ".join(p.rstrip('.') + ('*' if p.endswith('.') else '')
                                        for p in LIVE_PARAMETERS))
        scenario = {**self.values["scenario"], **{k: v for k, v in changes.items()
                                                  if k in self.values["scenario"]}}
        node = {**self.values["node"], **{k: v for k, v in changes.items()
                                          if k in self.values["node"]}}
        try:
            new_scenario = settings_from(self, Scenario, scenario)
            new_node = settings_from(self, SimNodeSettings, node)
        except REFUSED as e:
            return _refused(describe(e))
        self.values = {"scenario": scenario, "node": node}
        if new_scenario.environment != self.scenario.environment:
            self.sim.set_environment(new_scenario.environment)
        if new_scenario.initial != self.scenario.initial:
            self.get_logger().info("the new initial state applies at the next ~/reset")
        self.scenario = dataclasses.replace(self.scenario, environment=new_scenario.environment,
                                            initial=new_scenario.initial)
        self.settings = new_node
        self.commands.timeout, self.commands.failsafe = new_node.command_timeout, new_node.failsafe
        if self.lockstep is not None:
            self.lockstep.settings = new_node.lockstep
        self.get_logger().info("parameters set: " + ", ".join(f"{k} = {v}" for k, v in changes.items()))
        return SetParametersResult(successful=True)

    # -- inputs --------------------------------------------------------------------------
    def _on_surfaces(self, msg):
        self._accepted(msg, "surfaces", self.commands.surfaces_message(msg, time.monotonic()))

    def _on_winch(self, msg):
        self._accepted(msg, "winch", self.commands.winch_message(msg, time.monotonic()))

    def _on_attitude(self, msg):
        # in lockstep an attitude set point answers for the surfaces
        self._accepted(msg, "surfaces", self.commands.attitude_message(msg, time.monotonic()),
                       "attitude")

    def _accepted(self, msg, topic, refusal, name=None):
        if refusal is not None:
            self.get_logger().warning(f"controls/{name or topic} refused: {refusal} (the last good "
                                      "command stays)", throttle_duration_sec=1.0)
        elif self.lockstep is not None:
            stamp = msg.header.stamp
            self.lockstep.heard(topic, stamp.sec * 1_000_000_000 + stamp.nanosec)
            self._on_lockstep_timer()

    def _on_reset(self, request, response):
        # done at the next tick: a burst of calls is one reset, and no call waits for the model
        self.reset_requested = True
        response.success, response.message = True, "resetting to the initial state"
        return response

    def _reset(self):
        self.reset_requested = False
        self.sim.reset(self.scenario.initial)
        self.flying_by_wire = False       # its loops start afresh at the next step
        self.reported -= {"crashed", "failed", "touchdown"}
        self._publish(self.sim.observation)
        if self.lockstep is not None:
            # the stamps heard so far belong to the times before the reset
            self.lockstep = Lockstep(self.lockstep.settings, time.monotonic(), self.lockstep.step_ns)
        self.get_logger().info("reset to the initial state")

    def _on_pause(self, request, response):
        self.paused = bool(request.data)
        response.success, response.message = True, "paused" if self.paused else "running"
        return response

    # -- the step ------------------------------------------------------------------------
    def _on_timer(self):
        if self.mode != "realtime":
            self._tick(time.monotonic())
            return
        if self.schedule.next_due is None:
            self.schedule.anchor(time.monotonic() + 1e-9 * self.timer.time_until_next_call())
        skipped_before = self.schedule.skipped
        self.lateness.extend(self.schedule.run_due(time.monotonic, self._tick))
        self.window_skipped += self.schedule.skipped - skipped_before

    def _tick(self, now):
        if self.reset_requested:
            self._reset()
        elif not self.paused:
            self._step(now)

    def _on_lockstep_timer(self):
        now = time.monotonic()
        if self.reset_requested:
            self._reset()
            return
        if self.paused or self.sim.frozen:     # a crashed or failed kite: nothing to step
            return
        if self.lockstep.due(now):
            self._step(now)
            self.lockstep.stepped(_nanoseconds(self.sim.time), time.monotonic())
        elif self.lockstep.resend_due(now):
            # an answer (best effort) or the question got lost, or a controller joined late:
            # ask again; the bag records each step once
            self._publish(self.sim.observation, record=False)

    def _step(self, now):
        inputs = self.commands.current(now)
        start = time.perf_counter()
        attitude = self.commands.attitude_in_force
        if attitude is not None:          # the fly-by-wire moves the surfaces
            if not self.flying_by_wire:
                self.fly_by_wire.reset()
            state = KiteState.from_observation(self.sim.observation)
            surfaces, loops = self.fly_by_wire.advance(state, attitude, self.dt)
            self.fly_by_wire.commit(loops)
            inputs = dataclasses.replace(surfaces, winch_speed=inputs.winch_speed,
                                         winch_force=inputs.winch_force)
        self.flying_by_wire = attitude is not None
        frozen = self.sim.frozen
        o = self.sim.step(self.dt, inputs)
        # a frozen kite is published on (the schedule holds) but recorded once
        self._publish(o, record=not frozen)
        elapsed = time.perf_counter() - start
        self.compute.append(elapsed)
        if self.mode == "realtime" and elapsed > self.dt:
            self.overruns += 1
            self.window_overruns += 1
        self.solver_failures += o.solver.failed
        self._report_events(o)

    def _report_events(self, o):
        """Log what went wrong, once each, and publish diagnostics at once (not at the next
        second): a crash, a failed flight, a touchdown, a recorder that stopped writing."""
        log = self.get_logger()
        events = []
        if o.crashed and "crashed" not in self.reported:
            events.append("crashed")
            log.error(f"the kite crashed at t = {o.time:.2f} s: {o.crash_particle} hit the ground; "
                      "frozen until ~/reset")
        if o.failed and "failed" not in self.reported:
            events.append("failed")
            log.error(f"the solver failed the flight at t = {o.time:.2f} s ({o.solver.message}); "
                      "frozen until ~/reset")
        if o.touchdown and not o.crashed:
            log.warning(f"the kite touched down at t = {o.time:.2f} s", throttle_duration_sec=5.0)
        recorder = self.recorder
        if recorder is not None and recorder.failed and "recorder" not in self.reported:
            events.append("recorder")
            log.error(f"recording stopped: {recorder.error} (the bag holds what was written "
                      "before)")
        if events:
            self.reported.update(events)
            self._publish_diagnostics()

    def _publish(self, o, record=True):
        # each message is encoded once (io/cdr.py: 68 µs a step, where building the ROS message
        # classes and having rclpy serialize them took 435), published and recorded as it is
        encoded = {topic: self.encoders[topic](data)
                   for topic, data in observation_messages(o, prefix=self.prefix).items()}
        for topic, data in encoded.items():
            if topic in self.pubs:
                self.pubs[topic].publish(data)
        if self.clock_pub is not None:
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = divmod(_nanoseconds(o.time), 1_000_000_000)
            self.clock_pub.publish(clock)
        if self.recorder is not None and record:
            self.recorder.write_observation(o, encoded)
        if self.live_view is not None:
            self.live_view.publish(o)

    def _level(self, compute) -> tuple[int, str]:
        """The worst of what is wrong, and why."""
        o, recorder = self.sim.observation, self.recorder
        if o.crashed:
            return DiagnosticStatus.ERROR, f"crashed: {o.crash_particle} hit the ground (~/reset)"
        if o.failed:
            return DiagnosticStatus.ERROR, f"the solver failed the flight: {o.solver.message} (~/reset)"
        if recorder is not None and recorder.failed:
            return DiagnosticStatus.ERROR, f"recording stopped: {recorder.error}"
        if self.mode == "realtime" and compute.mean() > 1000.0 * self.dt:
            return DiagnosticStatus.ERROR, "cannot keep up with the rate"
        if self.window_overruns or self.window_skipped:
            return DiagnosticStatus.WARN, (f"{self.window_overruns} overruns, "
                                           f"{self.window_skipped} steps skipped")
        if recorder is not None and recorder.dropped:
            return DiagnosticStatus.WARN, f"the recorder dropped {recorder.dropped} steps"
        if o.kite_on_ground:
            return DiagnosticStatus.WARN, "the kite is on the ground"
        return DiagnosticStatus.OK, "ok"

    def _publish_diagnostics(self):
        compute = np.array(self.compute) * 1000.0 if self.compute else np.zeros(1)
        lateness = np.array(self.lateness) * 1000.0 if self.lateness else np.zeros(1)
        now = time.monotonic()
        stepped = self.sim.time - self.window_sim if self.sim.time >= self.window_sim else self.sim.time
        rtf = stepped / (now - self.window_start) if now > self.window_start else 0.0
        self.window_start, self.window_sim = now, self.sim.time
        status = DiagnosticStatus(name=f"{self.get_fully_qualified_name()}: step",
                                  hardware_id=self.sim.kite.name)
        status.level, status.message = self._level(compute)
        c = self.commands.counters
        values = {
            "compute_mean_ms": compute.mean(), "compute_p99_ms": np.percentile(compute, 99),
            "compute_max_ms": compute.max(), "overruns": self.overruns,
            "lateness_max_ms": lateness.max(), "steps_skipped": self.schedule.skipped,
            "real_time_factor": rtf,
            "solver_failures": self.solver_failures,
            "solver_residuals_last_step": self.sim.observation.solver.residual_evaluations,
            "commands_accepted": c.accepted, "commands_clamped": c.clamped,
            "commands_refused": c.refused, "commands_stale": c.stale,
            "failsafe": self.commands.in_failsafe, "sim_time": self.sim.time,
            "crashed": self.sim.crashed, "solver_failed_flight": self.sim.failed,
            "kite_on_ground": self.sim.observation.kite_on_ground,
            "particles_on_ground": self.sim.observation.particles_on_ground,
            "recording_dropped": self.recorder.dropped if self.recorder is not None else 0,
            "recording_error": str(self.recorder.error or "") if self.recorder is not None else "",
        }
        if self.lockstep is not None:
            values["lockstep_timeouts"] = self.lockstep.timeouts
            values["lockstep_resent"] = self.lockstep.resent
            values["lockstep_ignored"] = self.lockstep.ignored
        status.values = [KeyValue(key=k, value=f"{v:.4g}" if isinstance(v, float) else str(v))
                         for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(array)
        self.window_overruns = self.window_skipped = 0

    def close(self):
        if self.recorder is not None:
            self.recorder.close()
        if self.live_view is not None:
            self.live_view.close()


def _refused(reason: str):
    return SetParametersResult(successful=False, reason=reason)


def _nanoseconds(seconds: float) -> int:
    return int(round(seconds * 1e9))


def main(argv=None) -> int:
    return spin_node("kite_sim", KiteSimNode, argv)


if __name__ == "__main__":
    sys.exit(main())
