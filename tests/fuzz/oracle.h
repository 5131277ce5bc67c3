/* The guarantee check of the fuzz harnesses: a failed guarantee is printed with the harness's
 * name (FUZZ_NAME, defined before this header) and aborts, which libFuzzer reports as a
 * crash. */
#ifndef EDMD_FUZZ_ORACLE_H
#define EDMD_FUZZ_ORACLE_H

#include <stdio.h>
#include <stdlib.h>

#define ORACLE(cond, ...)                                                                   \
    do {                                                                                    \
        if (!(cond)) {                                                                      \
            fprintf(stderr, FUZZ_NAME ": guarantee failed at line %d: %s\n  ", __LINE__,     \
                    #cond);                                                                 \
            fprintf(stderr, __VA_ARGS__);                                                   \
            fprintf(stderr, "\n");                                                          \
            abort();                                                                        \
        }                                                                                   \
    } while (0)

#endif
