/* Structure-aware libFuzzer target for edmd_load: real snapshots, edited field by field.
 *
 * Seven base snapshots of running systems (walls; periodic with one big disc, so that the
 * big-disc reaches matter; a channel; three discs; a walled box under gravity; a periodic box
 * growing with rescaling; an inelastic channel under the Andersen thermostat, so that the
 * edits reach the gravity, growth and thermostat blocks) are made once. An input picks a base
 * (byte 0) and then reads as a sequence of typed mutations (tests/c/forge.h, forge_mutate:
 * indices, links, doubles incl. NaN, inf and huge values, flags, in the header's scalars, the
 * disc records, the events, the cell slots, the queue's nodes and ring), the checksum is
 * recomputed and the result loaded. Then:
 *   - refused: it must be EDMD_ECORRUPT with a message and no handle;
 *   - loaded: it runs a bounded number of events (EDMD_OK, or a stuck or slowed run's
 *     EDMD_ECOLLAPSE, EDMD_EJAMMED or EDMD_ERANGE, or with growth a box outgrown, EDMD_EGRID
 *     or EDMD_EBOX), and its own
 *     snapshot must load again with the same hash (every invariant still holds), unless a
 *     mass or speed lies beyond what doubles carry (then only memory safety is asked).
 * Any other outcome aborts (a crash for libFuzzer), as do sanitizer reports and hangs.
 *
 * Build (tests/fuzz/run.sh does this):
 *   clang -g -O1 -fsanitize=fuzzer,address,undefined -Ilibedmd/include -Ilibedmd/src \
 *         -Itests/c tests/fuzz/fuzz_snapshot.c libedmd/src/[a-z]*.c -lgsl -lgslcblas -lm
 * With -DFUZZ_STANDALONE it has a main() that runs the files named on the command line. */
#include "forge.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_EDITS 8

#define FUZZ_NAME "fuzz_snapshot"
#include "oracle.h"

typedef struct base {
    unsigned char *buf;
    size_t size;
    forge_map map;
} base;

#define N_BASES 7

static base g_base[N_BASES];
static int g_ready = 0;

/* The features a base system runs with (0 for none). */
typedef struct features {
    double xi, gy, growth, rescale_kT, andersen_rate;
} features;

static void make_base(base *b, size_t n, unsigned periodic, double phi, int big, uint64_t seed,
                      features f)
{
    char msg[512] = "";
    edmd_sim *sim = forge_system(n, periodic, phi, big, f.xi, seed, msg, sizeof msg);
    ORACLE(sim != NULL, "base system: %s", msg);
    const double g[2] = {0.0, f.gy};
    ORACLE(edmd_set_gravity(sim, g) == EDMD_OK, "base gravity: %s", edmd_last_error(sim));
    ORACLE(edmd_set_growth_rate(sim, f.growth) == EDMD_OK, "base growth: %s",
           edmd_last_error(sim));
    ORACLE(edmd_set_rescale(sim, f.rescale_kT, 2.0) == EDMD_OK, "base rescaling: %s",
           edmd_last_error(sim));
    ORACLE(edmd_set_andersen(sim, 1.0, f.andersen_rate, seed + 7) == EDMD_OK,
           "base thermostat: %s", edmd_last_error(sim));
    int st = forge_run(sim, 20 * n + 7);
    ORACLE(st == EDMD_OK, "base run: %d %s", st, edmd_last_error(sim));
    b->buf = forge_save(sim, &b->size);
    ORACLE(b->buf != NULL, "save");
    ORACLE(forge_map_of(b->buf, b->size, &b->map) == 0, "the snapshot layout is not forge.h's");
    edmd_free(sim);
}

static void setup(void)
{
    if (g_ready)
        return;
    const features plain = {1.0, 0.0, 0.0, 0.0, 0.0};
    make_base(&g_base[0], 60, 0, 0.4, 0, 1, plain);
    make_base(&g_base[1], 130, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 0.3, 1, 2, plain);
    make_base(&g_base[2], 80, EDMD_PERIODIC_X, 0.5, 0, 3, plain);
    make_base(&g_base[3], 3, 0, 0.05, 0, 4, plain);
    const features gravity = {1.0, -1.0, 0.0, 0.0, 0.0};
    const features growth = {1.0, 0.0, 0.02, 1.0, 0.0};
    const features thermostat = {0.9, 0.0, 0.0, 0.0, 0.5};
    make_base(&g_base[4], 60, 0, 0.3, 0, 5, gravity);
    make_base(&g_base[5], 60, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 0.3, 0, 6, growth);
    make_base(&g_base[6], 60, EDMD_PERIODIC_X, 0.4, 0, 7, thermostat);
    g_ready = 1;
}

/* The input as the source of choices: little-endian bytes, zeros once exhausted. */
typedef struct input {
    const uint8_t *p;
    size_t size, at;
} input;

static uint64_t input_below(void *state, uint64_t n)
{
    input *in = state;
    uint64_t v = 0;
    for (int k = 0; k < 8 && (n - 1) >> (8 * k); ++k)
        v |= (uint64_t)(in->at < in->size ? in->p[in->at++] : 0) << (8 * k);
    return n ? v % n : 0;
}

static void round_trip(const edmd_sim *sim)
{
    size_t size;
    unsigned char *buf = forge_save(sim, &size);
    ORACLE(buf != NULL, "save after the run");
    edmd_sim *again = NULL;
    char msg[512] = "";
    int st = edmd_load(buf, size, &again, msg, sizeof msg);
    ORACLE(st == EDMD_OK, "a loaded system's own snapshot after its run is refused: %s", msg);
    ORACLE(edmd_state_hash(again) == edmd_state_hash(sim), "the reloaded state differs");
    edmd_free(again);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    setup();
    if (size == 0)
        return 0;
    const base *b = &g_base[data[0] % N_BASES];
    input in = {data, size, 1};
    unsigned char *buf = malloc(b->size);
    ORACLE(buf, "out of memory");
    memcpy(buf, b->buf, b->size);
    int edits = 1 + (int)input_below(&in, MAX_EDITS);
    for (int e = 0; e < edits; ++e)
        forge_mutate(buf, &b->map, input_below, &in, getenv("EDMD_FUZZ_VERBOSE") != NULL);
    forge_reseal(buf, b->size);
    edmd_sim *sim = NULL;
    char msg[512] = "";
    int st = edmd_load(buf, b->size, &sim, msg, sizeof msg);
    free(buf);
    if (st != EDMD_OK) {
        ORACLE(st == EDMD_ECORRUPT && sim == NULL && msg[0] != '\0',
               "refused with %d (%s), message \"%s\"", st, edmd_strerror(st), msg);
        return 0;
    }
    int extreme = forge_beyond_double_range(sim);
    st = forge_run(sim, 40 * edmd_count(sim) + 100);
    if (!extreme) {
        int growing = edmd_growth_rate(sim) > 0.0;
        ORACLE(st == EDMD_OK || st == EDMD_ECOLLAPSE || st == EDMD_EJAMMED || st == EDMD_ERANGE ||
                   (growing && (st == EDMD_EGRID || st == EDMD_EBOX)),
               "the run of a loaded system: %d %s", st,
               edmd_last_error(sim));
        round_trip(sim);
    }
    edmd_free(sim);
    return 0;
}

#ifdef FUZZ_STANDALONE
int main(int argc, char **argv)
{
    int status = fuzz_replay(argc, argv, "fuzz_snapshot");
    for (int k = 0; k < N_BASES; ++k)
        free(g_base[k].buf);
    return status;
}
#endif
