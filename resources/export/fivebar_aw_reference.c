/* fivebar_aw_reference.c: the reference implementation of the c export (fivebar export --format
 * c, docs/export.md), the part of fivebar_controller.h that is the same for every parameter set.
 *
 * A fragment, not a translation unit of its own. core/io/export_c.cpp writes the header's comment,
 * its include guard, #include <math.h> and <stddef.h>, `extern "C" {` for C++ and the set's macros
 * and filter arrays, then appends this file from the line after this note, then closes extern "C"
 * and the include guard. The build embeds the file (cmake/EmbedFile.cmake, STRIP_THROUGH the
 * marker at the end of this note), so its text goes into every exported header verbatim: a change
 * here is a change of the export. It expects, defined before it:
 *   <math.h> (fabs, sqrt, ceil, isfinite, INFINITY) and <stddef.h> (NULL);
 *   the option codes FIVEBAR_AW_LINEAR ... FIVEBAR_AW_VECTOR, FIVEBAR_GAMMA_REST_ZERO/_LAST,
 *     FIVEBAR_K_SELECT_OVERLOAD/_DOMINANT, FIVEBAR_DISC_BACKWARD_EULER, FIVEBAR_FILTER_MAX_ORDER;
 *   the set: FIVEBAR_MODE, FIVEBAR_GAMMA_REST, FIVEBAR_K_SELECT, FIVEBAR_GAMMA_MAX, FIVEBAR_V1,
 *     FIVEBAR_T_I, FIVEBAR_TS, FIVEBAR_T_T, FIVEBAR_U_MAX_0/1, FIVEBAR_SATURATION_TORQUE,
 *     FIVEBAR_VELOCITY_FEEDFORWARD, FIVEBAR_ACCELERATION_FEEDFORWARD, FIVEBAR_DISCRETIZATION_CODE;
 *   the governor: the codes FIVEBAR_GOV_ONLINE/_LOOKAHEAD and the set's FIVEBAR_GOV_METHOD,
 *     FIVEBAR_GOV_RESERVE, _SDDOT_MAX, _SDOT_MIN, _GAIN_SAT, _GAIN_ERR, _ERROR_FREE;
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

/* ---- the path-speed governor (beyond the paper; docs/governor.md, core/control/governor.cpp) --
 * A time scaling of the reference's path parameter: the nominal trajectory (the caller's own:
 * x(tau), x'(tau) = dx/dtau, x''(tau) = d2x/dtau2) is evaluated at a governed path time tau
 * instead of the run's time t = n Ts (n = 0, 1, ... the samples since the start):
 *   tau_dot = sdot in [sdot_min, 1],  |sddot| <= sddot_max,  tau(0) = 0,
 *   x_ref = x(tau),  xdot_ref = x'(tau) sdot,  xddot_ref = x''(tau) sdot^2 + x'(tau) sddot.
 * sdot is continuous and piecewise linear in t: the reference is C1 and xddot_ref jumps where
 * sddot does. tau = t - lag, so tau is exactly t while sdot has stayed 1; the governed reference
 * is then the nominal one bit for bit. Two methods (FIVEBAR_GOV_METHOD, governor.method):
 *  online (a), after each sample, from the controller's u (before the saturation), the bound
 *   u_max in use and the position error e = |x_ref - x|:
 *     depth = max_i |u_i| / u_max,i - 1                                  (> 0: saturated)
 *     sdot* = clamp(1 - gain_sat max(0, depth) - gain_err max(0, e - error_free), sdot_min, 1)
 *             (1 until the loop has saturated; then until sdot is back at 1 unsaturated)
 *     sddot = clamp((sdot* - sdot) / Ts, -sddot_max, sddot_max)
 *     sdot' = clamp(sdot + sddot Ts, sdot_min, 1),  lag += Ts (1 - (sdot + sdot') / 2).
 *  lookahead (b, the default): before the run, z = sdot^2 on the grid tau_k = min(k h, D)
 *   (fivebar_gov_grid) from the sampled path: the largest z with
 *     |x''_i(tau_k) z + x'_i(tau_k) sddot| <= (1 - reserve) u_max,i,  |sddot| <= sddot_max,
 *     sdot_min^2 <= z <= 1,  dz/dtau = 2 sddot
 *   by time-optimal path parametrization (fivebar_gov_profile): the velocity limit curve and a
 *   backward pass (z_k + 2h sddot_min(z_k) <= z_k+1), then a forward pass (z_k+1 =
 *   min(z_backward,k+1, z_k + 2h sddot_max(z_k))); only the motions whose nominal reference
 *   leaves the u_max box are constrained (fivebar_gov_mark_overloaded). During the run
 *     sdot = sqrt(z(tau)), z linear in each cell, sddot = (z_k+1 - z_k) / (2h),
 *     lag += Ts - (Ts sdot + Ts^2 sddot / 2).
 * The same operations in the same order as core/control/governor.cpp: fed the same nominal
 * samples, the same governed reference bit for bit (tests/io/export_c_test.cpp; compile without
 * contraction into fused multiply-adds, e.g. -ffp-contract=off where the target has them).
 * Use (the profile and the sampled path in the caller's buffers; nothing allocates):
 *   count = fivebar_gov_grid(D, FIVEBAR_TS, &h);            (lookahead, D: the duration)
 *   for k < count: nominal(fivebar_gov_grid_tau(k, h, D)) -> xd[2k..], xdd[2k..], motion[k]
 *   fivebar_gov_mark_overloaded(count, xdd, motion, u_max_static, mask);
 *   fivebar_gov_profile(NULL, count, h, xd, xdd, mask, u_max_static, z);
 *   fivebar_gov_init(&gov, NULL, z, count, h);               (online: z = NULL, count = 0)
 *   every Ts, while fivebar_gov_tau(&gov) <= D:
 *     nominal(fivebar_gov_tau(&gov)) -> x, xd, xdd;
 *     fivebar_gov_reference(&gov, x, xd, xdd, x_ref, xd_ref, xdd_ref);
 *     k = fivebar_controller_step(&ctl, x_ref, xd_ref, xdd_ref, x_meas, xd_meas, u_max, u, v);
 *     fivebar_gov_update(&gov, u, u_max, fivebar_gov_error(x_ref, x_meas)); */

typedef struct {
  int method;                      /* FIVEBAR_GOV_ONLINE | FIVEBAR_GOV_LOOKAHEAD */
  double Ts;                       /* s: the sample time */
  double reserve;                  /* 1, lookahead: share of u_max kept for the feedback */
  double sddot_max;                /* 1/s: |d sdot / dt| bound */
  double sdot_min;                 /* 1: the slowest path speed */
  double gain_sat;                 /* 1, online: per unit of saturation depth */
  double gain_err;                 /* 1/m, online: per metre of position error ... */
  double error_free;               /* m, ... beyond error_free */
} fivebar_gov_config;

typedef struct {
  fivebar_gov_config cfg;
  const double* z; /* lookahead: the profile z_k = sdot^2 at tau_k = k h (the caller's) */
  long count;      /* its length */
  double h;        /* s: its grid step */
  double sdot, sddot, lag; /* 1, 1/s, s: tau = n Ts - lag */
  long n;                  /* samples since the start */
  int engaged;             /* online: saturated since sdot was last 1 */
} fivebar_gov_state;

/* The exported set's governor (the macros above). */
static inline void fivebar_gov_config_default(fivebar_gov_config* c) {
  c->method = FIVEBAR_GOV_METHOD;
  c->Ts = FIVEBAR_TS;
  c->reserve = FIVEBAR_GOV_RESERVE;
  c->sddot_max = FIVEBAR_GOV_SDDOT_MAX;
  c->sdot_min = FIVEBAR_GOV_SDOT_MIN;
  c->gain_sat = FIVEBAR_GOV_GAIN_SAT;
  c->gain_err = FIVEBAR_GOV_GAIN_ERR;
  c->error_free = FIVEBAR_GOV_ERROR_FREE;
}

/* The lookahead grid of a trajectory of duration D (s): returns the count N + 1 of the points
 * tau_k = min(k h, D), h = max(Ts, D / 2e6) in *h; 0 for a bad D or Ts. */
static inline long fivebar_gov_grid(double D, double Ts, double* h) {
  const double hmin = D / 2e6;
  double n;
  if (!(D >= 0) || !(Ts > 0) || !isfinite(D) || !isfinite(Ts)) return 0;
  *h = Ts < hmin ? hmin : Ts;
  n = ceil(D / *h - 1e-9);
  return (n < 0 ? 0 : (long)n) + 1;
}

static inline double fivebar_gov_grid_tau(long k, double h, double D) {
  const double t = (double)k * h;
  return D < t ? D : t;
}

/* The box of the grid points: constrained[k] = 1 on the motions whose nominal reference leaves
 * the u_max box (max_i |x''_i| / u_max,i > 1 on one of its grid points), 0 elsewhere. motion[k]:
 * an id of the motion (line, arc) that tau_k lies on, equal along the motion, -1 on a rest.
 * (core/control/governor.cpp checks 1001 points per motion instead of the grid's: the two agree
 * unless a motion's peak is within a grid step's variation of the box.) */
static inline void fivebar_gov_mark_overloaded(long count, const double* xdd, const int* motion,
                                               const double u_max[2], unsigned char* constrained) {
  long k = 0, j;
  while (k < count) {
    long end = k + 1;
    double peak = 0.0;
    while (end < count && motion[end] == motion[k]) ++end;
    for (j = k; j < end; ++j) {
      const double p0 = fabs(xdd[2 * j]) / u_max[0], p1 = fabs(xdd[2 * j + 1]) / u_max[1];
      if (peak < p0) peak = p0;
      if (peak < p1) peak = p1;
    }
    for (j = k; j < end; ++j) constrained[j] = (unsigned char)(motion[k] >= 0 && peak > 1);
    k = end;
  }
}

/* The sddot interval [lo, hi] keeping |a_i z + v_i w| <= U_i and |w| <= W at z; 0 when empty. */
static inline int fivebar_gov_sddot_range(const double a[2], const double v[2], const double U[2],
                                          double W, double z, double* lo, double* hi) {
  int i;
  *lo = -W;
  *hi = W;
  for (i = 0; i < 2; ++i) {
    if (v[i] != 0) {
      double l = (-U[i] - a[i] * z) / v[i], r = (U[i] - a[i] * z) / v[i];
      if (l > r) {
        const double s = l;
        l = r;
        r = s;
      }
      if (*lo < l) *lo = l;
      if (r < *hi) *hi = r;
    } else if (fabs(a[i]) * z > U[i]) {
      return 0;
    }
  }
  return *lo <= *hi;
}

/* Whether z is admissible at grid point k in the backward pass: inside the box, and braking
 * as hard as admissible reaches z_next (last: the end point, only the box). */
static inline int fivebar_gov_backward_ok(const double a[2], const double v[2], const double U[2],
                                          double W, double z, int last, double h, double z_next) {
  double lo, hi;
  if (!fivebar_gov_sddot_range(a, v, U, W, z, &lo, &hi)) return 0;
  return last || z + 2 * h * lo <= z_next;
}

/* The feasible profile under an explicit box: z[k] (count doubles, the caller's buffer) from the
 * path's x'(tau_k) = xd[2k], xd[2k + 1] and x''(tau_k) = xdd[2k], xdd[2k + 1]; constrained[k] = 0
 * frees point k from the box U (NULL: all constrained); |sddot| <= W, zmin <= z <= 1. The
 * backward pass writes z, the forward pass overwrites it in place. Returns 0, or -1 for bad
 * arguments. */
static inline int fivebar_gov_profile_box(long count, double h, const double* xd,
                                          const double* xdd, const unsigned char* constrained,
                                          const double U[2], double W, double zmin, double* z) {
  const double inf[2] = {INFINITY, INFINITY};
  double lo, hi;
  long k;
  if (count < 1 || !(h > 0) || !xd || !xdd || !z) return -1;
  /* the velocity limit curve, then the backward pass (bisection: the admissible z are an
   * interval containing 0) */
  for (k = count; k-- > 0;) {
    const double* box = constrained && !constrained[k] ? inf : U;
    const int last = k == count - 1;
    const double next = last ? 0.0 : z[k + 1];
    double zk;
    if (fivebar_gov_backward_ok(xdd + 2 * k, xd + 2 * k, box, W, 1.0, last, h, next)) {
      zk = 1.0;
    } else {
      double a = 0, b = 1.0;
      int it;
      for (it = 0; it < 60; ++it) {
        const double m = 0.5 * (a + b);
        if (fivebar_gov_backward_ok(xdd + 2 * k, xd + 2 * k, box, W, m, last, h, next))
          a = m;
        else
          b = m;
      }
      zk = a;
    }
    z[k] = zk < zmin ? zmin : zk;
  }
  /* the forward pass: the most acceleration admissible at z_k, below the backward curve */
  for (k = 0; k + 1 < count; ++k) {
    const double* box = constrained && !constrained[k] ? inf : U;
    double up = 0, next, m;
    if (fivebar_gov_sddot_range(xdd + 2 * k, xd + 2 * k, box, W, z[k], &lo, &hi)) up = hi;
    next = isfinite(up) ? z[k] + 2 * h * up : z[k + 1];
    m = next < z[k + 1] ? next : z[k + 1];
    z[k + 1] = m < zmin ? zmin : m;
  }
  return 0;
}

/* The governor's profile: U = (1 - reserve) u_max (the static box), W = sddot_max, zmin =
 * sdot_min^2. c == NULL: the exported configuration. */
static inline int fivebar_gov_profile(const fivebar_gov_config* c, long count, double h,
                                      const double* xd, const double* xdd,
                                      const unsigned char* constrained, const double u_max[2],
                                      double* z) {
  fivebar_gov_config d;
  double U[2];
  if (!c) {
    fivebar_gov_config_default(&d);
    c = &d;
  }
  U[0] = (1 - c->reserve) * u_max[0];
  U[1] = (1 - c->reserve) * u_max[1];
  return fivebar_gov_profile_box(count, h, xd, xdd, constrained, U, c->sddot_max,
                                 c->sdot_min * c->sdot_min, z);
}

/* lookahead: sdot and sddot of the profile at path time tau. */
static inline void fivebar_gov_profile_at(fivebar_gov_state* g, double tau) {
  const double top = (double)(g->count - 1), q = tau / g->h;
  const double cell = q < 0.0 ? 0.0 : (top < q ? top : q);
  long k = (long)cell;
  double dz;
  if (k > g->count - 1) k = g->count - 1;
  if (k + 1 >= g->count) {
    g->sdot = sqrt(g->z[g->count - 1]);
    g->sddot = 0;
    return;
  }
  dz = g->z[k + 1] - g->z[k];
  g->sdot = sqrt(g->z[k] + (cell - (double)k) * dz);
  g->sddot = dz / (2 * g->h);
}

/* c == NULL: the exported configuration. lookahead needs the profile (z, count, h: kept by
 * reference, not copied); online ignores it. Returns 0, or -1 without a profile. */
static inline int fivebar_gov_init(fivebar_gov_state* g, const fivebar_gov_config* c,
                                   const double* z, long count, double h) {
  if (c) g->cfg = *c;
  else fivebar_gov_config_default(&g->cfg);
  g->z = z;
  g->count = count;
  g->h = h;
  g->sdot = 1;
  g->sddot = 0;
  g->lag = 0;
  g->n = 0;
  g->engaged = 0;
  if (g->cfg.method == FIVEBAR_GOV_LOOKAHEAD) {
    if (!z || count < 1 || !(h > 0)) return -1;
    fivebar_gov_profile_at(g, 0);
  }
  return 0;
}

/* The governed path time of this sample (s): evaluate the nominal trajectory there. */
static inline double fivebar_gov_tau(const fivebar_gov_state* g) {
  return (double)g->n * g->cfg.Ts - g->lag;
}

/* in: the nominal x(tau) (m), x'(tau) (m/s), x''(tau) (m/s^2) at tau = fivebar_gov_tau(g);
 * out: the governed x_ref, xd_ref, xdd_ref (may be the same arrays as the inputs). */
static inline void fivebar_gov_reference(const fivebar_gov_state* g, const double x[2],
                                         const double xd[2], const double xdd[2],
                                         double x_ref[2], double xd_ref[2], double xdd_ref[2]) {
  const double sdot = g->sdot, sddot = g->sddot;
  int i;
  for (i = 0; i < 2; ++i) {
    const double p = x[i], d = xd[i], a = xdd[i];
    x_ref[i] = p;
    if (sdot == 1 && sddot == 0) { /* the nominal reference, bit for bit */
      xd_ref[i] = d;
      xdd_ref[i] = a;
    } else {
      xd_ref[i] = d * sdot;
      xdd_ref[i] = a * (sdot * sdot) + d * sddot;
    }
  }
}

/* The position error |x_ref - x| (m) that fivebar_gov_update takes. */
static inline double fivebar_gov_error(const double x_ref[2], const double x[2]) {
  const double d0 = x[0] - x_ref[0], d1 = x[1] - x_ref[1];
  return sqrt(d0 * d0 + d1 * d1);
}

/* After the sample: the controller's u and u_max in use (m/s^2), the position error (m);
 * advances sdot and tau to the next sample. */
static inline void fivebar_gov_update(fivebar_gov_state* g, const double u[2],
                                      const double u_max[2], double error) {
  const double Ts = g->cfg.Ts, W = g->cfg.sddot_max, smin = g->cfg.sdot_min;
  const double t = (double)g->n * Ts;
  ++g->n;
  if (g->cfg.method == FIVEBAR_GOV_LOOKAHEAD) {
    /* tau_n+1 = tau_n + Ts sdot + Ts^2 sddot / 2 (exact for the cell's constant sddot) */
    const double step = Ts * g->sdot + 0.5 * Ts * Ts * g->sddot;
    g->lag += Ts - step;
    fivebar_gov_profile_at(g, t + Ts - g->lag);
  } else {
    double depth = -1, target = 1, rate, next;
    int i, saturated;
    for (i = 0; i < 2; ++i) {
      const double d = fabs(u[i]) / u_max[i] - 1;
      if (depth < d) depth = d;
    }
    saturated = depth > 0;
    if (saturated) g->engaged = 1;
    if (g->engaged) {
      const double ds = 0.0 < depth ? depth : 0.0, ee = error - g->cfg.error_free;
      target = 1 - g->cfg.gain_sat * ds - g->cfg.gain_err * (0.0 < ee ? ee : 0.0);
      target = target < smin ? smin : (1.0 < target ? 1.0 : target);
    }
    rate = (target - g->sdot) / Ts;
    rate = rate < -W ? -W : (W < rate ? W : rate);
    next = g->sdot + rate * Ts;
    next = next < smin ? smin : (1.0 < next ? 1.0 : next);
    g->lag += Ts * (1 - 0.5 * (g->sdot + next));
    g->sddot = (next - g->sdot) / Ts;
    g->sdot = next;
    if (g->sdot == 1 && !saturated) {
      g->engaged = 0;
      g->sddot = 0;
    }
  }
}
