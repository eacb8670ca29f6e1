# Gripper profile: tapered arm, taper angle 9 deg.
# Heavier, bulkier, low-curvature objects (mug, phone, ball); 6.6 N pull-off on flat smooth
# surfaces. Bends more slowly (250 kPa in 1.2 +- 0.11 s) and less tightly than alpha 4.5 deg.
# Wrap pressure 170 kPa: the best pull-off on a curved surface (6.55 N) for this arm.
# Load with octogripper_ros.task.profiles.load_profile(path) -> (TaskConfig, ContactConfig).
description: "alpha 9 deg: heavier objects, wrap 170 kPa, slower inflation"
task:
  attach_timeout_s: 10.0
  seal_settle_s: 1.0        # let the larger suckers seal fully before loading them
  lift_s: 3.0               # heavier objects: slower lift
  lift_service: ""
  transport_s: 4.0
  transport_service: ""
  deliver_s: 0.0
  deliver_service: ""
  arm_timeout_s: 30.0
  wrap_kpa: 170.0
  wrap_s: 2.0               # inflation ~1.2 s plus margin
  wrap_require_pressure: true
  wrap_reached_fraction: 0.95
  wrap_timeout_s: 6.0       # 5x the measured inflation time
  grip_wraps: true
  ambient_tol_kpa: 5.0
  release_s: 2.0            # the bigger chamber vents more slowly
  hold_vacuum_on: [arm_failed, arm_timeout, wrap_timeout]
  max_inflation_kpa: 300.0
  arm_taper_deg: 9.0          # the arm this profile drives (model: object wrap, max_effort)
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
  lost_debounce_s: 0.010    # tapered arm peels sucker by sucker: demand a longer rise
  min_valid_kpa: -105.0
  max_valid_kpa: 100.0
  max_gap_s: 0.25
