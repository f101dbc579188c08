/* cli_interrupt.c -- see cli_interrupt.h. */
#include "cli_interrupt.h"

#include <signal.h>
#include <string.h>

static volatile sig_atomic_t cli__signal;

static void cli__on_signal(int sig)
{
    if (!cli__signal)
        cli__signal = sig;
}

void cli_interrupt_install(void)
{
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cli__on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART; /* blocking reads and writes carry on */
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++) {
        struct sigaction old;
        /* A signal ignored by whoever started us (nohup) stays ignored. */
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        sigaction(sigs[k], &sa, NULL);
    }
}

int cli_interrupted(void) { return cli__signal; }

void cli_interrupt_finish(void)
{
    int sig = cli__signal;
    if (!sig)
        return;
    signal(sig, SIG_DFL);
    raise(sig);
}
