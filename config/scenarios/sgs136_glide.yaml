# The SGS 1-36 sailplane gliding in free flight, as in the thesis' validation (§6.3), starting
# in a steady glide at 25 m/s held by the trim elevator.
kite: sgs136
description: SGS 1-36 glide in free flight, v_ref 6.92 m/s
duration: 60.0
rate_hz: 50
environment: {v_ref: 6.92, z_ref: 6.0, profile: fitted}
tether: none
initial: {position: [0.0, 0.0, 500.0], trim_airspeed: 25.0}
record: all
