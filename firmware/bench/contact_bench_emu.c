/* Runs build/contact_bench.elf on simavr to its end and prints, in emulated cycles, every edge
 * of the probe pin (PB6: "p CYCLE 0|1") and of the decision pin (PB7: "d CYCLE 1"), then
 * "s CYCLES state". bench/contact_firmware.py reads it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_ioport.h"
#include "sim_avr.h"
#include "sim_elf.h"

static avr_t *avr;

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    printf("%c %llu %u\n", *(const char *)param, (unsigned long long)avr->cycle, value);
}

int main(int argc, char **argv)
{
    elf_firmware_t fw;
    memset(&fw, 0, sizeof(fw));
    if (argc != 2 || elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "usage: contact-bench-emu build/contact_bench.elf\n");
        return 2;
    }
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr)
        return 1;
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    avr->frequency = 16000000;
    avr->log = LOG_ERROR;
    static const char probe = 'p', decision = 'd';
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 6), on_pin,
                            (void *)&probe);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 7), on_pin,
                            (void *)&decision);
    int state = cpu_Running;
    while (state != cpu_Done && state != cpu_Crashed)
        state = avr_run(avr);
    printf("s %llu %s\n", (unsigned long long)avr->cycle, state == cpu_Done ? "done" : "crashed");
    return state == cpu_Done ? 0 : 1;
}
