#include "crc16.h"

#include "yield.h"

uint16_t crc16(const uint8_t *data, size_t len)
{
    uint16_t crc = CRC16_INIT;
    while (len >= 16) { /* about 1 100 AVR cycles a block: a long frame yields between them */
        for (uint8_t i = 0; i < 16; i++)
            crc = crc16_update(crc, data[i]);
        data += 16;
        len -= 16;
        core_yield();
    }
    while (len--)
        crc = crc16_update(crc, *data++);
    return crc;
}
