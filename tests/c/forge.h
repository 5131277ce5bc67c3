/* Forging snapshots for tests: where each field of an edmd snapshot lies (the layout of
 * libedmd/src/snapshot.c, format version 2), typed reads and writes of a field, and the
 * checksum recomputed after an edit, so that a test reaches the loader's checks behind it
 * (as someone editing a file on purpose would). Shared by tests/c/test_snapshot.c and the
 * structure-aware fuzz target tests/fuzz/fuzz_snapshot.c. Needs the internal headers. */
#ifndef EDMD_TEST_FORGE_H
#define EDMD_TEST_FORGE_H

#include "internal.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define FORGE_HEADER 32 /* "EDMDSNAP" | u32 version | u32 byte order | u64 payload | u64 FNV-1a */

/* Byte offsets (from the start of the snapshot, header included) of every field. */
typedef struct forge_map {
    size_t n, nslot, ncell;
    /* scalars */
    size_t box, periodic, restitution, wall_restitution, wall_tangential, tc, origin, time,
        next_reorder, ledger, grid_nx, grid_ny, grid_wx, grid_wy, grid_box, grid_periodic,
        reach_small, reach_big, r_cut, big, nbig, q_root, q_overflow, q_to_spill, q_never,
        q_delta, q_inv_delta, q_current, q_in_ring, q_countdown;
    /* arrays: element k of one at base + k * stride */
    size_t disc, mass, species, id, n_coll, n_wall, t_last, tiny_streak, event, slot, is_big,
        node, ring, end;
} forge_map;

#define FORGE_MEMBER_SIZE(type, field) sizeof(((type *)0)->field)

/* The map of snapshot `buf` (size bytes, as edmd_save wrote it); 0, or -1 if it is too short
 * for its own counts. */
static inline int forge_map_of(const unsigned char *buf, size_t size, forge_map *m)
{
    if (size < FORGE_HEADER + 16)
        return -1;
    uint64_t n, nslot;
    memcpy(&n, buf + FORGE_HEADER, 8);
    memcpy(&nslot, buf + FORGE_HEADER + 8, 8);
    m->n = (size_t)n;
    m->nslot = (size_t)nslot;
    size_t at = FORGE_HEADER + 16;
#define FORGE_STEP(name, field)                                                              \
    m->name = at;                                                                          \
    at += FORGE_MEMBER_SIZE(edmd_sim, field);
    FORGE_STEP(box, box) FORGE_STEP(periodic, periodic) FORGE_STEP(restitution, restitution)
    FORGE_STEP(wall_restitution, wall_restitution) FORGE_STEP(wall_tangential, wall_tangential)
    FORGE_STEP(tc, tc) FORGE_STEP(origin, origin) FORGE_STEP(time, time)
    FORGE_STEP(next_reorder, next_reorder) FORGE_STEP(ledger, ledger)
    FORGE_STEP(grid_nx, grid.nx) FORGE_STEP(grid_ny, grid.ny) FORGE_STEP(grid_wx, grid.wx)
    FORGE_STEP(grid_wy, grid.wy) FORGE_STEP(grid_box, grid.box)
    FORGE_STEP(grid_periodic, grid.periodic) FORGE_STEP(reach_small, grid.reach_small)
    FORGE_STEP(reach_big, grid.reach_big) FORGE_STEP(r_cut, grid.r_cut)
    FORGE_STEP(big, grid.big) FORGE_STEP(nbig, grid.nbig) FORGE_STEP(q_root, queue.root)
    FORGE_STEP(q_overflow, queue.overflow) FORGE_STEP(q_to_spill, queue.to_spill)
    FORGE_STEP(q_never, queue.never) FORGE_STEP(q_delta, queue.delta)
    FORGE_STEP(q_inv_delta, queue.inv_delta) FORGE_STEP(q_current, queue.current)
    FORGE_STEP(q_in_ring, queue.in_ring) FORGE_STEP(q_countdown, queue.countdown)
#undef FORGE_STEP
    if (at + 8 > size)
        return -1;
    int32_t nx, ny;
    memcpy(&nx, buf + m->grid_nx, 4);
    memcpy(&ny, buf + m->grid_ny, 4);
    m->ncell = (size_t)nx * (size_t)ny;
    m->disc = at;
    at += m->n * sizeof(edmd__disc);
    m->mass = at;
    at += m->n * 8;
    m->species = at;
    at += m->n * 4;
    m->id = at;
    at += m->n * 4;
    m->n_coll = at;
    at += m->n * 8;
    m->n_wall = at;
    at += m->n * 8;
    m->t_last = at;
    at += m->n * 8;
    m->tiny_streak = at;
    at += m->n * 4;
    m->event = at; /* kind u8 | sub u8 | partner i32 | partner version u32 */
    at += m->n * 10;
    m->slot = at;
    at += m->ncell * EDMD__CELL_SLOTS * 4;
    m->is_big = at;
    at += m->n;
    m->node = at;
    at += m->n * sizeof(edmd__qnode);
    m->ring = at;
    at += m->nslot * 4;
    m->end = at;
    return at == size ? 0 : -1;
}

/* Offsets of the members of disc record k and queue node k. */
static inline size_t forge_disc(const forge_map *m, size_t k, size_t member)
{
    return m->disc + k * sizeof(edmd__disc) + member;
}
static inline size_t forge_node(const forge_map *m, size_t k, size_t member)
{
    return m->node + k * sizeof(edmd__qnode) + member;
}
#define FORGE_DISC_X offsetof(edmd__disc, x)
#define FORGE_DISC_VX offsetof(edmd__disc, vx)
#define FORGE_DISC_T offsetof(edmd__disc, t)
#define FORGE_DISC_R offsetof(edmd__disc, r)
#define FORGE_DISC_NEXT offsetof(edmd__disc, cell.next)
#define FORGE_DISC_CX offsetof(edmd__disc, cell.cx)
#define FORGE_NODE_KEY offsetof(edmd__qnode, key)
#define FORGE_NODE_CHILD offsetof(edmd__qnode, child)
#define FORGE_NODE_NEXT offsetof(edmd__qnode, next)
#define FORGE_NODE_PREV offsetof(edmd__qnode, prev)
#define FORGE_NODE_WHERE offsetof(edmd__qnode, where)

static inline double forge_get_f64(const unsigned char *b, size_t at)
{
    double v;
    memcpy(&v, b + at, 8);
    return v;
}
static inline void forge_set_f64(unsigned char *b, size_t at, double v) { memcpy(b + at, &v, 8); }
static inline int32_t forge_get_i32(const unsigned char *b, size_t at)
{
    int32_t v;
    memcpy(&v, b + at, 4);
    return v;
}
static inline void forge_set_i32(unsigned char *b, size_t at, int32_t v) { memcpy(b + at, &v, 4); }
static inline int64_t forge_get_i64(const unsigned char *b, size_t at)
{
    int64_t v;
    memcpy(&v, b + at, 8);
    return v;
}
static inline void forge_set_i64(unsigned char *b, size_t at, int64_t v) { memcpy(b + at, &v, 8); }

/* Recompute the FNV-1a checksum of the payload (snapshot.c) after an edit. */
static inline void forge_reseal(unsigned char *buf, size_t size)
{
    uint64_t h = 14695981039346656037ull;
    for (size_t k = FORGE_HEADER; k < size; ++k) {
        h ^= buf[k];
        h *= 1099511628211ull;
    }
    memcpy(buf + 24, &h, 8);
}

#endif
