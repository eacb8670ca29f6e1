#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "hw.h"
#include "pins.h"

#define RX_SIZE 128 /* powers of two: the indices wrap by masking */
#define TX_SIZE 256

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail; /* 8-bit indices: TX_SIZE 256 wraps by itself */
static volatile uint16_t tx_moved;        /* bytes handed to the UART since boot (wraps) */
static uint16_t tx_written;               /* bytes put in the ring since boot (wraps) */
volatile uint16_t uart_rx_dropped;       /* ring full: bytes lost, as on any UART */

void uart_init(void)
{
    /* U2X: UBRR 16 gives 117647 baud (+2.1 %), the Arduino core's choice for 115200 at 16 MHz. */
    const uint16_t ubrr = (uint16_t)((F_CPU_HZ / 8 + UART_BAUD / 2) / UART_BAUD - 1);
    UCSR0A = (1 << U2X0); /* before UBRR0L: simavr derives its byte time when UBRR0L is written */
    UBRR0H = (uint8_t)(ubrr >> 8);
    UBRR0L = (uint8_t)ubrr;
    UCSR0C = (1 << UCSZ01) | (1 << UCSZ00); /* 8N1 */
    UCSR0B = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
}

ISR(USART0_RX_vect)
{
    (void)UCSR0A; /* framing or overrun errors: the byte goes on; the decoder rejects garbage */
    uint8_t byte = UDR0;
    uint8_t next = (uint8_t)((rx_head + 1) & (RX_SIZE - 1));
    if (next == rx_tail) {
        uart_rx_dropped++;
        return;
    }
    rx_buf[rx_head] = byte;
    rx_head = next;
}

ISR(USART0_UDRE_vect)
{
    if (tx_head == tx_tail) {
        UCSR0B &= (uint8_t) ~(1 << UDRIE0);
        return;
    }
    UDR0 = tx_buf[tx_tail];
    tx_tail++;
    tx_moved++;
}

bool uart_rx_pending(void)
{
    return rx_head != rx_tail;
}

bool uart_read(uint8_t *byte)
{
    if (rx_head == rx_tail)
        return false;
    *byte = rx_buf[rx_tail];
    rx_tail = (uint8_t)((rx_tail + 1) & (RX_SIZE - 1));
    return true;
}

uint16_t uart_tx_free(void)
{
    uint8_t used;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { used = (uint8_t)(tx_head - tx_tail); }
    return (uint16_t)(TX_SIZE - 1 - used);
}

bool uart_write(const char *data, uint8_t len)
{
    /* Never waits for room: a frame goes in whole or not at all (only the main loop writes, so
     * the room can only grow between this check and the copy). */
    if (uart_tx_free() < len)
        return false;
    for (uint8_t i = 0; i < len; i++)
        tx_buf[(uint8_t)(tx_head + i)] = (uint8_t)data[i];
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        tx_head = (uint8_t)(tx_head + len);
        UCSR0B |= (1 << UDRIE0);
    }
    tx_written = (uint16_t)(tx_written + len);
    return true;
}

uint16_t uart_tx_written(void)
{
    return tx_written;
}

bool uart_tx_queued(uint16_t end)
{
    uint16_t moved;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { moved = tx_moved; }
    return (int16_t)(end - moved) > 0;
}
