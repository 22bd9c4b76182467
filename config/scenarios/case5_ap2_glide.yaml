# Thesis §7.3.1 case 5: the AP2 gliding in free flight (the thesis used a 1e-6 m tether; here
# there is none), starting in a steady glide at 22 m/s held by the trim elevator.
kite: ap2_thesis
description: thesis case 5, AP2 glide in free flight, v_ref 6.92 m/s
duration: 60.0
rate_hz: 50
environment: {v_ref: 6.92, z_ref: 6.0, profile: fitted}
tether: none
initial: {position: [0.0, 0.0, 300.0], trim_airspeed: 22.0}
record: all
