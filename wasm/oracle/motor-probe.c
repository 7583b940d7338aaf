/*
 * motor-probe: what an ODE hinge motor does in the authors' world (world CFM
 * 0.01, ERP 0.015, dWorldStep at 1 ms), measured rather than assumed
 * (docs/oracle.md, "The motor").
 *
 * One 1 m cube of mass M hinged to the static world through its centre about
 * z, no gravity, no contacts. Printed, one JSON line per measurement:
 *  - "load": a constant external torque T against a motor of target v; once
 *    steady, the speed error v − ω and the motor's torque (dJointFeedback):
 *    a motor row with CFM c is a damper of gain 1/c, T = (v − ω)/c, up to FMax;
 *  - "kick": one step from rest, the torque of the first step;
 *  - "limit": the motor driving into a stop at 0.75π with FMax; once steady,
 *    how far past the stop the hinge sits (a stop row is a spring of
 *    k = ERP/(h·CFM) against the motor's FMax, which ODE adds as an explicit torque).
 *
 *   motor-probe [--cfm X] [--erp X] [--mass M] [--dt H]
 */
#include <ode/ode.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double cfm = 0.01, erp = 0.015, mass = 1, h = 0.001;

typedef struct {
  dWorldID world;
  dBodyID body;
  dJointID hinge;
  dJointFeedback fb;
} Rig;

static void rig(Rig *r, double lo, double hi) {
  r->world = dWorldCreate();
  dWorldSetGravity(r->world, 0, 0, 0);
  dWorldSetCFM(r->world, cfm);
  dWorldSetERP(r->world, erp);
  r->body = dBodyCreate(r->world);
  dMass m;
  dMassSetBoxTotal(&m, mass, 1, 1, 1);
  dBodySetMass(r->body, &m);
  r->hinge = dJointCreateHinge(r->world, 0);
  dJointAttach(r->hinge, r->body, 0);
  dJointSetHingeAnchor(r->hinge, 0, 0, 0);
  dJointSetHingeAxis(r->hinge, 0, 0, 1);
  dJointSetHingeParam(r->hinge, dParamLoStop, lo);
  dJointSetHingeParam(r->hinge, dParamHiStop, hi);
  dJointSetHingeParam(r->hinge, dParamFudgeFactor, 0.3);
  dJointSetFeedback(r->hinge, &r->fb);
}

static void motor(Rig *r, double vel, double fmax) {
  dJointSetHingeParam(r->hinge, dParamVel, vel);
  dJointSetHingeParam(r->hinge, dParamFMax, fmax);
}

int main(int argc, char **argv) {
  for (int i = 1; i + 1 < argc; i += 2) {
    double v = atof(argv[i + 1]);
    if (strcmp(argv[i], "--cfm") == 0) cfm = v;
    else if (strcmp(argv[i], "--erp") == 0) erp = v;
    else if (strcmp(argv[i], "--mass") == 0) mass = v;
    else if (strcmp(argv[i], "--dt") == 0) h = v;
    else {
      fprintf(stderr, "usage: motor-probe [--cfm X] [--erp X] [--mass M] [--dt H]\n");
      return 2;
    }
  }
  dInitODE();
  double I = mass / 6; /* a cube's moment about an axis through its centre */
  printf("{\"probe\":\"setup\",\"cfm\":%g,\"erp\":%g,\"dt\":%g,\"mass\":%g,\"inertia\":%g,\"gainPredicted\":%g,\"stopStiffnessPredicted\":%g}\n",
         cfm, erp, h, mass, I, 1 / cfm, erp / (h * cfm));

  /* steady speed under a constant opposing load, target 2 rad/s */
  const double fmaxes[] = {100, 1000};
  const double loads[] = {0, 10, 50, 90, 100, 200, 500, 900, 990, 1100};
  for (int a = 0; a < 2; a++) {
    for (unsigned k = 0; k < sizeof loads / sizeof *loads; k++) {
      Rig r;
      rig(&r, -dInfinity, dInfinity);
      double v = 2, T = loads[k];
      for (int s = 0; s < 5000; s++) {
        motor(&r, v, fmaxes[a]);
        dBodyAddTorque(r.body, 0, 0, -T);
        dWorldStep(r.world, h);
      }
      double w = dBodyGetAngularVel(r.body)[2];
      double tm = r.fb.t1[2];
      printf("{\"probe\":\"load\",\"fmax\":%g,\"target\":%g,\"load\":%g,\"omega\":%.6g,\"error\":%.6g,\"motorTorque\":%.6g,\"gain\":%.6g}\n",
             fmaxes[a], v, T, w, v - w, tm, fabs(v - w) > 1e-12 ? tm / (v - w) : 0);
      dWorldDestroy(r.world);
    }
  }

  /* one step from rest: the implicit damper moves the body only part of the way */
  const double targets[] = {0.1, 1, 10, 100};
  for (int a = 0; a < 2; a++) {
    for (unsigned k = 0; k < sizeof targets / sizeof *targets; k++) {
      Rig r;
      rig(&r, -dInfinity, dInfinity);
      motor(&r, targets[k], fmaxes[a]);
      dWorldStep(r.world, h);
      double w = dBodyGetAngularVel(r.body)[2];
      double tm = r.fb.t1[2];
      double predicted = fmin(fmaxes[a], targets[k] / (cfm + h / I)); /* τ = (v − ω')/c, ω' = h τ / I */
      printf("{\"probe\":\"kick\",\"fmax\":%g,\"target\":%g,\"omega\":%.6g,\"motorTorque\":%.6g,\"torquePredicted\":%.6g,\"gain\":%.6g}\n",
             fmaxes[a], targets[k], w, tm, predicted, tm / (targets[k] - w));
      dWorldDestroy(r.world);
    }
  }

  /* driving into a stop: how far past it the soft stop lets the motor push */
  for (int a = 0; a < 2; a++) {
    Rig r;
    double stop = 0.75 * M_PI;
    rig(&r, -stop, stop);
    for (int s = 0; s < 20000; s++) {
      motor(&r, 5, fmaxes[a]);
      dWorldStep(r.world, h);
    }
    double angle = dJointGetHingeAngle(r.hinge);
    printf("{\"probe\":\"limit\",\"fmax\":%g,\"stop\":%.6g,\"angle\":%.6g,\"pastStop\":%.6g,\"pastStopPredicted\":%.6g,\"omega\":%.3g}\n",
           fmaxes[a], stop, angle, angle - stop, fmaxes[a] * h * cfm / erp, dBodyGetAngularVel(r.body)[2]);
    dWorldDestroy(r.world);
  }
  dCloseODE();
  return 0;
}
