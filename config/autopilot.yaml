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
  pitch_damping: 0.2             # elevator rad per rad/s of pitch rate

power:                           # figures of eight around 27 deg elevation, +-30 deg azimuth
  pattern: {elevation_deg: 27.0, azimuth_deg: 30.0, turn_azimuth_deg: 25.0, turn_done_deg: 45.0}
  alpha_deg: 5.0
  winch: {mode: controller}      # v = k sqrt(F) between f_low and f_high
  force_alpha_gain: 5.0          # deg of alpha less per kN above f_high (more per kN below f_low)
  alpha_min_deg: -3.0
  alpha_max_deg: 9.0
transition:                      # out of the power zone: up towards the reel-in pattern
  pattern: {elevation_deg: 50.0, azimuth_deg: 25.0, turn_azimuth_deg: 20.0, turn_done_deg: 45.0}
  alpha_deg: 3.0
  winch: {mode: controller}
  force_alpha_gain: 5.0
  alpha_min_deg: -3.0
  alpha_max_deg: 9.0
reel_in:                         # depowered, high in the window; the lower force controller reels in
  pattern: {elevation_deg: 60.0, azimuth_deg: 15.0, turn_azimuth_deg: 10.0, turn_done_deg: 45.0}
  alpha_deg: 0.0
  # at half the thesis' f_low: reel-in at 300 N took 123 s per cycle and 13 % of the reel-out
  # energy, at 600 N 157 s and 20 % (pumping_cycles.yaml)
  winch: {mode: controller, f_low: 300.0}
  force_alpha_gain: 5.0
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
