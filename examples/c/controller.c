/*
 * A tube MPC closed loop in C through the runtime's C ABI (docs/export.md).
 *
 * It loads a set file (the runtime checks its certificate), and for STEPS steps of Ts:
 * plans from the nominal state xi_bar with tsr_mpc_step, applies the ancillary law
 * u = u_bar_0 + K (xi - xi_bar) with tsr_ancillary, and moves the plant xi on the set's own
 * model f_d (tsr_set_step_model) plus a disturbance w = G c drawn inside W_d = G [-1, 1]^m
 * from a seeded generator. The nominal state moves along the plan. That is the setting of
 * the paper's Proposition: while no slack and no clip occur, xi - xi_bar stays in Z.
 *
 * It prints one summary line. For tests and comparisons, --print-first-plan also prints the
 * first plan's inputs before it, and --print-final-state the final state (17 digits) after it.
 * `mpc_timing --closed-loop` runs the same loop through the Rust API and prints the same lines.
 *
 * Build (from the repository root, after cargo build --release -p tubesynth-runtime-c):
 *   cc -std=c99 -O2 -Iruntime-c/include examples/c/controller.c \
 *      target/release/libtubesynth_runtime_c.a -lpthread -ldl -lm -o controller
 *   ./controller sets/gao2014.tube.ron
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tubesynth_runtime.h"

#define MAX_HP 256
#define MAX_STEPS 100000

/* splitmix64: the same sequence as mpc_timing's, so both loops see the same w */
static uint64_t next_u64(uint64_t *state) {
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* uniform in [-1, 1) */
static double next_unit(uint64_t *state) {
    return (double)(next_u64(state) >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0;
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int fail(const char *what, const tsr_error *err) {
    fprintf(stderr, "controller: %s: %s (%s)\n", what, err->message, tsr_status_name(err->code));
    return 1;
}

int main(int argc, char **argv) {
    const char *path = NULL;
    long steps = 100;
    uint64_t seed = 2014;
    int print_first_plan = 0, print_final_state = 0;
    int i;
    for (i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
            steps = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
            seed = (uint64_t)strtoull(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--print-first-plan") == 0) {
            print_first_plan = 1;
        } else if (strcmp(argv[i], "--print-final-state") == 0) {
            print_final_state = 1;
        } else if (path == NULL) {
            path = argv[i];
        } else {
            path = NULL;
            break;
        }
    }
    if (path == NULL || steps < 1 || steps > MAX_STEPS) {
        fprintf(stderr,
                "usage: controller SET [--steps N (1..%d)] [--seed S] [--print-first-plan] "
                "[--print-final-state]\n",
                MAX_STEPS);
        return 2;
    }

    tsr_error err;
    tsr_set *set = tsr_set_load(path, &err);
    if (set == NULL) {
        return fail("loading the set", &err);
    }
    tsr_set_info info;
    if (tsr_set_info_get(set, &info, &err) != TSR_OK) {
        return fail("set info", &err);
    }
    size_t m = info.n_w_generators;
    if (m > 64) {
        fprintf(stderr, "controller: W_d has %zu generators, at most 64 are drawn\n", m);
        return 1;
    }
    double *g = (double *)malloc(sizeof(double) * 6 * (m > 0 ? m : 1));
    double *z_a = (double *)malloc(sizeof(double) * 6 * (info.n_z_rows + 1));
    double *z_b = (double *)malloc(sizeof(double) * (info.n_z_rows + 1));
    double *times = (double *)malloc(sizeof(double) * (size_t)steps);
    if (g == NULL || z_a == NULL || z_b == NULL || times == NULL) {
        fprintf(stderr, "controller: out of memory\n");
        return 1;
    }
    if (tsr_set_w_generators(set, g, 6 * m, &err) != TSR_OK ||
        tsr_set_z_rows(set, z_a, 6 * info.n_z_rows, z_b, info.n_z_rows, &err) != TSR_OK) {
        return fail("set data", &err);
    }

    /* the paper's Table 1 with the §7.1 horizon */
    tsr_mpc_settings settings;
    tsr_mpc_settings_preset(TSR_PRESET_TABLE1, &settings, NULL);
    settings.hp = 32;
    settings.hc = 32;
    tsr_mpc *mpc = tsr_mpc_new(set, &settings, &err);
    if (mpc == NULL) {
        return fail("creating the MPC", &err);
    }
    size_t hp = 0;
    tsr_mpc_horizon(mpc, &hp, NULL);
    if (hp > MAX_HP) {
        fprintf(stderr, "controller: Hp %zu exceeds %d\n", hp, MAX_HP);
        return 1;
    }
    static double inputs[3 * MAX_HP], states[6 * (MAX_HP + 1)];
    tsr_plan plan;
    memset(&plan, 0, sizeof plan);
    plan.inputs = inputs;
    plan.inputs_len = sizeof inputs / sizeof inputs[0];
    plan.states = states;
    plan.states_len = sizeof states / sizeof states[0];

    /* two obstacles as in §7.1, the first in view; the car at v_bar, 0.2 m off the centre */
    const tsr_obstacle obstacles[2] = {{25.0, 0.5, 4.0, 1.5}, {70.0, -0.5, 4.0, 1.5}};
    double xi[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, xi_bar[6], u_prev[3] = {0.0, 0.0, 0.0};
    xi[1] = info.v_nominal;
    xi[4] = 0.2;
    memcpy(xi_bar, xi, sizeof xi);

    long fallbacks = 0, slack_steps = 0, clipped_steps = 0, in_outer = 0;
    double max_abs_ey = 0.0;
    uint64_t rng = seed;
    long k;
    for (k = 0; k < steps; ++k) {
        double t0 = now_s();
        if (tsr_mpc_step(mpc, xi_bar, u_prev, obstacles, 2, NULL, 0, &plan, &err) != TSR_OK) {
            return fail("tsr_mpc_step", &err);
        }
        times[k] = now_s() - t0;
        if (k == 0 && print_first_plan) {
            size_t j;
            printf("first_plan");
            for (j = 0; j < 3 * hp; ++j) {
                printf(" %.17g", inputs[j]);
            }
            printf("\n");
        }
        fallbacks += plan.status == TSR_PLAN_FALLBACK;
        slack_steps += plan.slack > 0.0;

        double u[3], w[6], next[6];
        int32_t clipped = 0;
        if (tsr_ancillary(set, inputs, xi, xi_bar, u, &clipped, &err) != TSR_OK ||
            tsr_set_step_model(set, xi, u, 0.0, next, &err) != TSR_OK) {
            return fail("the ancillary law or f_d", &err);
        }
        clipped_steps += clipped != 0;
        double c[64];
        size_t r, q;
        for (q = 0; q < m; ++q) {
            c[q] = next_unit(&rng);
        }
        for (r = 0; r < 6; ++r) {
            w[r] = 0.0;
            for (q = 0; q < m; ++q) {
                w[r] += g[r * m + q] * c[q];
            }
            xi[r] = next[r] + w[r];
            xi_bar[r] = states[6 + r];
        }
        memcpy(u_prev, inputs, sizeof u_prev);

        /* e = xi - xi_bar against Z's H outer bound (a necessary condition of e in Z) */
        int inside = 1;
        for (r = 0; r < info.n_z_rows; ++r) {
            double s = 0.0;
            for (q = 0; q < 6; ++q) {
                s += z_a[r * 6 + q] * (xi[q] - xi_bar[q]);
            }
            inside &= s <= z_b[r] + 1e-9;
        }
        in_outer += inside;
        if (fabs(xi[4]) > max_abs_ey) {
            max_abs_ey = fabs(xi[4]);
        }
    }
    qsort(times, (size_t)steps, sizeof(double), cmp_double);
    printf("controller: %ld steps (Hp %zu), %ld fallbacks, %ld with slack, %ld clipped, "
           "e in Z's outer bound %ld/%ld, max |e_y| %.3f m, s %.2f m; step median %.4f ms, "
           "max %.4f ms\n",
           steps, hp, fallbacks, slack_steps, clipped_steps, in_outer, steps, max_abs_ey, xi[5],
           1e3 * times[steps / 2], 1e3 * times[steps - 1]);
    if (print_final_state) {
        printf("final_xi %.17g %.17g %.17g %.17g %.17g %.17g\n", xi[0], xi[1], xi[2], xi[3], xi[4],
               xi[5]);
    }
    tsr_mpc_free(mpc);
    tsr_set_free(set);
    free(g);
    free(z_a);
    free(z_b);
    free(times);
    return 0;
}
