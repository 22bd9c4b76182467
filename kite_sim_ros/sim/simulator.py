"""The Simulator API: build from a kite definition, environment, tether, initial state and solver
settings; step(dt, inputs) -> Observation; reset(). No ROS here (docs/design.md §1)."""
from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np

from ..control.commands import CommandLimits, Inputs, bounded, control_surfaces
from ..control.winch_force import ForceToSpeedPI
from ..io.kite_files import load_kite
from ..io.schema import ConfigError
from ..model import observables as obs
from ..model.actuator import actuators_step
from ..model.atmosphere import Z_FLOOR, Environment, wind_factor
from ..model.dynamics import (IN_AILERON, IN_BRAKE, IN_FORCE, IN_RUDDER, IN_V_SET, N_INPUTS,
                              N_KITE, N_SURFACE_DIAG, SURF_ALPHA, SURF_CD, SURF_CL, SURF_CM,
                              SURF_SPEED, make_workspace, moving_particles, wind_velocity)
from ..model.geometry import planform_area
from ..model.ground import GroundContact
from ..model.kite import KiteDefinition
from ..model.mass import INERTIA_NAMES
from ..model.tether import TetherParameters
from ..model.winch import WinchParameters, brake_engaged, rate_limited_set_speed
from .compiled import CompiledCall
from .initial_state import InitialState, InitialStateError, initial_state, loaded_structure
from .model_setup import (LINK_DAMPING, LINK_STIFFNESS, X_WIND, build_model_arrays, floats,
                          wind_field)
from .observation import (AERO, AIRSPEED, CG, DISTANCE, DRAG, ELEVATION, FORCE_GROUND,
                          FORCE_KITE, LENGTH, LIFT, MASS, ON_GROUND, POWER, QW, REEL_OUT, RHO,
                          ROLL, VALUES, WIND, P, X, Observation, SurfaceState, kite_values)
from .particle_cache import load_particle_model
from .second_order import kite_problem
from .solvers import SolverSettings, StepStatistics, make_stepper
from .trim import glide_trim

log = logging.getLogger(__name__)
PARTICLE_NAMES = ("m0", "m1", "m2", "m3", "m4", "m5")
# a surface's diagnostics (model/dynamics.py) are SurfaceState's fields in its order
assert (SURF_ALPHA, SURF_CL, SURF_CD, SURF_CM, SURF_SPEED) == tuple(range(N_SURFACE_DIAG))


class Simulator:
    """A kite on its tether (or in free flight), stepped by the solver of its SolverSettings."""

    def __init__(self, kite: KiteDefinition | str = "ap2", environment: Environment = Environment(),
                 tether: TetherParameters | None = TetherParameters(),
                 initial: InitialState = InitialState(), solver: SolverSettings = SolverSettings(),
                 winch: WinchParameters = WinchParameters(), ground: GroundContact = GroundContact(),
                 link_stiffness: float = LINK_STIFFNESS, link_damping: float = LINK_DAMPING):
        self.kite = load_kite(kite) if isinstance(kite, str) else kite
        missing = [s for s in KiteDefinition.SURFACES if getattr(self.kite, s).aero_table is None]
        if missing:
            raise ConfigError(f"kite {self.kite.name}", f"{missing[0]}.aero_table",
                              "the simulator needs an aero table for every surface")
        self.environment, self.tether, self.initial = environment, tether, initial
        self.solver_settings = solver
        self.winch = winch
        self.force_pi = ForceToSpeedPI(winch.force_kp, winch.force_ki, -winch.max_reel_in_speed,
                                       winch.max_reel_out_speed)
        self.particles, _ = load_particle_model(self.kite)
        self.ground = ground
        self.model = build_model_arrays(self.kite, self.particles, environment, tether, self.winch,
                                        ground, link_stiffness, link_damping)
        self.n_segments = self.model.n_segments
        self.n_particles = moving_particles(self.n_segments)
        self._report = make_workspace(self.n_segments)
        self._values = np.zeros(len(VALUES))          # the observation's compiled values
        self._attitude = np.zeros((3, 3))
        self._inputs = np.zeros(N_INPUTS)
        self._kite_values = CompiledCall(kite_values)    # through its entry (sim/compiled.py)
        # the model as every solver takes it: constants, this step's inputs, workspaces
        self.problem = kite_problem(self.model, self._inputs, self.n_particles)
        self.wing_area = planform_area(self.kite.wing)
        controls = control_surfaces(self.kite)
        self.command_limits = CommandLimits.of(self.kite, winch)
        self.limits = np.array(self.command_limits.deflection)
        # the actuators' rate limits (rad/s) and time constants (s), as floats for each step's
        # actuator_step (model/actuator.py); rate_limits and time_constants show them as arrays
        self._actuators = (tuple(math.radians(c.rate_limit_deg_s) for c in controls),
                           tuple(float(c.time_constant) for c in controls))
        self.reset()

    def reset(self, initial: InitialState | None = None) -> Observation:
        """Back to the initial state (or to a new one); returns its observation."""
        if initial is not None:
            self.initial = initial
        self.time = 0.0
        # the state started from (a trimmed glide resolved) and its trim elevator, or None
        self.start, self.trim_elevator = self._resolved(self.initial)
        # free flight keeps a tether length in its state too (reported, never used)
        length = (self.tether or TetherParameters()).length
        self._y0 = initial_state(self.model, self.particles.positions, self.start, length)
        self._v_set = 0.0 if self.tether is None else float(self.initial.reel_out_speed)
        self._braking = self.tether is not None and brake_engaged(self._v_set, True, self.winch)
        self.force_pi.reset()
        self._deflections = None          # the first step's command sets them: a trimmed start
        self._inputs[:] = 0.0
        self._inputs[IN_V_SET], self._inputs[IN_BRAKE] = self._v_set, float(self._braking)
        self.stepper = make_stepper(self.problem, 0.0, self._y0, self.solver_settings)
        self.crashed, self.crash_particle = False, ""
        self.failed, self.failed_steps = False, 0       # the solver's, in a row
        self._kite_on_ground = False
        self._kite_velocities = None      # of the last state, for a touchdown's sink speed
        self._conclude(self._y0, StepStatistics(), 0)
        if self.initial.loaded:
            try:
                self.settle_structure()
            except InitialStateError as e:     # the undeformed start still flies: say so
                log.warning(f"{e}: the kite starts undeformed (initial.loaded)")
        return self.observation

    def warm_up(self, dt: float) -> float:
        """One step and back to the start: numba compiles (or loads) the whole step now, not in
        the first step of a real-time flight. Returns the seconds it took."""
        start = time.perf_counter()
        self.step(dt)
        self.reset()
        return time.perf_counter() - start

    def set_external_force(self, force) -> None:
        """A force on m0 (world, N) from the next step on, held until changed (zero after a
        reset): the measured tether's pull on a free-flying kite in a replay of a flight log."""
        self._inputs[IN_FORCE:IN_FORCE + 3] = force

    @property
    def rate_limits(self) -> np.ndarray:
        """The surfaces' slew-rate limits, rad/s (SURFACES' order)."""
        return np.array(self._actuators[0])

    @property
    def time_constants(self) -> np.ndarray:
        """The surfaces' actuator time constants, s (SURFACES' order)."""
        return np.array(self._actuators[1])

    def set_actuators(self, deflections) -> None:
        """The surfaces' actual deflections (aileron, elevator, rudder, rad) from now on; the
        next step's command moves them through the actuator model from there. A reset starts
        them at the first command; a replay starts them where the commands before its start
        left them (validation/replay.py)."""
        self._deflections = np.clip(np.asarray(deflections, float), -self.limits,
                                    self.limits).tolist()

    def actuator_response(self, commands, dt) -> np.ndarray:
        """The actual deflections (3,) after the commands (k, 3), held dt[j] each, starting at
        the first (what the actuators show at the end of a command history)."""
        commands = np.asarray(commands, float).tolist()
        deflections = commands[0]
        for command, step in zip(commands[1:], dt):
            deflections = actuators_step(deflections, command, float(step), *self._actuators)
        return np.array(deflections)

    def settle_structure(self) -> Observation:
        """The kite's particles moved to the shape the state's loads give them under the
        present deflections (initial_state.loaded_structure), the solver restarted there; for a
        state read from a log, which knows the rigid motion and not the links' stretch."""
        if self._deflections is not None:
            self._inputs[IN_AILERON:IN_RUDDER + 1] = self._deflections
        omega = self.observation.attitude @ self.observation.body_rates
        y = loaded_structure(self.model, self.stepper.y, self._inputs, omega)
        self.stepper.reset(self.time, y)
        self._conclude(y, StepStatistics(), 0)
        return self.observation

    def set_environment(self, environment: Environment) -> None:
        """Another wind (or air) from now on: the state goes on from where it is, the solver
        starts afresh from it (its Jacobian was the old wind's)."""
        self.environment = environment
        self._new_model(wind=wind_field(environment), rho_0=environment.rho_0)

    def set_wind(self, wind: np.ndarray, height: float) -> None:
        """The profile scaled and turned so that the wind at `height` is `wind` (world, m/s, any
        3-D vector) from now on: a measured wind replayed (validation/replay.py). Back to the
        environment's own wind with set_environment."""
        wind = np.asarray(wind, float)
        factor = wind_factor(max(height, Z_FLOOR), *self.model_profile())
        speed = float(np.linalg.norm(wind))
        direction = wind / speed if speed > 0.0 else X_WIND
        self._new_model(wind=self.model.wind._replace(v_ref=speed / factor,
                                                      direction=floats(direction)))

    def model_profile(self) -> tuple:
        """(profile id, z_ref, z0, alpha, K) of the model's wind profile."""
        w = self.model.wind
        return w.profile, w.z_ref, w.z0, w.alpha, w.k_profile

    def _new_model(self, **changes) -> None:
        """The model with `changes` from now on: the state goes on from where it is, the solver
        starts afresh from it (its Jacobian was the old model's)."""
        self.model = self.model._replace(**changes)
        self._kite_values.reset()
        self.problem = self.problem._replace(m=self.model)
        self.stepper.problem = self.problem
        self.stepper.reset(self.time, self.stepper.y.copy())

    def _resolved(self, initial: InitialState) -> tuple[InitialState, float | None]:
        """The state to start from and the trim elevator (rad; None unless a trimmed glide:
        free flight with trim_airspeed, at the wind of its height)."""
        if self.tether is not None or initial.trim_airspeed is None:
            return initial, None
        height = float(initial.free_flight_position()[2])
        wind = float(wind_velocity(height, self.model.wind))
        trimmed, elevator = glide_trim(self.model, self.particles, airspeed=initial.trim_airspeed,
                                       height=height, wind=wind)
        if initial.position is not None:
            trimmed = dataclasses.replace(trimmed, position=initial.position)
        return trimmed, elevator

    # -- once per step: commands -> the residual's input array --------------------------------
    def _winch_set_speed(self, inputs: Inputs, dt: float) -> float:
        if inputs.winch_force is None:
            self.force_pi.reset()
            wanted = inputs.winch_speed
        else:
            force = self._ground_force
            wanted = self.force_pi.calc_output(force, inputs.winch_force, dt)
            self.force_pi.update(force, inputs.winch_force, dt)
        return rate_limited_set_speed(wanted, self._v_set, dt, self.winch)

    def _apply(self, inputs: Inputs, dt: float) -> int:
        inputs, clamped = bounded(inputs, self.command_limits)
        commanded = inputs.deflections
        if self._deflections is None:
            self._deflections = list(commanded)
        else:
            self._deflections = actuators_step(self._deflections, commanded, dt,
                                               *self._actuators)
        self._inputs[IN_AILERON:IN_RUDDER + 1] = self._deflections
        if self.tether is not None:
            self._v_set = self._winch_set_speed(inputs, dt)
            self._braking = brake_engaged(self._v_set, self._braking, self.winch)
            self._inputs[IN_V_SET], self._inputs[IN_BRAKE] = self._v_set, float(self._braking)
        return clamped

    @property
    def frozen(self) -> bool:
        """Crashed, or the solver failed the flight: the state stays as it is until reset()."""
        return self.crashed or self.failed

    def step(self, dt: float, inputs: Inputs = Inputs()) -> Observation:
        """Advance by dt with these commands (held over the step). A solver failure that its
        retries cannot mend is reported in observation.solver and the state stays at the last
        good one; `solver.max_failed_steps` of them in a row fail the flight (`failed`). After a
        crash or a failed flight the state is frozen until reset()."""
        clamped = self.begin_step(dt, inputs)
        if clamped is None:
            return self.observation
        self.end_step(self.stepper.advance(self.time + dt), clamped)
        return self.observation

    # -- a step in two halves, around the solver (Simulator.step; the batch, sim/batch.py) ------
    def begin_step(self, dt: float, inputs: Inputs) -> int | None:
        """Check dt and the command and apply it (actuators, winch set point) to the solver's
        inputs: the number of values clamped, or None when the kite is frozen."""
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds (got {dt!r})")
        inputs.validate()
        if self.frozen:
            return None
        return self._apply(inputs, dt)

    def end_step(self, stats: StepStatistics, clamped: int, ground_force: float | None = None,
                 observe: bool = True) -> None:
        """The solver's step taken (stats: the stepper's): the clock, the failure count, ground
        events and the observation of the new state, built now (observe) or when first asked
        for. `ground_force`: the tension at the winch of the new state where the caller has it
        (the batch's compiled observation), for the next step's force mode."""
        if stats.failed:
            self.failed_steps += 1
            self.failed = self.failed_steps >= self.solver_settings.max_failed_steps
        else:
            self.time, self.failed_steps = self.stepper.t, 0
        self._conclude(self.stepper.y, stats, clamped, ground_force, observe)

    def _conclude(self, y: np.ndarray, stats: StepStatistics, clamped: int,
                  ground_force: float | None = None, observe: bool = True) -> None:
        """Ground events of the state y, and its observation (now, or on first access)."""
        touchdown = self._ground_events(y)
        self._pending = (y, stats, clamped, touchdown)
        self._observation = None
        if observe or ground_force is None:
            ground_force = self.observation.tether_force_ground
        self._ground_force = ground_force

    @property
    def observation(self) -> Observation:
        """The observation of the present state (built on first access after a batch step)."""
        if self._observation is None:
            self._observation = self._observe(*self._pending)
        return self._observation

    def _ground_events(self, y: np.ndarray) -> bool:
        """Whether the kite touches down now (an event); a touchdown that came down faster than
        ground.crash_sink_speed (the particle's sink speed at the last step, before the contact
        braked it) crashes the kite. Tether particles only lie on the ground."""
        n_p, ko = self.n_particles, self.n_particles - N_KITE
        heights = y[3 * ko + 2:3 * n_p:3]
        low = int(heights.argmin())
        below = bool(heights[low] < 0.0)
        touchdown = below and not self._kite_on_ground
        self._kite_on_ground = below
        if touchdown and not self.crashed:
            before = self._kite_velocities
            sink = -before[low, 2] if before is not None else 0.0
            if sink > self.ground.crash_sink_speed:
                self.crashed, self.crash_particle = True, PARTICLE_NAMES[low]
        self._kite_velocities = y[3 * (n_p + ko):6 * n_p].reshape(N_KITE, 3).copy()
        return touchdown

    # -- observation --------------------------------------------------------------------------
    def _observe(self, y: np.ndarray, stats: StepStatistics, clamped: int,
                 touchdown: bool) -> Observation:
        n_p, ko = self.n_particles, self.n_particles - N_KITE
        w = self._report
        self._kite_values(y, self._inputs, self.model, w, self._values, self._attitude)
        # the Observation's arrays are views of one copy of the state and one of the values
        state, row, attitude = y[:6 * n_p].copy(), self._values.copy(), self._attitude.copy()
        pos, vel = state[:3 * n_p].reshape(n_p, 3), state[3 * n_p:].reshape(n_p, 3)
        kite_p, kite_v = pos[ko:], vel[ko:]
        v = row.tolist()
        airspeed, rho, lift, drag = v[AIRSPEED], v[RHO], v[LIFT], v[DRAG]
        q_s = 0.5 * rho * airspeed**2 * self.wing_area
        cl, cd = (lift / q_s, drag / q_s) if q_s > 0 else (0.0, 0.0)
        tether_length, v_ro, f_ground = v[LENGTH], v[REEL_OUT], v[FORCE_GROUND]
        cd_t = 0.0
        if self.tether is not None:
            cd_t = obs.equivalent_tether_drag_coefficient(
                self.tether.drag_coefficient, tether_length, self.tether.diameter, self.wing_area)
        power, wind_x = v[POWER], v[WIND]
        elevation, azimuth = v[ELEVATION], v[ELEVATION + 1]
        # ground, tether particles, m0 (the attachment point)
        tether = np.empty((ko + 2, 3) if self.tether is not None else (1, 3))
        tether[0] = 0.0
        tether[-(ko + 1):] = pos[:ko + 1]
        mass = v[MASS]
        return Observation(
            time=self.time, particle_positions=pos, particle_velocities=vel,
            tether_positions=tether, kite_positions=kite_p, kite_velocities=kite_v,
            position=kite_p[0], velocity=kite_v[0],
            cg_position=self.particles.masses @ kite_p / mass,
            attitude=attitude, quaternion=row[QW:QW + 4], euler=row[ROLL:ROLL + 3],
            body_rates=row[P:P + 3], wind=row[WIND:WIND + 3], airspeed=airspeed,
            angle_of_attack=v[AIRSPEED + 1], sideslip=v[AIRSPEED + 2],
            aero_force=row[AERO:AERO + 3],
            lift=lift, drag=drag, lift_coefficient=cl, drag_coefficient=cd,
            lift_to_drag=lift / drag if drag > 0 else 0.0,
            lift_to_drag_with_tether=cl / (cd + cd_t) if cd + cd_t > 0 else 0.0,
            surfaces=[SurfaceState(*values) for values in w.surfaces.tolist()],
            deflections=self._inputs[IN_AILERON:IN_RUDDER + 1].copy(),
            tether_force_ground=f_ground, tether_force_kite=v[FORCE_KITE],
            tether_length=tether_length, reel_out_speed=v_ro, winch_set_speed=self._v_set,
            braking=bool(self._braking), power=power,
            power_harvesting_factor=obs.power_harvesting_factor(power, rho, wind_x, self.wing_area),
            quasi_steady_force=obs.quasi_steady_tether_force(rho, wind_x, self.wing_area,
                                                             cl, cd + cd_t, elevation, azimuth, v_ro),
            elevation=elevation, azimuth=azimuth, distance=v[DISTANCE],
            course=v[ELEVATION + 2], height=v[X + 2],
            mass_properties={"mass": mass, **dict(zip(INERTIA_NAMES, v[MASS + 1:CG])),
                             "cg": row[CG:CG + 3]},
            solver=stats, crashed=self.crashed, crash_particle=self.crash_particle,
            inputs_clamped=clamped, failed=self.failed,
            particles_on_ground=int(v[ON_GROUND]), kite_on_ground=self._kite_on_ground,
            touchdown=touchdown)

