/* The cursor of the snapshot (snapshot.c), for the modules that write and read blocks of
 * it themselves (thermostat.c). */
#ifndef EDMD_CURSOR_H
#define EDMD_CURSOR_H

#include <stddef.h>
#include <string.h>

/* A cursor that writes (or, with no buffer, only counts) and reads with bounds checks. */
typedef struct cursor {
    unsigned char *w;
    const unsigned char *r;
    size_t pos, size;
    int bad;
} cursor;

static inline void put(cursor *c, const void *p, size_t size)
{
    if (c->w)
        memcpy(c->w + c->pos, p, size);
    c->pos += size;
}

static inline void get(cursor *c, void *p, size_t size)
{
    if (c->bad || size > c->size - c->pos) {
        c->bad = 1;
        memset(p, 0, size);
        return;
    }
    memcpy(p, c->r + c->pos, size);
    c->pos += size;
}

#endif
