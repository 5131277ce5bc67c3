/* The prefetch pipeline of the event loop (prefetch.c). */
#ifndef EDMD_PREFETCH_H
#define EDMD_PREFETCH_H

#include "internal.h"

/* Switch the prefetch pipeline on when the hot data outgrows the caches, and empty it. */
void edmd__set_prefetch(edmd_sim *sim);
/* The same by choice, whatever N (for tests). */
void edmd__switch_prefetch(edmd_sim *sim, int on);
#if EDMD__HAVE_PREFETCH
/* One step of the prefetch pipeline; the event loop takes one per event. */
void edmd__prefetch_step(edmd_sim *sim);
#endif

#endif
