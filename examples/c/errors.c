/* The C ABI's errors, each within its call's timeout: a server that is not there, a NaN in a
 * sample, a wrong array size, a server that vanishes mid-run. Run by the SDK tests
 * (client-sdk/tests/test_native.py), which kill the server when this prints "READY".
 *
 *   errors --server URL --absent URL --scene FILE
 */
#include "surfzone.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define TIMEOUT 5.0

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int failures = 0;

/* Reports whether a call failed with `want` (any error when want < 0), with a message
 * containing `text`, within the timeout. */
static void expect(sz_participant *p, const char *name, int rc, int want, const char *text, double t0) {
    double dt = now() - t0;
    const char *msg = sz_last_error(p);
    int ok = rc != SZ_OK && (want < 0 || rc == want) && strstr(msg, text) && dt < TIMEOUT + 1.0;
    printf("%s %s: code %d (%s) after %.2f s: %s\n", ok ? "ok" : "FAILED", name, rc, sz_last_code(p), dt, msg);
    if (!ok) failures++;
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* A session on the scene's box, handshaken, with its first zone's sizes. */
static sz_participant *open_box(const char *server, const char *xml, sz_zone *z) {
    sz_participant *p = sz_participant_new();
    sz_constants c;
    if (sz_connect(p, server, TIMEOUT) || sz_open_session(p, xml, "errors-c", 30.0) ||
        sz_server_constants(p, &c) || sz_handshake(p, &c, 0.01, 5, 50) || sz_zone_info(p, 0, z)) {
        fprintf(stderr, "errors: setting up: %s\n", sz_last_error(p));
        exit(1);
    }
    return p;
}

/* Writes a still sample at t0 and t1 with u of length n_u, u[3] set to `u3`. */
static int window(sz_participant *p, const sz_zone *z, int64_t t0, int64_t t1, int64_t n_u, double u3) {
    int64_t nv = z->n_velocity_xi * z->n_section * z->n_z;
    double *eta = calloc((size_t)z->n_eta, sizeof(double));
    double *u = calloc((size_t)nv, sizeof(double)), *w = calloc((size_t)nv, sizeof(double));
    u[3] = u3;
    int rc = sz_write_sample(p, z->zone, t0, eta, z->n_eta, u, n_u, w, nv);
    if (!rc) rc = sz_write_sample(p, z->zone, t1, eta, z->n_eta, u, n_u, w, nv);
    free(eta); free(u); free(w);
    return rc;
}

int main(int argc, char **argv) {
    const char *server = NULL, *absent = NULL, *scene = NULL;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--server")) server = argv[i + 1];
        else if (!strcmp(argv[i], "--absent")) absent = argv[i + 1];
        else if (!strcmp(argv[i], "--scene")) scene = argv[i + 1];
    }
    char *xml = scene ? read_file(scene) : NULL;
    if (!server || !absent || !xml) { fprintf(stderr, "usage: errors --server URL --absent URL --scene FILE\n"); return 2; }

    sz_participant *p = sz_participant_new();
    double t0 = now();
    expect(p, "absent server", sz_connect(p, absent, TIMEOUT), SZ_ERR_CONNECT, "cannot connect", t0);
    t0 = now();
    expect(p, "a CA with an http:// URL", sz_connect_secure(p, server, TIMEOUT, "ca.pem", ""), SZ_ERR_CONNECT,
           "must be https://", t0);
    t0 = now();
    expect(p, "a missing token file", sz_connect_secure(p, server, TIMEOUT, "", "no-such.token"), SZ_ERR_CONNECT,
           "no-such.token", t0);
    t0 = now();
    expect(p, "call before connect", sz_advance(p), SZ_ERR_ARGUMENT, "not connected", t0);
    sz_participant_free(p);

    sz_zone z;
    p = open_box(server, xml, &z);
    int64_t nv = z.n_velocity_xi * z.n_section * z.n_z;
    t0 = now();
    int rc = window(p, &z, 0, 5, nv, NAN);
    if (!rc) rc = sz_advance(p);
    expect(p, "NaN in a sample", rc, SZ_ERR_REFUSED, "NaN is not a finite number", t0);
    t0 = now();
    rc = window(p, &z, 0, 5, nv - 1, 0.0);
    if (!rc) rc = sz_advance(p);
    expect(p, "wrong array size", rc, SZ_ERR_REFUSED, "the layout has", t0);
    t0 = now();
    expect(p, "null array", sz_write_sample(p, z.zone, 0, NULL, z.n_eta, NULL, 0, NULL, 0), SZ_ERR_ARGUMENT, "null pointer", t0);

    /* A good window, then the server is killed. */
    if (window(p, &z, 0, 5, nv, 0.0) || sz_advance(p)) {
        fprintf(stderr, "errors: a good window: %s\n", sz_last_error(p));
        return 1;
    }
    printf("READY\n");
    fflush(stdout);
    char line[16];
    if (!fgets(line, sizeof line, stdin)) return 1;
    t0 = now();
    rc = window(p, &z, 5, 10, nv, 0.0);
    if (!rc) rc = sz_advance(p);
    expect(p, "vanished server", rc, -1, "", t0);
    sz_participant_free(p);
    free(xml);
    printf("%d failed\n", failures);
    return failures ? 1 : 0;
}
