#include "frame.h"

#include <string.h>

#include "crc16.h"

void frame_decoder_init(frame_decoder_t *dec)
{
    memset(dec, 0, sizeof(*dec));
}

static int hex_value(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

static bool field_char_ok(char c)
{
    /* printable ASCII except '$' '*' ','; CR and LF are outside 0x20..0x7E already */
    return c >= 0x20 && c <= 0x7E && c != '$' && c != '*' && c != ',';
}

typedef enum { PARSE_OK, PARSE_MALFORMED, PARSE_CHECKSUM } parse_result_t;

/* The line between '$' and '\n' (len bytes in buf): trailer, checksum, then syntax, in the
 * order protocol.parse_line checks them (a bad CRC is counted as such even if the body's
 * syntax is also bad). */
static parse_result_t parse_line(char *buf, uint8_t len, frame_t *out)
{
    if (len > 0 && buf[len - 1] == '\r')
        len--;
    if (len < 5 || buf[len - 5] != '*')
        return PARSE_MALFORMED;
    uint16_t want = 0;
    for (uint8_t i = len - 4; i < len; i++) {
        int v = hex_value(buf[i]);
        if (v < 0)
            return PARSE_MALFORMED;
        want = (uint16_t)((want << 4) | (uint16_t)v);
    }
    uint8_t body = len - 5;
    if (crc16((const uint8_t *)buf, body) != want)
        return PARSE_CHECKSUM;
    buf[body] = '\0';

    /* seq: 1..5 decimal digits, <= 65535 */
    uint8_t i = 0;
    uint32_t seq = 0;
    while (i < body && buf[i] >= '0' && buf[i] <= '9') {
        seq = seq * 10 + (uint32_t)(buf[i] - '0');
        i++;
    }
    if (i == 0 || i > 5 || seq > 65535u || i >= body || buf[i] != ',')
        return PARSE_MALFORMED;
    buf[i++] = '\0';
    /* kind: one or more of A-Z */
    uint8_t kind_start = i;
    while (i < body && buf[i] >= 'A' && buf[i] <= 'Z')
        i++;
    if (i == kind_start || (i < body && buf[i] != ','))
        return PARSE_MALFORMED;
    out->seq = (uint16_t)seq;
    out->kind = &buf[kind_start];
    out->nfields = 0;
    /* fields: each may be empty; every byte in the field character set */
    while (i < body) {
        buf[i++] = '\0'; /* the ',' that opens this field */
        if (out->nfields < FRAME_MAX_FIELDS)
            out->fields[out->nfields] = &buf[i];
        if (out->nfields < 255)
            out->nfields++;
        while (i < body && buf[i] != ',') {
            if (!field_char_ok(buf[i]))
                return PARSE_MALFORMED;
            i++;
        }
    }
    return PARSE_OK;
}

bool frame_decoder_feed(frame_decoder_t *dec, uint8_t byte, frame_t *out)
{
    if (!dec->in_frame) {
        if (byte == '$') {
            dec->in_frame = true;
            dec->len = 0;
        } else {
            dec->stats.bytes_skipped++;
        }
        return false;
    }
    if (byte == '$') { /* a new frame before this one ended: this one is lost */
        dec->stats.rejected_malformed++;
        dec->len = 0;
        return false;
    }
    if (byte == '\n') {
        dec->in_frame = false;
        if ((uint16_t)dec->len + 2 > FRAME_MAX_LEN) {
            dec->stats.rejected_malformed++;
            return false;
        }
        switch (parse_line(dec->buf, dec->len, out)) {
        case PARSE_OK:
            dec->stats.frames_ok++;
            return true;
        case PARSE_CHECKSUM:
            dec->stats.rejected_checksum++;
            return false;
        default:
            dec->stats.rejected_malformed++;
            return false;
        }
    }
    dec->buf[dec->len++] = (char)byte;
    if ((uint16_t)dec->len + 1 > FRAME_MAX_LEN) {
        /* No LF within 120 bytes of the '$': drop the '$', skip the rest until the next one. */
        dec->stats.rejected_malformed++;
        dec->stats.bytes_skipped += dec->len;
        dec->in_frame = false;
    }
    return false;
}

/* --- writer ---------------------------------------------------------------------------- */

static void put(frame_writer_t *w, char c)
{
    if (w->len + 1 < w->cap)
        w->buf[w->len++] = c;
    else
        w->overflow = true;
}

static void puts_(frame_writer_t *w, const char *s)
{
    while (*s)
        put(w, *s++);
}

uint8_t format_uint(char *out, uint32_t value)
{
    /* Subtracting powers of ten: the AVR has no divider, and a 32-bit division costs ~600
     * cycles a digit. */
    static const uint32_t POWERS[] = {1000000000u, 100000000u, 10000000u, 1000000u, 100000u,
                                      10000u,      1000u,      100u,      10u,      1u};
    uint8_t n = 0;
    for (uint8_t i = 0; i < sizeof(POWERS) / sizeof(POWERS[0]); i++) {
        char digit = '0';
        while (value >= POWERS[i]) {
            value -= POWERS[i];
            digit++;
        }
        if (digit != '0' || n || i == 9)
            out[n++] = digit;
    }
    out[n] = '\0';
    return n;
}

void format_hex2(char *out, uint8_t value)
{
    static const char digits[] = "0123456789ABCDEF";
    out[0] = digits[value >> 4];
    out[1] = digits[value & 0x0F];
    out[2] = '\0';
}

void frame_begin(frame_writer_t *w, char *buf, uint8_t cap, uint16_t seq, const char *kind)
{
    char num[11];
    w->buf = buf;
    w->cap = cap;
    w->len = 0;
    w->overflow = false;
    put(w, '$');
    format_uint(num, seq);
    puts_(w, num);
    put(w, ',');
    puts_(w, kind);
}

void frame_field(frame_writer_t *w, const char *text)
{
    put(w, ',');
    puts_(w, text);
}

void frame_field_raw(frame_writer_t *w, const char *text)
{
    puts_(w, text);
}

uint8_t frame_end(frame_writer_t *w)
{
    uint16_t crc = crc16((const uint8_t *)w->buf + 1, (size_t)(w->len - 1));
    char hex[3];
    put(w, '*');
    format_hex2(hex, (uint8_t)(crc >> 8));
    puts_(w, hex);
    format_hex2(hex, (uint8_t)(crc & 0xFF));
    puts_(w, hex);
    put(w, '\n');
    if (w->overflow || w->len > FRAME_MAX_LEN)
        return 0;
    w->buf[w->len] = '\0';
    return w->len;
}
