#include "err_text.h"

#include <string.h>

#include "number.h"

void text_add(text_t *t, const char *s)
{
    while (*s && t->len < ERR_TEXT_WORK)
        t->buf[t->len++] = *s++;
    t->buf[t->len] = '\0';
}

void text_fit(text_t *t)
{
    if (t->len <= ERR_TEXT_MAX)
        return;
    uint8_t cut = ERR_TEXT_MAX - 2; /* room for " ~" */
    for (uint8_t i = cut; i-- > 0;) { /* the last word started before the cut is dropped */
        if (t->buf[i] == ' ') {
            cut = i;
            break;
        }
    }
    while (cut > 0 && (t->buf[cut - 1] == ' ' || t->buf[cut - 1] == '.' ||
                       t->buf[cut - 1] == ';' || t->buf[cut - 1] == ':'))
        cut--;
    t->buf[cut] = ' ';
    t->buf[cut + 1] = '~';
    t->len = cut + 2;
    t->buf[t->len] = '\0';
}

void text_sent(text_t *t, const char *field)
{
    while (*field == ' ')
        field++;
    uint8_t n = (uint8_t)strlen(field);
    while (n && field[n - 1] == ' ')
        n--;
    for (uint8_t i = 0; i < n && t->len < ERR_TEXT_WORK; i++)
        t->buf[t->len++] = field[i];
    t->buf[t->len] = '\0';
}

void text_g(text_t *t, float v)
{
    char num[16];
    format_g(num, v);
    text_add(t, num);
}

static const char *const FAULT_NAMES[] = {"OVERPRESSURE", "WATCHDOG", "SENSOR", "LEAK", "DWELL"};

void text_faults(text_t *t, uint8_t faults)
{
    bool first = true;
    for (uint8_t i = 0; i < 5; i++) {
        if (faults & (1u << i)) {
            if (!first)
                text_add(t, "+");
            text_add(t, FAULT_NAMES[i]);
            first = false;
        }
    }
}

