/* proto/columns.c — the column files' per-marker columns (see columns.h). */
#include "proto/columns.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const proto_column_suffix[PROTO_COLUMNS_RAW] = { "_x", "_y", "_z", "_speed", "_accel",
							     "_raw_speed", "_raw_accel" };
const char *const proto_column_unit[PROTO_COLUMNS_RAW] = { "mm", "mm", "mm", "mm/s", "mm/s^2",
							   "mm/s", "mm/s^2" };

int proto_columns_make(proto_columns *c, size_t nm, size_t per,
		       const char *(*marker)(const void *ud, size_t m), const void *ud)
{
	memset(c, 0, sizeof(*c));
	if (per < 1 || per > PROTO_COLUMNS_RAW || (nm && per > SIZE_MAX / sizeof(char *) / nm))
		return -EINVAL;
	size_t n = nm * per;
	c->names = calloc(n ? n : 1, sizeof(char *));
	c->units = calloc(n ? n : 1, sizeof(char *));
	c->n = n;
	if (!c->names || !c->units) {
		proto_columns_free(c);
		return -ENOMEM;
	}
	for (size_t m = 0; m < nm; m++) {
		const char *mn = marker(ud, m);
		if (!mn)
			mn = "";
		for (size_t k = 0; k < per; k++) {
			size_t len = strlen(mn) + strlen(proto_column_suffix[k]) + 1;
			char *s = malloc(len);
			if (!s) {
				proto_columns_free(c);
				return -ENOMEM;
			}
			snprintf(s, len, "%s%s", mn, proto_column_suffix[k]);
			c->names[m * per + k] = s;
			c->units[m * per + k] = proto_column_unit[k];
		}
	}
	return 0;
}

void proto_columns_free(proto_columns *c)
{
	if (c->names)
		for (size_t i = 0; i < c->n; i++)
			free(c->names[i]);
	free(c->names);
	free(c->units);
	memset(c, 0, sizeof(*c));
}
