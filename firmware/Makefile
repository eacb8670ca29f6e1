# octoboard firmware (ATmega2560), its simavr harness and the host build of its protocol core.
#   make            the firmware (build/octoboard.elf/.hex, both output arrangements) + avr-size
#   make emulator   the harness that runs an ELF on simavr behind a pty
#   make host       libocto_core.so and test_core for the host (gcc)
#   make flash PORT=/dev/ttyACM0 [OUTPUT=proportional]
MCU := atmega2560
F_CPU := 16000000UL
BUILD := build
OUTPUT ?= valves
PORT ?= /dev/ttyACM0
ifeq ($(filter valves proportional,$(OUTPUT)),)
$(error OUTPUT=$(OUTPUT): must be valves (on-off fill/exhaust valves, the default) or proportional)
endif

CORE_SRC := src/core/crc16.c src/core/frame.c src/core/bignum.c src/core/number_parse.c \
	src/core/number_print.c src/core/err_text.c src/core/requests.c src/core/board.c \
	src/core/control.c src/core/tx_share.c src/core/contact.c src/core/board_contact.c
AVR_SRC := src/avr/main.c src/avr/clock.c src/avr/sensors.c src/avr/uart.c src/avr/outputs.c
HEADERS := $(wildcard include/*.h src/core/*.h src/avr/*.h)
INCLUDES := -Iinclude -Isrc/core -Isrc/avr

AVR_CC := avr-gcc
# EXTRA_CFLAGS=-DBOARD_HAS_INFLATION=0 (or _VACUUM=0) builds a board for one line of a split rig.
AVR_CFLAGS := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -Os -std=gnu11 -Wall -Wextra -Werror \
	-ffunction-sections -fdata-sections -fshort-enums $(INCLUDES) $(EXTRA_CFLAGS)
AVR_LDFLAGS := -mmcu=$(MCU) -Wl,--gc-sections

HOST_CFLAGS := -O2 -std=c11 -Wall -Wextra -Werror -fPIC $(INCLUDES)
SIMAVR_CFLAGS := -O2 -std=gnu11 -Wall -Wextra -Werror -Iinclude -I/usr/include/simavr \
	-I/usr/include/simavr/parts
SIMAVR_LIBS := -lsimavr -lelf -lpthread -lm

ELF_valves := $(BUILD)/octoboard.elf
ELF_proportional := $(BUILD)/octoboard-proportional.elf

.PHONY: all firmware emulator host flash size clean contact-bench
all: firmware emulator host

firmware: $(ELF_valves) $(ELF_proportional) $(BUILD)/octoboard.hex $(BUILD)/octoboard-proportional.hex size

size: $(ELF_valves) $(ELF_proportional)
	@avr-size --mcu=$(MCU) -C $(ELF_valves) | grep -E "Program|Data"
	@avr-size --format=berkeley $(ELF_valves) $(ELF_proportional)

$(BUILD)/octoboard.elf: $(CORE_SRC) $(AVR_SRC) $(HEADERS) | $(BUILD)
	$(AVR_CC) $(AVR_CFLAGS) -DINFLATION_OUTPUT=1 $(CORE_SRC) $(AVR_SRC) $(AVR_LDFLAGS) -o $@

$(BUILD)/octoboard-proportional.elf: $(CORE_SRC) $(AVR_SRC) $(HEADERS) | $(BUILD)
	$(AVR_CC) $(AVR_CFLAGS) -DINFLATION_OUTPUT=2 $(CORE_SRC) $(AVR_SRC) $(AVR_LDFLAGS) -o $@

$(BUILD)/%.hex: $(BUILD)/%.elf
	avr-objcopy -O ihex -R .eeprom $< $@

emulator: $(BUILD)/octoboard-emu

HARNESS_SRC := harness/octoboard_emu.c harness/wire.c

$(BUILD)/octoboard-emu: $(HARNESS_SRC) harness/wire.h include/pins.h | $(BUILD)
	gcc $(SIMAVR_CFLAGS) $(HARNESS_SRC) -o $@ $(SIMAVR_LIBS)

host: $(BUILD)/libocto_core.so $(BUILD)/libocto_core_vac.so $(BUILD)/test_core

HOST_API := test/host_api.c test/host_contact.c

$(BUILD)/libocto_core.so: $(HOST_API) $(CORE_SRC) $(HEADERS) | $(BUILD)
	gcc $(HOST_CFLAGS) -shared $(HOST_API) $(CORE_SRC) -o $@ -lm

# A vacuum-only board (the vacuum generator's half of a split rig), for the host tests.
$(BUILD)/libocto_core_vac.so: $(HOST_API) $(CORE_SRC) $(HEADERS) | $(BUILD)
	gcc $(HOST_CFLAGS) -DBOARD_HAS_INFLATION=0 -shared $(HOST_API) $(CORE_SRC) -o $@ -lm

$(BUILD)/test_core: test/test_core.c $(CORE_SRC) $(HEADERS) | $(BUILD)
	gcc $(HOST_CFLAGS) test/test_core.c $(CORE_SRC) -o $@ -lm

# The contact detector alone on the emulated MCU, for bench/contact_firmware.py (which writes
# build/contact_stream.h, a table case's stream): with and without the detector, and the
# harness that counts each sample's cycles.
CONTACT_BENCH_SRC := bench/contact_bench.c src/core/contact.c

contact-bench: $(BUILD)/contact_bench.elf $(BUILD)/contact_bench_bare.elf $(BUILD)/contact-bench-emu

$(BUILD)/contact_bench.elf: $(CONTACT_BENCH_SRC) src/core/contact.h $(BUILD)/contact_stream.h
	$(AVR_CC) $(AVR_CFLAGS) -I$(BUILD) $(CONTACT_BENCH_SRC) $(AVR_LDFLAGS) -o $@

$(BUILD)/contact_bench_bare.elf: $(CONTACT_BENCH_SRC) src/core/contact.h $(BUILD)/contact_stream.h
	$(AVR_CC) $(AVR_CFLAGS) -DBENCH_NO_DETECTOR -I$(BUILD) $(CONTACT_BENCH_SRC) $(AVR_LDFLAGS) -o $@

$(BUILD)/contact-bench-emu: bench/contact_bench_emu.c | $(BUILD)
	gcc $(SIMAVR_CFLAGS) $< -o $@ $(SIMAVR_LIBS)

# The Mega 2560's stk500v2 bootloader: avrdude -c wiring, 115200 baud, no chip erase (-D).
flash: $(BUILD)/octoboard$(if $(filter proportional,$(OUTPUT)),-proportional).hex
	avrdude -p m2560 -c wiring -P $(PORT) -b 115200 -D -U flash:w:$<:i

$(BUILD):
	mkdir -p $@

clean:
	rm -rf $(BUILD)
