/*
 * One creature's world in ODE, the authors' engine (../../docs/oracle.md):
 * the boxes, hinges, contacts and motors of MODEL.md §1b, with a stepping
 * interface. The native oracle (../oracle/ode-oracle.c) and the WebAssembly
 * engine (engine.c, shared/ode.ts) both build and step their worlds here, so
 * the two cannot drift apart. Nothing here scores: the caller reads the state
 * and the ground contacts after each step.
 *
 * Axes are Rapier's: y is up, gravity along −y; ODE is given the same frame,
 * so nothing is converted except the quaternion order (ODE's is w, x, y, z).
 */
#ifndef UPRIGHT_ODE_WORLD_H
#define UPRIGHT_ODE_WORLD_H

#define OW_MAX_BOXES 32
#define OW_MAX_CONTACTS 64
/* per box in a state: p xyz, q xyzw, v xyz, w xyz (the kernel's `in`, shared/kernel.ts's STATE_STRIDE) */
#define OW_STRIDE 13

typedef struct {
  double gravity;
  double cfm, erp;             /* the world's: the hinges' rows and mode-0 contacts */
  double joint_cfm, joint_erp; /* < 0: the world's; set, the hinges take them and contacts keep cfm, erp */
  double motor_cfm;            /* < 0: cfm. Each hinge's dParamCFM, its motor row's softness */
  double mu;                   /* contact mu: a force bound per contact point in mode 0 */
  double fudge;                /* hinge limit fudge factor */
  double fmax;                 /* every actuation's dParamFMax */
  double drop;                 /* lift of every box (the phenotype's dropHeight) */
  int max_contacts;            /* dCollide's maximum per pair, 1..OW_MAX_CONTACTS */
  int pyramid;                 /* dContactApprox1: friction bounded by mu × the normal force */
} OwParams;

typedef struct {
  double size[3], mass, pos[3], rot[4] /* x y z w */, anchor_child[3], axis[3] /* this box's frame */, limits[2];
  int parent; /* −1 for the root (box 0), else a lower index */
} OwBox;

typedef struct OwWorld OwWorld;

/* The defaults of MODEL.md §1b: CFM 0.01, ERP 0.015, mu 1, fudge 0.3, 4 contacts, F_max 1000. */
OwParams ow_default_params(void);
/* Once per process, before any world. The fatal handler gets ODE's errors (it must not return). */
void ow_init(void (*fatal)(const char *message));
/* A world with the boxes at rest in their poses (lifted by drop), hinges at angle 0, no contacts
   yet; NULL when n or a box is out of range (why: ow_create_error()). */
OwWorld *ow_create(const OwParams *params, int n, const OwBox *boxes);
const char *ow_create_error(void);
void ow_destroy(OwWorld *w);
int ow_boxes(const OwWorld *w);
/* The state now, OW_STRIDE numbers per box. */
void ow_read(const OwWorld *w, double *state);
/* The contacts of the state now: they act in the next step, and say which boxes touch the ground
   (ow_touching: 1 when this pass made a box–plane contact joint for the box). */
void ow_collide(OwWorld *w);
const int *ow_touching(const OwWorld *w);
/* Every hinge's motor: target velocity vel[i] (rad/s) for box i's hinge (vel[0] unused), F_max. */
void ow_drive(OwWorld *w, const double *vel);
/* dWorldStep (not QuickStep) by dt; 0 when ODE ran out of memory. */
int ow_step(OwWorld *w, double dt);
/* Each hinge's anchors' distance (ODE's hinges are soft and stretch); 0 for the root. */
void ow_stretch(const OwWorld *w, double *out);
/* Contact points made so far; ODE's warnings (e.g. "LCP internal error", which do not stop a step)
   while this world stepped, and the first one's text. */
long ow_contact_points(const OwWorld *w);
int ow_messages(const OwWorld *w);
const char *ow_first_message(const OwWorld *w);

#endif
