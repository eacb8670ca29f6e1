#include "tx_share.h"

#include "frame.h"

bool tx_share_answer(tx_share_t *s, uint16_t room, uint8_t len, bool telemetry_due,
                     bool last_answer_queued)
{
    if (last_answer_queued)
        s->flooded = true; /* the host did not wait for the answer before this one */
    uint16_t need = len;
    if (s->flooded && telemetry_due)
        need += TEL_MAX_LEN; /* the TEL waiting behind the flood goes first */
    if (room >= need)
        return true;
    s->answers_dropped++; /* (only ever while flooded: a TEL leaves room for a longest answer) */
    return false;
}

bool tx_share_telemetry(tx_share_t *s, uint16_t room)
{
    uint16_t need = TEL_MAX_LEN;
    if (!s->flooded)
        need += FRAME_MAX_LEN; /* room for the answer of a host that waits for it */
    if (room < need)
        return false;
    s->flooded = false;
    return true;
}

bool tx_share_contact(const tx_share_t *s, uint16_t room, uint8_t len)
{
    uint16_t need = len;
    if (!s->flooded)
        need += FRAME_MAX_LEN;
    return room >= need;
}
