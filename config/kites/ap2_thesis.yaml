# Ampyx Power AP2 PowerPlane: thesis Appendix A (mass properties, geometry, stations) and
# Appendix B / §5.2 (airfoils). Stations: FS from the nose positive aft, BL positive right,
# WL from cg level positive up (m). Angles in degrees.
name: ap2_thesis
description: Ampyx Power AP2 PowerPlane (Karadayi 2016, Appendix A)

mass_properties:          # kg, kg m^2, about the cg in the body frame
  mass: 33.01
  Ixx: 37.75
  Iyy: 21.73
  Izz: 59.24
  Ixy: 0.0
  Ixz: 0.47
  Iyz: 0.0

cg: {fs: 1.696, bl: 0.0, wl: 0.0}

wing:
  span: 5.5               # tip to tip
  taper: 0.667            # c_tip / c_root
  root_chord: 0.666
  dihedral_deg: 0.0
  le_sweep_deg: 1.15617604970478
  incidence_deg: 4.0
  leading_edge: {fs: 1.487, bl: 0.0, wl: 0.0}
  airfoil: NACA 4414      # stand-in for the unpublished FDD14 (4 % camber, ~14 % thickness)
  camber_pct: 4.0
  aspect_ratio: 9.91      # b^2/S, as the thesis used for Kirke's AR factors
  control: {chord_pct: 8.2, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05}     # ailerons
  aero_table: ap2_wing.csv   # config/aero; scripts/generate_aero_tables.py

ht:
  span: 1.35
  taper: 1.0
  root_chord: 0.29
  dihedral_deg: 0.0
  le_sweep_deg: 0.0
  incidence_deg: 0.0
  leading_edge: {fs: 3.532, bl: 0.0, wl: 0.0}
  airfoil: NACA 0012
  camber_pct: 0.0
  aspect_ratio: 4.66
  control: {chord_pct: 24.0, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05}    # elevator
  aero_table: ap2_ht.csv   # config/aero; scripts/generate_aero_tables.py

vt:
  span: 0.65              # fin height h; eq 5.1 uses b = 2h (fin and its mirror image)
  taper: 0.7
  root_chord: 0.4
  dihedral_deg: 0.0
  le_sweep_deg: 2.6425452932398
  leading_edge: {fs: 3.499, bl: 0.0, wl: 0.0}
  airfoil: NACA 0012
  camber_pct: 0.0
  aspect_ratio: 1.91      # h^2/S of the single fin
  control: {chord_pct: 34.0, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05}    # rudder
  aero_table: ap2_vt.csv   # config/aero; scripts/generate_aero_tables.py
