/* See hot.h. The only file that uses an operating system's interface beyond C99. */
#if defined(__linux__)
#define _GNU_SOURCE /* posix_memalign, madvise and MADV_HUGEPAGE */
#include <sys/mman.h>
#endif
#include "hot.h"

#include <stdlib.h>
#include <string.h>

#define HUGE_PAGE ((size_t)2 << 20)
/* Below this an array spans so few huge pages that 4 KiB pages cover it about as well. */
#define HOT_MIN (2 * HUGE_PAGE)

void *edmd__alloc_hot(size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= HOT_MIN) {
        void *p = NULL;
        if (posix_memalign(&p, HUGE_PAGE, bytes) != 0)
            return NULL;
        (void)madvise(p, bytes, MADV_HUGEPAGE); /* a hint: refused or unsupported is fine */
        return p;
    }
#endif
    return malloc(bytes);
}

void *edmd__calloc_hot(size_t bytes)
{
    void *p = edmd__alloc_hot(bytes);
    if (p)
        memset(p, 0, bytes);
    return p;
}
