#include "crc16.h"

#include "yield.h"

uint16_t crc16(const uint8_t *data, size_t len)
{
    uint16_t crc = CRC16_INIT;
    for (size_t i = 0; i < len; i++) {
        crc = crc16_update(crc, data[i]);
        if ((i & 15) == 15) /* about 1 100 AVR cycles per 16 bytes: a long frame yields */
            core_yield();
    }
    return crc;
}
