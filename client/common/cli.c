/* client/common/cli.c — see cli.h. */
#include "client/common/cli.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

int cli_usage_error(const char *prog, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fprintf(stderr, "%s: ", prog);
	vfprintf(stderr, fmt, ap);
	fprintf(stderr, " (try --help)\n");
	va_end(ap);
	return 2;
}

void cli_stream_name(const char *path, char *out, size_t len)
{
	const char *b = strrchr(path, '/');
	b = b ? b + 1 : path;
	size_t k = 0;
	if (len > CLI_STREAM_NAME_MAX)
		len = CLI_STREAM_NAME_MAX;
	for (const char *p = b; *p && k + 1 < len; p++) {
		if (*p == '.' && p != b && strchr(p + 1, '.') == NULL)
			break;
		out[k++] = proto_stream_name_char_ok(*p) ? *p : '_';
	}
	if (k == 0)
		out[k++] = 's';
	out[k] = 0;
}

int cli_stream_name_ok(const char *s)
{
	return proto_stream_name_ok(s);
}

volatile sig_atomic_t cli_stop;

static void on_stop_signal(int sig)
{
	(void)sig;
	cli_stop = 1;
}

void cli_stop_on_signals(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_stop_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}
/* One component: made, or already a directory. */
static int mkdir_one(const char *p)
{
	struct stat st;
	if (mkdir(p, 0777) == 0)
		return 0;
	int err = errno;
	if (stat(p, &st) == 0)
		return S_ISDIR(st.st_mode) ? 0 : -ENOTDIR;
	return -err;
}

int cli_mkdir_p(const char *path, char *bad, size_t badlen)
{
	char p[4096];
	size_t n = strlen(path);
	if (n == 0 || n >= sizeof(p)) {
		snprintf(bad, badlen, "%s", path);
		return n ? -ENAMETOOLONG : -ENOENT;
	}
	memcpy(p, path, n + 1);
	for (size_t i = 1; i <= n; i++) {
		if (p[i] != '/' && p[i] != '\0')
			continue;
		if (p[i - 1] == '/') /* "a//b", or a trailing '/' */
			continue;
		char c = p[i];
		p[i] = '\0';
		int r = mkdir_one(p);
		if (r < 0) {
			snprintf(bad, badlen, "%s", p);
			return r;
		}
		p[i] = c;
	}
	return 0;
}
