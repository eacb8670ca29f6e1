/* The wire between the host and the emulated MCU (wire.h).
 *
 * The parts library's uart_pty was not used: it links the same /tmp/simavr-uartN for every
 * process (two runs collide) and raises UART interrupts from a thread of its own. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_cycle_timers.h"

#include "pins.h"
#include "wire.h"

#define STR_(x) #x
#define STR(x) STR_(x)
#define RX_QUEUE 8192

/* ATmega2560 data-space addresses (datasheet, register summary). */
enum {
    R_DDRA = 0x21, R_PORTA = 0x22, R_DDRB = 0x24, R_PORTB = 0x25, R_TCCR1A = 0x80,
    R_OCR1AL = 0x88, R_OCR1AH = 0x89, R_UCSR0A = 0xC0, R_UBRR0L = 0xC4, R_UBRR0H = 0xC5,
};

static avr_t *avr;
static FILE *trace;
static uint64_t (*now_cycles)(void);
static char link_copy[512];
static int pty_master = -1, pty_slave = -1;
static uint8_t rx_queue[RX_QUEUE];
static size_t rx_head, rx_tail;
static int inject_scheduled;
static int uart_xoff;
static uint8_t tx_buf[512]; /* the frame the UART is sending, or the rest of one the pty cut */
static size_t tx_len;
static bool tx_stalled;   /* tx_buf holds the rest of a frame the full pty took part of */
static bool tx_dropping;  /* the frame now coming out of the UART is dropped whole */
static bool tx_at_start = true;
static uint64_t tx_dropped;
static uint8_t valves, last_valves = 0xFF;
static int probe_level = -1;
static avr_irq_t *uart_in_irq;

/* --- pty ------------------------------------------------------------------------------ */

/* While it serves the link, the run holds an flock on <link>.lock, as the simulated board's
 * runner does: a link whose lock nobody holds is stale, and the driver refuses it. */
static int lock_fd = -1;
static char lock_path[600];

static bool failed(const char *what)
{
    fprintf(stderr, "octoboard-emu: %s: %s\n", what, strerror(errno));
    return false;
}

static bool take_link_lock(const char *link_path)
{
    snprintf(lock_path, sizeof(lock_path), "%s.lock", link_path);
    lock_fd = open(lock_path, O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock_fd < 0)
        return failed(lock_path);
    if (flock(lock_fd, LOCK_EX | LOCK_NB) < 0) {
        fprintf(stderr, "octoboard-emu: another board already serves %s\n", link_path);
        return false;
    }
    return true;
}

static bool open_pty(const char *link_path)
{
    char name[256];
    if (openpty(&pty_master, &pty_slave, name, NULL, NULL) < 0)
        return failed("openpty");
    struct termios tio;
    tcgetattr(pty_slave, &tio);
    cfmakeraw(&tio); /* no echo, no line discipline: bytes pass as they are */
    tcsetattr(pty_slave, TCSANOW, &tio);
    fcntl(pty_master, F_SETFL, fcntl(pty_master, F_GETFL) | O_NONBLOCK);
    char tmp[600];
    snprintf(tmp, sizeof(tmp), "%s.new", link_path);
    unlink(tmp);
    if (symlink(name, tmp) < 0 || rename(tmp, link_path) < 0) /* atomic, as pty_runner does */
        return failed(link_path);
    return true;
}

void wire_read_host(void)
{
    for (;;) {
        size_t free_space = RX_QUEUE - (rx_head - rx_tail);
        if (free_space == 0)
            return; /* the pty holds the rest: the host's writes block, as on a slow wire */
        uint8_t chunk[1024];
        size_t want = free_space < sizeof(chunk) ? free_space : sizeof(chunk);
        ssize_t n = read(pty_master, chunk, want);
        if (n <= 0)
            return;
        for (ssize_t i = 0; i < n; i++)
            rx_queue[(rx_head++) % RX_QUEUE] = chunk[i];
    }
}

/* Nobody reading and the pty full: frames are lost, as on a UART, but only whole ones (the host
 * sees no cut frame): the rest of one the pty took part of waits in tx_buf, and the frames the
 * UART sends meanwhile are dropped. */
void wire_flush(void)
{
    if (!tx_len)
        return;
    ssize_t n = write(pty_master, tx_buf, tx_len);
    if (n < 0)
        n = 0;
    tx_len -= (size_t)n;
    memmove(tx_buf, tx_buf + n, tx_len);
    tx_stalled = tx_len > 0;
}

/* --- UART: the wire into the firmware ------------------------------------------------- */

/* simavr's USART times a byte as 11 bit times (it counts a parity bit even with none); the
 * host's bytes go in at that pace, so its receive FIFO never overflows. */
static avr_cycle_count_t cycles_per_byte(void)
{
    uint32_t ubrr = avr->data[R_UBRR0L] | ((uint32_t)avr->data[R_UBRR0H] << 8);
    uint32_t per_bit = (ubrr + 1) * 8 * ((avr->data[R_UCSR0A] & 0x02) ? 1 : 2);
    return (avr_cycle_count_t)per_bit * 11;
}

static avr_cycle_count_t inject(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)a;
    (void)param;
    if (rx_head == rx_tail) {
        inject_scheduled = 0;
        return 0;
    }
    if (!uart_xoff) {
        uint8_t byte = rx_queue[(rx_tail++) % RX_QUEUE];
        avr_raise_irq(uart_in_irq, byte);
        if (byte == '\n' && trace)
            fprintf(trace, "r %llu\n",
                    (unsigned long long)(now_cycles() - avr->cycle + when + cycles_per_byte()));
    }
    return when + cycles_per_byte();
}

void wire_schedule_inject(void)
{
    if (!inject_scheduled && rx_head != rx_tail) {
        inject_scheduled = 1;
        avr_cycle_timer_register(avr, cycles_per_byte(), inject, NULL);
    }
}

static void on_uart_out(avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    if (tx_at_start && tx_stalled)
        wire_flush(); /* the cut frame's rest first */
    if (tx_at_start)
        tx_dropping = tx_stalled;
    tx_at_start = value == '\n';
    if (value == '\n' && trace)
        fprintf(trace, "t %llu\n", (unsigned long long)now_cycles());
    if (tx_dropping) {
        tx_dropped++;
        return;
    }
    if (tx_len == sizeof(tx_buf))
        wire_flush();
    if (tx_len == sizeof(tx_buf)) { /* a frame is < 128 bytes: only garbage gets here */
        tx_dropped++;
        return;
    }
    tx_buf[tx_len++] = (uint8_t)value;
    if (value == '\n')
        wire_flush();
}

static void on_xoff(avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    uart_xoff = value != 0;
}

static void on_xon(avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    if (value)
        uart_xoff = 0;
}

/* --- outputs -------------------------------------------------------------------------- */

static void sample_outputs(void)
{
    uint8_t driven = avr->data[R_PORTA] & avr->data[R_DDRA];
    valves = (uint8_t)((((driven >> FILL_VALVE_BIT) & 1) << 0) |
                       (((driven >> EXHAUST_VALVE_BIT) & 1) << 1) |
                       (((driven >> VACUUM_VALVE_BIT) & 1) << 2) |
                       (((driven >> VENT_VALVE_BIT) & 1) << 3));
    if (valves != last_valves && trace)
        fprintf(trace, "o %llu %u\n", (unsigned long long)now_cycles(), valves);
    last_valves = valves;
    int level = (avr->data[R_PORTB] & avr->data[R_DDRB] & (1 << PROBE_BIT)) != 0;
    if (level != probe_level && trace)
        fprintf(trace, "p %llu %d\n", (unsigned long long)now_cycles(), level);
    probe_level = level;
}

static void on_port(avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    (void)param;
    sample_outputs();
}

/* PWM duty of OC1A as the valve's input sees it: 0 when the pin is not driven (pull-down). */
double wire_pwm_duty(void)
{
    int pin_out = (avr->data[R_DDRB] >> PWM_BIT) & 1;
    if (!pin_out)
        return 0.0;
    if (avr->data[R_TCCR1A] & 0x80) { /* COM1A1: the timer drives the pin */
        unsigned ocr = avr->data[R_OCR1AL] | ((unsigned)avr->data[R_OCR1AH] << 8);
        return ocr >= PWM_TOP ? 1.0 : (double)ocr / PWM_TOP;
    }
    return (avr->data[R_PORTB] >> PWM_BIT) & 1 ? 1.0 : 0.0;
}


/* --- the wire's API -------------------------------------------------------------------- */

bool wire_open(const char *link_path)
{
    snprintf(link_copy, sizeof(link_copy), "%s", link_path);
    return take_link_lock(link_path) && open_pty(link_path);
}

void wire_close(void)
{
    unlink(link_copy); /* the files first, then the lock: no newcomer's lock file is removed */
    unlink(lock_path);
    close(lock_fd);
}

void wire_attach(const wire_setup_t *setup)
{
    avr = setup->avr;
    trace = setup->trace;
    now_cycles = setup->now_cycles;
    /* The UART's console echo would print every frame: off. */
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    uart_in_irq = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            on_uart_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            on_xoff, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            on_xon, NULL);
    const char ports[2] = {STR(VALVE_PORT)[0], STR(PROBE_PORT)[0]};
    for (int i = 0; i < 2; i++)
        avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(ports[i]),
                                              IOPORT_IRQ_PIN_ALL), on_port, NULL);
}

int wire_fd(void) { return pty_master; }

bool wire_has_room(void) { return rx_head - rx_tail < RX_QUEUE; }

void wire_timers_reset(void) { inject_scheduled = 0; }

uint8_t wire_valves(void)
{
    sample_outputs();
    return valves;
}

uint64_t wire_bytes_dropped(void) { return tx_dropped; }
