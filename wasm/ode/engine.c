/*
 * ODE as an evolution engine (shared/ode.ts): world.c's creature worlds
 * behind a flat WebAssembly interface. The caller stages a world's
 * parameters and boxes in two buffers, creates it, then per physics step
 * writes the motor targets into the world's `vel`, calls owx_advance and
 * reads `state` and `touching`: one call per step, no copies through the
 * JavaScript boundary but the state itself.
 *
 * Layouts (doubles):
 *   params: gravity, cfm, erp, joint_cfm, joint_erp, motor_cfm, mu, fudge, fmax, drop, max_contacts, pyramid
 *   box:    size xyz, mass, position xyz, rotation xyzw, anchor_child xyz, axis xyz, limits lo hi, parent
 */
#include "world.h"
#include <ode/ode.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define PARAMS 12
#define BOX 20

/* the host throws: an ODE error leaves this instance's heap in an unknown state, so the host discards it */
__attribute__((import_module("env"), import_name("ode_fatal"))) void host_fatal(const char *message);

typedef struct {
  OwWorld *world;
  double state[OW_STRIDE * OW_MAX_BOXES];
  double vel[OW_MAX_BOXES];
  int32_t touching[OW_MAX_BOXES];
} Handle;

static double params_buf[PARAMS];
static double boxes_buf[BOX * OW_MAX_BOXES];
static int ready;

double *owx_params(void) { return params_buf; }
double *owx_boxes(void) { return boxes_buf; }
int32_t owx_max_boxes(void) { return OW_MAX_BOXES; }
const char *owx_error(void) { return ow_create_error(); }

static void publish(Handle *h) {
  ow_read(h->world, h->state);
  const int *t = ow_touching(h->world);
  for (int l = 0; l < ow_boxes(h->world); l++) h->touching[l] = t[l];
}

/* A world from the staged buffers, its state read and its first contacts made; 0 when refused (owx_error). */
Handle *owx_create(int32_t n) {
  if (!ready) {
    ow_init(host_fatal);
    ready = 1;
  }
  const double *p = params_buf;
  OwParams wp = {.gravity = p[0], .cfm = p[1], .erp = p[2], .joint_cfm = p[3], .joint_erp = p[4], .motor_cfm = p[5],
                 .mu = p[6], .fudge = p[7], .fmax = p[8], .drop = p[9], .max_contacts = (int)p[10], .pyramid = p[11] != 0};
  OwBox boxes[OW_MAX_BOXES];
  int count = n < 0 ? 0 : n > OW_MAX_BOXES ? OW_MAX_BOXES : n;
  for (int i = 0; i < count; i++) {
    const double *b = boxes_buf + BOX * i;
    OwBox *o = &boxes[i];
    memcpy(o->size, b, 3 * sizeof(double));
    o->mass = b[3];
    memcpy(o->pos, b + 4, 3 * sizeof(double));
    memcpy(o->rot, b + 7, 4 * sizeof(double));
    memcpy(o->anchor_child, b + 11, 3 * sizeof(double));
    memcpy(o->axis, b + 14, 3 * sizeof(double));
    memcpy(o->limits, b + 17, 2 * sizeof(double));
    o->parent = (int)b[19];
  }
  OwWorld *w = ow_create(&wp, n, boxes);
  if (!w) return 0;
  Handle *h = calloc(1, sizeof *h);
  if (!h) {
    ow_destroy(w);
    return 0;
  }
  h->world = w;
  ow_collide(w);
  publish(h);
  return h;
}

double *owx_state(Handle *h) { return h->state; }
double *owx_vel(Handle *h) { return h->vel; }
int32_t *owx_touching(Handle *h) { return h->touching; }

/* One physics step by dt with the motor targets in vel, then the new state and its contacts; 0 when ODE ran out of memory. */
int32_t owx_advance(Handle *h, double dt) {
  ow_drive(h->world, h->vel);
  if (!ow_step(h->world, dt)) return 0;
  ow_collide(h->world);
  publish(h);
  return 1;
}

int32_t owx_messages(Handle *h) { return ow_messages(h->world); }
double owx_contact_points(Handle *h) { return (double)ow_contact_points(h->world); }
void owx_stretch(Handle *h, double *out) { ow_stretch(h->world, out); }

void owx_destroy(Handle *h) {
  if (!h) return;
  ow_destroy(h->world);
  free(h);
}
