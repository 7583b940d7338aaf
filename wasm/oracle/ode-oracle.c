/*
 * ode-oracle: one creature in ODE, the authors' engine, in the authors' world
 * (../shared MODEL.md §1b; docs/oracle.md). It reads a phenotype as
 * `./bin/upright phenotype` prints it, builds the boxes and hinges in ODE,
 * runs the project's own brain (wasm/kernel.c, compiled natively) and scores
 * the run with both fitness variants, written here anew from MODEL §5 and
 * §1b, so that the TypeScript fitness and the Rapier world can be checked
 * against it.
 *
 *   ode-oracle [options] [FILE|-]      one JSON line on stdout
 *
 * Exit codes: 0 scored (flagged or not), 2 bad input or usage, 3 ODE failed.
 * Axes are Rapier's: y is up, gravity along −y; ODE is given the same frame,
 * so nothing is converted except the quaternion order (ODE's is w, x, y, z).
 */
#include <ode/ode.h>
#include "../ode/world.h"
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "json.h"

/* ---- the kernel (../kernel.c): the same brain as in Rapier ---- */
int32_t k_create(void);
void k_destroy(int32_t id);
int32_t k_max_limbs(void);
int32_t k_max_neurons(void);
int32_t k_max_conns(void);
int32_t *k_parent(int32_t id);
double *k_axis(int32_t id);
double *k_q0rel(int32_t id);
int32_t *k_fn(int32_t id);
double *k_thr(int32_t id);
int32_t *k_conn_start(int32_t id);
int32_t *k_conn_count(int32_t id);
int32_t *k_conn_src(int32_t id);
double *k_conn_w(int32_t id);
int32_t *k_joint_neuron(int32_t id);
double *k_in(int32_t id);
double *k_out(int32_t id);
int32_t k_configure(int32_t id, int32_t n_limbs, int32_t n_neurons, int32_t n_conns, double dt,
                    int32_t proprioception, int32_t updates_per_step, double accel_scale);
int32_t k_step(int32_t id);

#define STRIDE OW_STRIDE /* per limb in the kernel's `in`: p xyz, q xyzw, v xyz, w xyz */
#define MAX_BOXES OW_MAX_BOXES
#define MAX_CONTACTS OW_MAX_CONTACTS

/* ---- errors ---- */
static void die(int code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("ode-oracle: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  exit(code);
}

static void ode_fatal(const char *message) {
  fprintf(stderr, "ode-oracle: %s\n", message);
  exit(3);
}

/* ---- reading the phenotype: every missing or mistyped field is exit 2 ---- */
static const JVal *need(const JVal *obj, const char *key, JType t, const char *where) {
  const JVal *v = json_get(obj, key);
  if (!v) die(2, "bad phenotype: %s.%s is missing", where, key);
  if (v->type != t) die(2, "bad phenotype: %s.%s has the wrong type", where, key);
  return v;
}
static double num(const JVal *obj, const char *key, const char *where) { return need(obj, key, J_NUM, where)->num; }
static double num_or(const JVal *obj, const char *key, double fallback) {
  const JVal *v = json_get(obj, key);
  return v && v->type == J_NUM ? v->num : fallback;
}
static int bool_or(const JVal *obj, const char *key, int fallback) {
  const JVal *v = json_get(obj, key);
  return v && v->type == J_BOOL ? (int)v->num : fallback;
}
/* A numeric array of exactly n items (n < 0: any length, returned through *len). */
static const JVal *nums(const JVal *obj, const char *key, int n, const char *where) {
  const JVal *a = need(obj, key, J_ARR, where);
  if (n >= 0 && a->n != n) die(2, "bad phenotype: %s.%s must have %d numbers", where, key, n);
  for (int k = 0; k < a->n; k++)
    if (a->items[k].type != J_NUM) die(2, "bad phenotype: %s.%s[%d] is not a number", where, key, k);
  return a;
}

typedef struct {
  int type; /* 0 HEAD, 1 TORSO, 2 LIMB */
  double size[3], mass, inertia[3], pos[3], rot[4], anchor_parent[3], anchor_child[3], axis[3], limits[2];
  int parent;
} Box;

typedef struct {
  /* sim */
  double dt, gravity, fmax, accel_scale, max_v, max_w, drop;
  int updates, proprioception;
  /* fitness */
  double delta, head_factor, scale, max_step_motion, theta, mu;
  int exempt, strict, vertical_spin;
  int steps, settle, head, n;
  Box box[MAX_BOXES];
  const JVal *brain;
} Creature;

static void read_creature(const JVal *root, Creature *c) {
  const JVal *fmt = json_get(root, "format");
  if (!fmt || fmt->type != J_STR || strcmp(fmt->str, "upright-phenotype/1") != 0)
    die(2, "bad phenotype: format must be \"upright-phenotype/1\" (./bin/upright phenotype prints it)");
  const JVal *params = need(root, "params", J_OBJ, "phenotype");
  const JVal *sim = need(params, "sim", J_OBJ, "params");
  const JVal *fit = need(params, "fitness", J_OBJ, "params");
  const JVal *sched = need(root, "schedule", J_OBJ, "phenotype");
  c->dt = num(sim, "dt", "sim");
  c->gravity = num(sim, "gravity", "sim");
  c->fmax = num(sim, "maxMotorForce", "sim");
  c->accel_scale = num(sim, "accelScale", "sim");
  c->updates = (int)num(sim, "brainUpdatesPerStep", "sim");
  c->proprioception = need(sim, "proprioception", J_BOOL, "sim")->num != 0;
  c->max_v = num(sim, "maxLinearSpeed", "sim");
  c->max_w = num(sim, "maxAngularSpeed", "sim");
  c->drop = num(root, "dropHeight", "phenotype");
  c->delta = num(fit, "delta", "fitness");
  c->head_factor = num(fit, "headDamageFactor", "fitness");
  c->exempt = (int)num(fit, "exemptLimbs", "fitness");
  c->scale = num(fit, "damageScale", "fitness");
  c->max_step_motion = num_or(fit, "maxStepMotion", INFINITY); /* absent: every step counts */
  c->strict = bool_or(fit, "strictThreshold", 0);
  const JVal *ang = json_get(fit, "authorsAngularDamage");
  c->vertical_spin = ang && ang->type == J_STR && strcmp(ang->str, "vertical") == 0;
  c->theta = num(sched, "theta", "schedule");
  c->mu = num(sched, "mu", "schedule");
  c->steps = (int)num(root, "steps", "phenotype");
  c->settle = (int)num(root, "settleSteps", "phenotype");
  c->head = (int)num(root, "head", "phenotype");
  if (!(c->dt > 0) || c->steps < 0 || c->settle < 0 || c->settle > c->steps) die(2, "bad phenotype: dt, steps or settleSteps out of range");
  const JVal *boxes = need(root, "boxes", J_ARR, "phenotype");
  c->n = boxes->n;
  if (c->n < 1 || c->n > MAX_BOXES) die(2, "bad phenotype: %d boxes (1 to %d)", c->n, MAX_BOXES);
  if (c->head < 0 || c->head >= c->n) die(2, "bad phenotype: head %d is not a box", c->head);
  for (int i = 0; i < c->n; i++) {
    const JVal *b = &boxes->items[i];
    Box *x = &c->box[i];
    char where[32];
    snprintf(where, sizeof where, "boxes[%d]", i);
    if (b->type != J_OBJ) die(2, "bad phenotype: %s is not an object", where);
    const char *t = need(b, "type", J_STR, where)->str;
    x->type = strcmp(t, "HEAD") == 0 ? 0 : strcmp(t, "TORSO") == 0 ? 1 : strcmp(t, "LIMB") == 0 ? 2 : -1;
    if (x->type < 0) die(2, "bad phenotype: %s.type \"%s\"", where, t);
#define COPY(field, key, len) { const JVal *a = nums(b, key, len, where); for (int k = 0; k < len; k++) x->field[k] = a->items[k].num; }
    COPY(size, "size", 3);
    COPY(inertia, "inertia", 3);
    COPY(pos, "position", 3);
    COPY(rot, "rotation", 4);
    COPY(anchor_parent, "anchorParent", 3);
    COPY(anchor_child, "anchorChild", 3);
    COPY(axis, "axis", 3);
    COPY(limits, "limits", 2);
#undef COPY
    x->mass = num(b, "mass", where);
    x->parent = (int)num(b, "parent", where);
    if (x->parent >= i || x->parent < -1 || (i > 0 && x->parent < 0)) die(2, "bad phenotype: %s.parent %d", where, x->parent);
    if (!(x->mass > 0) || !(x->size[0] > 0 && x->size[1] > 0 && x->size[2] > 0)) die(2, "bad phenotype: %s has no positive size or mass", where);
  }
  c->brain = need(root, "brain", J_OBJ, "phenotype");
}

/* Fills the kernel's configuration from the phenotype's BrainSpec, as shared/kernel.ts does. */
static int32_t make_controller(const Creature *c) {
  const JVal *b = c->brain;
  int32_t id = k_create();
  if (id < 0) die(3, "kernel: no free context");
  int nl = (int)num(b, "nLimbs", "brain");
  if (nl != c->n) die(2, "bad phenotype: brain.nLimbs %d but %d boxes", nl, c->n);
  const JVal *fn = nums(b, "fn", -1, "brain"), *src = nums(b, "connSrc", -1, "brain");
  int nn = fn->n, nc = src->n;
  if (nn > k_max_neurons() || nc > k_max_conns()) die(2, "bad phenotype: the brain is larger than the kernel takes");
#define I32(get, key, len) { const JVal *a = nums(b, key, len, "brain"); int32_t *d = get(id); for (int k = 0; k < (len); k++) d[k] = (int32_t)a->items[k].num; }
#define F64(get, key, len) { const JVal *a = nums(b, key, len, "brain"); double *d = get(id); for (int k = 0; k < (len); k++) d[k] = a->items[k].num; }
  I32(k_parent, "parent", nl);
  F64(k_axis, "axis", nl * 3);
  F64(k_q0rel, "q0rel", nl * 4);
  I32(k_fn, "fn", nn);
  F64(k_thr, "threshold", nn);
  I32(k_conn_start, "connStart", nn);
  I32(k_conn_count, "connCount", nn);
  I32(k_conn_src, "connSrc", nc);
  F64(k_conn_w, "connWeight", nc);
  I32(k_joint_neuron, "jointNeuron", nl);
#undef I32
#undef F64
  int32_t rc = k_configure(id, nl, nn, nc, c->dt, c->proprioception, c->updates, c->accel_scale);
  if (rc != 0) die(2, "bad phenotype: the kernel rejected the brain (code %d)", rc);
  return id;
}

/* ---- the fitness, both variants (MODEL §5; §1b for the code's) ---- */
typedef struct {
  double dmg_paper[MAX_BOXES], dmg_code[MAX_BOXES];
  double prev_v[MAX_BOXES * 3], prev_w[MAX_BOXES * 3];
  double z0, p0x, p0z, px, py, pz;
  double sx, sz; /* Σ T(z_i) Δp_i */
  double cx, cz; /* Σ Δp_i over the counted steps: the code's direction u */
} Fitness;

/* One instant: what the fitness reads, flat per box like the TypeScript Frame. */
typedef struct {
  int touching[MAX_BOXES];
  double v[MAX_BOXES * 3], w[MAX_BOXES * 3], q[MAX_BOXES * 4], head[3];
} Frame;

static void fit_prime(Fitness *f, const Creature *c, const Frame *fr) {
  memset(f, 0, sizeof *f);
  f->z0 = f->py = fr->head[1];
  f->p0x = f->px = fr->head[0];
  f->p0z = f->pz = fr->head[2];
  memcpy(f->prev_v, fr->v, sizeof(double) * 3 * c->n);
  memcpy(f->prev_w, fr->w, sizeof(double) * 3 * c->n);
}

/* J ω_prev with J = R diag(I) Rᵀ of the current rotation, in the order shared/fitness.ts computes it. */
static void inertia_times(const double *q, const double *I, const double *w, double *r) {
  double x = q[0], y = q[1], z = q[2], s = q[3];
  double tx = 2 * (-y * w[2] + z * w[1]), ty = 2 * (-z * w[0] + x * w[2]), tz = 2 * (-x * w[1] + y * w[0]);
  double l0 = w[0] + s * tx + (-y * tz + z * ty);
  double l1 = w[1] + s * ty + (-z * tx + x * tz);
  double l2 = w[2] + s * tz + (-x * ty + y * tx);
  double v0 = I[0] * l0, v1 = I[1] * l1, v2 = I[2] * l2;
  tx = 2 * (y * v2 - z * v1);
  ty = 2 * (z * v0 - x * v2);
  tz = 2 * (x * v1 - y * v0);
  r[0] = v0 + s * tx + (y * tz - z * ty);
  r[1] = v1 + s * ty + (z * tx - x * tz);
  r[2] = v2 + s * tz + (x * ty - y * tx);
}

/* Diagonal of R diag(I) Rᵀ: the code's per-axis angular test when it is not the vertical spin only. */
static void inertia_diagonal(const double *q, const double *I, double *d) {
  double x = q[0], y = q[1], z = q[2], w = q[3];
  double r[3][3] = {
      {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
      {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
      {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)},
  };
  for (int i = 0; i < 3; i++) d[i] = r[i][0] * r[i][0] * I[0] + r[i][1] * r[i][1] * I[1] + r[i][2] * r[i][2] * I[2];
}

static void fit_step(Fitness *f, const Creature *c, const Frame *fr) {
  double th = c->theta;
  for (int l = 0; l < c->n; l++) {
    const double *v = fr->v + 3 * l, *w = fr->w + 3 * l, *pv = f->prev_v + 3 * l, *pw = f->prev_w + 3 * l;
    const Box *b = &c->box[l];
    if (fr->touching[l]) {
      /* printed: I = −m V_t·V_(t−1), Iω = −ω_t·J ω_(t−1), each counted whole when above θ */
      double I = -b->mass * (v[0] * pv[0] + v[1] * pv[1] + v[2] * pv[2]);
      double Jw[3];
      inertia_times(fr->q + 4 * l, b->inertia, pw, Jw);
      double Iw = -(w[0] * Jw[0] + w[1] * Jw[1] + w[2] * Jw[2]);
      double d = 0;
      if (I > th) d += I;
      if (Iw > th) d += Iw;
      f->dmg_paper[l] += d;
      /* the code: per world axis, −c/θ when c < −θ; the angular term the vertical spin only */
      d = 0;
      for (int k = 0; k < 3; k++) {
        double cl = b->mass * v[k] * pv[k];
        if (cl < -th) d += -cl / th;
      }
      if (c->vertical_spin) {
        double cw = b->inertia[1] * w[1] * pw[1];
        if (cw < -th) d += -cw / th;
      } else {
        double J[3];
        inertia_diagonal(fr->q + 4 * l, b->inertia, J);
        for (int k = 0; k < 3; k++) {
          double cw = J[k] * w[k] * pw[k];
          if (cw < -th) d += -cw / th;
        }
      }
      f->dmg_code[l] += d;
    }
    for (int k = 0; k < 3; k++) {
      f->prev_v[3 * l + k] = v[k];
      f->prev_w[3 * l + k] = w[k];
    }
  }
  double hx = fr->head[0], hy = fr->head[1], hz = fr->head[2];
  double dx = hx - f->px, dy = hy - f->py, dz = hz - f->pz;
  double floor = (1 - c->delta) * f->z0;
  int above = c->strict ? hy > floor : hy >= floor;
  int jumped = sqrt(dx * dx + dy * dy + dz * dz) >= c->max_step_motion;
  double t = above && !jumped ? hy : 0;
  f->sx += t * dx;
  f->sz += t * dz;
  if (t != 0) {
    f->cx += dx;
    f->cz += dz;
  }
  f->px = hx;
  f->py = hy;
  f->pz = hz;
}

/* D: head ×factor, the `exempt` most damaged LIMBs left out (ties: the lower index), ×scale. */
static double total_damage(const Creature *c, const double *dmg) {
  int left_out[MAX_BOXES] = {0};
  for (int e = 0; e < c->exempt; e++) {
    int best = -1;
    for (int l = 0; l < c->n; l++)
      if (c->box[l].type == 2 && !left_out[l] && (best < 0 || dmg[l] > dmg[best])) best = l;
    if (best < 0) break;
    left_out[best] = 1;
  }
  double sum = 0;
  for (int l = 0; l < c->n; l++)
    if (!left_out[l]) sum += (c->box[l].type == 0 ? c->head_factor : 1) * dmg[l];
  return sum * c->scale;
}

typedef struct {
  int max_contacts, pyramid, guards;
  double cfm, erp, fudge, fmax_override, mu_override, motor_cfm, joint_cfm, joint_erp;
  const char *trace, *input;
} Options;

static void usage(void) {
  fputs(
      "usage: ode-oracle [options] [FILE|-]   (the phenotype of ./bin/upright phenotype; stdin when absent)\n"
      "  --contacts N        contact points per collision (dCollide's maximum; default 4)\n"
      "  --cfm X --erp X     world CFM and ERP (default 0.01, 0.015)\n"
      "  --fmax F            motor F_max (default: the phenotype's sim.maxMotorForce)\n"
      "  --joint-cfm X --joint-erp X\n"
      "                      the hinges' own CFM and ERP (their five positional rows and their stops;\n"
      "                      default: --cfm, --erp); contacts and the motor keep --cfm and --erp\n"
      "  --motor-cfm X       hinge dParamCFM, the motor's softness (default: --cfm)\n"
      "  --mu X              contact mu, a force limit per contact point in mode 0 (default 1, the authors')\n"
      "  --fudge X           hinge limit fudge factor (default 0.3)\n"
      "  --friction-pyramid  dContactApprox1: friction bounded by mu times the normal force\n"
      "  --no-guards         no runaway-speed guard (non-finite states still end the run)\n"
      "  --trace FILE        one JSON line per frame from the settle's end on (the fitness's frame, each\n"
      "                      box's position and each hinge's stretch, its anchors' distance)\n",
      stderr);
  exit(2);
}

static double arg_num(int argc, char **argv, int *i) {
  if (*i + 1 >= argc) usage();
  char *end;
  double v = strtod(argv[++*i], &end);
  if (*end != 0 || !isfinite(v)) die(2, "%s takes a number, got \"%s\"", argv[*i - 1], argv[*i]);
  return v;
}

static void parse_options(int argc, char **argv, Options *o) {
  *o = (Options){.max_contacts = 4, .guards = 1, .cfm = 0.01, .erp = 0.015, .fudge = 0.3, .fmax_override = -1, .mu_override = -1, .motor_cfm = -1, .joint_cfm = -1, .joint_erp = -1};
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--contacts") == 0) {
      double n = arg_num(argc, argv, &i);
      if (n < 1 || n > MAX_CONTACTS || n != (int)n) die(2, "--contacts must be an integer in [1, %d]", MAX_CONTACTS);
      o->max_contacts = (int)n;
    } else if (strcmp(a, "--cfm") == 0) o->cfm = arg_num(argc, argv, &i);
    else if (strcmp(a, "--erp") == 0) o->erp = arg_num(argc, argv, &i);
    else if (strcmp(a, "--fmax") == 0) o->fmax_override = arg_num(argc, argv, &i);
    else if (strcmp(a, "--motor-cfm") == 0) o->motor_cfm = arg_num(argc, argv, &i);
    else if (strcmp(a, "--joint-cfm") == 0) {
      if ((o->joint_cfm = arg_num(argc, argv, &i)) < 0) die(2, "--joint-cfm must be >= 0");
    } else if (strcmp(a, "--joint-erp") == 0) {
      o->joint_erp = arg_num(argc, argv, &i);
      if (o->joint_erp < 0 || o->joint_erp > 1) die(2, "--joint-erp must be in [0, 1]");
    }
    else if (strcmp(a, "--mu") == 0) o->mu_override = arg_num(argc, argv, &i);
    else if (strcmp(a, "--fudge") == 0) o->fudge = arg_num(argc, argv, &i);
    else if (strcmp(a, "--friction-pyramid") == 0) o->pyramid = 1;
    else if (strcmp(a, "--no-guards") == 0) o->guards = 0;
    else if (strcmp(a, "--trace") == 0) {
      if (i + 1 >= argc) usage();
      o->trace = argv[++i];
    } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) usage();
    else if (a[0] == '-' && a[1] != 0) die(2, "unknown option %s (--help lists them)", a);
    else if (o->input) die(2, "one input file only");
    else o->input = a;
  }
}

static char *read_all(const char *path) {
  FILE *f = !path || strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
  if (!f) die(2, "cannot read %s", path);
  size_t cap = 1 << 16, n = 0, got;
  char *buf = malloc(cap);
  while ((got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
    n += got;
    if (n + 1 >= cap) buf = realloc(buf, cap *= 2);
  }
  buf[n] = 0;
  if (f != stdin) fclose(f);
  if (memchr(buf, 0, n)) die(2, "the input holds a NUL byte: not JSON");
  return buf;
}

/* %.17g reads back as the same double; JSON has no NaN or infinity, so those are null. */
static void print_array(FILE *f, const double *a, int n) {
  fputc('[', f);
  for (int k = 0; k < n; k++) {
    if (k) fputc(',', f);
    if (isfinite(a[k])) fprintf(f, "%.17g", a[k]);
    else fputs("null", f);
  }
  fputc(']', f);
}

/* each box's centre, and how far each hinge's two anchors are apart (ODE's soft hinges stretch;
   0 for the root, which has no hinge) */
static void trace_bodies(FILE *f, const Creature *c, const OwWorld *W) {
  double pos[3 * MAX_BOXES], stretch[MAX_BOXES], state[STRIDE * MAX_BOXES];
  ow_read(W, state);
  for (int l = 0; l < c->n; l++)
    for (int k = 0; k < 3; k++) pos[3 * l + k] = state[STRIDE * l + k];
  ow_stretch(W, stretch);
  fputs(",\"position\":", f);
  print_array(f, pos, 3 * c->n);
  fputs(",\"stretch\":", f);
  print_array(f, stretch, c->n);
}

static void trace_frame(FILE *f, int step, const Creature *c, const Frame *fr, const OwWorld *W) {
  fprintf(f, "{\"step\":%d,\"touching\":[", step);
  for (int l = 0; l < c->n; l++) fprintf(f, l ? ",%d" : "%d", fr->touching[l]);
  fputs("],\"linvel\":", f);
  print_array(f, fr->v, 3 * c->n);
  fputs(",\"angvel\":", f);
  print_array(f, fr->w, 3 * c->n);
  fputs(",\"rotation\":", f);
  print_array(f, fr->q, 4 * c->n);
  fputs(",\"head\":", f);
  print_array(f, fr->head, 3);
  trace_bodies(f, c, W);
  fputs("}\n", f);
}

int main(int argc, char **argv) {
  Options opt;
  parse_options(argc, argv, &opt);
  char *text = read_all(opt.input);
  char err[160];
  JVal *root = json_parse(text, err, sizeof err);
  if (!root) die(2, "the input is not valid JSON: %s", err);
  if (root->type != J_OBJ) die(2, "the input must be one phenotype object (./bin/upright phenotype)");
  static Creature c;
  read_creature(root, &c);
  int32_t kid = make_controller(&c);
  json_free(root);
  free(text);
  double fmax = opt.fmax_override >= 0 ? opt.fmax_override : c.fmax;

  ow_init(ode_fatal);
  OwParams wp = ow_default_params();
  wp.gravity = c.gravity;
  wp.cfm = opt.cfm;
  wp.erp = opt.erp;
  wp.joint_cfm = opt.joint_cfm;
  wp.joint_erp = opt.joint_erp;
  wp.motor_cfm = opt.motor_cfm;
  /* [code] mu 1, whatever sim.friction says: that is Rapier's Coulomb coefficient, which a calibrated
     world sets to mimic this force limit (shared/worlds.ts), not ODE's mu */
  wp.mu = opt.mu_override >= 0 ? opt.mu_override : 1;
  wp.fudge = opt.fudge;
  wp.fmax = fmax;
  wp.drop = c.drop;
  wp.max_contacts = opt.max_contacts;
  wp.pyramid = opt.pyramid;
  static OwBox boxes[MAX_BOXES];
  for (int i = 0; i < c.n; i++) {
    const Box *b = &c.box[i];
    OwBox *o = &boxes[i];
    memcpy(o->size, b->size, sizeof o->size);
    o->mass = b->mass;
    memcpy(o->pos, b->pos, sizeof o->pos);
    memcpy(o->rot, b->rot, sizeof o->rot);
    memcpy(o->anchor_child, b->anchor_child, sizeof o->anchor_child);
    memcpy(o->axis, b->axis, sizeof o->axis);
    memcpy(o->limits, b->limits, sizeof o->limits);
    o->parent = b->parent;
  }
  OwWorld *W = ow_create(&wp, c.n, boxes);
  if (!W) die(2, "bad phenotype: %s", ow_create_error());

  FILE *trace = 0;
  if (opt.trace && !(trace = fopen(opt.trace, "w"))) die(2, "cannot write %s", opt.trace);
  double *in = k_in(kid), *out = k_out(kid);
  static Frame fr;
  static Fitness fit;
  const char *flag = 0;
  char note[200] = "";
  int step = 0;
  double max_v2 = c.max_v * c.max_v, max_w2 = c.max_w * c.max_w;
  for (;;) {
    /* the state after `step` physics steps, as the kernel and the fitness read it */
    int finite = 1;
    ow_read(W, in);
    for (int l = 0; l < c.n; l++) {
      const double *st = in + l * STRIDE;
      for (int k = 0; k < STRIDE; k++)
        if (!isfinite(st[k])) finite = 0;
      memcpy(fr.v + 3 * l, st + 7, sizeof(double) * 3);
      memcpy(fr.w + 3 * l, st + 10, sizeof(double) * 3);
      memcpy(fr.q + 4 * l, st + 3, sizeof(double) * 4);
      double v2 = st[7] * st[7] + st[8] * st[8] + st[9] * st[9];
      double w2 = st[10] * st[10] + st[11] * st[11] + st[12] * st[12];
      if (!flag && opt.guards && finite && (v2 > max_v2 || w2 > max_w2)) {
        flag = "runaway-speed";
        snprintf(note, sizeof note, "limb %d reached %.1f m/s, %.1f rad/s at step %d", l, sqrt(v2), sqrt(w2), step);
      }
    }
    if (!finite) {
      flag = "non-finite";
      snprintf(note, sizeof note, "a state is not finite at step %d", step);
    }
    if (flag) break;
    memcpy(fr.head, in + c.head * STRIDE, sizeof(double) * 3);
    /* contacts of this state: they act in the next step and say which boxes touch now */
    ow_collide(W);
    memcpy(fr.touching, ow_touching(W), sizeof fr.touching);
    if (step == c.settle) fit_prime(&fit, &c, &fr);
    else if (step > c.settle) fit_step(&fit, &c, &fr);
    if (trace && step >= c.settle) trace_frame(trace, step, &c, &fr, W);
    if (step >= c.steps) break;
    k_step(kid);
    ow_drive(W, out);
    if (!ow_step(W, c.dt)) die(3, "dWorldStep failed (out of memory)");
    step++;
  }
  if (trace) fclose(trace);

  /* one JSON line: both variants; a flagged run scores 0, as in shared/simulate.ts */
  int scored = step > c.settle && !flag;
  double dp = scored ? total_damage(&c, fit.dmg_paper) : 0, dc = scored ? total_damage(&c, fit.dmg_code) : 0;
  double ex = fit.px - fit.p0x, ez = fit.pz - fit.p0z;
  double area_paper = scored ? ex * fit.sx + ez * fit.sz : 0;
  double cn = sqrt(fit.cx * fit.cx + fit.cz * fit.cz);
  double area_code = scored && cn > 0 ? (fit.sx * fit.cx + fit.sz * fit.cz) / cn : 0;
  double f_paper = area_paper / (1 + c.mu * dp), f_code = area_code / (1 + c.mu * dc);
  printf("{\"paper\":{\"fitness\":%.17g,\"area\":%.17g,\"damage\":%.17g,\"damageByLimb\":", f_paper, area_paper, dp);
  print_array(stdout, fit.dmg_paper, c.n);
  printf("},\"authorsCode\":{\"fitness\":%.17g,\"area\":%.17g,\"damage\":%.17g,\"damageByLimb\":", f_code, area_code, dc);
  print_array(stdout, fit.dmg_code, c.n);
  printf("},\"steps\":%d,\"simSeconds\":%.17g,\"z0\":%.17g,\"head\":", step, step * c.dt, fit.z0);
  print_array(stdout, in + c.head * STRIDE, 3);
  printf(",\"flags\":[%s%s%s],\"notes\":[%s%s%s],\"limbs\":%d,\"contacts\":%d,\"contactPoints\":%ld,\"odeMessages\":%d,\"firstOdeMessage\":\"%s\"}\n",
         flag ? "\"" : "", flag ? flag : "", flag ? "\"" : "", flag ? "\"" : "", flag ? note : "", flag ? "\"" : "", c.n,
         opt.max_contacts, ow_contact_points(W), ow_messages(W), ow_first_message(W));

  k_destroy(kid);
  ow_destroy(W);
  dCloseODE();
  return 0;
}
