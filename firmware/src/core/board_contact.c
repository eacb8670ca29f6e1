/* The board's own contact decisions (PROTOCOL.md section 15): contact.c on every control
 * cycle's vacuum sample while the vacuum setpoint is below 0, each decision a CON frame on its
 * own counter. The simulated board does the same with task/contact.py (sim/board_contact.py). */
#include <stddef.h>

#include "board.h"
#include "number.h"

/* link/contact_report.py's DECISIONS and RULES, in contact.h's orders (test_board_spec.py). */
static const char *const DECISION_WORDS[] = {"READY", "SEALED", "LOST"};
static const char *const RULE_WORDS[] = {
    "SETTLED", "LEARN_TIMEOUT", "DROP", "PULL_DOWN", "VACUUM_ON", "BACK_OPEN", "RISE",
};

void board_contact(board_t *b, uint32_t now_ms, const measurement_t *m)
{
    if (!BOARD_HAS_VACUUM)
        return;
    if (!(b->vacuum_setpoint_kpa < 0.0f)) {
        if (b->contact_running)
            contact_stop(&b->contact);
        b->contact_running = false;
        return;
    }
    if (!b->contact_running) {
        contact_start(&b->contact, now_ms);
        b->contact_running = true;
    }
    contact_event_t ev;
    if (!contact_update(&b->contact, now_ms, m->vacuum_kpa, &ev))
        return;
    uint16_t seq = b->contact_seq++;
    if (b->contact_queued == CONTACT_QUEUE) {
        b->contact_dropped++; /* the host sees the gap in the CON counter */
        return;
    }
    b->contact_queue[(b->contact_head + b->contact_queued) % CONTACT_QUEUE] =
        (board_decision_t){.event = ev, .seq = seq};
    b->contact_queued++;
}

uint8_t board_contact_frame(const board_t *b, char *out, uint8_t cap)
{
    if (!b->contact_queued)
        return 0;
    const board_decision_t *d = &b->contact_queue[b->contact_head];
    const contact_event_t *ev = &d->event;
    frame_writer_t w;
    char num[16];
    frame_begin(&w, out, cap, d->seq, "CON");
    format_uint(num, ev->t_ms);
    frame_field(&w, num);
    frame_field(&w, DECISION_WORDS[ev->kind]);
    frame_field(&w, RULE_WORDS[ev->rule]);
    format_uint(num, ev->onset_ms);
    frame_field(&w, num);
    frame_field(&w, "");
    if (ev->has_baseline) {
        format_tenths(num, ev->baseline_kpa);
        frame_field_raw(&w, num);
    }
    format_tenths(num, ev->level_kpa);
    frame_field(&w, num);
    format_tenths(num, ev->delta_kpa);
    frame_field(&w, num);
    format_uint(num, ev->samples);
    frame_field(&w, num);
    return frame_end(&w);
}

void board_contact_sent(board_t *b)
{
    if (!b->contact_queued)
        return;
    b->contact_head = (uint8_t)((b->contact_head + 1) % CONTACT_QUEUE);
    b->contact_queued--;
}
