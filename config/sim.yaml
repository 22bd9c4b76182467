# kite_sim parameters:  kite_sim --ros-args --params-file config/sim.yaml [-p name:=value ...]
# (under a namespace, e.g. -r __ns:=/kite1, the node's name stays kite_sim: /kite1/kite_sim)
/**/kite_sim:
  ros__parameters:
    kite: ap2                   # a name under config/kites or a path
    scenario: ""                # a kite_run scenario: its kite, wind, tether, start, rate and solver
                                # replace the parameters below (the autopilot's scenarios, too)
    rate_hz: 50.0
    time_mode: realtime         # realtime (wall-paced) | fast (as fast as it can) | lockstep (one step
                                # per controller answer); fast and lockstep publish /clock
    command_timeout: 0.25       # s: older commands switch to the failsafe
    failsafe.surfaces: neutral  # neutral | hold
    failsafe.winch: stop        # stop (speed 0: the brake holds) | hold
    record: ""                  # a bag folder to record into, "" for none
    solver: radau_iia           # radau_iia (persistent numba RADAU5) | radau5dae | radau5ode
    environment.v_ref: 6.92     # m/s at z_ref
    environment.z_ref: 6.0
    environment.profile: fitted # power | log | fitted | uniform
    free_flight: false          # true: no tether
    tether.segments: 6
    tether.length: 150.0
    tether.diameter: 0.004
    initial.elevation_deg: 60.0
    initial.azimuth_deg: 0.0
    initial.pitch_deg: 0.0
    initial.height: 200.0       # free flight start height
    # lockstep: step once every topic listed has a command stamped at or after the last published
    # time (a controller answering odom stamps its command with odom's stamp); a controller that
    # only commands the surfaces sets [surfaces]. Silent for `timeout` s of wall time: step anyway.
    lockstep.wait_for: [surfaces, winch]
    lockstep.timeout: 1.0
    lockstep.resend: 0.25       # s: while waiting, the step's messages again (not recorded twice)
