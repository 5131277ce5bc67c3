/* FNV-1a, 64 bit (Fowler, Noll & Vo, http://www.isthe.com/chongo/tech/comp/fnv/): the state
 * hash (state.c) and the snapshot checksum (snapshot.c). */
#ifndef EDMD_FNV_H
#define EDMD_FNV_H

#include <stddef.h>
#include <stdint.h>

#define EDMD__FNV_OFFSET 14695981039346656037ull

/* Hash `h` continued over `size` bytes at `data`; start from EDMD__FNV_OFFSET. */
static inline uint64_t edmd__fnv1a(uint64_t h, const void *data, size_t size)
{
    const unsigned char *p = data;
    for (size_t k = 0; k < size; ++k) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

#endif
