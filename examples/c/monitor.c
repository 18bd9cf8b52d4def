/*
 * The run-time monitor in C through the runtime's C ABI (docs/export.md).
 *
 * It loads a set file (the runtime checks its certificate) and runs a short loop on the
 * set's own model f_d (tsr_set_step_model): the nominal input u_bar = 0, the nominal state
 * xi_bar moved by f_d, the ancillary law u = u_bar + K (xi - xi_bar) (tsr_ancillary), and the
 * plant xi moved by f_d plus a disturbance w = G c with c drawn in [-1, 1]^m from a seeded
 * generator (splitmix64, as examples/c/controller.c), so w is inside W_d = G [-1, 1]^m.
 * From step GUST_FROM to GUST_TO - 1 a gust sets one coefficient to 1.3: for the shipped set
 * (W_d read as Rate, G = Gamma diag(w_max)) coefficient 2 is the yaw_rate direction, so w
 * leaves W_d by 30 % there. At step 0 and at step REANCHOR_AT the controller plans from the
 * measured state (xi_bar := xi, a re-anchoring).
 *
 * Every step goes to tsr_monitor_observe. The example prints one line per change of the
 * status, naming the first step the new status applies to, e.g.
 *   step 12: void since 11 — w left W in yaw_rate by 30 % (gauge 1.300)
 * and a final summary line of the counts (tsr_monitor_stats_get).
 *
 * Build (from the repository root, after cargo build --release -p tubesynth-runtime-c):
 *   cc -std=c99 -O2 -Iruntime-c/include examples/c/monitor.c \
 *      target/release/libtubesynth_runtime_c.a -lpthread -ldl -lm -o monitor
 *   ./monitor sets/gao2014.tube.ron
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tubesynth_runtime.h"

#define MAX_STEPS 100000
#define MAX_GENERATORS 64
#define GUST_FROM 11
#define GUST_TO 21
#define GUST_COEFFICIENT 2
#define GUST 1.3
#define REANCHOR_AT 25

/* the runtime's state order */
static const char *const STATE_NAMES[6] = {"vy_p", "vx_p", "yaw_rate", "e_psi", "e_y", "s"};

/* splitmix64 */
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

static int fail(const char *what, const tsr_error *err) {
    fprintf(stderr, "monitor: %s: %s (%s)\n", what, err->message, tsr_status_name(err->code));
    return 1;
}

/* One line for the status that applies from step `from` on. */
static void print_status(unsigned long long from, const tsr_monitor_status *s) {
    if (s->guaranteed) {
        printf("step %llu: guaranteed\n", from);
    } else {
        printf("step %llu: void since %llu — %s\n", from, (unsigned long long)s->since,
               s->reason_text);
    }
}

static int same_status(const tsr_monitor_status *a, const tsr_monitor_status *b) {
    return a->guaranteed == b->guaranteed && a->since == b->since && a->reason == b->reason;
}

int main(int argc, char **argv) {
    const char *path = NULL;
    long steps = 40;
    uint64_t rng = 2014;
    int i;
    for (i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
            steps = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
            rng = (uint64_t)strtoull(argv[++i], NULL, 10);
        } else if (path == NULL) {
            path = argv[i];
        } else {
            path = NULL;
            break;
        }
    }
    if (path == NULL || steps < 1 || steps > MAX_STEPS) {
        fprintf(stderr, "usage: monitor SET [--steps N (1..%d)] [--seed S]\n", MAX_STEPS);
        return 2;
    }

    tsr_error err;
    tsr_set *set = tsr_set_load(path, &err);
    if (set == NULL) {
        return fail("loading the set", &err);
    }
    tsr_set_info info;
    double g[6 * MAX_GENERATORS];
    if (tsr_set_info_get(set, &info, &err) != TSR_OK) {
        return fail("set info", &err);
    }
    size_t m = info.n_w_generators;
    if (m > MAX_GENERATORS || m <= GUST_COEFFICIENT) {
        fprintf(stderr, "monitor: W_d has %zu generators, 3 to %d are drawn\n", m,
                MAX_GENERATORS);
        return 1;
    }
    if (tsr_set_w_generators(set, g, 6 * m, &err) != TSR_OK) {
        return fail("W_d's generators", &err);
    }
    /* the defaults: a re-anchoring starts the guarantee, a failed condition ends it */
    tsr_monitor *monitor = tsr_monitor_new(set, NULL, &err);
    if (monitor == NULL) {
        return fail("creating the monitor", &err);
    }

    tsr_monitor_status shown;
    tsr_monitor_status_get(monitor, &shown, NULL);
    print_status(0, &shown);

    const double u_bar[3] = {0.0, 0.0, 0.0};
    double xi[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, xi_bar[6];
    xi[1] = info.v_nominal;
    memcpy(xi_bar, xi, sizeof xi);
    long k;
    for (k = 0; k < steps; ++k) {
        tsr_observation o;
        tsr_verdict v;
        double next[6], c[MAX_GENERATORS];
        size_t r, q;
        o.reanchored = k == 0 || k == REANCHOR_AT;
        if (o.reanchored) {
            memcpy(xi_bar, xi, sizeof xi);
        }
        if (tsr_ancillary(set, u_bar, xi, xi_bar, o.u, NULL, &err) != TSR_OK ||
            tsr_set_step_model(set, xi, o.u, 0.0, next, &err) != TSR_OK) {
            return fail("the ancillary law or f_d", &err);
        }
        for (q = 0; q < m; ++q) {
            c[q] = next_unit(&rng);
        }
        if (k >= GUST_FROM && k < GUST_TO) {
            c[GUST_COEFFICIENT] = GUST;
        }
        for (r = 0; r < 6; ++r) {
            double w = 0.0;
            for (q = 0; q < m; ++q) {
                w += g[r * m + q] * c[q];
            }
            o.xi_next[r] = next[r] + w;
        }
        memcpy(o.xi, xi, sizeof xi);
        memcpy(o.xi_bar, xi_bar, sizeof xi_bar);
        memcpy(o.u_bar, u_bar, sizeof u_bar);
        o.slack = 0.0;
        o.psi_dot_d = 0.0;
        if (tsr_monitor_observe(monitor, &o, &v, &err) != TSR_OK) {
            return fail("tsr_monitor_observe", &err);
        }
        if (!same_status(&v.status, &shown)) {
            shown = v.status;
            print_status((unsigned long long)v.step + 1, &shown);
        }
        /* the nominal moves by f_d, the plant by f_d plus w */
        if (tsr_set_step_model(set, xi_bar, u_bar, 0.0, next, &err) != TSR_OK) {
            return fail("f_d", &err);
        }
        memcpy(xi_bar, next, sizeof next);
        memcpy(xi, o.xi_next, sizeof xi);
    }

    tsr_monitor_stats s;
    if (tsr_monitor_stats_get(monitor, &s, &err) != TSR_OK) {
        return fail("tsr_monitor_stats_get", &err);
    }
    int worst = 0, j, any;
    for (j = 1; j < 6; ++j) {
        if (s.max_gauge[j] > s.max_gauge[worst]) {
            worst = j;
        }
    }
    printf("monitor: %llu steps, %llu guaranteed (%llu in Z), %llu soundness failures, "
           "%llu re-anchorings; largest gauge %.3f in %s; w outside W by state:",
           (unsigned long long)s.steps, (unsigned long long)s.guaranteed_steps,
           (unsigned long long)s.guaranteed_in_z, (unsigned long long)s.soundness_failures,
           (unsigned long long)s.reanchors, s.max_gauge[worst], STATE_NAMES[worst]);
    for (j = 0, any = 0; j < 6; ++j) {
        if (s.w_outside_by_state[j] > 0) {
            printf(" %s %llu", STATE_NAMES[j], (unsigned long long)s.w_outside_by_state[j]);
            any = 1;
        }
    }
    printf("%s; failed conditions:", any ? "" : " none");
    for (j = 0, any = 0; j < TSR_N_VOID_REASONS; ++j) {
        if (s.reason_counts[j] > 0) {
            printf(" %s %llu", tsr_void_reason_name(j), (unsigned long long)s.reason_counts[j]);
            any = 1;
        }
    }
    printf("%s\n", any ? "" : " none");
    tsr_monitor_free(monitor);
    tsr_set_free(set);
    return 0;
}
