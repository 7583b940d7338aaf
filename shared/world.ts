/**
 * A creature's world, built as every evaluation starts it (the testbed's
 * initWorld()): buildWorld() makes a world with its gravity, step, solver
 * settings and ground; addCreature() builds a developed body's boxes and
 * hinges into it. Nothing here steps the world: Simulation (simulate.ts) does,
 * alone in a world of its own or with others in a shared one (world-batch.ts).
 */
import type { SimParams } from './params.ts';
import type { Phenotype } from './develop.ts';
import type { LimbMass } from './fitness.ts';
import type { Rapier } from './engine.ts';
import { type Quat, type Vec3, qmul, quatFromTo } from './geometry.ts';

/** A box's mass under the world's mass law (MODEL.md §1b: the authors' (l + w + h) / 3 kg). */
export function boxMass(size: readonly number[], sim: Pick<SimParams, 'density' | 'massLaw'>): number {
  const [x, y, z] = size;
  return sim.massLaw === 'authors' ? (x + y + z) / 3 : sim.density * x * y * z;
}

export function limbMasses(body: Phenotype, sim: Pick<SimParams, 'density' | 'massLaw'>): LimbMass[] {
  return body.limbs.map((l) => {
    const [x, y, z] = l.size;
    const mass = boxMass(l.size, sim);
    return { type: l.type, mass, inertia: [(mass * (y * y + z * z)) / 12, (mass * (x * x + z * z)) / 12, (mass * (x * x + y * y)) / 12] };
  });
}

export type RapierWorld = InstanceType<Rapier['World']>;
export type RigidBody = InstanceType<Rapier['RigidBody']>;
export type RevoluteJoint = InstanceType<Rapier['RevoluteImpulseJoint']>;

/**
 * A world as every evaluation starts: gravity, timestep, solver settings and
 * the ground, a fixed 2000 m × 1 m × 2000 m box whose top is y = 0.
 * groundGroups: the ground's collision groups when the world holds several
 * creatures (it must touch every one); absent, Rapier's default (all).
 */
export function buildWorld(R: Rapier, sim: SimParams, groundGroups?: number): RapierWorld {
  const world = new R.World({ x: 0, y: -sim.gravity, z: 0 });
  world.timestep = sim.dt;
  world.integrationParameters.numSolverIterations = sim.solverIterations;
  if (sim.contactNaturalFrequency !== undefined) world.integrationParameters.contact_natural_frequency = sim.contactNaturalFrequency;
  const ground = world.createRigidBody(R.RigidBodyDesc.fixed().setTranslation(0, -0.5, 0));
  const groundDesc = R.ColliderDesc.cuboid(1000, 0.5, 1000).setFriction(sim.friction);
  if (sim.restitution !== undefined) groundDesc.setRestitution(sim.restitution);
  if (groundGroups !== undefined) groundDesc.setCollisionGroups(groundGroups);
  world.createCollider(groundDesc, ground);
  return world;
}

/** A creature's Rapier objects: one body per limb, and the hinge to its parent (null for the root). */
export interface CreatureBodies {
  readonly bodies: readonly RigidBody[];
  readonly joints: readonly (RevoluteJoint | null)[];
}

/**
 * Builds a developed body's boxes and hinges into world, in limb order.
 * groups: its colliders' collision groups when it shares the world with
 * other creatures; absent, Rapier's default (all).
 */
export function addCreature(
  R: Rapier,
  world: RapierWorld,
  body: Phenotype,
  masses: readonly LimbMass[],
  sim: SimParams,
  groups?: number,
): CreatureBodies {
  const bodies: RigidBody[] = [];
  const joints: (RevoluteJoint | null)[] = [];
  const lift = sim.dropHeight ?? 0;
  for (const [i, limb] of body.limbs.entries()) {
    const [px, py, pz] = limb.position;
    const [qx, qy, qz, qw] = limb.rotation;
    const rb = world.createRigidBody(
      R.RigidBodyDesc.dynamic().setTranslation(px, lift ? py + lift : py, pz).setRotation({ x: qx, y: qy, z: qz, w: qw }).setCanSleep(false),
    );
    const desc = R.ColliderDesc.cuboid(limb.half[0], limb.half[1], limb.half[2]).setFriction(sim.friction);
    // a box's inertia follows from its shape and mass either way
    if (sim.massLaw === 'authors') desc.setMass(masses[i].mass);
    else desc.setDensity(sim.density);
    if (sim.restitution !== undefined) desc.setRestitution(sim.restitution);
    if (groups !== undefined) desc.setCollisionGroups(groups);
    world.createCollider(desc, rb);
    bodies.push(rb);
  }
  const v = (a: Vec3) => ({ x: a[0], y: a[1], z: a[2] });
  const q = (a: Quat) => ({ x: a[0], y: a[1], z: a[2], w: a[3] });
  for (const limb of body.limbs) {
    if (limb.parent < 0) {
      joints.push(null);
      continue;
    }
    const parent = body.limbs[limb.parent];
    // Joint frames whose x is the hinge axis and which coincide in the initial pose, so the angle starts at 0.
    const frame2 = quatFromTo([1, 0, 0], limb.axis);
    const rel: Quat = qmul([-parent.rotation[0], -parent.rotation[1], -parent.rotation[2], parent.rotation[3]], limb.rotation);
    const frame1 = qmul(rel, frame2);
    const data = R.JointData.revolute(v(limb.anchorParent), v(limb.anchorChild), { x: 1, y: 0, z: 0 });
    const joint = world.createImpulseJoint(data, bodies[limb.parent], bodies[limb.index], true) as RevoluteJoint;
    joint.setLocalFrame1(v(limb.anchorParent), q(frame1));
    joint.setLocalFrame2(v(limb.anchorChild), q(frame2));
    joint.setContactsEnabled(false);
    joint.setLimits(limb.limits[0], limb.limits[1]);
    joint.configureMotorModel(R.MotorModel.ForceBased);
    joint.setMotorMaxForce(sim.maxMotorForce);
    joint.configureMotorVelocity(0, sim.motorGain);
    joints.push(joint);
  }
  return { bodies, joints };
}
