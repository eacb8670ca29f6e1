# Parameters of driver_node. Pressures in kPa gauge (names say so); topics carry pascals.
/**:
  ros__parameters:
    port: sim                 # serial port of the regulator board; 'sim' = simulated board
    vacuum_port: ""           # separate vacuum-generator board; '' = same board as 'port'
    baud: 115200
    publish_rate_hz: 100.0
    control_rate_hz: 50.0
    max_inflation_kpa: 250.0  # hard cap 300 kPa is built in
    ramp_kpa_per_s: 2000.0    # 0 -> 250 kPa in 0.125 s: the paper's 4.5 deg arm bends in 0.3 s
    max_dwell_s: 120.0
    vacuum_level_kpa: -80.0
    watchdog_timeout_ms: 500.0
    heartbeat_period_s: 0.1
    ack_timeout_s: 0.2
    retries: 2
    reconnect_period_s: 0.5
    board_model_prefix: octoboard
    ambient_pressure_pa: 101325.0
    pressure_variance_pa2: 90000.0
    frame_id: ""              # '' = <namespace>/octogripper
    autostart: true           # configure (retried until the port opens) and activate at start
    log_reminder_s: 60.0      # a lasting cause is logged once, then reminded this often
    arm_taper_deg: 4.5        # for the arm_shape marker (RViz), computed from the model
    shape_rate_hz: 10.0
    wrap_kpa: 250.0           # octogripper_joint = 1 here (the task profile's wrap pressure)
    sim_scene: sheet
    sim_gripper: alpha_4_5
    sim_noise_kpa: 0.3
    sim_link_path: ""
    sim_seed: -1
    sim_leak_per_s: 0.0
