/* One creature's world in ODE: see world.h. */
#include "world.h"
#include <ode/ode.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct OwWorld {
  OwParams p;
  int n;
  dWorldID world;
  dSpaceID space;
  dJointGroupID contacts;
  dGeomID ground;
  dBodyID body[OW_MAX_BOXES];
  dJointID hinge[OW_MAX_BOXES];
  int touching[OW_MAX_BOXES];
  long contact_points;
  int messages;
  char first_message[160];
};

static void (*fatal_handler)(const char *message);
/* ODE's message handler is global: the world stepping now takes its warnings */
static OwWorld *stepping;
static char create_error[160];

static void ode_fatal(int num, const char *msg, va_list ap) {
  char text[200];
  int k = snprintf(text, sizeof text, "ODE error %d: ", num);
  vsnprintf(text + k, sizeof text - (size_t)k, msg, ap);
  fatal_handler(text);
}

static void ode_message(int num, const char *msg, va_list ap) {
  (void)num;
  OwWorld *w = stepping;
  if (!w) return;
  if (w->messages++ == 0) {
    vsnprintf(w->first_message, sizeof w->first_message, msg, ap);
    for (char *c = w->first_message; *c; c++)
      if (*c == '"' || *c == '\\' || (unsigned char)*c < 0x20) *c = ' '; /* it goes into a JSON string */
  }
}

OwParams ow_default_params(void) {
  return (OwParams){.gravity = 9.8, .cfm = 0.01, .erp = 0.015, .joint_cfm = -1, .joint_erp = -1, .motor_cfm = -1,
                    .mu = 1, .fudge = 0.3, .fmax = 1000, .drop = 0.01, .max_contacts = 4, .pyramid = 0};
}

void ow_init(void (*fatal)(const char *message)) {
  fatal_handler = fatal;
  dInitODE();
  dSetErrorHandler(ode_fatal);
  dSetDebugHandler(ode_fatal);
  dSetMessageHandler(ode_message);
}

/* q v q* for q = x, y, z, w (shared/geometry.ts's rotate). */
static void rotate(const double *q, const double *v, double *r) {
  double x = q[0], y = q[1], z = q[2], w = q[3];
  double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  r[0] = v[0] + w * tx + (y * tz - z * ty);
  r[1] = v[1] + w * ty + (z * tx - x * tz);
  r[2] = v[2] + w * tz + (x * ty - y * tx);
}

const char *ow_create_error(void) { return create_error; }

static OwWorld *refuse(const char *fmt, int a) {
  snprintf(create_error, sizeof create_error, fmt, a);
  return NULL;
}

OwWorld *ow_create(const OwParams *p, int n, const OwBox *boxes) {
  create_error[0] = 0;
  if (n < 1 || n > OW_MAX_BOXES) return refuse("%d boxes (1 to 32)", n);
  if (p->max_contacts < 1 || p->max_contacts > OW_MAX_CONTACTS) return refuse("contacts %d out of [1, 64]", p->max_contacts);
  for (int i = 0; i < n; i++) {
    const OwBox *b = &boxes[i];
    if (b->parent >= i || b->parent < -1 || (i > 0 && b->parent < 0)) return refuse("box %d's parent is not a lower box", i);
    if (!(b->mass > 0) || !(b->size[0] > 0 && b->size[1] > 0 && b->size[2] > 0)) return refuse("box %d has no positive size or mass", i);
  }
  OwWorld *W = calloc(1, sizeof *W);
  if (!W) return refuse("out of memory (%d)", n);
  W->p = *p;
  W->n = n;
  W->world = dWorldCreate();
  W->space = dSimpleSpaceCreate(0);
  W->contacts = dJointGroupCreate(0);
  dWorldSetGravity(W->world, 0, -p->gravity, 0);
  /* mode 0 contacts and the hinges take the world's CFM and ERP; joint_cfm/joint_erp part them */
  dWorldSetCFM(W->world, p->joint_cfm >= 0 ? p->joint_cfm : p->cfm);
  dWorldSetERP(W->world, p->joint_erp >= 0 ? p->joint_erp : p->erp);
  W->ground = dCreatePlane(W->space, 0, 1, 0, 0);
  for (int i = 0; i < n; i++) {
    const OwBox *b = &boxes[i];
    dBodyID body = dBodyCreate(W->world);
    /* [code] lifted so that the lowest point is dropHeight (1 cm) above the ground */
    dBodySetPosition(body, b->pos[0], b->pos[1] + p->drop, b->pos[2]);
    dQuaternion q = {b->rot[3], b->rot[0], b->rot[1], b->rot[2]};
    dBodySetQuaternion(body, q);
    dMass m;
    dMassSetBoxTotal(&m, b->mass, b->size[0], b->size[1], b->size[2]);
    dBodySetMass(body, &m);
    dBodySetData(body, (void *)(intptr_t)i);
    dGeomID g = dCreateBox(W->space, b->size[0], b->size[1], b->size[2]);
    dGeomSetBody(g, body);
    W->body[i] = body;
  }
  for (int i = 1; i < n; i++) {
    const OwBox *b = &boxes[i];
    dJointID j = dJointCreateHinge(W->world, 0);
    /* child first: ODE's hinge angle and motor velocity are body 1's turn relative to body 2 about the
       axis, which is Rapier's (frame 2 relative to frame 1) with the parent as Rapier's body 1 */
    dJointAttach(j, W->body[i], W->body[b->parent]);
    double a[3], ax[3];
    rotate(b->rot, b->anchor_child, a);
    rotate(b->rot, b->axis, ax);
    dJointSetHingeAnchor(j, b->pos[0] + a[0], b->pos[1] + p->drop + a[1], b->pos[2] + a[2]);
    dJointSetHingeAxis(j, ax[0], ax[1], ax[2]);
    dJointSetHingeParam(j, dParamLoStop, b->limits[0]);
    dJointSetHingeParam(j, dParamHiStop, b->limits[1]);
    dJointSetHingeParam(j, dParamFudgeFactor, p->fudge);
    /* dParamCFM (the motor row) starts at the world CFM, which joint_cfm may have changed */
    dJointSetHingeParam(j, dParamCFM, p->motor_cfm >= 0 ? p->motor_cfm : p->cfm);
    dJointSetHingeParam(j, dParamVel, 0);
    dJointSetHingeParam(j, dParamFMax, p->fmax / 10); /* [code] MAXFORCE at construction; every actuation sets F_max */
    W->hinge[i] = j;
  }
  return W;
}

void ow_destroy(OwWorld *W) {
  if (!W) return;
  dJointGroupDestroy(W->contacts);
  dSpaceDestroy(W->space); /* and its geoms */
  dWorldDestroy(W->world); /* and its bodies and hinges */
  free(W);
}

int ow_boxes(const OwWorld *W) { return W->n; }

void ow_read(const OwWorld *W, double *state) {
  for (int l = 0; l < W->n; l++) {
    const dReal *p = dBodyGetPosition(W->body[l]), *q = dBodyGetQuaternion(W->body[l]);
    const dReal *v = dBodyGetLinearVel(W->body[l]), *w = dBodyGetAngularVel(W->body[l]);
    double *s = state + l * OW_STRIDE;
    s[0] = p[0], s[1] = p[1], s[2] = p[2];
    s[3] = q[1], s[4] = q[2], s[5] = q[3], s[6] = q[0];
    s[7] = v[0], s[8] = v[1], s[9] = v[2];
    s[10] = w[0], s[11] = w[1], s[12] = w[2];
  }
}

static void near_callback(void *data, dGeomID g1, dGeomID g2) {
  OwWorld *W = data;
  dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
  /* [code] a limb does not collide with the limb it is jointed to */
  if (b1 && b2 && dAreConnectedExcluding(b1, b2, dJointTypeContact)) return;
  dContactGeom geoms[OW_MAX_CONTACTS];
  int n = dCollide(g1, g2, W->p.max_contacts, geoms, sizeof(dContactGeom));
  int soft = W->p.joint_cfm >= 0 || W->p.joint_erp >= 0;
  for (int k = 0; k < n; k++) {
    dContact contact;
    memset(&contact, 0, sizeof contact);
    /* [code] mode 0: no bounce, no soft ERP/CFM (the world's apply), and mu is a force limit per
       contact and direction, not a ratio to the normal force; pyramid makes it one */
    contact.surface.mode = W->p.pyramid ? dContactApprox1 : 0;
    contact.surface.mu = W->p.mu;
    /* with joint_cfm/joint_erp the world's values are the hinges'; the contacts keep cfm/erp */
    if (soft) {
      contact.surface.mode |= dContactSoftCFM | dContactSoftERP;
      contact.surface.soft_cfm = W->p.cfm;
      contact.surface.soft_erp = W->p.erp;
    }
    contact.geom = geoms[k];
    dJointID j = dJointCreateContact(W->world, W->contacts, &contact);
    dJointAttach(j, b1, b2);
  }
  W->contact_points += n;
  /* touching = this body has a ground contact joint this step (the only contacts that score damage) */
  if (n > 0 && (g1 == W->ground || g2 == W->ground)) {
    dBodyID b = g1 == W->ground ? b2 : b1;
    if (b) W->touching[(int)(intptr_t)dBodyGetData(b)] = 1;
  }
}

void ow_collide(OwWorld *W) {
  memset(W->touching, 0, sizeof W->touching);
  dJointGroupEmpty(W->contacts);
  stepping = W;
  dSpaceCollide(W->space, W, near_callback);
  stepping = NULL;
}

const int *ow_touching(const OwWorld *W) { return W->touching; }

void ow_drive(OwWorld *W, const double *vel) {
  for (int l = 1; l < W->n; l++) {
    dJointSetHingeParam(W->hinge[l], dParamVel, vel[l]);
    dJointSetHingeParam(W->hinge[l], dParamFMax, W->p.fmax);
  }
}

int ow_step(OwWorld *W, double dt) {
  stepping = W;
  int ok = dWorldStep(W->world, dt) != 0;
  stepping = NULL;
  return ok;
}

void ow_stretch(const OwWorld *W, double *out) {
  out[0] = 0;
  for (int l = 1; l < W->n; l++) {
    dVector3 a1, a2;
    dJointGetHingeAnchor(W->hinge[l], a1);
    dJointGetHingeAnchor2(W->hinge[l], a2);
    double dx = a1[0] - a2[0], dy = a1[1] - a2[1], dz = a1[2] - a2[2];
    out[l] = sqrt(dx * dx + dy * dy + dz * dz);
  }
}

long ow_contact_points(const OwWorld *W) { return W->contact_points; }
int ow_messages(const OwWorld *W) { return W->messages; }
const char *ow_first_message(const OwWorld *W) { return W->first_message; }
