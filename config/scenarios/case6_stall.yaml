# Thesis §7.3.2 case 6: a stall by a slow pull-up. From a steady glide the elevator is pulled
# (trailing edge up) over 25 s; the thesis saw the stall at about 17.5 deg of kite angle of
# attack (21.5 deg at the wing with its 4 deg incidence) and about 8.5 m/s.
kite: ap2_thesis
description: thesis case 6, AP2 stall by a slow pull-up in free flight
duration: 40.0
rate_hz: 50
environment: {v_ref: 6.92, z_ref: 6.0, profile: fitted}
tether: none
initial: {position: [0.0, 0.0, 400.0], trim_airspeed: 22.0}
controls:
  - {t: 5.0}
  - {t: 30.0, elevator_deg: -30.0, ramp: true}
record: all
