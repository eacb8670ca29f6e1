/* The text of an ERR answer (docs/PROTOCOL.md section 6), built in full, then cut to fit: the
 * same words as the simulated board's, character for character. */
#ifndef OCTO_ERR_TEXT_H
#define OCTO_ERR_TEXT_H

#include <stdint.h>

#define ERR_TEXT_MAX 60   /* PROTOCOL.md section 6 */
#define ERR_TEXT_WORK 127 /* built in full first (a field quoted in it is < 120), then fit */

typedef struct {
    char buf[ERR_TEXT_WORK + 1];
    uint8_t len;
} text_t;

void text_add(text_t *t, const char *s);
/* A value the host sent, as it sent it (without surrounding spaces): never rounded into looking
 * legal. Its characters are the protocol's field characters, so no ',' can come of it. */
void text_sent(text_t *t, const char *field);
void text_g(text_t *t, float v); /* a value the board holds (a limit, a setpoint), in %g */
void text_faults(text_t *t, uint8_t faults); /* "WATCHDOG+DWELL" */
/* At most ERR_TEXT_MAX characters; a longer text is cut at a word boundary and ends in " ~"
 * (as the simulated board's fit_text), never in the middle of a word or a number. */
void text_fit(text_t *t);

#endif
