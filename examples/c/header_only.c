/*
 * The tube in a C controller with nothing but an exported header: no library, no allocation,
 * no file reading at start-up (docs/export.md).
 *
 * The header carries the certified set as constants. What a controller does with it every
 * sample, given the nominal input u_bar and state xi_bar from its own planner and the
 * measured state xi, is tube_sample() below: the ancillary law, and the three checks that say
 * whether the tube's guarantee still applies (no clip, xi_bar in the tightened set, the error
 * in Z's outer bound; the last is necessary, not sufficient, for e in Z).
 *
 * main() runs tube_sample on three cases, then iterates the linear part of the error
 * dynamics, e+ = (Ad + Bd K) e, from the edge of Z's outer bound, to show the exported gain
 * contracting it. When W_d has a basis (a box, a rate or a parallelotope; TUBE_HAS_W_GAUGE),
 * it also gauges one measured disturbance w = xi_next - f_d(xi, u) in W_d, a fourth
 * condition of the guarantee.
 *
 * Build (from the repository root):
 *   cargo run --release -- export sets/gao2014.tube.ron --to c --prefix TUBE -o tube_set.h
 *   cc -std=c99 -O2 -I. examples/c/header_only.c -lm -o header_only && ./header_only
 */
#include <math.h>
#include <stdio.h>

#include "tube_set.h"

typedef struct {
    double u[3];
    int clipped_mask;   /* bit j: input j was cut back to U */
    int xi_bar_inside;  /* 1: the nominal state is in the tightened set */
    int error_inside;   /* 1: xi - xi_bar satisfies Z's outer bound */
} tube_output;

static int in_z_outer(const double e[6]) {
    int r, j;
    for (r = 0; r < TUBE_N_Z_ROWS; ++r) {
        double s = 0.0;
        for (j = 0; j < 6; ++j) {
            s += TUBE_Z_A[r][j] * e[j];
        }
        if (s > TUBE_Z_B[r] + 1e-9) {
            return 0;
        }
    }
    return 1;
}

static tube_output tube_sample(const double u_bar[3], const double xi_bar[6],
                               const double xi[6]) {
    tube_output out;
    double e[6];
    int j;
    for (j = 0; j < 6; ++j) {
        e[j] = xi[j] - xi_bar[j];
    }
    out.clipped_mask = TUBE_ancillary(u_bar, xi, xi_bar, out.u);
    out.xi_bar_inside = TUBE_in_tightened_state(xi_bar, 1e-9);
    out.error_inside = in_z_outer(e);
    return out;
}

static void show(const char *name, const double u_bar[3], const double xi_bar[6],
                 const double xi[6]) {
    tube_output o = tube_sample(u_bar, xi_bar, xi);
    printf("%-28s u = (%+.4f, %+.4f, %+.4f) clipped %d, xi_bar in tightened set %d, "
           "e in Z's outer bound %d\n",
           name, o.u[0], o.u[1], o.u[2], o.clipped_mask, o.xi_bar_inside, o.error_inside);
}

int main(void) {
    printf("%s tube (format %d, from %s, SHA-256 %.16s...): %d tightened state rows, "
           "%d rows of Z's outer bound, s_Z %.4f m, y_Z %.4f m\n",
           TUBE_VEHICLE, TUBE_FORMAT_VERSION, TUBE_SOURCE, TUBE_SOURCE_SHA256,
           TUBE_N_STATE_ROWS, TUBE_N_Z_ROWS, TUBE_S_Z, TUBE_Y_Z);

    const double v = 13.8889;
    const double u_bar[3] = {0.05, -0.02, 0.0};
    const double xi_bar[6] = {0.0, v, 0.0, 0.0, 0.0, 10.0};
    /* 1. a small error: the tube holds */
    const double xi_small[6] = {0.01, v + 0.02, 0.005, 0.002, 0.03, 10.02};
    show("small error", u_bar, xi_bar, xi_small);
    /* 2. a large lateral error: it leaves Z, and the feedback saturates */
    const double xi_large[6] = {0.5, v, 0.3, 0.2, 1.5, 10.0};
    show("large lateral error", u_bar, xi_bar, xi_large);
    /* 3. a nominal state outside the tightened set (e_y beyond the lane) */
    const double xi_bar_out[6] = {0.0, v, 0.0, 0.0, 5.0, 10.0};
    show("nominal outside the set", u_bar, xi_bar_out, xi_bar_out);

    /* the linear error loop A_K = Ad + Bd K from the largest e_y error in Z's outer bound */
    double ak[6][6], e[6] = {0.0, 0.0, 0.0, 0.0, TUBE_Y_Z, 0.0};
    int i, j, q, k;
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 6; ++j) {
            ak[i][j] = TUBE_AD[i][j];
            for (q = 0; q < 3; ++q) {
                ak[i][j] += TUBE_BD[i][q] * TUBE_K[q][j];
            }
        }
    }
    int stayed = in_z_outer(e);
    double first = fabs(e[4]);
    for (k = 0; k < 40; ++k) {
        double next[6];
        for (i = 0; i < 6; ++i) {
            next[i] = 0.0;
            for (j = 0; j < 6; ++j) {
                next[i] += ak[i][j] * e[j];
            }
        }
        for (i = 0; i < 6; ++i) {
            e[i] = next[i];
        }
        stayed &= in_z_outer(e);
    }
    printf("linear error loop: |e_y| %.4f m -> %.2e m after 40 steps (%.1f s), "
           "inside Z's outer bound throughout %d\n",
           first, fabs(e[4]), 40 * TUBE_TS, stayed);
#if TUBE_HAS_W_GAUGE
    {
        /* w = xi_next - f_d(xi, u) over one step, as a state estimator would measure it
         * (f_d itself is not in the header: the C ABI's tsr_set_step_model has it) */
        const double w[6] = {0.002, 0.001, 0.0105, 0.0001, 0.001, 0.0005};
        int state = 0;
        double gauge = TUBE_w_gauge(w, &state);
        printf("disturbance gauge %.3f, driven by %s: %s\n", gauge, TUBE_STATE_NAMES[state],
               gauge <= 1.0 + TUBE_W_GAUGE_TOL
                   ? "inside W_d"
                   : "outside W_d, the guarantee does not cover the next step");
    }
#endif
    return 0;
}
