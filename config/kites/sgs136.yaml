# Schweizer SGS 1-36 Sprite sailplane: thesis Appendix F.1 (mass properties, geometry, stations;
# the T-tail moved to a conventional tail as the thesis did) and §6.2.2 / Table 6.1 (fuselage).
# Stations: FS from the nose positive aft, BL positive right, WL from cg level positive up (m).
name: sgs136
description: Schweizer SGS 1-36 Sprite (Karadayi 2016, Appendix F.1 and Table 6.1)

mass_properties:
  mass: 396.4397
  Ixx: 1374.7994
  Iyy: 869.0793
  Izz: 2214.0507
  Ixy: 0.0
  Ixz: 66.9774
  Iyz: 0.0

cg: {fs: 1.99864, bl: 0.0, wl: 0.0}

wing:
  span: 14.0726
  taper: 0.45
  root_chord: 1.2802
  dihedral_deg: 4.0
  le_sweep_deg: 1.432
  incidence_deg: 0.0
  leading_edge: {fs: 1.59059, bl: 0.0, wl: 0.0}
  airfoil: FX 61-163      # Wortmann; camber of AeroSandbox's coordinates
  camber_pct: 2.6
  aspect_ratio: 15.16     # b^2/S of the trapezoidal planform
  control: {chord_pct: 7.7, max_deflection_deg: 32.0, rate_limit_deg_s: 200.0, time_constant: 0.05}     # ailerons
  aero_table: sgs136_wing.csv   # config/aero; scripts/generate_aero_tables.py

ht:
  span: 2.414
  taper: 0.742
  root_chord: 0.5669
  dihedral_deg: 0.0
  le_sweep_deg: 5.0
  incidence_deg: -1.9     # the extracted Appendix F.1 reads "1.9": its minus signs were lost (as in
                          # "d_tether 1.0e 6"); with +1.9 no glide below ~26 m/s trims within the
                          # +-20 deg elevator, yet the thesis flew the SGS at 22-25 m/s
  leading_edge: {fs: 5.45859, bl: 0.0, wl: 0.0}
  airfoil: NACA 0012
  camber_pct: 0.0
  aspect_ratio: 4.89
  control: {chord_pct: 34.0, max_deflection_deg: 20.0, rate_limit_deg_s: 200.0, time_constant: 0.05}    # elevator
  aero_table: sgs136_ht.csv   # config/aero; scripts/generate_aero_tables.py

vt:
  span: 1.3198            # fin height h
  taper: 0.69
  root_chord: 0.8
  dihedral_deg: 0.0
  le_sweep_deg: 27.0
  leading_edge: {fs: 5.14990, bl: 0.0, wl: 0.0}
  airfoil: NACA 0012
  camber_pct: 0.0
  aspect_ratio: 1.95      # h^2/S of the single fin
  control: {chord_pct: 45.0, max_deflection_deg: 30.0, rate_limit_deg_s: 200.0, time_constant: 0.05}    # rudder
  aero_table: sgs136_vt.csv   # config/aero; scripts/generate_aero_tables.py

fuselage:                 # thesis Table 6.1
  length: 6.278
  max_diameter: 0.991
  top_area: 2.628
  side_area: 3.342
