# Two commands do everything on a fresh machine:  make demo  and  make test.
# The ROS 2 kilted wheels are CPython 3.11 only, so the venv is built with python3.11 explicitly.
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# DDS stays on this machine unless the caller asked otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

.PHONY: venv demo lint test bench mutants clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found; the ROS 2 kilted wheels need CPython 3.11 (set PYTHON=/path/to/python3.11)"; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || { echo "error: $(PYTHON) is not CPython 3.11"; exit 1; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	venv_interfaces/build.sh $(VENV)
	touch $(STAMP)

# control_msgs/GripperCommand (msg + action) for the venv: no control_msgs wheel exists, so
# venv_interfaces/build.sh generates it with the rosidl wheels into the venv (about 15 s, once;
# again when these files change). Never part of the ament_python package's install: on a ROS
# install control_msgs comes from rosdep (package.xml).
$(STAMP): requirements-interfaces.txt $(wildcard venv_interfaces/build.sh venv_interfaces/control_msgs/*.* venv_interfaces/control_msgs/*/*)

demo: $(STAMP)
	$(PY) -m octogripper_ros.nodes.demo $(if $(BOARD),--board $(BOARD))

# Static checks: ruff, its format, mypy (strict on the ROS-free core; pyproject.toml). About
# 8 s the first time, under a second after (mypy's cache lives in the venv).
lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy

# The suite on two pytest-xdist workers: test/conftest.py keeps every real-time test in one group
# that one worker runs one test at a time (plain `pytest` runs it all serially).
test: lint
	OCTOGRIPPER_REQUIRE_FIRMWARE=1 $(PY) -m pytest -n 2 --dist loadgroup

BENCH_STAMP := $(VENV)/.bench-installed

$(BENCH_STAMP): $(STAMP) requirements-bench.txt
	$(PY) -m pip install --quiet -r requirements-bench.txt
	touch $(BENCH_STAMP)

# Every benchmark once (figures, not tests; several minutes). PyElastica only here.
bench: $(BENCH_STAMP)
	@for b in bench/[!_]*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

MUTANTS_STAMP := $(VENV)/.mutants-installed

$(MUTANTS_STAMP): $(STAMP) requirements-mutants.txt
	$(PY) -m pip install --quiet -r requirements-mutants.txt
	touch $(MUTANTS_STAMP)

# Mutation testing of safety.py, the link engine and the hardware modules (mutmut; tens of
# minutes, not part of make test): prints the score and every surviving mutant (docs/MUTANTS.md).
mutants: $(MUTANTS_STAMP)
	nice -n 19 $(PY) scripts/mutants.py

clean:
	rm -rf build install log *.egg-info .pytest_cache .ruff_cache

# --- Reference firmware (firmware/, docs/FIRMWARE.md) -------------------------------------------
# `make firmware` builds the ATmega2560 ELF/HEX (both inflation outputs) and prints avr-size;
# `make flash PORT=/dev/ttyACM0 [OUTPUT=proportional]` writes it with avrdude; `make test` also
# builds the simavr harness and the host build of the protocol core its tests use. Missing Debian
# packages are installed when running as root, otherwise the command that installs them is shown.
FIRMWARE_DEBS := gcc-avr avr-libc simavr libsimavr-dev libsimavrparts1 libelf-dev avrdude
OUTPUT ?= valves
PORT ?= /dev/ttyACM0

.PHONY: firmware firmware-emulator firmware-deps flash

firmware-deps:
	@missing=$$(for p in $(FIRMWARE_DEBS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
		| grep -q "install ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
			echo "installing $$missing"; \
			apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing \
				>/dev/null || exit 1; \
		else \
			echo "error: the firmware needs Debian packages: $$missing"; \
			echo "  sudo apt-get update && sudo apt-get install -y $(FIRMWARE_DEBS)"; \
			exit 1; \
		fi; \
	fi

firmware: firmware-deps
	$(MAKE) --no-print-directory -C firmware firmware

firmware-emulator: firmware-deps
	$(MAKE) --no-print-directory -C firmware all

flash: firmware-deps
	$(MAKE) --no-print-directory -C firmware flash PORT=$(PORT) OUTPUT=$(OUTPUT)

test: firmware-emulator

# make demo BOARD=firmware: the sheet task on the reference firmware, emulated.
ifeq ($(BOARD),firmware)
demo: firmware-emulator
endif
