/* Error messages into a caller's buffer, for every module (defined in message.c). */
#ifndef EDMD_MESSAGE_H
#define EDMD_MESSAGE_H

#include <stddef.h>

/* Format a message into msg (msg_size bytes; msg may be NULL) and return `code`. */
int edmd__message(char *msg, size_t msg_size, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* A caller's message buffer for a function that reads back its own messages: emptied, or,
 * when the caller gave none (NULL or size 0), `local` (of local_size bytes) in its place. */
static inline void edmd__message_buffer(char **msg, size_t *msg_size, char *local,
                                        size_t local_size)
{
    if (!*msg || !*msg_size) {
        *msg = local;
        *msg_size = local_size;
    }
    (*msg)[0] = '\0';
}

#endif
