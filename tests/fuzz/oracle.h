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

#ifdef FUZZ_STANDALONE
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Replay without libFuzzer: run each file named on the command line once, whole. 0, or 2 when
 * a file cannot be read. */
static int fuzz_replay(int argc, char **argv, const char *name)
{
    for (int k = 1; k < argc; ++k) {
        FILE *f = fopen(argv[k], "rb");
        if (!f) {
            fprintf(stderr, "cannot open %s\n", argv[k]);
            return 2;
        }
        size_t cap = 1 << 16, size = 0;
        uint8_t *buf = malloc(cap);
        while (buf) {
            size += fread(buf + size, 1, cap - size, f);
            if (size < cap)
                break;
            uint8_t *bigger = realloc(buf, 2 * cap);
            if (!bigger) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = bigger;
            cap *= 2;
        }
        fclose(f);
        if (!buf)
            return 2;
        LLVMFuzzerTestOneInput(buf, size);
        free(buf);
    }
    printf("%s: %d input(s) ran\n", name, argc - 1);
    return 0;
}
#endif

#endif
