# Thesis §7.1 case 1: strong wind, tethered, not manoeuvring; the particle model's mass
# properties under up to ~20x the kite's weight of lift. Winch braked.
kite: ap2_thesis
description: thesis case 1, v_ref 35 m/s, tethered, no manoeuvre (rigidity)
duration: 60.0
rate_hz: 50
environment: {v_ref: 35.0, z_ref: 6.0, profile: fitted}
tether: {segments: 6, diameter: 0.004, length: 150.0}
initial: {elevation_deg: 60.0, azimuth_deg: 0.0, pitch_deg: 0.0}
controls:
  - {t: 0.0, aileron_deg: 0.0, elevator_deg: 0.0, rudder_deg: 0.0, winch_speed: 0.0}
record: all
