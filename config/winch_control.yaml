# The winch controller (MODEL.md §5b; thesis Appendix G, "WinchController3" of Fechner's 2016
# PhD thesis): a speed controller on v = k sqrt(F), a lower (PI) and an upper (PID) force
# controller, cross-faded by a mixer. Speed set points in m/s, forces in N, gains in SI.
dt: 0.02               # s, control step (50 Hz)
t_blend: 0.25          # s, mixer fade (WinchControllers.jl's 0.1-0.25; thesis 3 s: the force rose 1 kN/s past f_high while the upper force controller faded in)
t_startup: 0.25        # s, lower force control held off while the tether may be slack (WinchControllers.jl)
speed_law_gain: 0.06   # k of v = k sqrt(F), m/s per sqrt(N): thesis reel-outs, 3.4 m/s at ~2.9 kN (case 3), 2.9 m/s at ~2.6 kN (case 4)
f_low: 600.0           # N, lower force limit (thesis)
f_high: 2500.0         # N, upper force limit = f_ro_max (thesis)
v_ro_max: 8.0          # m/s, largest reel-out set point (WinchControllers.jl v_sat; the thesis gives none)
v_ri_max: 5.0          # m/s, largest reel-in set point (thesis)
max_acceleration: 4.0  # m/s^2, set-point rate limit; the winch's own (config/winch.yaml), so anti-windup sees it
max_speed_error: 1.0   # m/s, speed error clipped at the speed controller's input (WinchControllers.jl v_sat_error)
speed:                 # PI on the reel-out speed (WinchControllers.jl; MODEL.md gives none)
  p: 0.125             # (m/s) per (m/s)
  i: 4.0               # 1/s
  k_b: 4.0             # 1/s, back-calculation anti-windup
  k_t: 5.0             # 1/s, tracking of the mixed output
lower_force:           # PI holding F >= f_low (thesis P)
  p: 1.44e-4           # m/s per N
  i: 2.25e-2           # m/s^2 per N (thesis 7.5e-3: the reel-in took 40 s to reach 4 m/s; 5e-2 crashed the kite)
  k_b: 1.0
  k_t: 8.0
upper_force:           # PID with derivative filter holding F <= f_high (thesis)
  p: 2.31e-3           # m/s per N (WinchControllers.jl: 2.304e-4; see scripts/winch_gain_study.py)
  i: 1.2e-2            # m/s^2 per N (WinchControllers.jl's; thesis 1e-3 left 3 kN for seconds after each turn)
  d: 0.0               # m/s per N/s
  n: 15.0              # 1/s, derivative filter
  k_b: 1.0
  k_t: 10.0
