/*
 * tubesynth_runtime.h: the C ABI of tubesynth-runtime (crate runtime-c).
 *
 * Load a tube set file through the runtime's full check (schema, records, the Rakovic
 * certificate, the tightened sets), read its data, apply the ancillary law, step the
 * prediction model f_d, run the tube MPC, and watch the tube's guarantee at run time (the
 * monitor). Link with libtubesynth_runtime_c.a (plus -lpthread -ldl -lm on Linux) or
 * libtubesynth_runtime_c.so.
 *
 * Conventions (docs/export.md has the whole story):
 *  - Every function returns a tsr_status (TSR_OK = 0) or, for a constructor, a handle that is
 *    NULL on failure. A non-NULL tsr_error receives the code and a one-line UTF-8 message;
 *    err may be NULL.
 *  - Fixed-size arrays (xi[6], u[3], ...) must have that many elements; buffers with a length
 *    argument are checked, and a short one is refused with TSR_ERR_SIZE before anything is
 *    written. Matrices are row-major.
 *  - NaN or infinity in any input is refused with TSR_ERR_NOT_FINITE; a NULL required pointer
 *    with TSR_ERR_NULL. No Rust panic crosses this boundary (TSR_ERR_INTERNAL).
 *  - Handles are owned by the caller and freed with their tsr_*_free; freeing NULL is a no-op.
 *    A tsr_mpc keeps its own copy of the set, so the tsr_set may be freed after tsr_mpc_new;
 *    so does a tsr_monitor after tsr_monitor_new.
 *  - Threads: a tsr_set is immutable and may be read from several threads at once. A tsr_mpc
 *    or a tsr_monitor may move between threads but must not be used by two at the same time.
 *
 * Written by hand; runtime-c/tests/layout.rs checks every struct's size and offsets and every
 * constant against the Rust definitions, and runtime-c/tests/c_programs.rs compiles this header
 * as C99 and C++17 with -Werror.
 */
#ifndef TUBESYNTH_RUNTIME_H
#define TUBESYNTH_RUNTIME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TSR_ABI_VERSION 1
#define TSR_N_STATES 6
#define TSR_N_INPUTS 3
#define TSR_ERROR_MESSAGE_LEN 512
#define TSR_REASON_LEN 160

/* Status codes. */
#define TSR_OK 0
#define TSR_ERR_NULL 1         /* a required pointer is NULL */
#define TSR_ERR_NOT_FINITE 2   /* NaN or infinity in an input */
#define TSR_ERR_SIZE 3         /* a buffer is shorter than needed, or a count is too large */
#define TSR_ERR_IO 4           /* the file cannot be read (missing, permissions) */
#define TSR_ERR_SET 5          /* the set file is refused: malformed, or its check failed */
#define TSR_ERR_SETTINGS 6     /* invalid MPC settings (horizons, weights, enum values) */
#define TSR_ERR_INPUT 7        /* an invalid argument (a bad obstacle, a non-UTF-8 path, ...) */
#define TSR_ERR_INTERNAL 8     /* a defect inside the runtime, caught at the boundary */

/* Settings presets (tsr_mpc_settings_preset). */
#define TSR_PRESET_TABLE1 0    /* the paper's simulation: Hp = Hc = 16, Hi = 2 */
#define TSR_PRESET_TABLE2 1    /* the paper's experiment: Hp = 12, Hc = 8, Hi = 2 */

/* tsr_mpc_settings.mode */
#define TSR_MODE_RTI 0         /* one QP per step (real-time iteration) */
#define TSR_MODE_CONVERGED 1   /* SQP until the input step is below sqp_tol */

/* tsr_mpc_settings.qp_solver */
#define TSR_QP_DUAL_ACTIVE_SET 0 /* the default, Clarabel re-solves what it does not certify */
#define TSR_QP_CLARABEL 1

/* tsr_mpc_settings.warm_start */
#define TSR_WARM_SHIFTED 0     /* the default */
#define TSR_WARM_PREVIOUS 1
#define TSR_WARM_COLD 2

/* tsr_plan.status */
#define TSR_PLAN_RTI 0           /* one real-time iteration solved */
#define TSR_PLAN_CONVERGED 1     /* SQP converged */
#define TSR_PLAN_NOT_CONVERGED 2 /* SQP hit its iteration limit; the last iterate */
#define TSR_PLAN_FALLBACK 3      /* the QP failed: the shifted previous plan; see reason */

/* tsr_monitor_status.reason: why the guarantee does not cover the coming steps. The
 * reasons are numbered as the runtime lists them (tubesynth_runtime::monitor::REASONS), so
 * tsr_monitor_stats.reason_counts[TSR_VOID_SLACK] counts the steps that used slack. */
#define TSR_VOID_NONE (-1)                    /* guaranteed */
#define TSR_VOID_NOT_ANCHORED 0               /* no re-anchoring (xi_bar := xi) yet */
#define TSR_VOID_SLACK 1                      /* the plan used its slack */
#define TSR_VOID_NOMINAL_OUTSIDE_TIGHTENED 2  /* xi_bar not in the tightened set, or u_bar
                                                 not in U_bar, without slack (row) */
#define TSR_VOID_OUTSIDE_ENVELOPE 3           /* the measured xi left the envelope (row) */
#define TSR_VOID_INPUT_CLIPPED 4              /* the applied u is not u_bar + K e (input) */
#define TSR_VOID_DISTURBANCE_OUTSIDE 5        /* w = xi_next - f_d(xi, u) left W_d (state,
                                                 gauge) */
#define TSR_VOID_NOMINAL_OFF_MODEL 6          /* xi_bar did not move by f_d */
#define TSR_VOID_NO_MEMBER 7                  /* no family member applies */
#define TSR_VOID_ERROR_OUTSIDE_Z 8            /* e left Z while every condition held: a
                                                 soundness failure of the tool */
#define TSR_N_VOID_REASONS 9

/* tsr_verdict.failed: one bit per condition of the step that failed (all, not only the first). */
#define TSR_FAILED_SLACK 0x01u                /* the plan used slack */
#define TSR_FAILED_NOMINAL_OUTSIDE 0x02u      /* xi_bar not in the tightened set, or u_bar
                                                 not in U_bar */
#define TSR_FAILED_OUTSIDE_ENVELOPE 0x04u     /* xi not in the envelope */
#define TSR_FAILED_CLIPPED 0x08u              /* u is not u_bar + K e */
#define TSR_FAILED_DISTURBANCE 0x10u          /* w not in W_d */
#define TSR_FAILED_OFF_MODEL 0x20u            /* xi_bar did not move by f_d */

typedef struct tsr_error {
    int32_t code;                          /* a TSR_* status */
    char message[TSR_ERROR_MESSAGE_LEN];   /* NUL-terminated UTF-8, "" when code is TSR_OK */
} tsr_error;

/* A checked tube set (opaque). */
typedef struct tsr_set tsr_set;
/* A tube MPC on a set (opaque). */
typedef struct tsr_mpc tsr_mpc;
/* The run-time monitor of a set's guarantee (opaque). */
typedef struct tsr_monitor tsr_monitor;

/* Sizes and scalars of a set. */
typedef struct tsr_set_info {
    double ts;                 /* sample time, s */
    double v_nominal;          /* nominal speed v_bar, m/s */
    double mu;                 /* road friction the set was made for */
    double s_z;                /* half-width of Z on s, m (obstacle margin (33)) */
    double y_z;                /* half-width of Z on e_y, m (obstacle margin (33)) */
    size_t n_state_rows;       /* rows of the tightened state set STATE_A xi <= STATE_B */
    size_t n_z_rows;           /* rows of Z's H outer bound Z_A e <= Z_B */
    size_t n_w_generators;     /* columns of W_d's generator matrix G (W_d = G [-1, 1]^m) */
} tsr_set_info;

/* An obstacle ellipse (s - s_o)^2 / a_o^2 + (e_y - y_o)^2 / b_o^2 >= 1 (a_o, b_o > 0). */
typedef struct tsr_obstacle {
    double s_o;
    double y_o;
    double a_o;
    double b_o;
} tsr_obstacle;

/* MPC settings: fill with tsr_mpc_settings_preset, then change fields. */
typedef struct tsr_mpc_settings {
    size_t hp;                 /* prediction horizon Hp (steps of ts) */
    size_t hc;                 /* control horizon Hc <= Hp */
    size_t hi;                 /* blocking: the increment is held over Hi steps */
    double q[6];               /* state weight diag(Q) */
    double r[3];               /* input weight diag(R), > 0 */
    double s[3];               /* rate weight diag(S), > 0 */
    double lambda;             /* exact-penalty weight of the slack, > 0 */
    int32_t has_reference;     /* 0: track (0, v_bar, 0, 0, 0, 0); 1: track reference */
    double reference[6];
    size_t max_obstacles;      /* obstacle slots in the QP (the nearest ahead are used) */
    int32_t mode;              /* TSR_MODE_* */
    size_t max_sqp_iterations; /* converged mode's iteration limit */
    double sqp_tol;            /* converged mode: max |input step| */
    uint32_t qp_max_iter;      /* Clarabel's iteration limit per QP */
    int32_t qp_solver;         /* TSR_QP_* */
    int32_t warm_start;        /* TSR_WARM_* */
} tsr_mpc_settings;

/*
 * A plan. The caller provides the buffers: inputs with room for 3 * Hp doubles (u_bar_0 ...
 * u_bar_{Hp-1}) and states with room for 6 * (Hp + 1) (xi_bar_0 ... xi_bar_Hp); states may be
 * NULL with states_len 0 when not wanted. tsr_mpc_horizon gives Hp.
 */
typedef struct tsr_plan {
    double *inputs;
    size_t inputs_len;
    double *states;
    size_t states_len;
    size_t hp;                     /* out: Hp */
    double slack;                  /* out: the slack eps >= 0 (0: every soft constraint holds) */
    double cost;                   /* out: the cost of (37) on the nonlinear prediction */
    double solve_time_s;           /* out: wall-clock time of the step */
    int32_t status;                /* out: TSR_PLAN_* */
    uint32_t qp_iterations;        /* out */
    uint32_t sqp_iterations;       /* out: QPs solved */
    uint32_t qp_resolves;          /* out: QPs the active-set solver handed to Clarabel */
    char reason[TSR_REASON_LEN];   /* out: why, for TSR_PLAN_FALLBACK; "" otherwise */
} tsr_plan;

/* Monitor settings: fill with tsr_monitor_settings_default, then change fields. */
typedef struct tsr_monitor_settings {
    size_t window;                 /* steps of the windowed largest gauge, 1 ... 1000000 */
    double slack_tol;              /* a slack at or below this is none (>= 0) */
    double nominal_tol;            /* relative tolerance of xi_bar in the tightened set and
                                      u_bar in U_bar (>= 0) */
    double model_tol;              /* relative tolerance of xi_bar_{k+1} = f_d(xi_bar_k,
                                      u_bar_k) (>= 0) */
    double input_tol;              /* absolute tolerance of u = u_bar + K e (>= 0) */
    int32_t restart_on_containment; /* 1: the guarantee restarts at any step whose e in Z is
                                       confirmed; 0 (the default): only at a re-anchoring */
} tsr_monitor_settings;

/* What the controller did at step k and what was measured after it. */
typedef struct tsr_observation {
    double xi[6];                  /* the measured xi_k */
    double u[3];                   /* the input applied over the step */
    double xi_next[6];             /* the measured xi_{k+1} */
    double xi_bar[6];              /* the plan's nominal xi_bar_k */
    double u_bar[3];               /* the plan's nominal u_bar_k */
    double slack;                  /* the plan's slack (0 when every soft constraint held) */
    double psi_dot_d;              /* the road heading rate the nominal's f_d used */
    int32_t reanchored;            /* 1: xi_bar_k was set to xi_k at this step; 0: not */
} tsr_observation;

/*
 * The status for the coming steps. Guaranteed: every condition of the guarantee held since
 * the last re-anchoring, so e = xi - xi_bar stays in Z; void: one failed at step since, and
 * no later step is covered until the next re-anchoring. The guarantee is about the model
 * plus W_d and the measured state: it says nothing about a sensor it is not given.
 * Fields that do not apply to the reason are -1 (state, row, input) and 0.0 (gauge).
 */
typedef struct tsr_monitor_status {
    int32_t guaranteed;            /* 1: guaranteed; 0: void */
    uint64_t since;                /* the step whose condition failed; 0 when guaranteed */
    int32_t reason;                /* TSR_VOID_* (TSR_VOID_NONE when guaranteed) */
    int32_t state;                 /* DISTURBANCE_OUTSIDE: the state driving the gauge */
    int32_t row;                   /* NOMINAL_OUTSIDE_TIGHTENED: the row of the tightened
                                      state set, then U_bar's (upper, lower per input);
                                      OUTSIDE_ENVELOPE: the envelope's row */
    int32_t input;                 /* INPUT_CLIPPED: the input */
    double gauge;                  /* DISTURBANCE_OUTSIDE: the gauge of w in W_d (> 1) */
    char reason_text[TSR_REASON_LEN]; /* one line, NUL-terminated UTF-8, e.g. "w left W in
                                         yaw_rate by 30 % (gauge 1.300)"; "" when
                                         guaranteed */
} tsr_monitor_status;

/* One step's verdict. */
typedef struct tsr_verdict {
    uint64_t step;                 /* k (0 for the first observation) */
    int32_t guaranteed;            /* 1: e_k was covered by the guarantee */
    int32_t in_z;                  /* 1: e_k = xi_k - xi_bar_k is in Z (exact test) */
    int32_t soundness_failure;     /* 1: covered, yet outside Z (a defect of the tool) */
    double w[6];                   /* w_k = xi_{k+1} - f_d(xi_k, u_k) */
    double gauge;                  /* the smallest lambda with w_k in lambda W_d (in: <= 1) */
    int32_t gauge_state;           /* the state driving it */
    double gauge_by_state[6];      /* the gauge per state */
    uint32_t failed;               /* TSR_FAILED_* bits: the conditions of step k that
                                      failed */
    tsr_monitor_status status;     /* the status for e_{k+1} onwards */
} tsr_verdict;

/* Counts since tsr_monitor_new or tsr_monitor_reset. */
typedef struct tsr_monitor_stats {
    uint64_t steps;                /* steps observed */
    uint64_t guaranteed_steps;     /* steps whose e was covered by the guarantee */
    uint64_t guaranteed_in_z;      /* of them, with e in Z (equals guaranteed_steps) */
    uint64_t soundness_failures;   /* covered steps with e not in Z (must be 0) */
    uint64_t in_z;                 /* steps with e in Z, covered or not */
    uint64_t reanchors;            /* re-anchorings observed */
    uint64_t reason_counts[TSR_N_VOID_REASONS]; /* per TSR_VOID_*, the steps at which that
                                                   condition failed */
    uint64_t w_outside_by_state[6]; /* steps with w not in W_d, by the state driving it */
    double max_gauge[6];           /* the largest gauge per state */
    double window_max_gauge[6];    /* the largest gauge per state over the last window
                                      steps */
} tsr_monitor_stats;

/* The runtime's version, e.g. "0.1.0" (static storage). */
const char *tsr_version(void);
/* A short name of a status code, e.g. "TSR_ERR_SET" (static storage). */
const char *tsr_status_name(int32_t code);

/* ---- sets ---- */

/* Load a .tube.ron or .tube.json file and run the whole check; NULL when refused. */
tsr_set *tsr_set_load(const char *path, tsr_error *err);
void tsr_set_free(tsr_set *set);

int32_t tsr_set_info_get(const tsr_set *set, tsr_set_info *out, tsr_error *err);
/* The vehicle name, NUL-terminated; needs len > strlen(name). */
int32_t tsr_set_vehicle_name(const tsr_set *set, char *buf, size_t len, tsr_error *err);
/* K (3 x 6), Ad (6 x 6), Bd (6 x 3), Gamma (6 x 6), row-major. */
int32_t tsr_set_k(const tsr_set *set, double *out, size_t len, tsr_error *err);
int32_t tsr_set_ad(const tsr_set *set, double *out, size_t len, tsr_error *err);
int32_t tsr_set_bd(const tsr_set *set, double *out, size_t len, tsr_error *err);
int32_t tsr_set_gamma(const tsr_set *set, double *out, size_t len, tsr_error *err);
/* The tightened state set: a (n_state_rows x 6) and b (n_state_rows). */
int32_t tsr_set_state_rows(const tsr_set *set, double *a, size_t a_len, double *b, size_t b_len,
                           tsr_error *err);
/* Z's H outer bound: a (n_z_rows x 6) and b (n_z_rows). */
int32_t tsr_set_z_rows(const tsr_set *set, double *a, size_t a_len, double *b, size_t b_len,
                       tsr_error *err);
/* The tightened input box U_bar and the actuator box U, 3 each. */
int32_t tsr_set_input_box(const tsr_set *set, double lo[3], double hi[3], tsr_error *err);
int32_t tsr_set_actuator_box(const tsr_set *set, double lo[3], double hi[3], tsr_error *err);
/* The input rate bound per step, 3. */
int32_t tsr_set_rate(const tsr_set *set, double rate[3], tsr_error *err);
/* W_d's generators G (6 x n_w_generators), row-major. */
int32_t tsr_set_w_generators(const tsr_set *set, double *out, size_t len, tsr_error *err);

/* u = u_bar + K (xi - xi_bar), clipped to U; *clipped_mask (may be NULL): bit j set when
 * input j was clipped. */
int32_t tsr_ancillary(const tsr_set *set, const double u_bar[3], const double xi[6],
                      const double xi_bar[6], double u[3], int32_t *clipped_mask,
                      tsr_error *err);
/* *inside = 1 when STATE_A xi <= STATE_B + tol in every row, else 0 (tol >= 0). */
int32_t tsr_set_in_tightened_state(const tsr_set *set, const double xi[6], double tol,
                                   int32_t *inside, tsr_error *err);
/* xi_next = f_d(xi, u) with road heading rate psi_dot_d: the set's prediction model. */
int32_t tsr_set_step_model(const tsr_set *set, const double xi[6], const double u[3],
                           double psi_dot_d, double xi_next[6], tsr_error *err);

/* ---- the MPC ---- */

int32_t tsr_mpc_settings_preset(int32_t preset, tsr_mpc_settings *out, tsr_error *err);
/* A controller on a copy of set; settings NULL means TSR_PRESET_TABLE1. NULL when refused. */
tsr_mpc *tsr_mpc_new(const tsr_set *set, const tsr_mpc_settings *settings, tsr_error *err);
void tsr_mpc_free(tsr_mpc *mpc);
/* Hp of the controller (sizes the plan's buffers). */
int32_t tsr_mpc_horizon(const tsr_mpc *mpc, size_t *hp, tsr_error *err);
/* Plan from xi0 with the previously applied input u_prev, n_obs obstacles (obs may be NULL
 * when n_obs is 0) and the road heading-rate preview over the horizon (n_preview entries;
 * missing ones are 0; preview may be NULL when n_preview is 0). A failed QP is not an error:
 * the plan is the shifted previous one with status TSR_PLAN_FALLBACK. */
int32_t tsr_mpc_step(tsr_mpc *mpc, const double xi0[6], const double u_prev[3],
                     const tsr_obstacle *obs, size_t n_obs, const double *preview,
                     size_t n_preview, tsr_plan *out, tsr_error *err);
/* Forget the previous plan (the next step starts cold). */
int32_t tsr_mpc_reset(tsr_mpc *mpc, tsr_error *err);
/* Track reference[6] from the next step on; NULL: (0, v_bar, 0, 0, 0, 0). */
int32_t tsr_mpc_set_reference(tsr_mpc *mpc, const double *reference, tsr_error *err);

/* ---- the run-time monitor ---- */

int32_t tsr_monitor_settings_default(tsr_monitor_settings *out, tsr_error *err);
/* A monitor of set's guarantee; settings NULL means the defaults. It keeps what it needs
 * (the row names of its reasons included), so set may be freed afterwards. NULL when
 * refused. The status starts void (TSR_VOID_NOT_ANCHORED) until a re-anchoring. */
tsr_monitor *tsr_monitor_new(const tsr_set *set, const tsr_monitor_settings *settings,
                             tsr_error *err);
void tsr_monitor_free(tsr_monitor *monitor);
/* Observe step k (one call per step, in order); the verdict into *out when out is not
 * NULL. A void guarantee is not an error: it is the verdict's status. */
int32_t tsr_monitor_observe(tsr_monitor *monitor, const tsr_observation *observation,
                            tsr_verdict *out, tsr_error *err);
/* The status for the coming steps. */
int32_t tsr_monitor_status_get(const tsr_monitor *monitor, tsr_monitor_status *out,
                               tsr_error *err);
/* The counts so far (the windowed maxima computed now). */
int32_t tsr_monitor_stats_get(const tsr_monitor *monitor, tsr_monitor_stats *out,
                              tsr_error *err);
/* Forget every step and count: the next observation must be a re-anchoring to be covered. */
int32_t tsr_monitor_reset(tsr_monitor *monitor, tsr_error *err);
/* The short name of a TSR_VOID_* reason, e.g. "disturbance_outside"; "guaranteed" for
 * TSR_VOID_NONE (static storage). */
const char *tsr_void_reason_name(int32_t reason);

#ifdef __cplusplus
}
#endif

#endif /* TUBESYNTH_RUNTIME_H */
