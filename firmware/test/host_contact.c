/* The contact detector for pytest (test/contact_ports.py): a table case's stream in, its
 * decisions and the detector's end state out, so the C port runs the same table as
 * task/contact.py (test/test_contact_table.py). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "contact.h"

enum { OP_SAMPLE, OP_START, OP_STOP }; /* test/contact_table.py's SAMPLE, START, STOP */

/* What a test reads of a detector at the end of a stream. */
typedef struct {
    uint8_t state;
    bool has_baseline, has_noise, has_sealed_level;
    float baseline_kpa, noise_kpa, sealed_level_kpa;
    float seal_threshold_kpa, lost_rise_threshold_kpa;
    contact_stats_t stats;
} contact_view_t;

void *octo_contact_new(const contact_config_t *cfg)
{
    contact_t *c = malloc(sizeof(*c));
    if (c)
        contact_init(c, cfg);
    return c;
}

void octo_contact_free(void *c) { free(c); }

size_t octo_contact_sizeof(void) { return sizeof(contact_t); }

/* Plays n ops; writes at most cap decisions to out; returns how many it made. */
size_t octo_contact_run(void *c, const uint8_t *op, const uint32_t *t_ms, const float *kpa,
                        size_t n, contact_event_t *out, size_t cap)
{
    size_t made = 0;
    contact_event_t ev;
    for (size_t i = 0; i < n; i++) {
        if (op[i] == OP_START)
            contact_start(c, t_ms[i]);
        else if (op[i] == OP_STOP)
            contact_stop(c);
        else if (contact_update(c, t_ms[i], kpa[i], &ev)) {
            if (made < cap)
                out[made] = ev;
            made++;
        }
    }
    return made;
}

void octo_contact_view(const void *p, contact_view_t *v)
{
    const contact_t *c = p;
    *v = (contact_view_t){
        .state = c->state,
        .has_baseline = c->has_baseline,
        .has_noise = c->has_noise,
        .has_sealed_level = c->state == CONTACT_STATE_SEALED,
        .baseline_kpa = c->baseline_kpa,
        .noise_kpa = c->noise_kpa,
        .sealed_level_kpa = c->sealed_level_kpa,
        .seal_threshold_kpa = contact_seal_threshold(c),
        .lost_rise_threshold_kpa = contact_lost_rise_threshold(c),
        .stats = c->stats,
    };
}
