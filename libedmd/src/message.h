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

#endif
