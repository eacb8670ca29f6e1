# Gripper profile: tapered arm, taper angle 4.5 deg (the reference sheet task gripper).
# Light, thin or small curved objects (sheet, egg, test tube, can). Fully bends to 250 kPa in
# 0.3 +- 0.06 s; at 250 kPa the arm curls into a spiral past its own base (wraps a sheet into a roll).
# Load with octogripper_ros.task.profiles.load_profile(path) -> (TaskConfig, ContactConfig).
description: "alpha 4.5 deg: light thin objects, sheet task timeline (wrap 250 kPa)"
task:
  attach_timeout_s: 10.0
  seal_settle_s: 0.5        # seal at 4 s -> lift at 4.5 s
  lift_s: 2.0               # -> wrap at 6.5 s
  lift_service: ""          # "" = timed; a std_srvs/Trigger service name = ask the arm
  transport_s: 4.0          # 8 s -> 12 s
  transport_service: ""
  deliver_s: 0.0            # the sheet is let go where transport ends
  deliver_service: ""
  arm_timeout_s: 30.0
  wrap_kpa: 250.0
  wrap_s: 1.5               # 6.5 s -> 8 s (inflation itself takes ~0.3 s)
  wrap_require_pressure: true
  wrap_reached_fraction: 0.95
  wrap_timeout_s: 3.0       # 10x the measured inflation time
  grip_wraps: true
  ambient_tol_kpa: 5.0
  release_s: 1.0
  hold_vacuum_on: [arm_failed, arm_timeout, wrap_timeout]
  max_inflation_kpa: 300.0
  arm_taper_deg: 4.5          # the arm this profile drives (model: object wrap, max_effort)
contact:
  settle_window_s: 0.1
  settle_slope_kpa_s: 5.0
  min_learn_s: 0.3
  learn_timeout_s: 3.0
  open_max_kpa: -20.0
  direct_seal_kpa: -68.5
  direct_seal: true
  baseline_tau_s: 1.0
  noise_tau_s: 5.0
  seal_drop_kpa: 2.5
  noise_k: 4.0
  seal_debounce_samples: 2
  seal_debounce_s: 0.001
  lost_drop_kpa: 0.5
  lost_rise_kpa: 6.0
  sealed_tau_s: 0.3
  lost_debounce_samples: 3
  lost_debounce_s: 0.005
  min_valid_kpa: -105.0
  max_valid_kpa: 100.0
  max_gap_s: 0.25
