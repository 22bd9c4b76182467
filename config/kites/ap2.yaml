# Ampyx Power AP2 PowerPlane as it flew its 2017 pumping cycles (docs/validation.md): the
# thesis' geometry (Appendix A, ap2.yaml), with the mass and inertia of the aircraft of those
# flights and the physics the thesis' model leaves out (docs/model.md §3.8).
# Calibrated: the values at the end.
# Stations: FS from the nose positive aft, BL positive right, WL from cg level positive up (m).
# Angles in degrees.
name: ap2
description: Ampyx Power AP2 as flown in 2017 (mass and inertia of Malz et al. 2019; tail
  downwash, fin sidewash, thin-aerofoil flaps, non-lifting parts' drag)

# Malz, Koenemann, Sieberling, Gros, Renewable Energy 140 (2019) 1004-1011, as awebox's
# opts/kite_data/ampyx_data.py has them: the aircraft validated on flight FC114
mass_properties:          # kg, kg m^2, about the cg in the body frame
  mass: 36.8
  Ixx: 25.0
  Iyy: 32.0
  Izz: 56.0
  Ixy: 0.0
  Ixz: 0.47
  Iyz: 0.0

corrections:
  tail_downwash: 1.2425  # fitted; the prior's source: the elliptic wing's far field: eps = 2 C_L / (pi AR)
  tail_dynamic_pressure_ratio: 0.8  # fitted; the prior's source: Etkin & Reid's typical tail in a wing's wake
  # eta_v (1 - d sigma / d beta): the identified C_n,beta 0.058 (Licitra et al. 2019) over the
  # model's 0.104 with a bare fin (docs/validation.md, Stability derivatives)
  fin_dynamic_pressure_ratio: 0.7766  # fitted
  # C_D0 of the identified AP2 polar (Licitra 2014, as awebox has it: 0.0273 at C_L 0.53)
  # less the surfaces' own profile drag in this model: fuselage pod, tail boom, gear
  parasite_drag_area: 0.08  # fitted

cg: {fs: 1.696, bl: 0.0, wl: 0.0}

wing:
  span: 5.5               # tip to tip
  taper: 0.667            # c_tip / c_root
  root_chord: 0.666
  dihedral_deg: 4.8326  # fitted
  le_sweep_deg: 1.15617604970478
  incidence_deg: 4.0
  leading_edge: {fs: 1.487, bl: 0.0, wl: 0.0}
  airfoil: NACA 4414      # stand-in for the unpublished FDD14 (4 % camber, ~14 % thickness)
  camber_pct: 4.0
  aspect_ratio: 9.91      # b^2/S, as the thesis used for Kirke's AR factors
  control: {chord_pct: 8.2, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05, effectiveness: 2.0}     # ailerons
  aero_table: ap2_wing.csv   # config/aero; scripts/generate_aero_tables.py

ht:
  span: 1.35
  taper: 1.0
  root_chord: 0.29
  dihedral_deg: 0.0
  le_sweep_deg: 0.0
  incidence_deg: 1.3483  # fitted
  leading_edge: {fs: 3.532, bl: 0.0, wl: 0.0}
  airfoil: NACA 0012
  camber_pct: 0.0
  aspect_ratio: 4.66
  # elevator; Glauert's thin aerofoil: tau 0.60 for its 24 % chord (the flat plate: 0.24)
  control: {chord_pct: 24.0, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05, flap_model: thin_aerofoil, effectiveness: 0.6}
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

# fitted by scripts/calibrate_kite.py on ap2_fc114_reel_out.csv (--tether model --winch kinematic, 100 evaluations);
# 4 of 8 values at a bound (docs/validation.md)
#   ht.incidence_deg = 1.348  (bounds [-3, 3], prior 0)
#   corrections.tail_downwash = 1.242  (bounds [0.5, 1.5], prior 1)
#   corrections.tail_dynamic_pressure_ratio = 0.8  (bounds [0.8, 1], prior 0.9)
#   ht.control.effectiveness = 0.6  (bounds [0.6, 1.2], prior 1)
#   wing.control.effectiveness = 2  (bounds [0.5, 2], prior 1)
#   corrections.fin_dynamic_pressure_ratio = 0.7766  (bounds [0.4, 1], prior 0.56)
#   corrections.parasite_drag_area = 0.08  (bounds [0, 0.08], prior 0.04)
#   wing.dihedral_deg = 4.833  (bounds [0, 6], prior 2.2)
