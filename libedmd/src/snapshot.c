/* Checkpoint and restart: the full state of a handle as a versioned binary image with a
 * checksum. Restoring and continuing is bitwise identical to never having stopped, because
 * everything that decides the future is stored as it is: disc records, cell slots, the
 * queue's nodes and buckets, counters, accounts.
 *
 * Layout (native byte order and sizes, checked on load):
 *   "EDMDSNAP" | u32 format version | u32 byte-order mark 0x01020304 | u64 payload bytes |
 *   u64 FNV-1a checksum of the payload | payload. */
#include "internal.h"
#include "hot.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SNAP_MAGIC "EDMDSNAP"
#define SNAP_VERSION 2u /* 2: cells as slots (1: linked lists) */
#define SNAP_BOM 0x01020304u
#define SNAP_HEADER (8 + 4 + 4 + 8 + 8)

static uint64_t fnv1a(const unsigned char *p, size_t size)
{
    uint64_t h = 14695981039346656037ull;
    for (size_t k = 0; k < size; ++k) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

/* A cursor that writes (or, with no buffer, only counts) and reads with bounds checks. */
typedef struct cursor {
    unsigned char *w;
    const unsigned char *r;
    size_t pos, size;
    int bad;
} cursor;

static void put(cursor *c, const void *p, size_t size)
{
    if (c->w)
        memcpy(c->w + c->pos, p, size);
    c->pos += size;
}

static void get(cursor *c, void *p, size_t size)
{
    if (c->bad || size > c->size - c->pos) {
        c->bad = 1;
        memset(p, 0, size);
        return;
    }
    memcpy(p, c->r + c->pos, size);
    c->pos += size;
}

/* Every field, in one order for writing and reading. */
#define FIELDS(X, ARR)                                                                      \
    X(sim->box) X(sim->periodic) X(sim->restitution) X(sim->wall_restitution)                \
    X(sim->wall_tangential) X(sim->tc) X(sim->origin) X(sim->time) X(sim->next_reorder) X(sim->ledger)      \
    X(sim->grid.nx) X(sim->grid.ny) X(sim->grid.wx) X(sim->grid.wy) X(sim->grid.box)         \
    X(sim->grid.periodic) X(sim->grid.reach_small) X(sim->grid.reach_big) X(sim->grid.r_cut) \
    X(sim->grid.big) X(sim->grid.nbig) X(sim->queue.root) X(sim->queue.overflow)             \
    X(sim->queue.to_spill) X(sim->queue.never) X(sim->queue.delta)                       \
    X(sim->queue.inv_delta) X(sim->queue.current) X(sim->queue.in_ring)                      \
    X(sim->queue.countdown)

static void put_event(cursor *c, const edmd__event *e)
{
    put(c, &e->kind, 1);
    put(c, &e->sub, 1);
    put(c, &e->pair_partner, sizeof e->pair_partner);
    put(c, &e->pair_version, sizeof e->pair_version);
}

static void get_event(cursor *c, edmd__event *e)
{
    memset(e, 0, sizeof *e);
    get(c, &e->kind, 1);
    get(c, &e->sub, 1);
    get(c, &e->pair_partner, sizeof e->pair_partner);
    get(c, &e->pair_version, sizeof e->pair_version);
}

/* A field of every tally record, as the array the format has always stored. */
#define PUT_TALLY(field)                                                                   \
    for (size_t i = 0; i < sim->n; ++i)                                                    \
        put(c, &sim->tally[i].field, sizeof sim->tally[i].field);
#define GET_TALLY(field)                                                                   \
    for (size_t i = 0; i < sim->n; ++i)                                                    \
        get(&c, &sim->tally[i].field, sizeof sim->tally[i].field);

/* Bytes of one tally record as written above (its padding is not). */
#define TALLY_BYTES (8 + 8 + 8 + 4)

/* Bytes of one event as written above. */
#define EVENT_BYTES (1 + 1 + 4 + 4)

static void write_payload(const edmd_sim *sim, cursor *c)
{
    uint64_t n = sim->n, nslot = sim->queue.nslot;
    size_t ncell = (size_t)sim->grid.nx * (size_t)sim->grid.ny;
    put(c, &n, sizeof n);
    put(c, &nslot, sizeof nslot);
#define PUT(f) put(c, &(f), sizeof(f));
    FIELDS(PUT, 0)
#undef PUT
    put(c, sim->disc, sim->n * sizeof *sim->disc);
    PUT_TALLY(mass)
    put(c, sim->species, sim->n * sizeof *sim->species);
    put(c, sim->id, sim->n * sizeof *sim->id);
    PUT_TALLY(n_coll)
    put(c, sim->n_wall, sim->n * sizeof *sim->n_wall);
    PUT_TALLY(t_last)
    PUT_TALLY(tiny_streak)
    for (size_t i = 0; i < sim->n; ++i)
        put_event(c, &sim->event[i]);
    put(c, sim->grid.slot, ncell * EDMD__CELL_SLOTS * sizeof *sim->grid.slot);
    put(c, sim->grid.is_big, sim->n);
    put(c, sim->queue.node, sim->n * sizeof *sim->queue.node);
    put(c, sim->queue.slot, sim->queue.nslot * sizeof *sim->queue.slot);
}

int edmd_save(const edmd_sim *sim, void *buffer, size_t *size)
{
    if (!sim || !size)
        return EDMD_EINVAL;
    cursor count = {NULL, NULL, 0, 0, 0};
    write_payload(sim, &count);
    size_t need = SNAP_HEADER + count.pos;
    if (!buffer) {
        *size = need;
        return EDMD_OK;
    }
    if (*size < need) {
        *size = need;
        return EDMD_EBUFFER;
    }
    unsigned char *out = buffer;
    cursor c = {out + SNAP_HEADER, NULL, 0, 0, 0};
    write_payload(sim, &c);
    uint32_t version = SNAP_VERSION, bom = SNAP_BOM;
    uint64_t payload = c.pos, sum = fnv1a(out + SNAP_HEADER, c.pos);
    memcpy(out, SNAP_MAGIC, 8);
    memcpy(out + 8, &version, 4);
    memcpy(out + 12, &bom, 4);
    memcpy(out + 16, &payload, 8);
    memcpy(out + 24, &sum, 8);
    *size = need;
    return EDMD_OK;
}

/* Structural check of a restored handle: every index in range, the caller numbering a
 * permutation, every small disc exactly once in the list of its own cell, every queue node
 * exactly once in the heap, a ring bucket, the overflow or the never list, as its `where`
 * says, and the heap and lists free of cycles. The checksum only catches accidents; this
 * keeps a file edited on purpose from steering the engine out of bounds. Returns a
 * description of the first fault, or NULL. O(N). */
static const char *check_structure(const edmd_sim *sim)
{
    size_t n = sim->n;
    const edmd__grid *g = &sim->grid;
    const edmd__queue *q = &sim->queue;
    size_t ncell = (size_t)g->nx * (size_t)g->ny;
    const char *fault = NULL;
    unsigned char *seen = calloc(n, 1);
    int32_t *stack = malloc(n * sizeof *stack);
    if (!seen || !stack) {
        fault = "out of memory checking the snapshot";
        goto done;
    }
#define FAULT(text)                                                                         \
    do {                                                                                    \
        fault = text;                                                                       \
        goto done;                                                                          \
    } while (0)
#define IN(i) ((i) >= 0 && (size_t)(i) < n)
    if (g->nbig < 0 || g->nbig > EDMD__MAX_BIG || g->reach_small < 1 || g->reach_big < 1)
        FAULT("grid parameters out of range");
    for (int32_t b = 0; b < g->nbig; ++b)
        if (!IN(g->big[b]) || !g->is_big[g->big[b]])
            FAULT("big-disc list out of range");
    for (size_t i = 0; i < n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        const edmd__event *e = &sim->event[i];
        if (!IN(sim->id[i]) || seen[sim->id[i]])
            FAULT("disc numbering is not a permutation");
        seen[sim->id[i]] = 1;
        if (d->cell.cx < 0 || d->cell.cx >= g->nx || d->cell.cy < 0 || d->cell.cy >= g->ny)
            FAULT("a disc's cell lies outside the grid");
        if (d->cell.next != -1 && !IN(d->cell.next))
            FAULT("cell chain link out of range");
        if (e->pair_partner != -1 && !IN(e->pair_partner))
            FAULT("event partner out of range");
        if (e->kind > EDMD__EV_RECHECK || e->sub > 3 || (e->kind == EDMD__EV_PAIR && e->pair_partner < 0))
            FAULT("event kind out of range");
        if (g->is_big[i] > 1)
            FAULT("big-disc flag out of range");
    }
    memset(seen, 0, n);
    for (size_t c = 0; c < ncell; ++c) {
        const int32_t *s = edmd__grid_slots(g, c);
        for (int k = 0; k < EDMD__CELL_SLOTS; ++k) {
            int32_t v = s[k];
            if (v >= 0 ? !IN(v) : v < EDMD__CELL_EMPTY && (k != EDMD__CELL_SLOTS - 1 || !IN(-2 - v)))
                FAULT("cell slot out of range");
            /* (so a chain, only ever in the last slot, has every slot before it full) */
            if (k > 0 && v != EDMD__CELL_EMPTY && s[k - 1] == EDMD__CELL_EMPTY)
                FAULT("cell with an occupied slot after an empty one");
        }
        size_t steps = 0;
        edmd__cell_walk w = edmd__grid_walk(g, c);
        for (int32_t j; (j = edmd__grid_step(g, &w)) >= 0;) {
            if (!IN(j) || seen[j] || g->is_big[j] || ++steps > n ||
                (size_t)sim->disc[j].cell.cy * (size_t)g->nx + (size_t)sim->disc[j].cell.cx != c)
                FAULT("cell contents inconsistent");
            seen[j] = 1;
        }
        if (s[EDMD__CELL_SLOTS - 1] < EDMD__CELL_EMPTY && steps < EDMD__CELL_SLOTS + 1)
            FAULT("overflow chain shorter than two discs");
    }
    for (size_t i = 0; i < n; ++i)
        if (!g->is_big[i] && !seen[i])
            FAULT("a disc is missing from its cell list");

    /* the queue: heap by depth-first walk, then the lists */
    memset(seen, 0, n);
    size_t top = 0;
    if (q->root != -1) {
        if (!IN(q->root) || q->node[q->root].prev != -1)
            FAULT("queue root out of range");
        stack[top++] = q->root;
    }
    while (top > 0) {
        int32_t i = stack[--top];
        if (seen[i] || q->node[i].where != EDMD__Q_HEAP)
            FAULT("queue heap inconsistent");
        seen[i] = 1;
        for (int32_t c = q->node[i].child; c != -1; c = q->node[c].next) {
            if (!IN(c) || seen[c] || top >= n)
                FAULT("queue heap inconsistent");
            if (q->node[c].key < q->node[i].key)
                FAULT("queue heap out of order");
            stack[top++] = c;
        }
    }
    size_t in_ring = 0;
    for (size_t slot = 0; slot <= q->nslot + 1; ++slot) {
        int32_t head = slot < q->nslot ? q->slot[slot] : (slot == q->nslot ? q->overflow : q->never);
        int32_t where = slot < q->nslot ? (int32_t)slot
                                        : (slot == q->nslot ? EDMD__Q_OVERFLOW : EDMD__Q_NEVER);
        for (int32_t i = head; i != -1; i = q->node[i].next) {
            if (!IN(i) || seen[i] || q->node[i].where != where || q->node[i].child != -1)
                FAULT("queue lists inconsistent");
            seen[i] = 1;
            in_ring += slot < q->nslot;
        }
    }
    if (in_ring != q->in_ring)
        FAULT("queue ring count inconsistent");
    for (size_t i = 0; i < n; ++i)
        if (!seen[i])
            FAULT("a disc is missing from the queue");
#undef IN
#undef FAULT
done:
    free(seen);
    free(stack);
    return fault;
}

int edmd_load(const void *buffer, size_t size, edmd_sim **out, char *msg, size_t msg_size)
{
    if (msg && msg_size)
        msg[0] = '\0';
    if (!out)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_load: output pointer is NULL");
    *out = NULL;
    if (!buffer)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_load: buffer is NULL");
    const unsigned char *in = buffer;
    if (size < SNAP_HEADER || memcmp(in, SNAP_MAGIC, 8) != 0)
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                    "not an edmd snapshot (%zu bytes, no EDMDSNAP header)", size);
    uint32_t version, bom;
    uint64_t payload, sum;
    memcpy(&version, in + 8, 4);
    memcpy(&bom, in + 12, 4);
    memcpy(&payload, in + 16, 8);
    memcpy(&sum, in + 24, 8);
    if (bom != SNAP_BOM)
        return edmd__message(msg, msg_size, EDMD_EVERSION,
                    "snapshot written on a machine of the other byte order");
    if (version != SNAP_VERSION)
        return edmd__message(msg, msg_size, EDMD_EVERSION,
                    "snapshot format version %u; this libedmd %s reads version %u", version,
                    edmd_version(), SNAP_VERSION);
    if (payload != size - SNAP_HEADER)
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                    "snapshot truncated or padded: header says %llu payload bytes, %zu present",
                    (unsigned long long)payload, size - SNAP_HEADER);
    if (fnv1a(in + SNAP_HEADER, (size_t)payload) != sum)
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot checksum mismatch: the data is corrupted");

    cursor c = {NULL, in + SNAP_HEADER, 0, (size_t)payload, 0};
    uint64_t n, nslot;
    get(&c, &n, sizeof n);
    get(&c, &nslot, sizeof nslot);
    if (c.bad || n == 0 || n > (uint64_t)INT32_MAX - 1 || nslot == 0 || (nslot & (nslot - 1)) ||
        nslot > (uint64_t)1 << 31 || n * 64 > payload)
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot has an impossible size (N = %llu)",
                    (unsigned long long)n);

    /* A handle of the right size, then every field read into place. */
    edmd_sim *sim = edmd__alloc_sim((size_t)n);
    if (!sim)
        return edmd__message(msg, msg_size, EDMD_ENOMEM, "out of memory restoring N = %llu discs",
                             (unsigned long long)n);
#define GET(f) get(&c, &(f), sizeof(f));
    FIELDS(GET, 0)
#undef GET
    size_t ncell = (size_t)sim->grid.nx * (size_t)sim->grid.ny;
    /* the grid holds about 4 N + 64 cells, more only on periodic axes that need 3 or more */
    if (c.bad || sim->grid.nx < 1 || sim->grid.ny < 1 || ncell > 1024 * ((size_t)n + 64) ||
        sim->grid.nbig < 0 || sim->grid.nbig > EDMD__MAX_BIG) {
        edmd_free(sim);
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot has an inconsistent grid");
    }
    /* what the rest of the payload must hold, checked before anything that size is allocated
     * (a forged header could otherwise ask for gigabytes and fail as out of memory) */
    uint64_t rest = (uint64_t)sim->n * (sizeof *sim->disc + TALLY_BYTES + sizeof *sim->species +
                            sizeof *sim->id + sizeof *sim->n_wall + EVENT_BYTES + 1 +
                            sizeof *sim->queue.node) +
                    (uint64_t)ncell * EDMD__CELL_SLOTS * sizeof *sim->grid.slot +
                    nslot * sizeof *sim->queue.slot;
    if (rest != c.size - c.pos) {
        edmd_free(sim);
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot payload does not match its header");
    }
    sim->grid.slot = edmd__alloc_hot(ncell * EDMD__CELL_SLOTS * sizeof *sim->grid.slot);
    sim->grid.count = edmd__alloc_hot(ncell);
    sim->grid.is_big = edmd__alloc_hot(sim->n);
    sim->queue.node = edmd__alloc_hot((sim->n + 1) * sizeof *sim->queue.node); /* (+ scratch) */
    sim->queue.slot = edmd__alloc_hot((size_t)nslot * sizeof *sim->queue.slot);
    if (!sim->grid.slot || !sim->grid.count || !sim->grid.is_big || !sim->queue.node || !sim->queue.slot) {
        edmd_free(sim);
        return edmd__message(msg, msg_size, EDMD_ENOMEM, "out of memory restoring N = %llu discs",
                             (unsigned long long)n);
    }
    sim->grid.n = sim->queue.n = sim->n;
    edmd__set_prefetch(sim);
    sim->queue.nslot = (size_t)nslot;
    sim->grid.members = (char *)&sim->disc[0].cell;
    sim->grid.stride = sizeof *sim->disc;
    get(&c, sim->disc, sim->n * sizeof *sim->disc);
    GET_TALLY(mass)
    get(&c, sim->species, sim->n * sizeof *sim->species);
    get(&c, sim->id, sim->n * sizeof *sim->id);
    GET_TALLY(n_coll)
    get(&c, sim->n_wall, sim->n * sizeof *sim->n_wall);
    GET_TALLY(t_last)
    GET_TALLY(tiny_streak)
    for (size_t i = 0; i < sim->n; ++i)
        get_event(&c, &sim->event[i]);
    get(&c, sim->grid.slot, ncell * EDMD__CELL_SLOTS * sizeof *sim->grid.slot);
    get(&c, sim->grid.is_big, sim->n);
    get(&c, sim->queue.node, sim->n * sizeof *sim->queue.node);
    get(&c, sim->queue.slot, (size_t)nslot * sizeof *sim->queue.slot);
    if (c.bad || c.pos != c.size) {
        edmd_free(sim);
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot payload does not match its header");
    }
    const char *fault = check_structure(sim);
    if (fault) {
        edmd_free(sim);
        return edmd__message(msg, msg_size, EDMD_ECORRUPT, "snapshot rejected: %s", fault);
    }
    edmd__grid_recount(&sim->grid);
    sim->interrupt = 0;
    sim->err[0] = '\0';
    *out = sim;
    return EDMD_OK;
}

int edmd_save_file(edmd_sim *sim, const char *path)
{
    if (!sim || !path)
        return EDMD_EINVAL;
    edmd_sim *s = sim;
    size_t size = 0;
    edmd_save(sim, NULL, &size);
    void *buf = malloc(size);
    if (!buf)
        return edmd__fail(s, EDMD_ENOMEM, "out of memory for a snapshot of %zu bytes", size);
    edmd_save(sim, buf, &size);
    FILE *f = fopen(path, "wb");
    int status = EDMD_OK;
    if (!f) {
        status = edmd__fail(s, EDMD_EIO, "cannot open %s for writing", path);
    } else {
        if (fwrite(buf, 1, size, f) != size)
            status = edmd__fail(s, EDMD_EIO, "cannot write %zu bytes to %s", size, path);
        if (fclose(f) != 0 && status == EDMD_OK)
            status = edmd__fail(s, EDMD_EIO, "cannot close %s", path);
    }
    free(buf);
    return status;
}

int edmd_load_file(const char *path, edmd_sim **out, char *msg, size_t msg_size)
{
    if (!out)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_load_file: output pointer is NULL");
    *out = NULL;
    if (!path)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_load_file: path is NULL");
    FILE *f = fopen(path, "rb");
    if (!f)
        return edmd__message(msg, msg_size, EDMD_EIO, "cannot open %s for reading", path);
    size_t cap = 1 << 16, size = 0;
    unsigned char *buf = malloc(cap);
    int status = EDMD_OK;
    while (buf) {
        size += fread(buf + size, 1, cap - size, f);
        if (size < cap)
            break;
        unsigned char *bigger = realloc(buf, cap * 2);
        if (!bigger) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = bigger;
        cap *= 2;
    }
    if (!buf)
        status = edmd__message(msg, msg_size, EDMD_ENOMEM, "out of memory reading %s", path);
    else if (ferror(f))
        status = edmd__message(msg, msg_size, EDMD_EIO, "cannot read %s", path);
    fclose(f);
    if (status == EDMD_OK)
        status = edmd_load(buf, size, out, msg, msg_size);
    free(buf);
    return status;
}
