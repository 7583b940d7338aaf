/*
 * Upright controller kernel.
 *
 * Everything transcendental on the simulation path (tanh, exp, sin, cos,
 * atan2) runs here, compiled once to WebAssembly, so that Node and every
 * browser compute the same bits. Per physics step TypeScript copies the
 * bodies' poses and velocities into `in`, calls k_step, and reads motor
 * target velocities (and joint angles) from `out`.
 *
 * No libc allocation: contexts live in a static pool, so the module has no
 * imports and its memory layout is fixed.
 */
#include <math.h>
#include <stdint.h>

#define MAX_LIMBS 32
#define SENSORS_PER_LIMB 7 /* lin acc xyz, ang acc xyz, joint angle */
#define MAX_NEURONS (MAX_LIMBS * 12)
#define MAX_CONNS (MAX_NEURONS * 10)
#define MAX_SIGNALS (MAX_LIMBS * SENSORS_PER_LIMB + MAX_NEURONS)
#define STATE_STRIDE 13 /* p xyz, q xyzw, v xyz, w xyz */
#define MAX_CTX 64 /* creatures at once per kernel instance: a batched world holds up to 15 */

#define EXPORT __attribute__((used, visibility("default")))

typedef struct {
  int32_t used;
  int32_t n_limbs, n_neurons, n_conns, proprioception, updates_per_step;
  double dt, accel_scale;
  /* morphology */
  int32_t parent[MAX_LIMBS];
  double axis[MAX_LIMBS * 3];   /* hinge axis in the child's frame */
  double q0rel[MAX_LIMBS * 4];  /* initial conj(q_parent) * q_child */
  /* network */
  int32_t fn[MAX_NEURONS];      /* 0 sigmoid, 1 tanh, 2 actuator (tanh, no threshold) */
  double thr[MAX_NEURONS];
  int32_t conn_start[MAX_NEURONS], conn_count[MAX_NEURONS];
  int32_t conn_src[MAX_CONNS];
  double conn_w[MAX_CONNS];
  int32_t joint_neuron[MAX_LIMBS]; /* actuator neuron per limb, -1 for the root */
  /* state */
  double prev_v[MAX_LIMBS * 3], prev_w[MAX_LIMBS * 3];
  double signals[MAX_SIGNALS], next[MAX_NEURONS];
  double motor_v[MAX_LIMBS];
  /* I/O */
  double in[MAX_LIMBS * STATE_STRIDE];
  double out[MAX_LIMBS * 2]; /* motor target velocity, joint angle */
} Ctx;

static Ctx pool[MAX_CTX];

/* ---- math exported for development code (attachment directions etc.) ---- */
EXPORT double k_sin(double x) { return sin(x); }
EXPORT double k_cos(double x) { return cos(x); }
EXPORT double k_tanh(double x) { return tanh(x); }
EXPORT double k_exp(double x) { return exp(x); }
EXPORT double k_atan2(double y, double x) { return atan2(y, x); }

/* ---- context lifetime ---- */
EXPORT int32_t k_create(void) {
  for (int i = 0; i < MAX_CTX; i++) {
    if (!pool[i].used) {
      Ctx *c = &pool[i];
      unsigned char *b = (unsigned char *)c;
      for (unsigned long k = 0; k < sizeof(Ctx); k++) b[k] = 0;
      c->used = 1;
      c->updates_per_step = 6;
      c->accel_scale = 5.0;
      return i;
    }
  }
  return -1;
}
EXPORT void k_destroy(int32_t id) {
  if (id >= 0 && id < MAX_CTX) pool[id].used = 0;
}

EXPORT int32_t k_max_limbs(void) { return MAX_LIMBS; }
EXPORT int32_t k_max_neurons(void) { return MAX_NEURONS; }
EXPORT int32_t k_max_conns(void) { return MAX_CONNS; }

/* Pointers into a context, for TypeScript to fill its configuration. */
EXPORT int32_t *k_parent(int32_t id) { return pool[id].parent; }
EXPORT double *k_axis(int32_t id) { return pool[id].axis; }
EXPORT double *k_q0rel(int32_t id) { return pool[id].q0rel; }
EXPORT int32_t *k_fn(int32_t id) { return pool[id].fn; }
EXPORT double *k_thr(int32_t id) { return pool[id].thr; }
EXPORT int32_t *k_conn_start(int32_t id) { return pool[id].conn_start; }
EXPORT int32_t *k_conn_count(int32_t id) { return pool[id].conn_count; }
EXPORT int32_t *k_conn_src(int32_t id) { return pool[id].conn_src; }
EXPORT double *k_conn_w(int32_t id) { return pool[id].conn_w; }
EXPORT int32_t *k_joint_neuron(int32_t id) { return pool[id].joint_neuron; }
EXPORT double *k_in(int32_t id) { return pool[id].in; }
EXPORT double *k_out(int32_t id) { return pool[id].out; }
EXPORT double *k_signals(int32_t id) { return pool[id].signals; }

/* Sets sizes and scalars after the arrays are filled; clears all state. */
EXPORT int32_t k_configure(int32_t id, int32_t n_limbs, int32_t n_neurons, int32_t n_conns,
                           double dt, int32_t proprioception, int32_t updates_per_step,
                           double accel_scale) {
  if (id < 0 || id >= MAX_CTX || !pool[id].used) return -1;
  if (n_limbs < 1 || n_limbs > MAX_LIMBS || n_neurons < 0 || n_neurons > MAX_NEURONS ||
      n_conns < 0 || n_conns > MAX_CONNS || !(dt > 0) || updates_per_step < 1)
    return -2;
  Ctx *c = &pool[id];
  int n_signals = n_limbs * SENSORS_PER_LIMB + n_neurons;
  for (int n = 0; n < n_neurons; n++) {
    if (c->conn_start[n] < 0 || c->conn_count[n] < 0 || c->conn_start[n] + c->conn_count[n] > n_conns)
      return -3;
  }
  for (int k = 0; k < n_conns; k++) {
    if (c->conn_src[k] < 0 || c->conn_src[k] >= n_signals) return -4;
  }
  for (int l = 0; l < n_limbs; l++) {
    if (c->joint_neuron[l] >= n_neurons || c->parent[l] >= l) return -5;
  }
  c->n_limbs = n_limbs;
  c->n_neurons = n_neurons;
  c->n_conns = n_conns;
  c->dt = dt;
  c->proprioception = proprioception;
  c->updates_per_step = updates_per_step;
  c->accel_scale = accel_scale;
  for (int i = 0; i < MAX_LIMBS * 3; i++) c->prev_v[i] = c->prev_w[i] = 0;
  for (int i = 0; i < MAX_SIGNALS; i++) c->signals[i] = 0;
  for (int i = 0; i < MAX_LIMBS; i++) c->motor_v[i] = 0;
  for (int i = 0; i < MAX_LIMBS * 2; i++) c->out[i] = 0;
  return 0;
}

/* v' = conj(q) v q: a world vector in the body's frame. */
static void rotate_inv(const double *q, const double *v, double *r) {
  double x = -q[0], y = -q[1], z = -q[2], w = q[3];
  double tx = 2 * (y * v[2] - z * v[1]);
  double ty = 2 * (z * v[0] - x * v[2]);
  double tz = 2 * (x * v[1] - y * v[0]);
  r[0] = v[0] + w * tx + (y * tz - z * ty);
  r[1] = v[1] + w * ty + (z * tx - x * tz);
  r[2] = v[2] + w * tz + (x * ty - y * tx);
}

/* a * b for quaternions stored x, y, z, w. */
static void qmul(const double *a, const double *b, double *r) {
  r[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  r[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  r[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  r[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

/* Hinge angle of limb l relative to its initial pose, in (-pi, pi]. */
static double joint_angle(const Ctx *c, int l) {
  int p = c->parent[l];
  if (p < 0) return 0;
  const double *qp = c->in + p * STATE_STRIDE + 3;
  const double *qc = c->in + l * STATE_STRIDE + 3;
  double qpc[4] = {-qp[0], -qp[1], -qp[2], qp[3]};
  double rel[4], d[4];
  qmul(qpc, qc, rel);
  const double *q0 = c->q0rel + l * 4;
  double q0c[4] = {-q0[0], -q0[1], -q0[2], q0[3]};
  qmul(q0c, rel, d); /* rotation since the start, in the child's frame */
  const double *a = c->axis + l * 3;
  double s = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
  double w = d[3];
  if (w < 0) { s = -s; w = -w; } /* q and -q are the same rotation */
  return 2 * atan2(s, w);
}

static double activate(int fn, double x) {
  if (fn == 0) return 1.0 / (1.0 + exp(-x));
  return tanh(x);
}

/* One physics step of control: sensors, the network, actuators. */
EXPORT int32_t k_step(int32_t id) {
  Ctx *c = &pool[id];
  int nl = c->n_limbs;
  double inv_dt = 1.0 / c->dt;
  double *sig = c->signals;
  for (int l = 0; l < nl; l++) {
    const double *s = c->in + l * STATE_STRIDE;
    const double *q = s + 3, *v = s + 7, *w = s + 10;
    double aw[3], al[3], bw[3], bl[3];
    for (int k = 0; k < 3; k++) {
      aw[k] = (v[k] - c->prev_v[l * 3 + k]) * inv_dt;
      bw[k] = (w[k] - c->prev_w[l * 3 + k]) * inv_dt;
      c->prev_v[l * 3 + k] = v[k];
      c->prev_w[l * 3 + k] = w[k];
    }
    rotate_inv(q, aw, al);
    rotate_inv(q, bw, bl);
    double *o = sig + l * SENSORS_PER_LIMB;
    for (int k = 0; k < 3; k++) {
      o[k] = tanh(al[k] / c->accel_scale);
      o[3 + k] = tanh(bl[k] / c->accel_scale);
    }
    double angle = joint_angle(c, l);
    o[6] = c->proprioception ? angle : 0.0;
    c->out[nl + l] = angle;
  }
  double *nout = sig + nl * SENSORS_PER_LIMB;
  for (int u = 0; u < c->updates_per_step; u++) {
    for (int n = 0; n < c->n_neurons; n++) {
      int cs = c->conn_start[n], cc = c->conn_count[n];
      double acc = 0;
      for (int k = cs; k < cs + cc; k++) acc += c->conn_w[k] * sig[c->conn_src[k]];
      double state = cc > 0 ? acc / cc : 0.0;
      c->next[n] = c->fn[n] == 2 ? tanh(state) : activate(c->fn[n], state + c->thr[n]);
    }
    for (int n = 0; n < c->n_neurons; n++) nout[n] = c->next[n];
  }
  for (int l = 0; l < nl; l++) {
    int jn = c->joint_neuron[l];
    if (jn < 0) { c->out[l] = 0; continue; }
    double out = nout[jn];
    /* The authors' published code's rule (MODEL.md §4 marks it [code]; the paper
     * is silent): a low-pass of the actuator output into the hinge motor's
     * target velocity, a steady out = ±1 settling at ±6. */
    c->motor_v[l] = (2.0 * c->motor_v[l] + 6.0 * out) / 3.0;
    c->out[l] = c->motor_v[l];
  }
  return 0;
}
