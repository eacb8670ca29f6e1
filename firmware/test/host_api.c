/* A flat C API over the protocol core for the host build (libocto_core.so), so pytest can put
 * the C decoder and board beside their Python counterparts (test/test_firmware_core.py). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"
#include "frame.h"

/* --- decoder: frames come back as "seq\x1fkind\x1ffield...\n" lines ---------------------- */

void *octo_decoder_new(void)
{
    frame_decoder_t *dec = malloc(sizeof(*dec));
    frame_decoder_init(dec);
    return dec;
}

void octo_decoder_free(void *dec) { free(dec); }

static size_t append(char *out, size_t at, size_t cap, const char *text)
{
    size_t n = strlen(text);
    if (at + n < cap) {
        memcpy(out + at, text, n);
        at += n;
    }
    return at;
}

/* Feeds len bytes; writes the decoded frames to out; returns the bytes written. */
size_t octo_decoder_feed(void *dec, const uint8_t *data, size_t len, char *out, size_t cap)
{
    size_t at = 0;
    frame_t f;
    for (size_t i = 0; i < len; i++) {
        if (!frame_decoder_feed(dec, data[i], &f))
            continue;
        char num[12];
        format_uint(num, f.seq);
        at = append(out, at, cap, num);
        at = append(out, at, cap, "\x1f");
        at = append(out, at, cap, f.kind);
        for (uint8_t k = 0; k < f.nfields && k < FRAME_MAX_FIELDS; k++) {
            at = append(out, at, cap, "\x1f");
            at = append(out, at, cap, f.fields[k]);
        }
        at = append(out, at, cap, "\n");
    }
    out[at] = '\0';
    return at;
}

void octo_decoder_stats(void *dec, uint32_t *out)
{
    const decoder_stats_t *s = &((frame_decoder_t *)dec)->stats;
    out[0] = s->frames_ok;
    out[1] = s->rejected_checksum;
    out[2] = s->rejected_malformed;
    out[3] = s->bytes_skipped;
}

/* --- board: requests in as encoded frames, answers out as encoded frames ----------------- */

typedef struct {
    board_t board;
    frame_decoder_t decoder;
    measurement_t measured;
} host_board_t;

void *octo_board_new(void)
{
    host_board_t *h = calloc(1, sizeof(*h));
    board_init(&h->board, 0);
    frame_decoder_init(&h->decoder);
    h->measured.inflation_sensor_ok = h->measured.vacuum_sensor_ok = true;
    return h;
}

void octo_board_free(void *h) { free(h); }

/* Feeds encoded bytes at time now_ms; writes every answer, concatenated, into out. */
size_t octo_board_receive(void *hp, const uint8_t *data, size_t len, uint32_t now_ms, char *out,
                          size_t cap)
{
    host_board_t *h = hp;
    size_t at = 0;
    frame_t f;
    char answer[FRAME_MAX_LEN + 8];
    for (size_t i = 0; i < len; i++) {
        if (!frame_decoder_feed(&h->decoder, data[i], &f))
            continue;
        board_handle(&h->board, &f, now_ms, now_ms * 1000u, answer, sizeof(answer));
        at = append(out, at, cap, answer);
    }
    out[at] = '\0';
    return at;
}

/* The next control cycles see a sensor out of its range (a cut wire). */
void octo_board_sensor_fault(void *hp)
{
    ((host_board_t *)hp)->measured.inflation_sensor_ok = false;
}

void octo_board_control(void *hp, uint32_t now_ms, float inflation_kpa, float vacuum_kpa)
{
    host_board_t *h = hp;
    h->measured.inflation_kpa = inflation_kpa;
    h->measured.vacuum_kpa = vacuum_kpa;
    board_control(&h->board, now_ms, &h->measured);
    board_contact(&h->board, now_ms, &h->measured); /* as main.c's control cycle */
}

/* The CON frames waiting, oldest first, as the firmware's loop would send them. */
size_t octo_board_contact(void *hp, char *out, size_t cap)
{
    host_board_t *h = hp;
    size_t at = 0;
    char frame[FRAME_MAX_LEN + 8];
    while (board_contact_frame(&h->board, frame, sizeof(frame))) {
        at = append(out, at, cap, frame);
        board_contact_sent(&h->board);
    }
    out[at] = '\0';
    return at;
}

/* The TEL frames due up to now_ms, as the firmware's loop would send them. */
size_t octo_board_telemetry(void *hp, uint32_t now_ms, char *out, size_t cap)
{
    host_board_t *h = hp;
    size_t at = 0;
    char frame[FRAME_MAX_LEN + 8];
    while (board_telemetry_due(&h->board, now_ms * 1000u)) {
        board_telemetry(&h->board, now_ms, now_ms * 1000u, &h->measured, frame, sizeof(frame));
        at = append(out, at, cap, frame);
    }
    out[at] = '\0';
    return at;
}

float octo_board_target(void *hp) { return ((host_board_t *)hp)->board.inflation_target_kpa; }

uint8_t octo_board_faults(void *hp) { return ((host_board_t *)hp)->board.faults; }

uint8_t octo_board_status(void *hp) { return board_status(&((host_board_t *)hp)->board); }
