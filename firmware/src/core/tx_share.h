/* The UART's transmit ring, shared by answers and telemetry, without ever waiting for room
 * (docs/PROTOCOL.md section 9, "A full line"). Pure logic: the caller says how many bytes the
 * ring has free and writes a frame, whole, only when told it fits.
 *
 * - A TEL goes out only if it leaves room for a longest answer after it, so the answer to a
 *   host that waits for it (one request at a time, as the driver does) always fits, even with
 *   the line full of telemetry at RATE 2000.
 * - An answer that does not fit is dropped and counted. The request was carried out all the
 *   same; the host's ack timeout and retry recover the answer as a frame lost on the wire.
 * - A host that sends faster than the line carries the answers back (an answer is longer than
 *   its request) floods the ring with answers. The board knows it the moment an answer comes
 *   while the one before is still in the ring. Then a due TEL takes the next
 *   room: answers leave room for it, and it needs no room for an answer after it. So the
 *   telemetry keeps its rate under a flood, and the answers take the rest of the line. */
#ifndef OCTO_TX_SHARE_H
#define OCTO_TX_SHARE_H

#include <stdbool.h>
#include <stdint.h>

#define TEL_MAX_LEN 48 /* the longest TEL frame is 47 bytes (PROTOCOL.md section 1) */

typedef struct {
    uint32_t answers_dropped; /* since boot; first, so a debugger finds it at the symbol */
    bool flooded;             /* answers have crowded the ring since the last TEL went out */
} tx_share_t;

/* An answer of len bytes, with `room` bytes free in the ring and the answer before it still
 * there or not: true if it is to be written now; false if it is dropped (and counted). */
bool tx_share_answer(tx_share_t *s, uint16_t room, uint8_t len, bool telemetry_due,
                     bool last_answer_queued);

/* A due TEL: true if it is to be built and written now; false if it waits for a later cycle. */
bool tx_share_telemetry(tx_share_t *s, uint16_t room);

/* A CON frame of len bytes (PROTOCOL.md section 15): as a TEL, it leaves room for the answer
 * of a host that waits for it; true if it is to be written now, else it waits in its queue. */
bool tx_share_contact(const tx_share_t *s, uint16_t room, uint8_t len);

#endif
