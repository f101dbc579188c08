/* test_main.c -- runs the registered tests (all, or those named). */
#include "test_list.h"
#include "test_util.h"

#include "splinecast.h"

#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *name;
    void (*fn)(void);
} test_entry;

static const test_entry TESTS[] = {
#define TEST_ENTRY(name) {#name, test_##name},
    TEST_LIST(TEST_ENTRY)
#undef TEST_ENTRY
};

int main(int argc, char **argv)
{
    int passed = 0, failed = 0;
    /* Kernels forced to a set this machine cannot run are refused and the
     * generic ones run instead: the whole list would repeat the generic
     * run, so only the refusal's own test runs (core_cpu_generic and the
     * core.* entries test those kernels). */
    const char *why = NULL, *want = getenv("SPLINECAST_CPU");
    int refused = argc < 2 && want && *want && sc_cpu_status(&why) != SC_OK;
    if (refused)
        printf("SPLINECAST_CPU=%s refused (%s): its refusal is tested, not the generic "
               "kernels again\n", want, why);
    for (size_t t = 0; t < sizeof TESTS / sizeof TESTS[0]; t++) {
        int wanted = argc < 2 && (!refused || !strcmp(TESTS[t].name, "cpu_path_reported"));
        for (int a = 1; a < argc; a++)
            wanted |= strcmp(argv[a], TESTS[t].name) == 0;
        if (!wanted)
            continue;
        int before = test_failures;
        TESTS[t].fn();
        int ok = test_failures == before;
        printf("%s %s\n", ok ? "ok  " : "FAIL", TESTS[t].name);
        ok ? passed++ : failed++;
    }
    for (int a = 1; a < argc; a++) { /* a name that matches nothing is an error */
        int known = 0;
        for (size_t t = 0; t < sizeof TESTS / sizeof TESTS[0]; t++)
            known |= strcmp(argv[a], TESTS[t].name) == 0;
        if (!known) {
            fprintf(stderr, "no test named '%s'\n", argv[a]);
            failed++;
        }
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
