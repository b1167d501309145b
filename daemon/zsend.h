/* daemon/zsend.h — send a multipart ZeroMQ message all or nothing. zmq_send copies each part
 * into a message it allocates (parts over 33 bytes); when that allocation fails after an
 * earlier part went out with ZMQ_SNDMORE, the next message's parts are glued onto the
 * half-sent one (a subscriber saw [topic, topic, body]). Here every part is built first; only
 * when all exist are they handed to the socket, where libzmq takes the parts of a multipart
 * message that has begun without failing.
 */
#ifndef MOCAP_DAEMON_ZSEND_H
#define MOCAP_DAEMON_ZSEND_H

#include <stddef.h>

typedef struct daemon_part {
	const void *data;   /* borrowed; copied before the call returns */
	size_t len;
} daemon_part;

#define DAEMON_MAX_PARTS 4

/* Send parts[0..n) (1 <= n <= DAEMON_MAX_PARTS) as one message on sock with flags (e.g.
 * ZMQ_DONTWAIT) on the first part. 0, or negative errno: -ENOMEM (nothing was sent), -EINVAL,
 * or the socket's error for the first part (nothing was sent). */
int daemon_zsend(void *sock, const daemon_part *parts, size_t n, int flags);

/* The common case: [topic, body]. */
int daemon_zsend2(void *sock, const void *topic, size_t topic_len, const void *body, size_t len);

#endif
