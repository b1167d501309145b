/* daemon/zsend.c — all-or-nothing multipart sends (see zsend.h). */
#include "daemon/zsend.h"

#include <errno.h>
#include <string.h>
#include <zmq.h>

int daemon_zsend(void *sock, const daemon_part *parts, size_t n, int flags)
{
	if (!sock || !parts || n == 0 || n > DAEMON_MAX_PARTS)
		return -EINVAL;
	zmq_msg_t m[DAEMON_MAX_PARTS];
	size_t built = 0;
	for (; built < n; built++) {
		if (zmq_msg_init_size(&m[built], parts[built].len) != 0)
			break;
		if (parts[built].len)
			memcpy(zmq_msg_data(&m[built]), parts[built].data, parts[built].len);
	}
	int rc = 0;
	if (built < n) {
		rc = -ENOMEM;
	} else {
		for (size_t i = 0; i < n; i++) {
			int f = (i + 1 < n ? ZMQ_SNDMORE : 0) | (i == 0 ? flags : 0);
			if (zmq_msg_send(&m[i], sock, f) < 0) {
				/* only the first part can be refused (HWM, a closing socket): the
				 * parts after it of a begun message are always taken */
				rc = -zmq_errno();
				break;
			}
		}
	}
	/* a sent message is emptied by zmq_msg_send; closing it is still required */
	for (size_t i = 0; i < built; i++)
		zmq_msg_close(&m[i]);
	return rc;
}

int daemon_zsend2(void *sock, const void *topic, size_t topic_len, const void *body, size_t len)
{
	const daemon_part p[2] = { { topic, topic_len }, { body, len } };
	return daemon_zsend(sock, p, 2, 0);
}
