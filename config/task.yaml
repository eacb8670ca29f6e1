# Parameters of task_node. Timings, pressures and detector settings live in the gripper
# profile (config/profiles/<profile>.yaml).
/**:
  ros__parameters:
    profile: alpha_4_5
    grip_timeout_s: 30.0
    tick_rate_hz: 50.0
    link_timeout_s: 1.0       # the driver reports a lost serial link at once; this catches a silent driver
    ambient_pressure_pa: 101325.0
    joy_bend_button: 0
    joy_suction_button: 1
    object_radius_mm: 0.0     # > 0: wrap pressure from the model for this object size
