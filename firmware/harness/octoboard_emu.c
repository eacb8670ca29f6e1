/* octoboard-emu: the compiled firmware on an emulated ATmega2560 (simavr), behind a pty.
 *
 *   octoboard-emu --elf build/octoboard.elf --link /tmp/x/board --plant-fd 3 [--trace FILE]
 *
 * - USART0 <-> a pseudo-terminal whose slave is linked at --link, a path of this run's own
 *   (wire.c: the bridge lives in the emulation loop; host bytes go into the UART one per byte
 *   time, as on a wire).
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
#include <gelf.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "avr_adc.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_time.h"

#include "pins.h"
#include "wire.h"

#define PLANT_PERIOD_US 500
#define SUPPLY_MV 5000.0
#define LAG_RESET_NS 200000000LL /* further behind than this: re-anchor, do not race to catch up */
#define PACE_SLACK_NS 300000LL

static avr_t *avr;
static FILE *trace; /* NULL unless --trace */
static int plant_fd = -1;
static char link_path[512];
static volatile sig_atomic_t reset_requested, stop_requested;

static uint64_t cycle_base; /* emulated cycles before the last reset */
static uint64_t sleeping_cycles;
static int64_t wall_anchor_ns; /* wall time at emulated cycle 0 */
static uint64_t lag_resets;
static avr_irq_t *adc_irq;
static uint32_t answers_dropped_addr; /* the firmware's tx_share.answers_dropped in data space */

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

/* --- the firmware's own counters ------------------------------------------------------ */

/* Data-space address of a global of the ELF (avr-gcc links RAM at 0x800000), 0 if absent. */
static uint32_t data_symbol(const char *elf_path, const char *name)
{
    uint32_t addr = 0;
    int fd = open(elf_path, O_RDONLY);
    if (fd < 0 || elf_version(EV_CURRENT) == EV_NONE)
        return 0;
    Elf *e = elf_begin(fd, ELF_C_READ, NULL);
    for (Elf_Scn *scn = NULL; e && (scn = elf_nextscn(e, scn)) != NULL;) {
        GElf_Shdr sh;
        if (!gelf_getshdr(scn, &sh) || sh.sh_type != SHT_SYMTAB)
            continue;
        Elf_Data *data = elf_getdata(scn, NULL);
        for (size_t i = 0; data && i < sh.sh_size / sh.sh_entsize; i++) {
            GElf_Sym sym;
            const char *sym_name;
            if (gelf_getsym(data, (int)i, &sym) && (sym_name = elf_strptr(e, sh.sh_link, sym.st_name))
                && !strcmp(sym_name, name))
                addr = (uint32_t)(sym.st_value & 0xFFFF);
        }
    }
    if (e)
        elf_end(e);
    close(fd);
    return addr;
}

static uint32_t answers_dropped(void)
{
    if (!answers_dropped_addr)
        return 0;
    const uint8_t *b = &avr->data[answers_dropped_addr]; /* little-endian, as the AVR stores it */
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

/* --- plant ---------------------------------------------------------------------------- */

#pragma pack(push, 1)
typedef struct {
    double time_s; /* emulated, monotonic across resets */
    uint8_t valves; /* bit 0 fill, 1 exhaust closed, 2 vacuum generator, 3 vent closed */
    uint8_t reserved;
    float pwm_duty;
    uint32_t answers_dropped; /* the firmware's count, for the rig's `counters` command */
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
    plant_request_t req = {
        .time_s = (double)now_cycles() / avr->frequency,
        .valves = wire_valves(),
        .pwm_duty = (float)wire_pwm_duty(),
        .answers_dropped = answers_dropped(),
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
        struct pollfd pfd = {.fd = wire_fd(), .events = wire_has_room() ? POLLIN : 0};
        if (ppoll(&pfd, 1, &ts, NULL) > 0 && (pfd.revents & POLLIN)) {
            wire_read_host();
            wire_schedule_inject();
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
    wire_read_host();
    wire_schedule_inject();
    wire_flush();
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
    wire_timers_reset();
    avr_cycle_timer_register_usec(avr, PLANT_PERIOD_US, plant_tick, NULL);
    wire_schedule_inject();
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
    answers_dropped_addr = data_symbol(elf, "tx_share");

    adc_irq = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, 0);

    if (trace_path && !(trace = fopen(trace_path, "w")))
        die(trace_path);
    wire_attach(&(wire_setup_t){.avr = avr, .trace = trace, .now_cycles = now_cycles});
    signal(SIGPIPE, SIG_IGN);
    struct sigaction sa = {.sa_handler = on_signal};
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGUSR1, &sa, NULL);

    if (!wire_open(link_path))
        return 1;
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
            "%llu bytes to nobody, %lu answers dropped since the last reset\n",
            (double)now_cycles() / avr->frequency,
            100.0 * (double)sleeping_cycles / (double)(now_cycles() ? now_cycles() : 1),
            (unsigned long long)lag_resets, (unsigned long long)wire_bytes_dropped(),
            (unsigned long)answers_dropped());
    wire_close();
    return exit_code;
}
