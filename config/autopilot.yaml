# The autopilot (kite_sim_ros/control/autopilot.py): figures of eight in the power zone while
# reeling out, and, with `cycle.enabled`, the pumping cycle POWER -> TRANSITION -> REEL_IN ->
# POWER. Angles in degrees, forces in N, speeds in m/s. Scenarios override single keys under
# their `autopilot:` key; kite_autopilot reads this file (or another: -p config:=PATH).
winch_control: winch_control     # config/winch_control.yaml: the winch controller of MODEL.md §5b
start: power                     # power | park | transition | reel_in

gains:                           # flight path controller (tuned on thesis case 3)
  course: {kp: 0.8, ki: 0.1, limit: 0.873, integral_limit: 0.349}   # rad of bank per rad
  bank_kp: 3.0                   # aileron rad per rad of bank error
  roll_damping: 0.15             # aileron rad per rad/s of roll rate
  sideslip_kp: 1.0               # rudder rad per rad of sideslip
  yaw_damping: 0.1               # rudder rad per rad/s of yaw rate
  alpha: {kp: 1.0, ki: 1.0, limit: 0.524, integral_limit: 0.524}    # elevator rad per rad
  pitch_damping: 0.4             # elevator rad per rad/s of pitch rate (relative to the path's)
  alpha_feedforward: 2.5         # elevator rad per rad of alpha set point (the AP2's trim slope)
  path_pitch_feedforward: 0.15   # elevator rad per rad/s of the path's pitch rate (the tail's damping in a turn)
zero_lift_alpha_deg: -8.4        # the AP2's (wing -4.4 deg less 4 deg incidence), for lift_hold
force_limit_rate: 100.0          # N/s: f_low and f_high move to a new phase's at this rate

power:                           # figures of eight around 27 deg elevation, +-30 deg azimuth
  # from the reel-in high in the window the kite descends (the attractors at most 10 deg below
  # it) instead of diving 30 deg into the pattern; turns at 40 deg of bank at most
  pattern: {elevation_deg: 27.0, azimuth_deg: 30.0, turn_azimuth_deg: 25.0, turn_done_deg: 45.0,
            max_bank_deg: 40.0, max_descent_deg: 10.0}
  alpha_deg: 5.0
  winch: {mode: controller}      # v = k sqrt(F) between f_low and f_high
  # alpha gives way to the tether force (control/force_alpha.py): a PI on F / limit - 1 in deg
  # and deg/s, above ceiling x f_high (with the upper force controller of the winch, which
  # alone took seconds) and below floor x f_low (the dips after a turn)
  force_alpha: {kp: 3.0, ki: 10.0, ceiling: 1.0, floor: 0.95}
  alpha_min_deg: -3.0
  alpha_max_deg: 9.0
transition:                      # out of the power zone: up towards the reel-in pattern
  pattern: {elevation_deg: 50.0, azimuth_deg: 25.0, turn_azimuth_deg: 20.0, turn_done_deg: 45.0}
  alpha_deg: 3.0
  # the reel-in's f_low already: the force falls as the kite climbs, and the lower force
  # controller should reel in only once it is below the reel-in's limit
  winch: {mode: controller, f_low: 300.0}
  force_alpha: {kp: 3.0, ki: 10.0, ceiling: 1.0, floor: 0.95}
  alpha_min_deg: -3.0
  alpha_max_deg: 9.0
reel_in:                         # depowered, high in the window; the lower force controller reels in
  # wide turns at 35 deg of bank at most: a 45 deg bank tilted a third of the lift off the
  # tether, and the pitch rate of a tight turn took more elevator than the slow kite has (at
  # 25 deg the lift's sideways part no longer always beat the weight's: the kite sank away)
  pattern: {elevation_deg: 60.0, azimuth_deg: 30.0, turn_azimuth_deg: 20.0, turn_done_deg: 45.0,
            max_bank_deg: 35.0}
  alpha_deg: 0.0
  # at half the thesis' f_low (the force at 600 N cost 20 % of the reel-out energy, at 300 N 13 %);
  # while the force is still above it the speed controller reverses the drum towards 3 m/s of
  # reel-in (on the law it reeled out, and the lower force controller reversed the drum only
  # once the force had dipped under the band: docs/force_band.md, third round)
  winch: {mode: controller, f_low: 300.0, v_set_in: -3.0}
  # alpha holds the force just under f_low both ways, so the lower force controller reels in as
  # fast as it may while the lift keeps the tether from slackening in the turns; at 0.97 f_low,
  # 21 N above the band's bottom (0.9 f_low): at 0.95 every reel-in turn's 20-35 N dip left it.
  # With the winch at its 5 m/s limit it holds f_low itself (limit_floor): the margin would
  # only ask for a faster reel-in, and a turn's dip from 0.97 f_low left the band
  force_alpha: {kp: 5.0, ki: 20.0, floor: 0.97, limit_floor: 1.0, hold_floor: true, max_error: 0.3}
  # alpha follows the bank and the airspeed (over 5 s) so that the lift along the tether stays
  lift_hold: {enabled: true, airspeed_time: 5.0}
  alpha_min_deg: -3.0
  alpha_max_deg: 9.0
park:                            # a holding pattern with the drum held
  pattern: {elevation_deg: 45.0, azimuth_deg: 25.0, turn_azimuth_deg: 20.0, turn_done_deg: 45.0}
  alpha_deg: 3.0
  winch: {mode: speed, speed: 0.0}

cycle:
  enabled: false                 # true: pump between min_length and max_length
  max_length: 490.0              # m: POWER -> TRANSITION
  min_length: 330.0              # m: REEL_IN -> POWER
  reel_in_elevation_deg: 40.0    # TRANSITION -> REEL_IN once this high
