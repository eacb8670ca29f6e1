/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR): the checksum of
 * every frame, docs/PROTOCOL.md section 3. Builds for the AVR and for the host. */
#ifndef OCTO_CRC16_H
#define OCTO_CRC16_H

#include <stddef.h>
#include <stdint.h>

#define CRC16_INIT 0xFFFFu

/* One byte into the running CRC: the byte-wise form of the bit loop in PROTOCOL.md, with no
 * table and no loop (about 20 AVR instructions a byte). */
static inline uint16_t crc16_update(uint16_t crc, uint8_t byte)
{
    crc = (uint16_t)((crc >> 8) | (crc << 8));
    crc ^= byte;
    crc ^= (uint8_t)(crc & 0xFF) >> 4;
    crc ^= (uint16_t)(crc << 12);
    crc ^= (uint16_t)((crc & 0xFF) << 5);
    return crc;
}

uint16_t crc16(const uint8_t *data, size_t len);

#endif
