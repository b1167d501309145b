/* tests/fuzz/fuzz_config.c — the config file parser (proto/config.c) on arbitrary text. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "proto/config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char *text = malloc(size + 1);
	if (!text)
		return 0;
	memcpy(text, data, size);
	text[size] = 0;
	proto_config cfg;
	proto_config_defaults(&cfg);
	char err[600];
	proto_config_load_string(&cfg, text, "fuzz.json", err, sizeof(err));
	proto_config_free(&cfg);
	free(text);
	return 0;
}
