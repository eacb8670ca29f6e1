/* octoboard-emu: the compiled firmware on an emulated ATmega2560 (simavr), behind a pty.
 *
 *   octoboard-emu --elf build/octoboard.elf --link /tmp/x/board --plant-fd 3 [--trace FILE]
 *
 * - USART0 <-> a pseudo-terminal whose slave is linked at --link (a path of this run's own;
 *   the parts library's bridge always links /tmp/simavr-uart0, so two runs would collide, and
 *   it raises UART interrupts from its own thread). Here the bridge lives in the emulation
 *   loop: host bytes go into the UART one per byte time, as on a wire.
 * - The valve outputs and the PWM go to the plant over --plant-fd (a socket to the Python
 *   plant, octogripper_ros/emulated/), every 0.5 ms of emulated time; the plant answers the
 *   two sensors' outputs as a fraction of their supply, which drive ADC0 and ADC1.
 * - Emulated time is paced to wall time (the firmware sleeps between interrupts; the sleep
 *   waits for the wall clock), so a driver on the pty sees a board running in real time.
 * - SIGUSR1 resets the MCU (the reset button); SIGTERM ends the run.
 *
 * --trace writes events in emulated cycles for bench/firmware.py: "o C V" valve outputs,
 * "p C 0|1" the control-cycle probe pin, "r C" a host LF delivered to the firmware, "t C" an
 * LF the firmware sent, "z C" a reset, and at the end "s TOTAL SLEEPING" cycles. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <pty.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "avr_adc.h"
#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_time.h"

#include "pins.h"

#define STR_(x) #x
#define STR(x) STR_(x)

/* ATmega2560 data-space addresses (datasheet, register summary). */
enum {
    R_DDRA = 0x21, R_PORTA = 0x22, R_DDRB = 0x24, R_PORTB = 0x25, R_TCCR1A = 0x80,
    R_OCR1AL = 0x88, R_OCR1AH = 0x89, R_UCSR0A = 0xC0, R_UBRR0L = 0xC4, R_UBRR0H = 0xC5,
};

#define PLANT_PERIOD_US 500
#define SUPPLY_MV 5000.0
#define LAG_RESET_NS 200000000LL /* further behind than this: re-anchor, do not race to catch up */
#define RX_QUEUE 8192
#define PACE_SLACK_NS 300000LL

static avr_t *avr;
static int pty_master = -1, pty_slave = -1, plant_fd = -1;
static char link_path[512];
static FILE *trace;
static volatile sig_atomic_t reset_requested, stop_requested;

static uint64_t cycle_base; /* emulated cycles before the last reset */
static uint64_t sleeping_cycles;
static int64_t wall_anchor_ns; /* wall time at emulated cycle 0 */
static uint64_t lag_resets;

static uint8_t rx_queue[RX_QUEUE];
static size_t rx_head, rx_tail;
static int inject_scheduled;
static int uart_xoff;
static uint8_t tx_buf[512];
static size_t tx_len;
static uint64_t tx_dropped;

static uint8_t valves, last_valves = 0xFF;
static int probe_level = -1;
static avr_irq_t *adc_irq, *uart_in_irq;

static uint64_t now_cycles(void) { return cycle_base + avr->cycle; }

static int64_t wall_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int64_t cycles_to_ns(uint64_t c) { return (int64_t)((double)c * 1e9 / avr->frequency); }

static void die(const char *what)
{
    fprintf(stderr, "octoboard-emu: %s: %s\n", what, strerror(errno));
    exit(1);
}

/* --- pty ------------------------------------------------------------------------------ */

/* While it serves the link, the run holds an flock on <link>.lock, as the simulated board's
 * runner does: a link whose lock nobody holds is stale, and the driver refuses it. */
static int lock_fd = -1;
static char lock_path[600];

static void take_link_lock(void)
{
    snprintf(lock_path, sizeof(lock_path), "%s.lock", link_path);
    lock_fd = open(lock_path, O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock_fd < 0)
        die(lock_path);
    if (flock(lock_fd, LOCK_EX | LOCK_NB) < 0) {
        fprintf(stderr, "octoboard-emu: another board already serves %s\n", link_path);
        exit(1);
    }
}

static void open_pty(void)
{
    char name[256];
    if (openpty(&pty_master, &pty_slave, name, NULL, NULL) < 0)
        die("openpty");
    struct termios tio;
    tcgetattr(pty_slave, &tio);
    cfmakeraw(&tio); /* no echo, no line discipline: bytes pass as they are */
    tcsetattr(pty_slave, TCSANOW, &tio);
    fcntl(pty_master, F_SETFL, fcntl(pty_master, F_GETFL) | O_NONBLOCK);
    char tmp[600];
    snprintf(tmp, sizeof(tmp), "%s.new", link_path);
    unlink(tmp);
    if (symlink(name, tmp) < 0 || rename(tmp, link_path) < 0) /* atomic, as pty_runner does */
        die(link_path);
}

static void read_host(void)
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

static void flush_tx(void)
{
    if (!tx_len)
        return;
    ssize_t n = write(pty_master, tx_buf, tx_len);
    if (n < 0)
        n = 0;
    tx_dropped += tx_len - (size_t)n; /* nobody reading: lost, as on a UART */
    tx_len = 0;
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
            fprintf(trace, "r %llu\n", (unsigned long long)(cycle_base + when + cycles_per_byte()));
    }
    return when + cycles_per_byte();
}

static void schedule_inject(void)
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
    if (tx_len == sizeof(tx_buf))
        flush_tx();
    tx_buf[tx_len++] = (uint8_t)value;
    if (value == '\n') {
        if (trace)
            fprintf(trace, "t %llu\n", (unsigned long long)now_cycles());
        flush_tx();
    }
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
static double pwm_duty(void)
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

/* --- plant ---------------------------------------------------------------------------- */

#pragma pack(push, 1)
typedef struct {
    double time_s; /* emulated, monotonic across resets */
    uint8_t valves; /* bit 0 fill, 1 exhaust closed, 2 vacuum generator, 3 vent closed */
    uint8_t reserved;
    float pwm_duty;
} plant_request_t;
typedef struct {
    float inflation_ratio; /* sensor output / supply */
    float vacuum_ratio;
} plant_reply_t;
#pragma pack(pop)

static void full_io(int fd, void *buf, size_t len, int writing)
{
    uint8_t *p = buf;
    while (len) {
        ssize_t n = writing ? write(fd, p, len) : read(fd, p, len);
        if (n == 0) { /* the plant is gone: so is the rig */
            stop_requested = 1;
            return;
        }
        if (n < 0) {
            if (errno == EINTR)
                continue;
            stop_requested = 1;
            return;
        }
        p += n;
        len -= (size_t)n;
    }
}

static uint32_t ratio_to_mv(float ratio)
{
    /* simavr converts mV * 1023 / Vref; the ATmega's ADC is V * 1024 / Vref: scale so the
     * emulated ADC returns the datasheet's code. */
    double mv = ratio * SUPPLY_MV * 1024.0 / 1023.0;
    if (mv < 0)
        mv = 0;
    return (uint32_t)(mv + 0.5);
}

static void exchange_with_plant(void)
{
    sample_outputs();
    plant_request_t req = {
        .time_s = (double)now_cycles() / avr->frequency,
        .valves = valves,
        .pwm_duty = (float)pwm_duty(),
    };
    plant_reply_t rep;
    full_io(plant_fd, &req, sizeof(req), 1);
    full_io(plant_fd, &rep, sizeof(rep), 0);
    if (stop_requested)
        return;
    avr_raise_irq(adc_irq + ADC_IRQ_ADC0 + INF_SENSOR_ADC, ratio_to_mv(rep.inflation_ratio));
    avr_raise_irq(adc_irq + ADC_IRQ_ADC0 + VAC_SENSOR_ADC, ratio_to_mv(rep.vacuum_ratio));
}

/* --- pacing --------------------------------------------------------------------------- */

/* Wait until the wall clock reaches emulated cycle `target`, taking host bytes meanwhile.
 * Returns early once bytes arrived, so they reach the UART without a sleep's delay (the next
 * wait makes up for it). */
static void pace_until(uint64_t target)
{
    for (;;) {
        int64_t ahead = wall_anchor_ns + cycles_to_ns(target) - wall_ns();
        if (ahead < -LAG_RESET_NS) { /* frozen or starved: this board lost that time */
            wall_anchor_ns -= ahead;
            lag_resets++;
            return;
        }
        if (ahead <= 0)
            return;
        struct timespec ts = {(time_t)(ahead / 1000000000LL), (long)(ahead % 1000000000LL)};
        int room = rx_head - rx_tail < RX_QUEUE;
        struct pollfd pfd = {.fd = pty_master, .events = room ? POLLIN : 0};
        if (ppoll(&pfd, 1, &ts, NULL) > 0 && (pfd.revents & POLLIN)) {
            read_host();
            schedule_inject();
            return;
        }
    }
}

static void sleep_cb(avr_t *a, avr_cycle_count_t how_long)
{
    sleeping_cycles += how_long;
    /* The MCU sleeps ~9 times a millisecond; wait on the wall clock only once it is ahead by
     * more than PACE_SLACK_NS, not on every one (a system call each). */
    uint64_t target = cycle_base + a->cycle + how_long;
    if (wall_anchor_ns + cycles_to_ns(target) - wall_ns() > PACE_SLACK_NS)
        pace_until(target);
}

static avr_cycle_count_t plant_tick(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)param;
    read_host();
    schedule_inject();
    flush_tx();
    exchange_with_plant();
    if (trace)
        fflush(trace);
    /* A busy firmware never sleeps: hold it back here too. */
    if (wall_anchor_ns + cycles_to_ns(cycle_base + when) - wall_ns() > 1000000)
        pace_until(cycle_base + when);
    return when + avr_usec_to_cycles(a, PLANT_PERIOD_US);
}

static void start_timers(void)
{
    inject_scheduled = 0;
    avr_cycle_timer_register_usec(avr, PLANT_PERIOD_US, plant_tick, NULL);
    schedule_inject();
}

/* --- main ----------------------------------------------------------------------------- */

static void on_signal(int sig)
{
    if (sig == SIGUSR1)
        reset_requested = 1;
    else
        stop_requested = 1;
}

static void usage(void)
{
    fprintf(stderr, "usage: octoboard-emu --elf FILE --link PATH --plant-fd N [--trace FILE]\n");
    exit(2);
}

int main(int argc, char **argv)
{
    const char *elf = NULL, *trace_path = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--elf") && i + 1 < argc)
            elf = argv[++i];
        else if (!strcmp(argv[i], "--link") && i + 1 < argc)
            snprintf(link_path, sizeof(link_path), "%s", argv[++i]);
        else if (!strcmp(argv[i], "--plant-fd") && i + 1 < argc)
            plant_fd = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--trace") && i + 1 < argc)
            trace_path = argv[++i];
        else
            usage();
    }
    if (!elf || !link_path[0] || plant_fd < 0)
        usage();

    elf_firmware_t fw;
    memset(&fw, 0, sizeof(fw));
    if (elf_read_firmware(elf, &fw) != 0) {
        fprintf(stderr, "octoboard-emu: cannot read %s\n", elf);
        return 1;
    }
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr)
        return 1;
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    avr->frequency = F_CPU_HZ;
    avr->vcc = avr->avcc = avr->aref = (uint32_t)SUPPLY_MV;
    avr->log = LOG_ERROR;
    avr->sleep = sleep_cb;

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
    adc_irq = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, 0);
    const char ports[2] = {STR(VALVE_PORT)[0], STR(PROBE_PORT)[0]};
    for (int i = 0; i < 2; i++) {
        avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(ports[i]),
                                              IOPORT_IRQ_PIN_ALL), on_port, NULL);
    }

    if (trace_path && !(trace = fopen(trace_path, "w")))
        die(trace_path);
    signal(SIGPIPE, SIG_IGN);
    struct sigaction sa = {.sa_handler = on_signal};
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGUSR1, &sa, NULL);

    take_link_lock();
    open_pty();
    exchange_with_plant(); /* sensors read the rig before the first instruction */
    start_timers();
    wall_anchor_ns = wall_ns();
    printf("octoboard-emu: %s on %s\n", elf, link_path);
    fflush(stdout);

    uint64_t last_cycle = 0;
    uint32_t steps = 0;
    int exit_code = 0;
    while (!stop_requested) {
        if (reset_requested) {
            reset_requested = 0;
            avr_reset(avr);
        }
        int state = avr_run(avr);
        if (avr->cycle < last_cycle) /* some simavr versions restart the count on reset */
            cycle_base += last_cycle;
        last_cycle = avr->cycle;
        /* A reset (the button, or the MCU's own watchdog) cancels every cycle timer. */
        if ((++steps & 0xFFF) == 0 && avr_cycle_timer_status(avr, plant_tick, NULL) == 0) {
            if (trace)
                fprintf(trace, "z %llu\n", (unsigned long long)now_cycles());
            start_timers();
        }
        if (state == cpu_Done || state == cpu_Crashed) {
            fprintf(stderr, "octoboard-emu: the firmware stopped (state %d)\n", state);
            exit_code = 3;
            break;
        }
    }
    if (trace) {
        fprintf(trace, "s %llu %llu\n", (unsigned long long)now_cycles(),
                (unsigned long long)sleeping_cycles);
        fclose(trace);
    }
    fprintf(stderr, "octoboard-emu: %.3f s emulated, %.1f %% asleep, %llu lag resets, "
            "%llu bytes to nobody\n", (double)now_cycles() / avr->frequency,
            100.0 * (double)sleeping_cycles / (double)(now_cycles() ? now_cycles() : 1),
            (unsigned long long)lag_resets, (unsigned long long)tx_dropped);
    unlink(link_path); /* the files first, then the lock: no newcomer's lock file is removed */
    unlink(lock_path);
    close(lock_fd);
    return exit_code;
}
