/* A linear-wave model coupled to a surfzone SPH box, in C: the smallest real peer.
 *
 * Airy's regular wave (linear potential flow) on the server's depth, ramped in over the first
 * period, with Wheeler stretching above the still level and the return current that carries
 * the wave's mass flux back. Each coupling window it fills the coupled zone's grid (eta at
 * eta_xi; u, w at every (velocity_xi, section, z)) at every tick of the window, advances SPH and
 * keeps SPH's gauges; at the end it prints, as JSON, the wave height each gauge saw over the
 * last period beside the model's own.
 *
 *   make -C examples/c
 *   surfzone serve --data srv &
 *   examples/c/airy_peer --scene examples/scenes/coupled_box.xml --periods 4
 */
#include "surfzone.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_GAUGES 16

static double wavenumber(double omega, double d, double g) {
    double k = omega * omega / g;
    for (int i = 0; i < 50; i++) {
        double t = tanh(k * d);
        double step = (g * k * t - omega * omega) / (g * t + g * k * d * (1.0 - t * t));
        k -= step;
        if (fabs(step) < 1e-14 * k) break;
    }
    return k;
}

typedef struct { double a, omega, k, d, g, ramp; } wave;

static double amplitude(const wave *w, double t) {
    return t >= w->ramp ? w->a : w->a * 0.5 * (1.0 - cos(M_PI * t / w->ramp));
}

static double eta_at(const wave *w, double x, double t) {
    return amplitude(w, t) * cos(w->k * x - w->omega * t);
}

/* u, w at x and height z_rel above the still level (Wheeler stretching), the return current
 * taken off u. */
static void velocity(const wave *w, double x, double z_rel, double t, double *u, double *v) {
    double a = amplitude(w, t), ph = w->k * x - w->omega * t, eta = a * cos(ph);
    double zs = w->d * (fmin(z_rel, eta) - eta) / (w->d + eta);
    if (zs < -w->d) zs = -w->d;
    if (zs > 0.0) zs = 0.0;
    double s = sinh(w->k * w->d);
    *u = a * w->omega * cosh(w->k * (zs + w->d)) / s * cos(ph) - w->g * a * a * w->k / (2.0 * w->omega * w->d);
    *v = a * w->omega * sinh(w->k * (zs + w->d)) / s * sin(ph);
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

static int check(sz_participant *p, int rc, const char *what) {
    if (rc != SZ_OK) {
        fprintf(stderr, "airy_peer: %s: error %d (%s): %s\n", what, rc, sz_last_code(p), sz_last_error(p));
        sz_participant_free(p);
        exit(1);
    }
    return rc;
}

int main(int argc, char **argv) {
    const char *server = "http://127.0.0.1:50051", *scene = NULL, *zenoh = NULL;
    double height = 0.05, period = 1.3, periods = 4.0, window = 0.05, timeout = 120.0;
    int substeps = 5;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--server")) server = argv[i + 1];
        else if (!strcmp(argv[i], "--scene")) scene = argv[i + 1];
        else if (!strcmp(argv[i], "--zenoh")) zenoh = argv[i + 1];
        else if (!strcmp(argv[i], "--height")) height = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--period")) period = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--periods")) periods = atof(argv[i + 1]);
        else { fprintf(stderr, "airy_peer: unknown argument %s\n", argv[i]); return 2; }
    }
    if (!scene) { fprintf(stderr, "usage: airy_peer --scene FILE [--server URL] [--zenoh ENDPOINT] [--periods N]\n"); return 2; }
    char *xml = read_file(scene);
    if (!xml) { fprintf(stderr, "airy_peer: cannot read %s\n", scene); return 1; }

    sz_participant *p = sz_participant_new();
    check(p, zenoh ? sz_connect_zenoh(p, server, zenoh, timeout) : sz_connect(p, server, timeout), "connect");
    check(p, sz_open_session(p, xml, "airy-peer-c", timeout), "open session");
    free(xml);
    sz_constants c;
    check(p, sz_server_constants(p, &c), "constants");
    double tick = window / substeps;
    int64_t end_tick = (int64_t)llround(periods * period / tick);
    /* SPH reports its surface back at 0.5 m and 1.0 m into the box (the zone's plane at 0). */
    const double feedback_xi[2] = {0.5, 1.0};
    check(p, sz_set_feedback(p, 0, feedback_xi, 2), "feedback points");
    check(p, sz_handshake(p, &c, tick, substeps, end_tick), "handshake");

    double omega = 2.0 * M_PI / period;
    wave wv = { height / 2.0, omega, wavenumber(omega, c.depth, c.g), c.depth, c.g, period };

    /* The zone's grid (the first coupled zone). */
    sz_zone z;
    check(p, sz_zone_info(p, 0, &z), "zone");
    double *eta_xi = malloc(sizeof(double) * (size_t)z.n_eta);
    double *vel_xi = malloc(sizeof(double) * (size_t)z.n_velocity_xi);
    double *zz = malloc(sizeof(double) * (size_t)z.n_z);
    check(p, sz_zone_grid(p, 0, SZ_GRID_ETA_XI, eta_xi, z.n_eta), "grid");
    check(p, sz_zone_grid(p, 0, SZ_GRID_VELOCITY_XI, vel_xi, z.n_velocity_xi), "grid");
    check(p, sz_zone_grid(p, 0, SZ_GRID_Z, zz, z.n_z), "grid");
    int64_t nv = z.n_velocity_xi * z.n_section * z.n_z;
    double *eta = malloc(sizeof(double) * (size_t)z.n_eta);
    double *u = malloc(sizeof(double) * (size_t)nv), *w = malloc(sizeof(double) * (size_t)nv);

    char names[MAX_GAUGES][64];
    double lo[MAX_GAUGES], hi[MAX_GAUGES];
    int ng = 0;
    for (int g = 0; g < MAX_GAUGES; g++) { lo[g] = INFINITY; hi[g] = -INFINITY; }
    double t_last = end_tick * tick - period;
    while (sz_is_coupling_ongoing(p)) {
        int64_t t0, t1;
        check(p, sz_window_span(p, &t0, &t1), "window span");
        for (int64_t t = t0; t <= t1; t++) {
            double time = t * tick;
            for (int64_t i = 0; i < z.n_eta; i++) eta[i] = eta_at(&wv, z.origin[0] + z.normal[0] * eta_xi[i], time);
            for (int64_t a = 0; a < z.n_velocity_xi; a++)
                for (int64_t s = 0; s < z.n_section; s++)
                    for (int64_t k = 0; k < z.n_z; k++) {
                        int64_t i = (a * z.n_section + s) * z.n_z + k;
                        velocity(&wv, z.origin[0] + z.normal[0] * vel_xi[a], zz[k] - c.swl, time, &u[i], &w[i]);
                        u[i] *= z.normal[0];
                    }
            check(p, sz_write_sample(p, z.zone, t, eta, z.n_eta, u, nv, w, z.takes_w ? nv : 0), "write sample");
        }
        check(p, sz_advance(p), "advance");
        sz_output o;
        check(p, sz_output_info(p, &o), "output");
        ng = (int)sz_gauge_count(p);
        if (ng > MAX_GAUGES) ng = MAX_GAUGES;
        for (int g = 0; g < ng; g++) {
            const char *name = sz_gauge_name(p, g);
            double v;
            check(p, sz_gauge_value(p, name, &v), "gauge");
            snprintf(names[g], sizeof names[g], "%s", name);
            if (o.end_tick * tick > t_last + 1e-9) { /* the last period */
                lo[g] = fmin(lo[g], v);
                hi[g] = fmax(hi[g], v);
            }
        }
    }
    /* SPH's feedback at the last window's end. */
    double fb_eta[2], fb_u[2], fb_w[2];
    check(p, sz_feedback(p, z.zone, fb_eta, fb_u, fb_w, 2), "feedback");
    sz_session_state st;
    check(p, sz_finalize(p, &st), "finalize");
    printf("{\n  \"transport\": \"%s\",\n  \"windows\": %lld,\n  \"sph_steps\": %lld,\n  \"height_m\": %g,\n  \"depth_m\": %g,\n",
           zenoh ? "zenoh" : "grpc", (long long)st.windows_done, (long long)st.sph_steps, height, c.depth);
    printf("  \"sph_height_last_period_m\": {");
    for (int g = 0; g < ng; g++) printf("%s\"%s\": %.6f", g ? ", " : "", names[g], hi[g] - lo[g]);
    printf("},\n  \"sph_feedback_last\": {\"%d\": {\"xi_m\": [%g, %g], \"eta_m\": [%.6e, %.6e], \"u_surface_m_s\": [%.6e, %.6e]}}\n}\n",
           z.zone, feedback_xi[0], feedback_xi[1], fb_eta[0], fb_eta[1], fb_u[0], fb_u[1]);
    sz_participant_free(p);
    free(eta_xi); free(vel_xi); free(zz); free(eta); free(u); free(w);
    return 0;
}
