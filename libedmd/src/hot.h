/* Allocation of the large arrays that the event loop reads at random places. */
#ifndef EDMD_HOT_H
#define EDMD_HOT_H

#include <stddef.h>

/* Like malloc (free the result with free()), but on Linux an array of several megabytes is
 * aligned to 2 MiB and marked for transparent huge pages: at N = 1e6 almost every event
 * lands in a new 4 KiB page of each array, and the page walks then cost as much as the cache
 * misses (measured in bench/README.md). Elsewhere, or when the kernel says no, plain pages. */
void *edmd__alloc_hot(size_t bytes);
/* The same, zero-filled. */
void *edmd__calloc_hot(size_t bytes);

#endif
