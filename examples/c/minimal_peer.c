/* The minimal surfzone peer (docs/coupling-guide.md): a ramped Airy wave into a coupled box.
 *
 *   minimal_peer URL SCENE.xml PERIODS
 */
#include "surfzone.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define CHECK(call)                                                                              \
    do {                                                                                         \
        if ((call) != SZ_OK) {                                                                   \
            fprintf(stderr, "%s: %s (%s)\n", #call, sz_last_error(p), sz_last_code(p));          \
            return 1;                                                                            \
        }                                                                                        \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 4) return 2;
    const double H = 0.05, T = 1.3, tick = 0.01; /* the wave; the peer's clock */
    FILE *f = fopen(argv[2], "rb");
    if (!f) return 1;
    static char xml[1 << 20];
    xml[fread(xml, 1, sizeof xml - 1, f)] = 0;
    fclose(f);

    sz_participant *p = sz_participant_new();
    sz_constants c;
    sz_zone z;
    CHECK(sz_connect(p, argv[1], 60.0));
    CHECK(sz_open_session(p, xml, "minimal-c", 60.0));
    CHECK(sz_server_constants(p, &c)); /* the scene's g, rho0, depth, swl */
    CHECK(sz_handshake(p, &c, tick, 5, llround(atof(argv[3]) * T / tick)));
    CHECK(sz_zone_info(p, 0, &z)); /* the first coupled zone's plane and grid sizes */
    double om = 2 * M_PI / T, d = c.depth, k = om * om / c.g;
    for (int i = 0; i < 50; i++) { /* the dispersion relation om^2 = g k tanh(k d), by Newton */
        double th = tanh(k * d);
        k -= (c.g * k * th - om * om) / (c.g * th + c.g * k * d * (1 - th * th));
    }
    int64_t nv = z.n_velocity_xi * z.n_section * z.n_z;
    double *eta_xi = malloc(z.n_eta * sizeof(double)), *xi = malloc(z.n_velocity_xi * sizeof(double));
    double *zz = malloc(z.n_z * sizeof(double)), *eta = malloc(z.n_eta * sizeof(double));
    double *u = malloc(nv * sizeof(double)), *w = malloc(nv * sizeof(double));
    CHECK(sz_zone_grid(p, 0, SZ_GRID_ETA_XI, eta_xi, z.n_eta));
    CHECK(sz_zone_grid(p, 0, SZ_GRID_VELOCITY_XI, xi, z.n_velocity_xi));
    CHECK(sz_zone_grid(p, 0, SZ_GRID_Z, zz, z.n_z));
    double x0 = z.origin[0], nx = z.normal[0], lo = INFINITY, hi = -INFINITY, t_end = atof(argv[3]) * T;

    while (sz_is_coupling_ongoing(p)) {
        int64_t t0, t1;
        CHECK(sz_window_span(p, &t0, &t1));
        for (int64_t tk = t0; tk <= t1; tk++) { /* every tick of the window, both ends included */
            double t = tk * tick, a = H / 2 * fmin(1.0, t / T); /* ramped in over one period */
            for (int64_t i = 0; i < z.n_eta; i++) eta[i] = a * cos(k * (x0 + nx * eta_xi[i]) - om * t);
            for (int64_t i = 0; i < nv; i++) { /* index (i_xi * n_section + i_section) * n_z + i_z */
                double ph = k * (x0 + nx * xi[i / (z.n_section * z.n_z)]) - om * t;
                double zr = fmin(zz[i % z.n_z] - c.swl, a * cos(ph)); /* up to the surface */
                double fa = a * om / sinh(k * d), back = c.g * a * a * k / (2 * om * d); /* return current */
                u[i] = nx * (fa * cosh(k * (zr + d)) * cos(ph) - back);
                w[i] = fa * sinh(k * (zr + d)) * sin(ph);
            }
            CHECK(sz_write_sample(p, z.zone, tk, eta, z.n_eta, u, nv, w, z.takes_w ? nv : 0));
        }
        CHECK(sz_advance(p)); /* SPH runs the window; its gauges and feedback come back */
        sz_output o;
        double m1;
        CHECK(sz_output_info(p, &o));
        CHECK(sz_gauge_value(p, "m1", &m1));
        if (o.end_tick * tick > t_end - T) lo = fmin(lo, m1), hi = fmax(hi, m1);
    }
    sz_session_state st;
    CHECK(sz_finalize(p, &st));
    sz_participant_free(p);
    printf("m1 height over the last period: %.4f m (the wave's: %g m)\n", hi - lo, H);
    return 0;
}
