/* fivebar_aw_reference.c: the reference implementation of the c export (fivebar export --format
 * c, docs/export.md), the part of fivebar_controller.h that is the same for every parameter set.
 *
 * A fragment, not a translation unit of its own. core/io/export_c.cpp writes the header's comment,
 * its include guard, #include <math.h> and <stddef.h>, `extern "C" {` for C++ and the set's macros
 * and filter arrays, then appends this file from the line after this note, then closes extern "C"
 * and the include guard. The build embeds the file (cmake/EmbedFile.cmake, STRIP_THROUGH the
 * marker at the end of this note), so its text goes into every exported header verbatim: a change
 * here is a change of the export. It expects, defined before it:
 *   <math.h> (fabs, sqrt) and <stddef.h> (NULL);
 *   the option codes FIVEBAR_AW_LINEAR ... FIVEBAR_AW_VECTOR, FIVEBAR_GAMMA_REST_ZERO/_LAST,
 *     FIVEBAR_K_SELECT_OVERLOAD/_DOMINANT, FIVEBAR_DISC_BACKWARD_EULER, FIVEBAR_FILTER_MAX_ORDER;
 *   the set: FIVEBAR_MODE, FIVEBAR_GAMMA_REST, FIVEBAR_K_SELECT, FIVEBAR_GAMMA_MAX, FIVEBAR_V1,
 *     FIVEBAR_T_I, FIVEBAR_TS, FIVEBAR_T_T, FIVEBAR_U_MAX_0/1, FIVEBAR_SATURATION_TORQUE,
 *     FIVEBAR_VELOCITY_FEEDFORWARD, FIVEBAR_ACCELERATION_FEEDFORWARD, FIVEBAR_DISCRETIZATION_CODE;
 *   the discrete filters: FIVEBAR_K_VEL_ORDER, FIVEBAR_K_POS_ORDER, FIVEBAR_K_A_ORDER (n, at most
 *     FIVEBAR_FILTER_MAX_ORDER) and the arrays fivebar_k_vel_b/_a, fivebar_k_pos_b/_a,
 *     fivebar_k_a_b/_a of n + 1 doubles each.
 * tests/io/export_c_test.cpp compiles it that way (#include of this file between the generated
 * head and tail, as strict C99) and checks that the exported header holds it verbatim.
 * ==== end of the note: the export starts on the next line ==== */
/* ==== Reference implementation ===========================================================
 * One controller sample per call, per Cartesian axis i = 0 (x), 1 (y), after exact
 * linearization (eq. 9, 10). Every function is static inline and prefixed fivebar_; nothing
 * allocates, nothing depends on more than <math.h>. The step functions read all their inputs
 * before they write an output.
 */

/* Discrete transfer function in z^-1 (b, a as above) and its direct form II transposed runner,
 * split for the algebraic loop: y[n] = b[0] x[n] + z[0], so the feedthrough b[0] and the
 * pending part z[0] give y before x[n] is known. */
typedef struct {
  int order;
  double b[FIVEBAR_FILTER_MAX_ORDER + 1];
  double a[FIVEBAR_FILTER_MAX_ORDER + 1];
} fivebar_tf;

typedef struct {
  fivebar_tf tf;
  double z[FIVEBAR_FILTER_MAX_ORDER];
} fivebar_filter;

static inline void fivebar_tf_set(fivebar_tf* tf, int order, const double* b, const double* a) {
  int i;
  tf->order = order;
  for (i = 0; i <= FIVEBAR_FILTER_MAX_ORDER; ++i) {
    tf->b[i] = i <= order ? b[i] : 0.0;
    tf->a[i] = i <= order ? a[i] : 0.0;
  }
}

static inline void fivebar_filter_reset(fivebar_filter* f) {
  int i;
  for (i = 0; i < FIVEBAR_FILTER_MAX_ORDER; ++i) f->z[i] = 0.0;
}

static inline void fivebar_filter_init(fivebar_filter* f, const fivebar_tf* tf) {
  f->tf = *tf;
  fivebar_filter_reset(f);
}

static inline double fivebar_filter_feedthrough(const fivebar_filter* f) { return f->tf.b[0]; }

static inline double fivebar_filter_pending(const fivebar_filter* f) {
  return f->tf.order > 0 ? f->z[0] : 0.0;
}

/* Advances one sample with input x[n]; returns y[n]. */
static inline double fivebar_filter_step(fivebar_filter* f, double x) {
  const int n = f->tf.order;
  const double y = f->tf.b[0] * x + fivebar_filter_pending(f);
  int i;
  for (i = 0; i < n; ++i) {
    const double next = (i + 1 < n) ? f->z[i + 1] : 0.0;
    f->z[i] = next + f->tf.b[i + 1] * x - f->tf.a[i + 1] * y;
  }
  return y;
}

/* ---- the anti-windup block (velocity loop) ---- */

typedef struct {
  int mode;            /* FIVEBAR_AW_LINEAR ... FIVEBAR_AW_VECTOR */
  int gamma_rest;      /* FIVEBAR_GAMMA_REST_ZERO | FIVEBAR_GAMMA_REST_LAST (awca) */
  int k_select;        /* FIVEBAR_K_SELECT_OVERLOAD | FIVEBAR_K_SELECT_DOMINANT (awca) */
  double gamma_max;    /* 1, |gamma(i,k)| clip (awca, eq. 18) */
  fivebar_tf k_vel;    /* K_vel at Ts (eq. 11) */
  fivebar_tf k_a;      /* K_A at Ts (eq. 13c, 14) */
  double V1, T_I;      /* 1/s, s: the PI of the textbook modes (clamping, backcalc, vector) */
  double Ts, T_t;      /* s: sample time, back-calculation tracking time */
  int backward_euler;  /* textbook integrator: h = Ts (backward Euler) or Ts/2 (Tustin) */
} fivebar_aw_config;

typedef struct {
  fivebar_aw_config cfg;
  fivebar_filter kv[2], ka[2];
  double dir[2];    /* direction of motion for Gamma (awca, eq. 18) */
  double I[2];      /* integrator of the textbook modes (m/s^2) */
  double gamma[2];  /* awca: gamma(i,k) in use, stored at index i (0 elsewhere) */
  double ki, h;     /* textbook: V1/T_I and the integrator's feedthrough step */
} fivebar_aw_state;

/* The exported set's configuration (the macros above). */
static inline void fivebar_aw_config_default(fivebar_aw_config* c) {
  c->mode = FIVEBAR_MODE;
  c->gamma_rest = FIVEBAR_GAMMA_REST;
  c->k_select = FIVEBAR_K_SELECT;
  c->gamma_max = FIVEBAR_GAMMA_MAX;
  fivebar_tf_set(&c->k_vel, FIVEBAR_K_VEL_ORDER, fivebar_k_vel_b, fivebar_k_vel_a);
  fivebar_tf_set(&c->k_a, FIVEBAR_K_A_ORDER, fivebar_k_a_b, fivebar_k_a_a);
  c->V1 = FIVEBAR_V1;
  c->T_I = FIVEBAR_T_I;
  c->Ts = FIVEBAR_TS;
  c->T_t = FIVEBAR_T_T;
  c->backward_euler = FIVEBAR_DISCRETIZATION_CODE == FIVEBAR_DISC_BACKWARD_EULER;
}

static inline void fivebar_aw_reset(fivebar_aw_state* s) {
  int i;
  for (i = 0; i < 2; ++i) {
    fivebar_filter_reset(&s->kv[i]);
    fivebar_filter_reset(&s->ka[i]);
    s->dir[i] = 0.0;
    s->I[i] = 0.0;
    s->gamma[i] = 0.0;
  }
}

/* c == NULL: the exported configuration. The state starts at rest (all filter states 0). */
static inline void fivebar_aw_init(fivebar_aw_state* s, const fivebar_aw_config* c) {
  int i;
  if (c) s->cfg = *c;
  else fivebar_aw_config_default(&s->cfg);
  for (i = 0; i < 2; ++i) {
    fivebar_filter_init(&s->kv[i], &s->cfg.k_vel);
    fivebar_filter_init(&s->ka[i], &s->cfg.k_a);
  }
  s->ki = s->cfg.V1 / s->cfg.T_I;
  s->h = s->cfg.backward_euler ? s->cfg.Ts : s->cfg.Ts / 2;
  fivebar_aw_reset(s);
}

static inline double fivebar_aw_sat(double u, double umax) {
  return u < -umax ? -umax : (umax < u ? umax : u);
}

/* The scalar algebraic loop u = r + l0 sat(u), 0 <= l0 < 1: its unique solution. */
static inline double fivebar_aw_solve_loop(double r, double l0, double umax) {
  if (r > (1 - l0) * umax) return r + l0 * umax;
  if (r < -(1 - l0) * umax) return r - l0 * umax;
  return r / (1 - l0);
}

/* eq. (18): gamma(i,k) = xdot_i,ref / xdot_k,ref from the direction of motion, clipped to
 * +-gamma_max; 0 where the direction has no component along k. */
static inline double fivebar_aw_gamma(const double dir[2], int i, int k, double gamma_max) {
  double g;
  if (fabs(dir[k]) < 1e-12) return 0.0;
  g = dir[i] / dir[k];
  return g < -gamma_max ? -gamma_max : (gamma_max < g ? gamma_max : g);
}

/* linear, saturated, awcs, awca: the GLAWC family, eq. (13c) with K_D = 0 per axis:
 *   utilde = a_ff + K_vel (e + K_A (v - utilde)),  v = sat(u)
 *   awcs: u = utilde
 *   awca (eq. 19, 25, K_D,k = E_k): u_k = utilde_k,  u_i = utilde_i + gamma(i,k) (v_k - utilde_k)
 * With the filters split into feedthrough and pending state, utilde_i = r_i + l0 v_i,
 * l0 = g/(1 + g), g = b0(K_vel) b0(K_A), and the loop is solved exactly. */
static inline int fivebar_aw_step_glawc(fivebar_aw_state* s, const double e[2],
                                        const double a_ff[2], const double u_max[2],
                                        const double xd_ref[2], double u[2], double v[2]) {
  const int mode = s->cfg.mode;
  const int aw = mode == FIVEBAR_AW_AWCS || mode == FIVEBAR_AW_AWCA;
  double r[2], l0 = 0.0;
  int i, k = -1;
  for (i = 0; i < 2; ++i) {
    const double kv0 = fivebar_filter_feedthrough(&s->kv[i]);
    const double c = a_ff[i] + fivebar_filter_pending(&s->kv[i]) +
                     kv0 * (e[i] + (aw ? fivebar_filter_pending(&s->ka[i]) : 0.0));
    const double g = aw ? kv0 * fivebar_filter_feedthrough(&s->ka[i]) : 0.0;
    r[i] = c / (1 + g);
    l0 = g / (1 + g);
  }
  s->gamma[0] = s->gamma[1] = 0.0;
  if (mode == FIVEBAR_AW_LINEAR) {
    for (i = 0; i < 2; ++i) u[i] = v[i] = r[i];
  } else if (mode == FIVEBAR_AW_SATURATED) {
    for (i = 0; i < 2; ++i) {
      u[i] = r[i];
      v[i] = fivebar_aw_sat(r[i], u_max[i]);
    }
  } else if (mode == FIVEBAR_AW_AWCS) {
    for (i = 0; i < 2; ++i) {
      u[i] = fivebar_aw_solve_loop(r[i], l0, u_max[i]);
      v[i] = fivebar_aw_sat(u[i], u_max[i]);
    }
  } else {
    /* Direction of motion for Gamma (eq. 18): the reference velocity; while it rests, the
     * last direction (GAMMA_REST_LAST) or none (GAMMA_REST_ZERO, the paper's footnote). */
    const double speed = sqrt(xd_ref[0] * xd_ref[0] + xd_ref[1] * xd_ref[1]);
    double u0[2];
    int s0, s1;
    if (speed > 1e-9) {
      s->dir[0] = xd_ref[0] / speed;
      s->dir[1] = xd_ref[1] / speed;
    } else if (s->cfg.gamma_rest == FIVEBAR_GAMMA_REST_ZERO) {
      s->dir[0] = s->dir[1] = 0.0;
    }
    for (i = 0; i < 2; ++i) u0[i] = fivebar_aw_solve_loop(r[i], l0, u_max[i]);
    s0 = fabs(u0[0]) > u_max[0];
    s1 = fabs(u0[1]) > u_max[1];
    if (!s0 && !s1) { /* nothing saturates: transparent, u = utilde */
      for (i = 0; i < 2; ++i) u[i] = v[i] = u0[i];
    } else {
      double gamma, rho;
      if (s0 && s1) { /* both saturate: which axis is k */
        if (s->cfg.k_select == FIVEBAR_K_SELECT_DOMINANT)
          k = fabs(xd_ref[0]) >= fabs(xd_ref[1]) ? 0 : 1;
        else
          k = fabs(u0[0]) / u_max[0] >= fabs(u0[1]) / u_max[1] ? 0 : 1;
      } else {
        k = s0 ? 0 : 1;
      }
      i = 1 - k;
      gamma = fivebar_aw_gamma(s->dir, i, k, s->cfg.gamma_max);
      /* Row k of E_k is zero: u_k = utilde_k alone. Row i (eq. 19, 25):
       *   u_i = r_i - gamma r_k + l0 v_i + gamma (1 - l0) v_k */
      u[k] = u0[k];
      v[k] = fivebar_aw_sat(u[k], u_max[k]);
      rho = r[i] - gamma * r[k] + gamma * (1 - l0) * v[k];
      u[i] = fivebar_aw_solve_loop(rho, l0, u_max[i]);
      v[i] = fivebar_aw_sat(u[i], u_max[i]);
      s->gamma[i] = gamma;
    }
  }
  for (i = 0; i < 2; ++i) {
    const double ut = r[i] + l0 * v[i]; /* utilde (= r = u for linear and saturated) */
    const double ka = aw ? fivebar_filter_step(&s->ka[i], v[i] - ut) : 0.0;
    fivebar_filter_step(&s->kv[i], e[i] + ka);
  }
  return k;
}

/* clamping, backcalc, vector: the textbook PI with an explicit integrator I,
 *   u = a_ff + V1 e + I + h w,  then I <- I + Ts w,  w = (V1/T_I) e (+ (v - u)/T_t). */
static inline int fivebar_aw_step_textbook(fivebar_aw_state* s, const double e[2],
                                           const double a_ff[2], const double u_max[2], double u[2],
                                           double v[2]) {
  const double h = s->h, ki = s->ki, Ts = s->cfg.Ts, Tt = s->cfg.T_t;
  double c[2], beta, l0;
  int i;
  s->gamma[0] = s->gamma[1] = 0.0;
  for (i = 0; i < 2; ++i) c[i] = a_ff[i] + s->cfg.V1 * e[i] + s->I[i] + h * ki * e[i];
  if (s->cfg.mode == FIVEBAR_AW_CLAMPING) {
    for (i = 0; i < 2; ++i) {
      int clamp;
      u[i] = c[i];
      v[i] = fivebar_aw_sat(c[i], u_max[i]);
      /* integrate unless saturated with the error pushing further into saturation */
      clamp = u[i] != v[i] && e[i] * u[i] > 0;
      if (!clamp) s->I[i] += Ts * ki * e[i];
    }
    return -1;
  }
  /* back-calculation: u = c + beta (v - u), beta = h/T_t  =>  u = r + l0 v */
  beta = h / Tt;
  l0 = beta / (1 + beta);
  if (s->cfg.mode == FIVEBAR_AW_BACKCALC) {
    for (i = 0; i < 2; ++i) {
      u[i] = fivebar_aw_solve_loop(c[i] / (1 + beta), l0, u_max[i]);
      v[i] = fivebar_aw_sat(u[i], u_max[i]);
    }
  } else { /* vector: v = sigma c, the point of the bound box along c */
    double sigma = 1;
    for (i = 0; i < 2; ++i)
      if (fabs(c[i]) > u_max[i]) {
        const double q = u_max[i] / fabs(c[i]);
        if (q < sigma) sigma = q;
      }
    if (sigma >= 1) {
      for (i = 0; i < 2; ++i) u[i] = v[i] = c[i];
    } else {
      for (i = 0; i < 2; ++i) {
        v[i] = sigma * c[i];
        u[i] = c[i] / (1 + beta) + l0 * v[i];
      }
    }
  }
  for (i = 0; i < 2; ++i) {
    const double w = ki * e[i] + (v[i] - u[i]) / Tt;
    s->I[i] += Ts * w;
  }
  return -1;
}

/* One sample of the anti-windup block.
 *   in:  e[2]      velocity-loop error xdot_cmd - xdot (m/s)
 *        a_ff[2]   acceleration feed-forward xddot_ref (m/s^2), or 0
 *        u_max[2]  saturation bounds (m/s^2), > 0
 *        xd_ref[2] reference velocity (m/s), for Gamma (eq. 18)
 *   out: u[2]      actuating variable into the saturation (m/s^2)
 *        v[2]      out of the saturation: what the linearization (eq. 9) applies (m/s^2)
 *   returns k:     awca: the axis the schedule uses (eq. 19, 25), -1 when none saturates
 *                  (and in every other mode). s->gamma holds gamma(i,k) at index i. */
static inline int fivebar_aw_step(fivebar_aw_state* s, const double e[2], const double a_ff[2],
                                  const double u_max[2], const double xd_ref[2], double u[2],
                                  double v[2]) {
  const int mode = s->cfg.mode;
  double uu[2], vv[2];
  int k;
  if (mode == FIVEBAR_AW_CLAMPING || mode == FIVEBAR_AW_BACKCALC || mode == FIVEBAR_AW_VECTOR)
    k = fivebar_aw_step_textbook(s, e, a_ff, u_max, uu, vv);
  else
    k = fivebar_aw_step_glawc(s, e, a_ff, u_max, xd_ref, uu, vv);
  u[0] = uu[0];
  u[1] = uu[1];
  v[0] = vv[0];
  v[1] = vv[1];
  return k;
}

/* ---- the position loop (eq. 11): xdot_cmd = xdot_ref + K_pos (x_ref - x) ---- */

typedef struct {
  fivebar_filter kpos[2];
  int velocity_feedforward; /* xdot_ref into the velocity loop */
} fivebar_pos_state;

static inline void fivebar_pos_reset(fivebar_pos_state* s) {
  fivebar_filter_reset(&s->kpos[0]);
  fivebar_filter_reset(&s->kpos[1]);
}

static inline void fivebar_pos_init(fivebar_pos_state* s) {
  fivebar_tf tf;
  fivebar_tf_set(&tf, FIVEBAR_K_POS_ORDER, fivebar_k_pos_b, fivebar_k_pos_a);
  fivebar_filter_init(&s->kpos[0], &tf);
  fivebar_filter_init(&s->kpos[1], &tf);
  s->velocity_feedforward = FIVEBAR_VELOCITY_FEEDFORWARD;
}

/* in: x_ref[2], x[2] (m), xd_ref[2] (m/s); out: xd_cmd[2] (m/s). */
static inline void fivebar_pos_step(fivebar_pos_state* s, const double x_ref[2], const double x[2],
                                    const double xd_ref[2], double xd_cmd[2]) {
  int i;
  for (i = 0; i < 2; ++i)
    xd_cmd[i] = (s->velocity_feedforward ? xd_ref[i] : 0.0) +
                fivebar_filter_step(&s->kpos[i], x_ref[i] - x[i]);
}

/* ---- one sample of the whole cascade (Fig. 3, 7): position loop, velocity loop, anti-windup */

typedef struct {
  fivebar_pos_state pos;
  fivebar_aw_state aw;
  int acceleration_feedforward; /* xddot_ref into u */
} fivebar_controller;

/* aw == NULL: the exported anti-windup configuration. */
static inline void fivebar_controller_init(fivebar_controller* c, const fivebar_aw_config* aw) {
  fivebar_pos_init(&c->pos);
  fivebar_aw_init(&c->aw, aw);
  c->acceleration_feedforward = FIVEBAR_ACCELERATION_FEEDFORWARD;
}

static inline void fivebar_controller_reset(fivebar_controller* c) {
  fivebar_pos_reset(&c->pos);
  fivebar_aw_reset(&c->aw);
}

/* in:  reference x_ref (m), xd_ref (m/s), xdd_ref (m/s^2); measured x (m), xd (m/s);
 *      u_max (m/s^2): FIVEBAR_U_MAX_0/1, or eq. (24)'s bound when FIVEBAR_SATURATION_TORQUE
 * out: u, v (m/s^2); then apply eq. (9) with v: tau = M_q J^-1 (v - Jdot qd) + C_q qd + eta_q.
 * returns k as fivebar_aw_step. */
static inline int fivebar_controller_step(fivebar_controller* c, const double x_ref[2],
                                          const double xd_ref[2], const double xdd_ref[2],
                                          const double x[2], const double xd[2],
                                          const double u_max[2], double u[2], double v[2]) {
  double xd_cmd[2], e[2], a_ff[2];
  int i;
  fivebar_pos_step(&c->pos, x_ref, x, xd_ref, xd_cmd);
  for (i = 0; i < 2; ++i) {
    e[i] = xd_cmd[i] - xd[i];
    a_ff[i] = c->acceleration_feedforward ? xdd_ref[i] : 0.0;
  }
  return fivebar_aw_step(&c->aw, e, a_ff, u_max, xd_ref, u, v);
}

/* The static saturation bounds of the set (m/s^2). */
static inline void fivebar_u_max_static(double u_max[2]) {
  u_max[0] = FIVEBAR_U_MAX_0;
  u_max[1] = FIVEBAR_U_MAX_1;
}
