/* Everything a bench rig calibrates, in one place (docs/FIRMWARE.md, "Calibration").
 * Plain numbers only: the emulator's plant (octogripper_ros/emulated/calibration.py) reads this
 * file too, so the simulated sensors and the firmware agree on every constant here. */
#ifndef OCTO_CALIBRATION_H
#define OCTO_CALIBRATION_H

/* Ratiometric pressure sensors: output = supply * (0.1 + 0.8 * (p - MIN) / (MAX - MIN)), i.e.
 * 0.5 V at MIN and 4.5 V at MAX on a 5 V supply. The ADC uses the same 5 V (AVCC) as its
 * reference, so supply drift cancels. OFFSET is the zero trim: the reading with the line open
 * to air, subtracted. */
#define INF_SENSOR_MIN_KPA 0.0
#define INF_SENSOR_MAX_KPA 500.0
#define INF_SENSOR_OFFSET_KPA 0.0
#define VAC_SENSOR_MIN_KPA -100.0
#define VAC_SENSOR_MAX_KPA 0.0
#define VAC_SENSOR_OFFSET_KPA 0.0

/* A reading outside this share of the supply is no pressure at all but a cut or shorted wire
 * (each input has a pull-down, so an open sensor reads 0 V): latch SENSOR and vent. */
#define SENSOR_VALID_LOW_FRACTION 0.05
#define SENSOR_VALID_HIGH_FRACTION 0.95

/* Inflation output. 1 = fill and exhaust on-off valves (the default: the paper's arrangement);
 * 2 = one proportional valve on PWM (5/3 centre-closed, 50 % duty = closed). */
#define INFLATION_OUTPUT_VALVES 1
#define INFLATION_OUTPUT_PROPORTIONAL 2
#ifndef INFLATION_OUTPUT
#define INFLATION_OUTPUT INFLATION_OUTPUT_VALVES
#endif

/* On-off valves: a valve opens only for an error above this, or above half the pressure step
 * it was last seen to make in one control cycle if that is more (control.c learns it). */
#define VALVE_OPEN_ERROR_KPA 1.5
/* The fill step assumed until one is seen (the exhaust's: twice it): near the largest step the
 * rig makes, so a first approach pulses instead of overshooting. */
#define VALVE_STEP_PRIOR_KPA 12.0

/* Proportional valve: fully open this far from target. The band widens toward low pressure,
 * where the chamber is stiff and the pressure moves fastest per unit of flow (16 kPa/ms at
 * full flow and 0 kPa on the 4.5 deg arm, 0.35 kPa/ms at 250 kPa): a 1 kHz loop with ~1 ms of
 * delay stays stable with band * 1.5 > speed * delay. Tune both to the actuator. */
#define PROPORTIONAL_BAND_KPA 8.0          /* at and above the knee */
#define PROPORTIONAL_BAND_LOW_KPA 24.0     /* at 0 kPa */
#define PROPORTIONAL_BAND_KNEE_KPA 120.0

/* Vacuum generator valve: off once the line reaches the setpoint, on again this much above. */
#define VACUUM_HYSTERESIS_KPA 2.0

#endif
