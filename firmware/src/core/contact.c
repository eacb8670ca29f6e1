/* The contact detector: octogripper_ros/task/contact.py rule for rule (see contact.h). The
 * functions are named after the specification's methods, in its order. */
#include "contact.h"

#include <math.h>
#include <string.h>

void contact_config_default(contact_config_t *cfg)
{
    *cfg = (contact_config_t){
        .settle_window_s = 0.1f,
        .settle_slope_kpa_s = 5.0f,
        .min_learn_s = 0.3f,
        .learn_timeout_s = 3.0f,
        .open_max_kpa = -20.0f,
        .direct_seal_kpa = -68.5f,
        .direct_seal = true,
        .baseline_tau_s = 1.0f,
        .noise_tau_s = 5.0f,
        .seal_drop_kpa = 2.5f,
        .noise_k = 4.0f,
        .seal_debounce_samples = 2,
        .seal_debounce_s = 0.001f,
        .lost_drop_kpa = 0.5f,
        .lost_rise_kpa = 6.0f,
        .sealed_tau_s = 0.3f,
        .lost_debounce_samples = 3,
        .lost_debounce_s = 0.005f,
        .min_valid_kpa = -105.0f,
        .max_valid_kpa = 100.0f,
        .max_gap_s = 0.25f,
    };
}

/* --- spans in whole ms, compared as the specification compares seconds (to the us) ------ */

static uint32_t ms_clamped(float ms)
{
    if (!(ms > 0.0f))
        return 0;
    return ms >= 4294967040.0f ? UINT32_MAX : (uint32_t)ms;
}

/* The shortest span in ms that is at_least(span, limit_s): span >= limit_s - 1 us. */
static uint32_t at_least_ms(float limit_s) { return ms_clamped(ceilf(limit_s * 1000.0f - 0.001f)); }

/* The longest span in ms that is not longer_than(span, limit_s): span <= limit_s + 1 us. */
static uint32_t longest_ms(float limit_s) { return ms_clamped(floorf(limit_s * 1000.0f + 0.001f)); }

/* --- the evidence: learning windows and debounce runs (contact_evidence.py) -------------- */

static void window_start(contact_window_t *w, uint32_t t_ms, float v)
{
    memset(w, 0, sizeof(*w));
    w->t0_ms = w->t_last_ms = t_ms;
    w->v0 = v; /* the sums are taken about the first level: float32 keeps the scatter */
}

static void window_add(contact_window_t *w, uint32_t t_ms, float v)
{
    float x = (float)(t_ms - w->t0_ms) * 0.001f;
    float u = v - w->v0;
    w->n++;
    w->st += x;
    w->stt += x * x;
    w->sv += u;
    w->svv += u * u;
    w->stv += x * u;
    w->t_last_ms = t_ms;
}

static float window_mean(const contact_window_t *w) { return w->v0 + w->sv / (float)w->n; }

static float window_residual_sigma(const contact_window_t *w)
{
    if (w->n < 3)
        return 0.0f;
    float n = (float)w->n;
    float ctt = w->stt - w->st * w->st / n;
    float cvv = w->svv - w->sv * w->sv / n;
    float ctv = w->stv - w->st * w->sv / n;
    float ssr = cvv - (ctt > 0.0f ? ctv * ctv / ctt : 0.0f);
    return sqrtf((ssr > 0.0f ? ssr : 0.0f) / (n - 2.0f));
}

/* Mean level change per second from closed window a to the later b. */
static float slope(const contact_closed_t *a, const contact_closed_t *b)
{
    float dt = (float)(int32_t)(b->t0_ms - a->t0_ms) * 0.001f + (b->t_mid_s - a->t_mid_s);
    return (b->mean - a->mean) / (dt > 1e-9f ? dt : 1e-9f);
}

/* EvidenceRun.extend: true once the run holds `samples` samples over `span_ms`. */
static bool run_extend(contact_run_t *r, uint32_t t_ms, float v, bool condition, uint16_t samples,
                       uint32_t span_ms)
{
    if (!condition) {
        r->count = 0;
        return false;
    }
    if (r->count == 0) {
        r->onset_ms = t_ms;
        r->sum_kpa = 0.0f;
    }
    r->count++;
    r->sum_kpa += v;
    return r->count >= samples && t_ms - r->onset_ms >= span_ms;
}

static float run_mean(const contact_run_t *r) { return r->sum_kpa / (float)r->count; }

static float decay(contact_decay_t *d, uint32_t dt_ms, float tau_s)
{
    if (dt_ms != d->dt_ms) {
        d->dt_ms = dt_ms;
        d->alpha = 1.0f - expf(-((float)dt_ms * 0.001f) / tau_s);
    }
    return d->alpha;
}

/* --- the detector ------------------------------------------------------------------------ */

static void reset(contact_t *c)
{
    c->state = CONTACT_STATE_OFF;
    c->has_last = c->has_baseline = c->has_noise = c->in_window = false;
    c->t_start_ms = c->last_ms = 0;
    c->baseline_kpa = c->noise_kpa = 0.0f;
    c->sealed_level_kpa = 0.0f;
    c->n_closed = 0;
    c->run.count = 0;
    c->history_at = c->history_n = 0;
}

void contact_init(contact_t *c, const contact_config_t *cfg)
{
    memset(c, 0, sizeof(*c));
    c->cfg = *cfg;
    c->settle_window_ms = at_least_ms(cfg->settle_window_s);
    c->min_learn_ms = at_least_ms(cfg->min_learn_s);
    c->learn_timeout_ms = at_least_ms(cfg->learn_timeout_s);
    c->seal_debounce_ms = at_least_ms(cfg->seal_debounce_s);
    c->lost_debounce_ms = at_least_ms(cfg->lost_debounce_s);
    c->max_gap_ms = longest_ms(cfg->max_gap_s);
    c->baseline_decay.dt_ms = c->noise_decay.dt_ms = c->sealed_decay.dt_ms = UINT32_MAX;
    reset(c);
}

void contact_start(contact_t *c, uint32_t t_ms)
{
    reset(c);
    c->state = CONTACT_STATE_LEARNING;
    c->t_start_ms = t_ms;
}

void contact_stop(contact_t *c) { reset(c); }

static float noise_or_zero(const contact_t *c) { return c->has_noise ? c->noise_kpa : 0.0f; }

float contact_seal_threshold(const contact_t *c)
{
    float k = c->cfg.noise_k * noise_or_zero(c);
    return c->cfg.seal_drop_kpa > k ? c->cfg.seal_drop_kpa : k;
}

float contact_lost_rise_threshold(const contact_t *c)
{
    float k = c->cfg.noise_k * noise_or_zero(c);
    return c->cfg.lost_rise_kpa > k ? c->cfg.lost_rise_kpa : k;
}

/* A quarter of the decision threshold, but above the noise, marks where the change began. */
static float onset_kpa(const contact_t *c, float threshold)
{
    float quarter = 0.25f * threshold, noise = 3.0f * noise_or_zero(c);
    return quarter > noise ? quarter : noise;
}

/* Walk back through the recent samples while they are departed from `ref` by `by` or more,
 * downward (below) or upward; the first one is the onset. */
static uint32_t onset(const contact_t *c, float ref, float by, bool below)
{
    uint16_t i = (uint16_t)((c->history_at + CONTACT_HISTORY - 1) % CONTACT_HISTORY);
    uint32_t t = c->history_ms[i];
    for (uint16_t k = 0; k < c->history_n; k++) {
        float d = c->history_kpa[i] - ref;
        if (below ? !(d <= -by) : !(d >= by))
            break;
        t = c->history_ms[i];
        i = (uint16_t)(i ? i - 1 : CONTACT_HISTORY - 1);
    }
    return t;
}

static void enter_sealed(contact_t *c, float level)
{
    c->state = CONTACT_STATE_SEALED;
    c->sealed_level_kpa = level;
    c->run.count = 0;
}

static bool event(contact_event_t *ev, uint8_t kind, uint8_t rule, uint32_t t_ms, uint32_t onset_ms,
                  const float *baseline, float level, float delta, uint32_t samples)
{
    *ev = (contact_event_t){.kind = kind, .rule = rule, .has_baseline = baseline != NULL,
                            .t_ms = t_ms, .onset_ms = onset_ms,
                            .baseline_kpa = baseline ? *baseline : 0.0f, .level_kpa = level,
                            .delta_kpa = delta, .samples = samples};
    return true;
}

/* While still learning, a level clearly below any open-sucker level is a seal already. */
static bool early_direct_seal(contact_t *c, uint32_t t_ms, float v, contact_event_t *ev)
{
    const contact_config_t *cfg = &c->cfg;
    if (!(cfg->direct_seal && c->n_closed))
        return false;
    float noise = c->closed[0].sigma; /* the least disturbed window */
    for (uint8_t i = 1; i < c->n_closed; i++)
        noise = c->closed[i].sigma < noise ? c->closed[i].sigma : noise;
    float thr = cfg->direct_seal_kpa - cfg->noise_k * noise;
    if (!run_extend(&c->run, t_ms, v, v <= thr, cfg->seal_debounce_samples, c->seal_debounce_ms))
        return false;
    float level = run_mean(&c->run);
    uint32_t n = c->run.count, first = c->run.onset_ms;
    c->noise_kpa = noise;
    c->has_noise = true;
    enter_sealed(c, level);
    return event(ev, CONTACT_EVENT_SEALED, CONTACT_RULE_PULL_DOWN, t_ms, first, NULL, level,
                 level - cfg->direct_seal_kpa, n);
}

static bool learn(contact_t *c, uint32_t t_ms, float v, contact_event_t *ev)
{
    const contact_config_t *cfg = &c->cfg;
    if (early_direct_seal(c, t_ms, v, ev))
        return true;
    contact_window_t *w = &c->window;
    if (!c->in_window) {
        window_start(w, t_ms, v);
        c->in_window = true;
    }
    window_add(w, t_ms, v);
    if (w->t_last_ms - w->t0_ms < c->settle_window_ms || w->n < 3)
        return false;
    c->in_window = false;
    contact_closed_t closed = {.t0_ms = w->t0_ms, .t_mid_s = w->st / (float)w->n,
                               .mean = window_mean(w), .sigma = window_residual_sigma(w)};
    if (c->n_closed == 3)
        memmove(&c->closed[0], &c->closed[1], 2 * sizeof(closed));
    else
        c->n_closed++;
    c->closed[c->n_closed - 1] = closed;
    uint32_t elapsed = t_ms - c->t_start_ms;
    if (c->n_closed < 3 || closed.mean > cfg->open_max_kpa)
        return false;
    const contact_closed_t *first = &c->closed[0], *middle = &c->closed[1];
    /* Slope across two window lengths; each step must be flat too (a line that turned). */
    float s = slope(first, &closed);
    float s1 = fabsf(slope(first, middle)), s2 = fabsf(slope(middle, &closed));
    bool steady = (s1 > s2 ? s1 : s2) <= 2.0f * cfg->settle_slope_kpa_s;
    bool settled = fabsf(s) <= cfg->settle_slope_kpa_s && steady && elapsed >= c->min_learn_ms;
    bool timed_out = elapsed >= c->learn_timeout_ms;
    if (!(settled || timed_out))
        return false;
    float var = 0.0f;
    for (uint8_t i = 0; i < 3; i++)
        var += c->closed[i].sigma * c->closed[i].sigma;
    c->noise_kpa = sqrtf(var / 3.0f);
    c->has_noise = true;
    if (cfg->direct_seal && closed.mean <= cfg->direct_seal_kpa) {
        /* Sealed during pull-down: no open level was ever seen. */
        enter_sealed(c, closed.mean);
        return event(ev, CONTACT_EVENT_SEALED, CONTACT_RULE_VACUUM_ON, t_ms, w->t0_ms, NULL,
                     closed.mean, closed.mean - cfg->direct_seal_kpa, w->n);
    }
    c->baseline_kpa = closed.mean;
    c->has_baseline = true;
    c->state = CONTACT_STATE_OPEN;
    return event(ev, CONTACT_EVENT_READY,
                 settled ? CONTACT_RULE_SETTLED : CONTACT_RULE_LEARN_TIMEOUT, t_ms, w->t0_ms,
                 &c->baseline_kpa, closed.mean, 0.0f, w->n);
}

static bool open_line(contact_t *c, uint32_t t_ms, uint32_t dt_ms, float v, contact_event_t *ev)
{
    const contact_config_t *cfg = &c->cfg;
    float delta = v - c->baseline_kpa;
    float drop = contact_seal_threshold(c);
    bool below = delta <= -drop;
    if (!below) {
        /* Follow leak drift, and refine the noise estimate. */
        c->baseline_kpa += (v - c->baseline_kpa) * decay(&c->baseline_decay, dt_ms,
                                                         cfg->baseline_tau_s);
        float var = noise_or_zero(c) * noise_or_zero(c);
        var += (delta * delta - var) * decay(&c->noise_decay, dt_ms, cfg->noise_tau_s);
        c->noise_kpa = sqrtf(var);
        c->has_noise = true;
    }
    if (!run_extend(&c->run, t_ms, v, below, cfg->seal_debounce_samples, c->seal_debounce_ms))
        return false;
    float level = run_mean(&c->run);
    uint32_t n = c->run.count;
    uint32_t first = onset(c, c->baseline_kpa, onset_kpa(c, drop), true);
    float base = c->baseline_kpa;
    enter_sealed(c, level);
    return event(ev, CONTACT_EVENT_SEALED, CONTACT_RULE_DROP, t_ms, first, &base, level,
                 level - base, n);
}

static bool sealed(contact_t *c, uint32_t t_ms, uint32_t dt_ms, float v, contact_event_t *ev)
{
    const contact_config_t *cfg = &c->cfg;
    float rise_thr = contact_lost_rise_threshold(c);
    float rise = v - c->sealed_level_kpa;
    bool back_open = c->has_baseline && v - c->baseline_kpa >= -cfg->lost_drop_kpa;
    bool lost = back_open || rise >= rise_thr;
    if (rise < rise_thr / 2.0f) /* track a seal that deepens, not the rise we may call */
        c->sealed_level_kpa += (v - c->sealed_level_kpa) * decay(&c->sealed_decay, dt_ms,
                                                                 cfg->sealed_tau_s);
    if (!run_extend(&c->run, t_ms, v, lost, cfg->lost_debounce_samples, c->lost_debounce_ms))
        return false;
    float level = run_mean(&c->run);
    uint32_t n = c->run.count;
    float ref = c->sealed_level_kpa;
    uint32_t first = onset(c, ref, onset_kpa(c, rise_thr), false);
    c->run.count = 0;
    uint8_t rule;
    if (c->has_baseline && level - c->baseline_kpa >= -cfg->lost_drop_kpa) {
        rule = CONTACT_RULE_BACK_OPEN;
        c->state = CONTACT_STATE_OPEN;
    } else {
        /* Not at the known open level: learn where the line settles now. */
        rule = CONTACT_RULE_RISE;
        c->state = CONTACT_STATE_LEARNING;
        c->in_window = false;
        c->n_closed = 0;
        c->t_start_ms = t_ms;
    }
    return event(ev, CONTACT_EVENT_LOST, rule, t_ms, first,
                 c->has_baseline ? &c->baseline_kpa : NULL, level, level - ref, n);
}

bool contact_update(contact_t *c, uint32_t t_ms, float kpa, contact_event_t *ev)
{
    const contact_config_t *cfg = &c->cfg;
    if (!isfinite(kpa)) {
        c->stats.rejected_nonfinite++;
        return false;
    }
    if (c->state == CONTACT_STATE_OFF) {
        c->stats.ignored_off++;
        return false;
    }
    if (!(cfg->min_valid_kpa <= kpa && kpa <= cfg->max_valid_kpa)) {
        c->stats.rejected_range++;
        return false;
    }
    if ((c->has_last && (int32_t)(t_ms - c->last_ms) <= 0) ||
        (int32_t)(t_ms - c->t_start_ms) < 0) {
        c->stats.rejected_time++; /* stale, repeated or out-of-order timestamp */
        return false;
    }
    uint32_t dt_ms = c->has_last ? t_ms - c->last_ms : 0;
    if (c->has_last && dt_ms > c->max_gap_ms)
        c->run.count = 0; /* evidence across a hole in the data is no evidence */
    c->last_ms = t_ms;
    c->has_last = true;
    c->stats.accepted++;
    c->history_ms[c->history_at] = t_ms;
    c->history_kpa[c->history_at] = kpa;
    c->history_at = (uint16_t)((c->history_at + 1) % CONTACT_HISTORY);
    if (c->history_n < CONTACT_HISTORY)
        c->history_n++;
    if (c->state == CONTACT_STATE_LEARNING)
        return learn(c, t_ms, kpa, ev);
    if (c->state == CONTACT_STATE_OPEN)
        return open_line(c, t_ms, dt_ms, kpa, ev);
    return sealed(c, t_ms, dt_ms, kpa, ev);
}
