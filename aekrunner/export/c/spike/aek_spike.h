/* The strategy's application for a SPIKE Prime hub under SPIKE-RT: the tasks and the cyclic
 * notification of app.cfg, and what the configurator needs to build them.
 *
 * app.cfg includes this header, and the configurator reads it with TOPPERS_MACRO_ONLY defined,
 * so everything but the macros stays inside the #ifndef below.
 */
#ifndef AEK_SPIKE_H
#define AEK_SPIKE_H

#include <kernel.h>

/* Task priorities (1 is the highest). 5 is the priority of SPIKE-RT's sample main tasks, below
 * its pybricks task (4, drivers/pybricks.h), which serves the devices. The main task sets up the
 * devices and the runtime, starts the cyclic notification and ends; the tick task has the same
 * priority, so that it first runs once the main task has ended. */
#ifndef AEK_SPIKE_MAIN_PRIORITY
#define AEK_SPIKE_MAIN_PRIORITY 5
#endif
#ifndef AEK_SPIKE_TICK_PRIORITY
#define AEK_SPIKE_TICK_PRIORITY 5
#endif

#ifndef AEK_SPIKE_STACK_SIZE
#define AEK_SPIKE_STACK_SIZE 4096 /* bytes, as SPIKE-RT's samples give each task */
#endif

/* The tick task's period in microseconds (ASP3's time unit): the runtime's tick, the GCD of its
 * task periods (4, 4, 10, 50 and 4 ms), which is 2 ms. aek_spike.c refuses to start when the
 * runtime's tick differs. */
#ifndef AEK_SPIKE_TICK_US
#define AEK_SPIKE_TICK_US 2000
#endif

#ifndef TOPPERS_MACRO_ONLY

extern void aek_spike_main_task(intptr_t exinf);
extern void aek_spike_tick_task(intptr_t exinf);

#endif /* TOPPERS_MACRO_ONLY */

#endif
