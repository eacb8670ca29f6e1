/* The core's long work (a request's fields read and printed one after the other, a hostile
 * field's 256-bit division bit by bit, a long frame's checksum 16 bytes at a time) calls
 * core_yield() between its steps. The firmware runs a
 * due control cycle there (main.c), so no request, however long its fields, holds the 1 ms cycle
 * up by more than one step (a few hundred microseconds). A no-op unless the program defines it:
 * the default is weak (bignum.c). A step never leaves the board half changed: a request's state
 * changes come after its fields are read and before its answer is printed. */
#ifndef OCTO_YIELD_H
#define OCTO_YIELD_H

void core_yield(void);

#endif
