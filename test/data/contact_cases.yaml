# The contact detector's behaviour, as a table: every port of the detector runs every case
# (test/test_contact_table.py): task/contact.py, the specification, and the firmware's
# firmware/src/core/contact.c through its host build. test/contact_table.py builds the streams.
#
# A case:
#   name, why        what it shows, and why it matters
#   config           ContactConfig fields that differ from the defaults
#   stream           one part, or a list of parts played one after the other. A part is either
#                    generated or an explicit `samples: [[t_s, kpa], ...]` list (`.nan`, `.inf`
#                    allowed; `[t_s, start]` / `[t_s, stop]` in a list without `steps` start and
#                    stop the detector right there, whatever the times around). Generated: `rate_hz` (1000; it divides the board's 1 ms), samples
#                    from `t0_s` (0) to `end_s`, the line's level from `start_kpa` (0) moved by
#                    `steps`, plus `offset_kpa` (0), Gaussian `noise_kpa` (0.3) drawn with `seed`
#                    (0), `drift_kpa_s` (0) from the first vacuum_on, no samples in `holes_s`
#                    [[from_s, to_s], ...], and `inject` (bad samples while the detector is on:
#                    `{every: N, before: [kpa...]}` at the N-th samples' time before them,
#                    `{every: N, after_dt_ms: [dt...]}` the same value again dt ms later).
#   steps            `{KIND: t_s, to_kpa, tau_s, name}`: from t_s the level approaches to_kpa
#                    with time constant tau_s (0: at once). KIND (default to_kpa, tau_s):
#                      vacuum_on (-60, 0.3)  also starts the detector at t_s
#                      touch (-80, 0.01)  slip (-60, 0.01)  level (to_kpa given, 0.01)
#                      vent (0, 0.05)  also stops the detector
#                      start, stop  the detector only, the line unchanged
#                    Each step is a mark named by its KIND (or `name`) for the expectations.
#   each             a list of part-key overrides: the case runs once per entry
#   expect.events    the decisions in order, all of them: `kind` (ready, sealed, lost), `rule`
#                    (ContactRule), times in ms after the mark `after` (default: the first
#                    step): `within_ms` (the decision), `onset_ms`; `baseline_kpa` (null: none
#                    learned), `level_kpa`, `delta_kpa`, `samples`. A range is [lo, hi].
#   expect.*         at the end of the stream: state, baseline_kpa, noise_kpa, sealed_level_kpa,
#                    seal_threshold_kpa, stats (DetectorStats counters)
#   agree            how close two ports must come on this case: `ms` (decision and onset
#                    times, default 0: the same sample), `kpa` (levels, default 0.01)

cases:
  # ---- seal -------------------------------------------------------------------------------------
  - name: seal_on_open_line
    why: >-
      the open level is learned, a seal is decided a few samples after the touch, its onset
      within a few ms of the true one
    stream:
      end_s: 5.0
      seed: 3
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0, tau_s: 0.005}
    expect:
      events:
        - {kind: ready, rule: settled, within_ms: [300, 1500], baseline_kpa: [-61.0, -59.0]}
        - {kind: sealed, rule: drop, after: touch, within_ms: [1, 20], onset_ms: [-3, 3],
           baseline_kpa: [-61.0, -59.0], delta_kpa: [-20.0, -4.0], samples: [2, 20]}
      state: sealed

  - name: the_onset_is_where_the_fall_passed_a_quarter_of_the_threshold
    why: >-
      a slow touch (tau 50 ms) on a quiet line: the onset is the first sample 0.625 kPa (a quarter
      of the 2.5 kPa seal drop, above 3 sigma) below the open level, the decision the second
      sample 2.5 kPa below
    stream:
      end_s: 5.0
      noise_kpa: 0.05
      seed: 14
      steps:
        - {vacuum_on: 0.5}
        - {touch: 4.0, tau_s: 0.05}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch, within_ms: [7, 9], onset_ms: [2, 2]}

  - name: one_period_debounce_decides_on_the_second_sample
    why: >-
      2 samples over 1 ms at 1 kHz is met by the second sample below, whatever the float
      rounding of k/1000 - (k-1)/1000
    config: {seal_debounce_samples: 2, seal_debounce_s: 0.001}
    stream:
      end_s: 5.0
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0, tau_s: 0.005}
    each: [{seed: 0}, {seed: 1}, {seed: 2}, {seed: 3}]
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch, within_ms: [1, 10], samples: 2}

  - name: a_hole_in_the_data_restarts_the_debounce
    why: >-
      evidence across a gap longer than max_gap_s (0.25 s) is no evidence; the run starts over
    config: {seal_debounce_samples: 3, seal_debounce_s: 0.02}
    stream:
      rate_hz: 100
      end_s: 6.0
      noise_kpa: 0.1
      holes_s: [[4.02, 4.30]]
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch, within_ms: [320, 320], samples: 3}

  - name: a_gap_of_max_gap_s_is_no_hole
    why: >-
      the gap rule at its limit, either side, to the millisecond (times are compared to the
      microsecond, so float seconds and whole ms agree): 250 ms between two samples keeps the
      run, 251 ms restarts it
    config: {seal_debounce_samples: 3, seal_debounce_s: 0.002}
    stream:
      end_s: 5.0
      noise_kpa: 0.1
      holes_s: [[4.002, 4.251]]
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch, within_ms: [251, 251], samples: 3}

  - name: a_gap_1_ms_over_max_gap_s_is_a_hole
    why: >-
      the other side of the limit: 251 ms between two samples, and the run starts over
    config: {seal_debounce_samples: 3, seal_debounce_s: 0.002}
    stream:
      end_s: 5.0
      noise_kpa: 0.1
      holes_s: [[4.002, 4.252]]
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch, within_ms: [254, 254], samples: 3}

  # ---- false alarms -----------------------------------------------------------------------------
  - name: no_false_seal_on_noise
    why: >-
      100 000 samples of an open line with 0.3 kPa of noise give nothing but the open level
    stream:
      steps:
        - {vacuum_on: 0.0}
    each:
      - {rate_hz: 100, end_s: 1000.0, seed: 0}
      - {rate_hz: 100, end_s: 1000.0, seed: 1}
      - {rate_hz: 100, end_s: 1000.0, seed: 2}
      - {rate_hz: 1000, end_s: 100.0, seed: 0}
      - {rate_hz: 1000, end_s: 100.0, seed: 1}
      - {rate_hz: 1000, end_s: 100.0, seed: 2}
    expect:
      events:
        - {kind: ready, rule: settled}
      state: open

  - name: leak_drift_and_offset_are_followed
    why: >-
      an open level creeping 0.2 kPa/s deeper for 60 s (12 kPa) moves the baseline, not a seal
    stream:
      end_s: 60.0
      seed: 5
      offset_kpa: 1.0
      drift_kpa_s: -0.2
      steps:
        - {vacuum_on: 0.0}
    expect:
      events:
        - {kind: ready, rule: settled}
      state: open
      baseline_kpa: [-72.0, -70.0]

  - name: noisy_line_raises_the_thresholds
    why: >-
      on a 2 kPa line the learned noise sets the seal threshold (4 sigma), so noise seals nothing
    stream:
      end_s: 100.0
      noise_kpa: 2.0
      seed: 11
      steps:
        - {vacuum_on: 0.0}
    expect:
      events:
        - {kind: ready}
      state: open
      noise_kpa: [1.5, 2.5]
      seal_threshold_kpa: [6.0, 10.0]

  - name: no_chatter_at_the_seal_threshold
    why: >-
      noise straddling the seal threshold (the learned -60 less 2.5 kPa) for 20 s seals once
    stream:
      end_s: 22.0
      seed: 20
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -60.0, tau_s: 0}
        - {level: 2.0, to_kpa: -62.5, tau_s: 0, name: at_threshold}
    expect:
      events:
        - {kind: ready, rule: settled, baseline_kpa: [-60.1, -59.9]}
        - {kind: sealed, rule: drop, after: at_threshold}
      state: sealed

  - name: no_chatter_between_the_thresholds
    why: >-
      sealed shallowly, then hovering 30 s in the 2 kPa band between the seal and back-open
      levels, it stays sealed
    stream:
      end_s: 32.0
      seed: 26
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -60.0, tau_s: 0}
        - {level: 2.0, to_kpa: -63.0, tau_s: 0, name: deep}
        - {level: 3.0, to_kpa: -61.5, tau_s: 0, name: band}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed, rule: drop, after: deep, within_ms: [1, 20]}
      state: sealed

  - name: rate_changes_are_followed_by_the_baseline
    why: >-
      the drift tracking takes each sample's own interval: after a 0.5 s hole in the data, in
      which the open level moved 1.5 kPa, the baseline moves 40 % of the way at once
    stream:
      end_s: 3.05
      noise_kpa: 0.05
      holes_s: [[2.5, 3.0]]
      steps:
        - {vacuum_on: 0.0}
        - {level: 2.7, to_kpa: -61.5, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled}
      state: open
      baseline_kpa: [-60.8, -60.4]

  # ---- lost -------------------------------------------------------------------------------------
  - name: slip_is_lost_and_the_open_level_relearned
    why: >-
      the rise criterion fires before the line is back open, then the open level is learned
    stream: &slip
      rate_hz: 1000
      end_s: 6.0
      seed: 7
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0}
        - {slip: 5.0}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop}
        - {kind: lost, rule: rise, after: slip, within_ms: [1, 20], delta_kpa: [6.0, 20.0]}
        - {kind: ready, rule: settled, after: slip, baseline_kpa: [-60.5, -59.5]}
      state: open

  - name: slip_is_lost_at_100_hz
    why: >-
      the same at the default telemetry rate, within five periods
    stream: {<<: *slip, rate_hz: 100}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop}
        - {kind: lost, rule: rise, after: slip, within_ms: [1, 50], delta_kpa: [6.0, 20.0]}
        - {kind: ready, rule: settled, after: slip, baseline_kpa: [-60.5, -59.5]}
      state: open

  - name: shallow_seal_lost_back_at_the_open_level
    why: >-
      a seal 4 kPa deep ends when the line is back within lost_drop_kpa of the open level,
      before it has risen lost_rise_kpa: open again on the known baseline, nothing relearned
    stream:
      end_s: 6.0
      seed: 12
      steps:
        - {vacuum_on: 0.5}
        - {touch: 4.0, to_kpa: -64.0}
        - {slip: 5.0}
    expect:
      events:
        - {kind: ready, rule: settled}
        - {kind: sealed, rule: drop, after: touch}
        - {kind: lost, rule: back_open, after: slip, within_ms: [1, 60],
           baseline_kpa: [-60.5, -59.5]}
      state: open

  - name: reseal_after_lost
    why: >-
      the same line re-attached a second later seals again
    stream:
      - {end_s: 6.0, seed: 8, steps: [{vacuum_on: 2.0}, {touch: 4.0}, {slip: 5.0}]}
      - t0_s: 6.0
        end_s: 8.0
        seed: 9
        steps:
          - {level: 5.9, to_kpa: -60.0, tau_s: 0.001}
          - {touch: 7.0, name: touch_again}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
        - {kind: lost, after: slip}
        - {kind: ready, after: slip}
        - {kind: sealed, rule: drop, after: touch_again, within_ms: [1, 20]}
      state: sealed

  - name: no_chatter_at_the_lost_threshold
    why: >-
      just short of back-open, noisy, for 20 s: lost once by the rise rule, the new level
      learned, no re-seal
    stream:
      end_s: 25.0
      seed: 22
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0}
        - {level: 5.0, to_kpa: -61.0, tau_s: 0, name: short_of_open}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
        - {kind: lost, rule: rise, after: short_of_open}
        - {kind: ready, after: short_of_open, baseline_kpa: [-61.2, -60.8]}
      state: open
      baseline_kpa: [-61.3, -60.7]

  - name: partial_rise_is_not_lost
    why: >-
      a rise of 4 kPa, short of the lost threshold (6) but over half of it, for 5 s keeps the
      seal, and the sealed level is not tracked up toward it (it would soon call a rise lost)
    stream:
      end_s: 10.0
      seed: 24
      steps:
        - {vacuum_on: 1.0}
        - {touch: 3.0}
        - {level: 5.0, to_kpa: -76.0, tau_s: 0, name: partial}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
      state: sealed
      sealed_level_kpa: [-80.5, -79.5]

  - name: caught_again_straight_after_a_slip
    why: >-
      the object slips off and is caught again 20 ms later: after the rise lost the detector
      learns afresh, and a direct seal needs a closed window of the new learning for its noise
      (the first holds the catch itself, too scattered: the second, 200 ms after the lost)
    stream:
      end_s: 6.0
      seed: 15
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0}
        - {slip: 5.0, tau_s: 0.002}
        - {touch: 5.02, tau_s: 0.002, name: caught}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
        - {kind: lost, rule: rise, after: slip, within_ms: [1, 15]}
        - {kind: sealed, rule: pull_down, after: caught, within_ms: [150, 230],
           baseline_kpa: null}
      state: sealed

  - name: vent_stops_the_detector
    why: >-
      vacuum off forgets everything; the vent's rise is no lost
    stream:
      end_s: 6.0
      seed: 13
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0}
        - {vent: 5.0}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
      state: "off"
      baseline_kpa: null

  # ---- learning ---------------------------------------------------------------------------------
  - name: sealed_at_vacuum_on
    why: >-
      suckers already on the surface: sealed during the pull-down, without waiting for it to
      settle; after the slip the open level it never saw is learned
    stream:
      end_s: 4.0
      seed: 30
      steps:
        - {vacuum_on: 2.0}
        - {touch: 2.05}
        - {slip: 3.5}
    expect:
      events:
        - {kind: sealed, rule: pull_down, after: touch, within_ms: [0, 200], baseline_kpa: null}
        - {kind: lost, rule: rise, after: slip}
        - {kind: ready, rule: settled, after: slip, within_ms: [1, 500],
           baseline_kpa: [-60.5, -59.5]}
      state: open

  - name: direct_seal_at_the_shallowest_sealed_level
    why: >-
      vacuum on with the suckers on the surface, the shallowest sealed level (-72 + 1)
    stream: &direct
      end_s: 4.0
      seed: 32
      offset_kpa: 1.0
      steps:
        - {vacuum_on: 1.0, to_kpa: -72.0}
    expect:
      events:
        - {kind: sealed, rule: pull_down, baseline_kpa: null}
      state: sealed

  - name: direct_seal_at_the_deepest_sealed_level
    why: >-
      the deepest sealed level (-85 - 1)
    stream: {<<: *direct, offset_kpa: -1.0, steps: [{vacuum_on: 1.0, to_kpa: -85.0}]}
    expect:
      events:
        - {kind: sealed, rule: pull_down, baseline_kpa: null}
      state: sealed

  - name: direct_seal_on_a_noisy_line_waits_for_the_settled_level
    why: >-
      on a 2 kPa line the shallowest sealed level (-72 + 1) is not clearly below the direct-seal
      level less 4 sigma while it falls; decided once the level settles
    stream: {<<: *direct, noise_kpa: 2.0}
    expect:
      events:
        - {kind: sealed, rule: vacuum_on, baseline_kpa: null}
      state: sealed

  - name: deepest_open_level_is_no_seal
    why: >-
      the deepest open level (-65 - 1) is learned as open
    stream: {<<: *direct, offset_kpa: -1.0, steps: [{vacuum_on: 1.0, to_kpa: -65.0}]}
    expect:
      events:
        - {kind: ready, rule: settled, baseline_kpa: [-67.0, -64.0]}
      state: open
      baseline_kpa: [-66.5, -65.5]

  - name: shallowest_open_level_is_no_seal
    why: >-
      the shallowest open level (-50 + 1)
    stream: {<<: *direct, steps: [{vacuum_on: 1.0, to_kpa: -50.0}]}
    expect:
      events:
        - {kind: ready, rule: settled, baseline_kpa: [-50.0, -47.0]}
      state: open
      baseline_kpa: [-49.5, -48.5]

  - name: three_windows_are_needed_even_without_a_minimum_learning_time
    why: >-
      with min_learn_s 0 a line already at its open level is learned at the third closed window
      (the slope is taken across three), not before
    config: {min_learn_s: 0.0}
    stream:
      end_s: 1.0
      seed: 16
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -60.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled, within_ms: [302, 302], samples: 101}

  - name: settled_wins_over_the_learn_timeout
    why: >-
      a window that closes both settled and at the learn timeout is reported settled (windows
      close 101 ms apart at 1 kHz: the first at or after 1.111 s is at 1.211 s, the timeout)
    config: {min_learn_s: 1.111, learn_timeout_s: 1.211}
    stream:
      end_s: 2.0
      seed: 17
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -60.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: settled, within_ms: [1211, 1211]}

  - name: a_line_that_dipped_is_not_settled
    why: >-
      three windows that end where they began (-50, -51.2, -50 kPa) are flat across, but each
      step is 12 kPa/s, over twice the settle slope: not settled until three flat windows
    stream:
      end_s: 1.0
      noise_kpa: 0.05
      seed: 18
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -50.0, tau_s: 0}
        - {level: 0.101, to_kpa: -51.2, tau_s: 0, name: dip}
        - {level: 0.202, to_kpa: -50.0, tau_s: 0, name: back}
    expect:
      events:
        - {kind: ready, rule: settled, within_ms: [504, 504], baseline_kpa: [-50.1, -49.9]}

  - name: direct_seal_switched_off
    why: >-
      with direct_seal false a deep level is an open level
    config: {direct_seal: false}
    stream:
      end_s: 3.0
      seed: 33
      steps:
        - {vacuum_on: 1.0, to_kpa: -80.0}
    expect:
      events:
        - {kind: ready, rule: settled, baseline_kpa: [-81.0, -79.0]}
      state: open

  - name: no_vacuum_stays_learning
    why: >-
      a line that never pulls below open_max_kpa learns nothing
    stream:
      rate_hz: 100
      end_s: 10.0
      seed: 31
      steps:
        - {start: 0.0}
        - {level: 0.0, to_kpa: -1.0, tau_s: 0}
    expect:
      events: []
      state: learning
      baseline_kpa: null

  - name: unsettled_line_is_taken_after_the_learn_timeout
    why: >-
      a line still falling 8 kPa/s at learn_timeout_s gives its last window as the open level
    stream:
      rate_hz: 100
      end_s: 3.2
      noise_kpa: 0.0
      drift_kpa_s: -8.0
      steps:
        - {vacuum_on: 0.0, to_kpa: -40.0, tau_s: 0}
    expect:
      events:
        - {kind: ready, rule: learn_timeout, within_ms: [3000, 3200]}
      state: open

  # ---- input ------------------------------------------------------------------------------------
  - name: bad_samples_are_counted_and_change_nothing
    why: >-
      NaN, inf and out-of-range values, repeated and backward times are ignored and counted;
      the decisions are those of the clean stream
    stream:
      end_s: 5.0
      seed: 40
      steps:
        - {vacuum_on: 2.0}
        - {touch: 4.0}
      inject:
        - {every: 97, before: [.nan, .inf, -.inf, -500.0, 101.0]}
        - {every: 89, after_dt_ms: [0, -500]}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed, rule: drop, after: touch, within_ms: [1, 20]}
      state: sealed
      # 31 samples are the 97th (2037..4947), 34 the 89th (2047..4984) while the detector is on
      stats: {rejected_nonfinite: 93, rejected_range: 62, rejected_time: 68, ignored_off: 2000,
              accepted: 3000}

  - name: off_ignores_samples
    why: >-
      before start and after stop nothing is decided or learned; the samples are counted
    stream:
      samples: [[0.0, -80.0], [2.0, -80.0]]
      steps:
        - {start: 1.0}
        - {stop: 1.5}
    expect:
      events: []
      state: "off"
      baseline_kpa: null
      stats: {ignored_off: 2, accepted: 0}

  - name: a_sample_from_before_the_start_is_refused
    why: >-
      the first sample after start(t) stamped before t is a stale one: refused and counted
    stream:
      samples: [[1.0, start], [0.5, -60.0], [1.0, -60.0], [1.001, -60.0], [1.001, -60.0]]
    expect:
      events: []
      state: learning
      stats: {rejected_time: 2, accepted: 2}

  - name: start_resets_after_the_clock_jumps_back
    why: >-
      a restarted clock (sim time from 0 again) is accepted after stop and start
    stream:
      - {rate_hz: 100, t0_s: 2.0, end_s: 5.0, seed: 41,
         steps: [{vacuum_on: 2.0}, {touch: 4.0}, {stop: 5.0}]}
      - {rate_hz: 100, end_s: 5.0, seed: 41,
         steps: [{vacuum_on: 2.0, name: on_again}, {touch: 4.0, name: touch_again}]}
    expect:
      events:
        - {kind: ready}
        - {kind: sealed}
        - {kind: ready, after: on_again}
        - {kind: sealed, after: touch_again, within_ms: [1, 30]}
      state: sealed
