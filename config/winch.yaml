# The ground winch (MODEL.md §5b): KiteSim's asynchronous machine, thesis Appendix G
# ("winch 8000 RW"), with the machine's rating from which the rotor resistance follows.
gear_ratio: 6.2            # n
drum_radius: 0.1615        # r, m
inertia: 0.328             # kg m^2, lumped at the motor
voltage: 231.0             # u_nom, V (phase)
inductivity: 2.97e-3       # L, H (Appendix G: 2.97 mH)
synchronous_speed_rpm: 1500.0  # omega_sn (Appendix G: speed_nom 4.09 m/s = 1500 rpm * r/n)
rated_speed_rpm: 1460.0
rated_torque: 121.0        # N m
breakdown_torque: 363.0    # N m
coulomb_friction: 3.18     # tau_s, N m
viscous_friction: 0.799    # c_f, N m per m/s
friction_epsilon: 6.0      # rad/s, width of the smooth sign
brake_speed: 0.2           # m/s: |v_set| below this applies the brake
brake_hysteresis: 0.05     # m/s: released only above brake_speed + this
brake_rate: 25.0           # 1/s: braked deceleration a = -25 v_ro
max_acceleration_set: 4.0  # m/s^2: set-point rate limit, applied once per step
max_force: 8000.0          # N (f_max)
