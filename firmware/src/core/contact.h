/* The contact detector on the board: the vacuum line's samples in, ready / sealed / lost
 * decisions out. A port of octogripper_ros/task/contact.py (the specification; its docstring
 * says how it decides), rule for rule, in 32-bit floats, with no allocation and a fixed state
 * (sizeof(contact_t), with CONTACT_HISTORY samples for the onset estimate). Times are the
 * board's whole milliseconds (uint32, wrap-safe differences); spans are compared to them as
 * the specification compares float seconds, to the microsecond. test/test_contact_table.py
 * runs this file (through the host build) and contact.py over the same table of cases,
 * test/data/contact_cases.yaml, and holds the names below to the Python ones. */
#ifndef OCTO_CONTACT_H
#define OCTO_CONTACT_H

#include <stdbool.h>
#include <stdint.h>

/* ContactDetector.HISTORY: recent samples the onset walk may go back over. */
#define CONTACT_HISTORY 256

/* ContactConfig, field for field, in its order and with its names (test_contact_c.py). */
typedef struct {
    float settle_window_s;
    float settle_slope_kpa_s;
    float min_learn_s;
    float learn_timeout_s;
    float open_max_kpa;
    float direct_seal_kpa;
    bool direct_seal;
    float baseline_tau_s;
    float noise_tau_s;
    float seal_drop_kpa;
    float noise_k;
    uint16_t seal_debounce_samples;
    float seal_debounce_s;
    float lost_drop_kpa;
    float lost_rise_kpa;
    float sealed_tau_s;
    uint16_t lost_debounce_samples;
    float lost_debounce_s;
    float min_valid_kpa;
    float max_valid_kpa;
    float max_gap_s;
} contact_config_t;

/* ContactState, ContactEventKind and ContactRule, in their orders. */
enum { CONTACT_STATE_OFF, CONTACT_STATE_LEARNING, CONTACT_STATE_OPEN, CONTACT_STATE_SEALED };
enum { CONTACT_EVENT_READY, CONTACT_EVENT_SEALED, CONTACT_EVENT_LOST };
enum {
    CONTACT_RULE_SETTLED,
    CONTACT_RULE_LEARN_TIMEOUT,
    CONTACT_RULE_DROP,
    CONTACT_RULE_PULL_DOWN,
    CONTACT_RULE_VACUUM_ON,
    CONTACT_RULE_BACK_OPEN,
    CONTACT_RULE_RISE,
};

/* ContactEvent without its text: the host writes the words. */
typedef struct {
    uint8_t kind; /* CONTACT_EVENT_* */
    uint8_t rule; /* CONTACT_RULE_* */
    bool has_baseline;
    uint32_t t_ms;
    uint32_t onset_ms;
    float baseline_kpa; /* when has_baseline */
    float level_kpa;
    float delta_kpa;
    uint32_t samples;
} contact_event_t;

/* DetectorStats. */
typedef struct {
    uint32_t accepted;
    uint32_t rejected_nonfinite;
    uint32_t rejected_range;
    uint32_t rejected_time;
    uint32_t ignored_off;
} contact_stats_t;

/* A learning window: sums for a straight-line fit, times from t0 in s, levels from v0. */
typedef struct {
    uint32_t t0_ms;
    uint32_t t_last_ms;
    uint32_t n;
    float v0;
    float st, stt, sv, svv, stv;
} contact_window_t;

/* A closed window: what the slope and noise need of it. */
typedef struct {
    uint32_t t0_ms;
    float t_mid_s; /* after t0 */
    float mean;
    float sigma; /* residual scatter about the fitted line */
} contact_closed_t;

/* The debounce run: the samples meeting a decision's condition, as a count, a first time and
 * a sum (the specification keeps the samples; only these are read of them). */
typedef struct {
    uint32_t count;
    uint32_t onset_ms;
    float sum_kpa;
} contact_run_t;

/* 1 - exp(-dt / tau), kept for the last dt (the samples come at one rate). */
typedef struct {
    uint32_t dt_ms;
    float alpha;
} contact_decay_t;

typedef struct {
    contact_config_t cfg;
    /* spans of the configuration in whole ms: a span meets a limit at >= *_ms ... */
    uint32_t settle_window_ms, min_learn_ms, learn_timeout_ms, seal_debounce_ms,
        lost_debounce_ms;
    uint32_t max_gap_ms; /* ... and exceeds max_gap_s at > max_gap_ms */
    contact_stats_t stats;
    uint8_t state; /* CONTACT_STATE_* */
    bool has_last, has_baseline, has_noise, in_window;
    uint32_t t_start_ms;
    uint32_t last_ms;
    float baseline_kpa;
    float noise_kpa;
    float sealed_level_kpa;
    contact_window_t window;
    contact_closed_t closed[3]; /* the last closed windows, oldest first */
    uint8_t n_closed;
    contact_run_t run;
    contact_decay_t baseline_decay, noise_decay, sealed_decay;
    uint16_t history_at, history_n; /* next slot, samples held */
    uint32_t history_ms[CONTACT_HISTORY];
    float history_kpa[CONTACT_HISTORY];
} contact_t;

/* ContactConfig(): the defaults. */
void contact_config_default(contact_config_t *cfg);

/* A detector that is off, with this configuration (already checked, as ContactConfig checks
 * it) and zeroed counters. */
void contact_init(contact_t *c, const contact_config_t *cfg);

/* Vacuum switched on at t_ms: forget everything and learn the open level afresh. */
void contact_start(contact_t *c, uint32_t t_ms);

/* Vacuum switched off. */
void contact_stop(contact_t *c);

/* One sample; true when it completed a decision, written to *ev. */
bool contact_update(contact_t *c, uint32_t t_ms, float kpa, contact_event_t *ev);

/* The effective seal drop and lost rise (configured floors, raised on a noisy line). */
float contact_seal_threshold(const contact_t *c);
float contact_lost_rise_threshold(const contact_t *c);

#endif
