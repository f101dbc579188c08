/* cli_interrupt.h -- SIGINT, SIGTERM and SIGHUP end a command cleanly: the
 * handler only records the signal; long library calls see it through
 * their progress callback and cancel (removing their temporaries), edit
 * scripts stop between operations, and main then dies of the same signal
 * so that the shell sees how the command ended. */
#ifndef CLI_INTERRUPT_H
#define CLI_INTERRUPT_H

/* Install the handlers (once, in main). */
void cli_interrupt_install(void);
/* The signal received so far, or 0. */
int cli_interrupted(void);
/* If a signal was received: restore its default action and raise it. */
void cli_interrupt_finish(void);

#endif
