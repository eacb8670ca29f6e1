/* octoboard firmware for the ATmega2560 (Arduino Mega 2560): protocol v1 on USART0 at 115200,
 * both pressure loops closed on the board at 1 kHz, the safety of PROTOCOL.md section 9.
 *
 * From reset every valve is de-energised, which vents both lines (control.h); the board then
 * streams telemetry at 100 Hz with no host, and arms its host watchdog on the first frame. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>

#include "board.h"
#include "control.h"
#include "frame.h"
#include "hw.h"
#include "tx_share.h"
#include "yield.h"

/* A hung loop must not leave valves energised: the MCU's own watchdog resets it (into the
 * safe state) if no control cycle has run for this long. */
#define MCU_WATCHDOG WDTO_60MS

static board_t board;
static loop_state_t loops;
static frame_decoder_t decoder;
static measurement_t measured;
static char answer[FRAME_MAX_LEN + 8];
static char telemetry[FRAME_MAX_LEN + 8]; /* its own: a TEL may go out while an answer is built */
/* Answers dropped for want of TX room are counted in tx_share.answers_dropped (read it with a
 * debugger; the emulator prints it when it stops). */
tx_share_t tx_share;
static uint16_t answer_end; /* uart_tx_written() after the last answer */

/* After a watchdog reset the watchdog stays enabled at its shortest period: turn it off before
 * main() so start-up cannot be reset mid-way. */
void early_wdt_off(void) __attribute__((naked, used, section(".init3")));
void early_wdt_off(void)
{
    MCUSR = 0;
    wdt_disable();
}

static void control_cycle(void)
{
    probe(true);
    wdt_reset();
    sensors_read(&measured);
    board_control(&board, clock_ms(), &measured);
    outputs_t out;
    control_step(&loops, board.inflation_target_kpa, measured.inflation_kpa,
                 board.vacuum_setpoint_kpa, measured.vacuum_kpa, &out);
    outputs_apply(&out);
    fault_led(board.faults != 0);
    board_contact(&board, clock_ms(), &measured); /* after the outputs: they never wait for it */
    probe(false);
}

/* Bytes until one frame is handled, or until the next control cycle is due: a stream of input,
 * however fast, holds the cycle up by one request's work at most, and an answer that finds the
 * TX ring full is dropped, never waited for. */
static void handle_input(void)
{
    uint8_t byte;
    frame_t frame;
    while (!sensors_ready_pending() && uart_read(&byte)) {
        if (frame_decoder_feed(&decoder, byte, &frame)) {
            uint32_t now_us = clock_us();
            uint8_t len = board_handle(&board, &frame, clock_ms(), now_us, answer,
                                       sizeof(answer));
            bool tel_due = board_telemetry_due(&board, now_us);
            bool queued = uart_tx_queued(answer_end);
            if (tx_share_answer(&tx_share, uart_tx_free(), len, tel_due, queued)) {
                uart_write(answer, len);
                answer_end = uart_tx_written();
            }
            return;
        }
    }
}

/* The board's contact decisions, the oldest first, while the TX ring has room (section 15). */
static void send_contact(void)
{
    uint8_t len;
    while ((len = board_contact_frame(&board, telemetry, sizeof(telemetry))) &&
           tx_share_contact(&tx_share, uart_tx_free(), len)) {
        uart_write(telemetry, len);
        board_contact_sent(&board);
    }
}

static void send_telemetry(void)
{
    uint32_t now_us = clock_us();
    if (!board_telemetry_due(&board, now_us) || !tx_share_telemetry(&tx_share, uart_tx_free()))
        return;
    uint8_t len = board_telemetry(&board, clock_ms(), now_us, &measured, telemetry,
                                  sizeof(telemetry));
    uart_write(telemetry, len);
}

/* The 1 ms work, when the ADC has handed over a sequence. Also run between the steps of a
 * request's work (core_yield, yield.h): its answer has a buffer of its own. */
static void run_cycle(void)
{
    static bool running; /* a TEL's own checksum yields too: no cycle inside a cycle */
    if (running || !sensors_take_ready()) /* once a millisecond, on samples a few 100 us old */
        return;
    running = true;
    control_cycle();
    send_contact();
    send_telemetry(); /* checked once a cycle: the schedule keeps microseconds */
    running = false;
}

/* Asked ~10 times a millisecond (each wake-up, each yield): the test comes before the call, whose
 * register saves alone cost 4 % of the MCU. */
static inline void run_cycle_if_due(void)
{
    if (sensors_ready_pending())
        run_cycle();
}

void core_yield(void)
{
    run_cycle_if_due();
}

static void idle(void)
{
    /* Sleep until the next interrupt unless work is already waiting; sei right before sleep
     * takes effect after it, so no wake-up can slip in between. */
    cli();
    if (!uart_rx_pending() && !sensors_ready_pending()) {
        sleep_enable();
        sei();
        sleep_cpu();
        sleep_disable();
    }
    sei();
}

int main(void)
{
    outputs_init();
    clock_init();
    sensors_init();
    uart_init();
    frame_decoder_init(&decoder);
    control_init(&loops);
    board_init(&board, 0);
    measured.inflation_sensor_ok = measured.vacuum_sensor_ok = true;
    set_sleep_mode(SLEEP_MODE_IDLE);
    wdt_enable(MCU_WATCHDOG);
    sei();
    for (;;) {
        handle_input();
        run_cycle_if_due();
        idle();
    }
}
