/* tests/proto/test_config.c — the config loader: defaults (DESIGN section 4 values, exact), the
 * DESIGN example file applied key by key, dump -> load round trip (identical dump text), layering
 * and marker-override storage, error-leaves-config-unchanged, and the bad-config corpus: every
 * tests/proto/bad_config/NAME.json must fail with one line that starts with its path and contains
 * the substring in NAME.expect.   usage: proto_config BAD_CONFIG_DIR
 */
#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "proto/config.h"
#include "testutil.h"

static char *dump(const proto_config *c)
{
	proto_jsonw *w = proto_jsonw_create(0);
	proto_config_dump(c, w);
	char *s = strdup(proto_jsonw_cstr(w));
	proto_jsonw_destroy(&w);
	return s;
}

static void test_defaults(void)
{
	proto_config c;
	proto_config_defaults(&c);
	CHECK(c.n_ingest == 1 && strcmp(c.ingest[0], "tcp://127.0.0.1:5570") == 0, "ingest %s",
	      c.ingest[0]);
	CHECK(strcmp(c.publish, "tcp://127.0.0.1:5571") == 0, "publish %s", c.publish);
	CHECK(strcmp(c.control, "tcp://127.0.0.1:5572") == 0, "control %s", c.control);
	CHECK(c.n_subscribe == 0, "subscribe");
	CHECK_NEAR(c.idle_timeout_s, 10, 0, "idle_timeout_s");
	CHECK(c.max_message_bytes == 1048576 && c.max_streams == 64 && c.max_markers == 1024,
	      "limits");
	CHECK(c.engine.order == 2, "order");
	CHECK_NEAR(c.engine.noise_floor_hz, 12, 0, "noise_floor_hz");
	CHECK_NEAR(c.engine.window_s, 4, 0, "window_s");
	CHECK(c.engine.window == DSP_WINDOW_HANN, "window");
	CHECK_NEAR(c.engine.bands_every_s, 0.1, 0, "bands_every_s");
	CHECK(c.engine.n_probes == 1, "n_probes");
	CHECK_NEAR(c.engine.probes_hz[0], 5, 0, "probe");
	CHECK_NEAR(c.engine.settle, 8, 0, "settle");
	CHECK_NEAR(c.engine.max_gap_s, 0.25, 0, "max_gap_s");
	CHECK(c.engine.raw, "raw");
	CHECK(c.engine.classes.n == 9, "classes");
	CHECK(c.n_markers == 0 && c.engine.n_overrides == 0 && c.engine.overrides == NULL,
	      "no overrides");
	/* the empty object is a valid config */
	char err[256];
	CHECK(proto_config_load_string(&c, "{}", "empty.json", err, sizeof err) == 0, "{}: %s", err);
	proto_config_free(&c);
}

static const char *design_example =
	"{\"ingest\":[\"tcp://127.0.0.1:5570\"], \"publish\":\"tcp://127.0.0.1:5571\", "
	"\"control\":\"tcp://127.0.0.1:5572\",\n"
	" \"filter\":{\"order\":2},\n"
	" \"classes\":{\"wrist\":{\"cutoff_hz\":2.0,\"match\":[\"*wrist*\",\"*hand\",\"?wr?\"]}},\n"
	" \"markers\":{\"RWRA\":{\"class\":\"wrist\"}, \"M3\":{\"cutoff_hz\":3.0}},\n"
	" \"noise_floor_hz\":12,\n"
	" \"sdft\":{\"window_s\":4.0,\"window\":\"hann\",\"bands_every_s\":0.1,\"probes_hz\":[5.0]},\n"
	" \"settled\":{\"settle\":8}, \"gaps\":{\"max_gap_s\":0.25}, \"output\":{\"raw\":true},\n"
	" \"limits\":{\"max_message_bytes\":1048576,\"max_streams\":64,\"max_markers\":1024}}\n";

static void test_apply(void)
{
	proto_config c;
	char err[256] = "";
	proto_config_defaults(&c);
	int r = proto_config_load_string(&c, design_example, "design.json", err, sizeof err);
	CHECK(r == 0, "DESIGN example rejected: %s", err);
	int w = dsp_class_table_find(&c.engine.classes, "wrist");
	CHECK(w >= 0 && c.engine.classes.cls[w].n_match == 3 &&
	      strcmp(c.engine.classes.cls[w].match[2], "?wr?") == 0, "wrist patterns replaced");
	CHECK(c.n_markers == 2 && c.engine.n_overrides == 2 && c.engine.overrides == c.markers,
	      "overrides point into the config");
	CHECK(strcmp(c.markers[0].name, "RWRA") == 0 && strcmp(c.markers[0].cls, "wrist") == 0 &&
	      c.markers[0].cutoff_hz == 0, "RWRA override");
	CHECK(strcmp(c.markers[1].name, "M3") == 0 && c.markers[1].cls[0] == '\0', "M3 override");
	CHECK_NEAR(c.markers[1].cutoff_hz, 3.0, 0, "M3 cut-off");

	/* every key changed, a new class defined AFTER the marker that uses it (classes apply
	 * first), ingest as a single string */
	const char *all =
		"{\"ingest\":\"ipc:///tmp/in\", \"publish\":\"ipc:///tmp/pub\","
		" \"control\":\"inproc://ctl\", \"subscribe\":[\"tcp://10.0.0.2:5571\"],"
		" \"idle_timeout_s\":0, \"markers\":{\"J1\":{\"class\":\"JAW\",\"cutoff_hz\":1.5}},"
		" \"filter\":{\"order\":4}, \"classes\":{\"jaw\":{\"cutoff_hz\":3,\"strength_deg\":0.01,"
		" \"match\":[\"*jaw*\"]}, \"hips\":{\"strength_deg\":0.005}},"
		" \"noise_floor_hz\":10.5, \"sdft\":{\"window_s\":2,\"window\":\"rect\","
		" \"bands_every_s\":0.5,\"probes_hz\":[3,6,9]}, \"settled\":{\"settle\":6,\"two_pass_correct\":true},"
		" \"gaps\":{\"max_gap_s\":0}, \"output\":{\"raw\":false},"
		" \"limits\":{\"max_message_bytes\":4096,\"max_streams\":2,\"max_markers\":7}}";
	r = proto_config_load_string(&c, all, "all.json", err, sizeof err);
	CHECK(r == 0, "all keys: %s", err);
	CHECK(c.n_ingest == 1 && strcmp(c.ingest[0], "ipc:///tmp/in") == 0, "ingest string");
	CHECK(strcmp(c.publish, "ipc:///tmp/pub") == 0 && strcmp(c.control, "inproc://ctl") == 0,
	      "endpoints");
	CHECK(c.n_subscribe == 1 && strcmp(c.subscribe[0], "tcp://10.0.0.2:5571") == 0, "subscribe");
	CHECK_NEAR(c.idle_timeout_s, 0, 0, "idle");
	CHECK(c.engine.order == 4, "order");
	int j = dsp_class_table_find(&c.engine.classes, "jaw");
	CHECK(j == (int)c.engine.classes.n - 2, "new class before other (at %d)", j);
	CHECK(j >= 0 && c.engine.classes.cls[j].cutoff_hz == 3 &&
	      c.engine.classes.cls[j].strength_deg == 0.01, "jaw values");
	int h = dsp_class_table_find(&c.engine.classes, "hips");
	CHECK(c.engine.classes.cls[h].strength_deg == 0.005 && c.engine.classes.cls[h].cutoff_hz == 0.25,
	      "hips strength changed, cut-off kept");
	CHECK(c.n_markers == 3 && strcmp(c.markers[2].name, "J1") == 0 &&
	      strcmp(c.markers[2].cls, "jaw") == 0 && c.markers[2].cutoff_hz == 1.5,
	      "layered: RWRA, M3 kept, J1 added with the table's class spelling");
	CHECK_NEAR(c.engine.noise_floor_hz, 10.5, 0, "noise floor");
	CHECK(c.engine.window == DSP_WINDOW_RECT && c.engine.window_s == 2 &&
	      c.engine.bands_every_s == 0.5, "sdft");
	CHECK(c.engine.n_probes == 3 && c.engine.probes_hz[2] == 9, "probes");
	CHECK(c.engine.settle == 6 && c.engine.max_gap_s == 0 && !c.engine.raw, "settled/gaps/raw");
	CHECK(c.engine.two_pass_correct, "settled.two_pass_correct");
	CHECK(c.max_message_bytes == 4096 && c.max_streams == 2 && c.max_markers == 7, "limits");

	/* dump -> load -> dump is the identity */
	char *d1 = dump(&c);
	proto_config c2;
	proto_config_defaults(&c2);
	r = proto_config_load_string(&c2, d1, "dump.json", err, sizeof err);
	CHECK(r == 0, "dump does not load back: %s\n%s", err, d1);
	char *d2 = dump(&c2);
	CHECK(strcmp(d1, d2) == 0, "dump round trip differs:\n%s\n%s", d1, d2);
	free(d1);
	free(d2);

	/* copy is deep */
	proto_config c3;
	proto_config_defaults(&c3);
	CHECK(proto_config_copy(&c3, &c) == 0, "copy");
	CHECK(c3.markers != c.markers && c3.engine.overrides == c3.markers && c3.n_markers == 3 &&
	      strcmp(c3.markers[2].name, "J1") == 0, "deep copy");

	/* an error leaves the config unchanged */
	char *before = dump(&c);
	r = proto_config_load_string(&c, "{\"filter\":{\"order\":3},\"sdft\":{\"window\":\"x\"}}",
				     "half.json", err, sizeof err);
	CHECK(r == -EINVAL, "bad file accepted");
	char *after = dump(&c);
	CHECK(strcmp(before, after) == 0, "config changed by a failed load");
	CHECK(c.engine.order == 4, "order unchanged by failed load");
	free(before);
	free(after);

	/* missing file */
	r = proto_config_load_file(&c, "/nonexistent/mocapd.json", err, sizeof err);
	CHECK(r == -ENOENT && strstr(err, "/nonexistent/mocapd.json: No such file") != NULL,
	      "missing file: %d %s", r, err);
	/* err may be NULL */
	CHECK(proto_config_load_string(&c, "{\"x\":1}", "n.json", NULL, 0) == -EINVAL, "NULL err");
	proto_config_free(&c3);
	proto_config_free(&c2);
	proto_config_free(&c);
	CHECK(c.markers == NULL && c.n_markers == 0, "free resets");
	proto_config_free(NULL);

	CHECK(proto_config_endpoint_check("tcp://*:5570") == 0, "tcp");
	CHECK(proto_config_endpoint_check("ipc:///run/mocapd/pub") == 0, "ipc");
	CHECK(proto_config_endpoint_check("inproc://x") == 0, "inproc");
	CHECK(proto_config_endpoint_check("tcp://") == -EINVAL, "no address");
	CHECK(proto_config_endpoint_check("udp://x") == -EINVAL, "udp");
	CHECK(proto_config_endpoint_check(NULL) == -EINVAL, "NULL");
}

static int cmp_str(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

static void test_bad_corpus(const char *dir)
{
	DIR *d = opendir(dir);
	CHECK(d != NULL, "cannot open %s", dir);
	if (!d)
		return;
	char *names[256];
	size_t n = 0;
	struct dirent *e;
	while ((e = readdir(d)) && n < 256) {
		size_t len = strlen(e->d_name);
		if (len > 5 && strcmp(e->d_name + len - 5, ".json") == 0)
			names[n++] = strdup(e->d_name);
	}
	closedir(d);
	qsort(names, n, sizeof names[0], cmp_str);
	CHECK(n >= 15, "only %zu bad configs", n);
	proto_config defaults;
	proto_config_defaults(&defaults);
	char *want_dump = dump(&defaults);
	for (size_t i = 0; i < n; i++) {
		char path[1024], xpath[1024], expect[512] = "";
		snprintf(path, sizeof path, "%s/%s", dir, names[i]);
		snprintf(xpath, sizeof xpath, "%.*s.expect", (int)(strlen(path) - 5), path);
		FILE *f = fopen(xpath, "r");
		CHECK(f != NULL, "%s: no .expect file", names[i]);
		if (f) {
			if (!fgets(expect, sizeof expect, f))
				expect[0] = '\0';
			fclose(f);
			expect[strcspn(expect, "\n")] = '\0';
		}
		CHECK(expect[0], "%s: empty expectation", names[i]);
		proto_config c;
		proto_config_defaults(&c);
		char err[512] = "";
		int r = proto_config_load_file(&c, path, err, sizeof err);
		CHECK(r < 0, "%s: accepted", names[i]);
		CHECK(strstr(err, expect) != NULL, "%s: error \"%s\" lacks \"%s\"", names[i], err,
		      expect);
		CHECK(strncmp(err, path, strlen(path)) == 0, "%s: error does not start with the path: %s",
		      names[i], err);
		CHECK(strchr(err, '\n') == NULL, "%s: error is not one line", names[i]);
		char *got_dump = dump(&c);
		CHECK(strcmp(got_dump, want_dump) == 0, "%s: config modified", names[i]);
		free(got_dump);
		fprintf(stderr, "  %-24s %s\n", names[i], err);
		proto_config_free(&c);
		free(names[i]);
	}
	fprintf(stderr, "bad configs: %zu\n", n);
	free(want_dump);
	proto_config_free(&defaults);
}

int main(int argc, char **argv)
{
	test_defaults();
	test_apply();
	if (argc > 1)
		test_bad_corpus(argv[1]);
	else
		CHECK(0, "usage: proto_config BAD_CONFIG_DIR");
	return test_done("proto_config");
}
