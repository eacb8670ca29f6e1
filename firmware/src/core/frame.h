/* Frames of protocol v1 (docs/PROTOCOL.md sections 2 and 11): a byte-at-a-time decoder with a
 * fixed line buffer, and a writer that appends the checksum. Builds for the AVR and the host.
 *
 * The decoder counts exactly what octogripper_ros.link.wire.FrameDecoder counts when that one is
 * fed one byte at a time (test/test_firmware_core.py holds them to it). */
#ifndef OCTO_FRAME_H
#define OCTO_FRAME_H

#include <stdbool.h>
#include <stdint.h>

#define FRAME_MAX_LEN 120 /* '$' to '\n' inclusive */
#define FRAME_MAX_FIELDS 8 /* fields kept; more are counted (no request takes more than 4) */

typedef struct {
    uint16_t seq;
    const char *kind;
    uint8_t nfields; /* fields in the frame, even past FRAME_MAX_FIELDS */
    const char *fields[FRAME_MAX_FIELDS];
} frame_t;

typedef struct {
    uint32_t frames_ok;
    uint32_t rejected_checksum;
    uint32_t rejected_malformed;
    uint32_t bytes_skipped;
} decoder_stats_t;

typedef struct {
    decoder_stats_t stats;
    bool in_frame;
    uint8_t len;                    /* bytes after '$' */
    char buf[FRAME_MAX_LEN + 8];    /* the line after '$', NUL-split once decoded */
} frame_decoder_t;

void frame_decoder_init(frame_decoder_t *dec);

/* Feed one byte. Returns true when it completed a valid frame, then written to *out; its
 * strings point into the decoder's buffer and stay valid until the next call. */
bool frame_decoder_feed(frame_decoder_t *dec, uint8_t byte, frame_t *out);

/* Building a frame: "$seq,KIND" then fields, then the "*CRC\n" trailer. */
typedef struct {
    char *buf;
    uint8_t cap;
    uint8_t len;
    bool overflow;
} frame_writer_t;

void frame_begin(frame_writer_t *w, char *buf, uint8_t cap, uint16_t seq, const char *kind);
void frame_field(frame_writer_t *w, const char *text); /* ",text" */
void frame_field_raw(frame_writer_t *w, const char *text); /* text appended to the last field */
/* Appends the trailer; returns the frame's length, or 0 if it did not fit FRAME_MAX_LEN. */
uint8_t frame_end(frame_writer_t *w);

/* Helpers shared with the board: decimal and hex text without printf. */
uint8_t format_uint(char *out, uint32_t value);           /* returns length, NUL-terminated */
void format_hex2(char *out, uint8_t value);               /* two upper-case digits + NUL */

#endif
