# Pumping cycles flown by the autopilot (issue 9) with the calibrated AP2 in the conditions of
# flight FC114 (docs/validation.md): strong wind at altitude (about 12.5 m/s at 200 m, FC114's
# 12.8 at 150-220 m), the tether pumped between 330 and 490 m (FC114: 330-488 m), figures of
# eight at 18-38 deg elevation while reeling out, a climb out of the power zone, a depowered
# reel-in high in the window.
kite: ap2
description: AP2 pumping cycles by the autopilot, v_ref 9.3 m/s (12.5 m/s at 200 m)
duration: 650.0
rate_hz: 50
environment: {v_ref: 9.3, z_ref: 6.0, profile: fitted}
# FC114's tether, as awebox's AP2 examples have it (the toolbox of Malz et al. 2019, whose model
# was validated on this flight): 2 mm, C_D 1.2, 4.6 g/m; its EA and damping the thesis'
# tether's for the quarter of its cross-section (the same rope)
tether: {segments: 6, length: 330.0, diameter: 0.002, drag_coefficient: 1.2, density: 1464.0,
         unit_stiffness: 153650.0, unit_damping: 118.25}
# the kite starts crosswind at 25 m/s over the ground with the drum at rest (at 30 m/s the
# launch pulled 2.9 kN, past the band's 2.75 kN, before the winch was up to speed)
initial: {elevation_deg: 27.0, azimuth_deg: 0.0, course_deg: 90.0, speed: 25.0, angle_of_attack_deg: 5.0}
autopilot:                       # the shipped autopilot (control/autopilot.py), pumping
  cycle: {enabled: true, min_length: 330.0, max_length: 490.0}
record: all
