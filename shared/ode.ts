/**
 * ODE 0.16.2, the authors' engine, compiled to WebAssembly (wasm/ode/engine.c
 * over wasm/ode/world.c, the same world the native oracle builds): one
 * creature's world per OdeWorld. The caller supplies the module's bytes
 * (Node reads wasm/ode/build/ode-engine.wasm, the browser fetches it), so
 * this file has no platform dependency. The same bytes give the same bits in
 * every JavaScript engine: WebAssembly's arithmetic is IEEE's, and ODE's
 * maths library is inside the module.
 *
 * ODE's source is not in the repository: wasm/ode/build.sh fetches Debian's
 * tarball and builds the module (docs/oracle.md, "ODE as the engine").
 */
import type { SimParams } from './params.ts';
import { STATE_STRIDE } from './kernel.ts';

/** The contact and hinge settings of MODEL.md §1b that SimParams does not carry (wasm/ode/world.h's defaults). */
export const ODE_WORLD = Object.freeze({
  cfm: 0.01,
  erp: 0.015,
  /** A force bound per contact point and friction direction (contact mode 0), N. */
  mu: 1,
  fudge: 0.3,
  maxContacts: 4,
});

/** What a world is built from, per box: a developed limb (shared/develop.ts) with its mass (shared/world.ts); the phenotype's boxes carry the same fields. */
export interface OdeBox {
  /** Full extents (m) along the box's own x, y, z. */
  readonly size: readonly number[];
  /** Under the world's mass law (sim.massLaw). */
  readonly mass: number;
  /** Centre at the start, the creature's lowest point at y = 0 (before the drop). */
  readonly position: readonly number[];
  /** Orientation at the start, quaternion x, y, z, w (Rapier's order; ODE's is w, x, y, z). */
  readonly rotation: readonly number[];
  /** Hinge anchor in this box's frame; axis (unit) in this box's frame. */
  readonly anchorChild: readonly number[];
  readonly axis: readonly number[];
  /** Hinge angle limits (rad), the child's turn about `axis` relative to the parent, 0 in the initial pose. */
  readonly limits: readonly number[];
  /** −1 for the root; otherwise the box this one is hinged to (always a lower index). */
  readonly parent: number;
}

interface OdeExports {
  memory: WebAssembly.Memory;
  _initialize(): void;
  owx_params(): number;
  owx_boxes(): number;
  owx_max_boxes(): number;
  owx_error(): number;
  owx_create(n: number): number;
  owx_state(h: number): number;
  owx_vel(h: number): number;
  owx_touching(h: number): number;
  owx_advance(h: number, dt: number): number;
  owx_contact_points(h: number): number;
  owx_messages(h: number): number;
  owx_destroy(h: number): void;
}

const PARAMS = 12;
const BOX = 20;

/** ODE failed inside a step (its error handler): the instance is discarded, and the creature's evaluation fails. */
export class OdeFailure extends Error {
  override name = 'OdeFailure';
}

function cString(memory: WebAssembly.Memory, ptr: number): string {
  const bytes = new Uint8Array(memory.buffer, ptr);
  let end = 0;
  while (end < bytes.length && bytes[end] !== 0) end++;
  return new TextDecoder().decode(bytes.subarray(0, end));
}

/** One instance of the module. An ODE error poisons it; OdeEngine then makes a new one. */
class Instance {
  broken = false;
  private constructor(readonly x: OdeExports) {}

  private static imports(holder: { inst?: Instance; x?: OdeExports }): WebAssembly.Imports {
    const fail = (what: string): never => {
      if (holder.inst) holder.inst.broken = true;
      throw new OdeFailure(what);
    };
    return {
      env: {
        ode_fatal: (ptr: number) => fail(holder.x ? cString(holder.x.memory, ptr) : 'ODE error'),
        emscripten_notify_memory_growth: () => {},
      },
      // nothing here prints or exits; were it to, the instance would be in an unknown state
      wasi_snapshot_preview1: {
        proc_exit: (code: number) => fail(`ODE exited (${code})`),
        fd_write: () => fail('ODE tried to print'),
        fd_close: () => fail('ODE tried to close a file'),
        fd_seek: () => fail('ODE tried to seek a file'),
      },
    };
  }

  private static made(holder: { inst?: Instance; x?: OdeExports }, exports: WebAssembly.Exports): Instance {
    const x = exports as unknown as OdeExports;
    holder.x = x;
    x._initialize();
    return (holder.inst = new Instance(x));
  }

  static async create(module: WebAssembly.Module): Promise<Instance> {
    const holder = {};
    return Instance.made(holder, (await WebAssembly.instantiate(module, Instance.imports(holder))).exports);
  }

  /** Synchronously: only to replace a poisoned instance (a browser's main thread may refuse it, and says so). */
  static createSync(module: WebAssembly.Module): Instance {
    const holder = {};
    return Instance.made(holder, new WebAssembly.Instance(module, Instance.imports(holder)).exports);
  }
}

export class OdeEngine {
  readonly maxBoxes: number;

  private constructor(
    private readonly module: WebAssembly.Module,
    private instance: Instance,
  ) {
    this.maxBoxes = instance.x.owx_max_boxes();
  }

  static async load(bytes: BufferSource): Promise<OdeEngine> {
    const module = await WebAssembly.compile(bytes);
    return new OdeEngine(module, await Instance.create(module));
  }

  /**
   * A creature's world: its boxes at rest in their poses, lifted by
   * sim.dropHeight, hinges at angle 0; ODE's contacts of that state made.
   */
  world(sim: Pick<SimParams, 'gravity' | 'maxMotorForce' | 'dropHeight'>, boxes: readonly OdeBox[]): OdeWorld {
    if (this.instance.broken) this.instance = Instance.createSync(this.module);
    const inst = this.instance;
    const { x } = inst;
    if (boxes.length < 1 || boxes.length > this.maxBoxes) throw new RangeError(`ODE takes 1 to ${this.maxBoxes} boxes, not ${boxes.length}`);
    const p = new Float64Array(x.memory.buffer, x.owx_params(), PARAMS);
    p.set([sim.gravity, ODE_WORLD.cfm, ODE_WORLD.erp, -1, -1, -1, ODE_WORLD.mu, ODE_WORLD.fudge, sim.maxMotorForce, sim.dropHeight ?? 0, ODE_WORLD.maxContacts, 0]);
    const b = new Float64Array(x.memory.buffer, x.owx_boxes(), BOX * boxes.length);
    for (const [i, box] of boxes.entries()) {
      b.set([...box.size, box.mass, ...box.position, ...box.rotation, ...box.anchorChild, ...box.axis, ...box.limits, box.parent], BOX * i);
    }
    const h = x.owx_create(boxes.length);
    if (!h) throw new RangeError(`ODE refused the creature: ${cString(x.memory, x.owx_error())}`);
    return new OdeWorld(inst, h, boxes.length);
  }
}

/** One creature's ODE world. Step: write the motor targets (vel), advance, read state and touching. */
export class OdeWorld {
  private freed = false;
  private buffer: ArrayBuffer | SharedArrayBuffer | null = null;
  private stateView!: Float64Array;
  private velView!: Float64Array;
  private touchingView!: Int32Array;

  /** @internal */
  constructor(
    private readonly inst: { readonly x: OdeExports; readonly broken: boolean },
    private readonly h: number,
    readonly boxes: number,
  ) {}

  /** Views into the module's memory, made again after it grew. */
  private views(): void {
    const buf = this.inst.x.memory.buffer;
    if (buf === this.buffer) return;
    this.buffer = buf;
    const { x } = this.inst;
    this.stateView = new Float64Array(buf, x.owx_state(this.h), STATE_STRIDE * this.boxes);
    this.velView = new Float64Array(buf, x.owx_vel(this.h), this.boxes);
    this.touchingView = new Int32Array(buf, x.owx_touching(this.h), this.boxes);
  }

  private live(): void {
    if (this.freed) throw new Error('this ODE world has been freed');
    if (this.inst.broken) throw new OdeFailure('ODE failed in another world of this instance');
  }

  /** The state now, STATE_STRIDE numbers per box, into out. */
  readState(out: Float64Array): void {
    this.live();
    this.views();
    out.set(this.stateView);
  }

  /** Whether each box touched the ground (an ODE box–plane contact) in the state now. */
  readTouching(out: Uint8Array): void {
    this.live();
    this.views();
    const t = this.touchingView;
    for (let i = 0; i < this.boxes; i++) out[i] = t[i];
  }

  /** One physics step by dt with each hinge's motor target vel[i] (box i's hinge; vel[0] unused). */
  advance(vel: ArrayLike<number>, dt: number): void {
    this.live();
    this.views();
    const v = this.velView;
    for (let i = 1; i < this.boxes; i++) v[i] = vel[i];
    if (!this.inst.x.owx_advance(this.h, dt)) throw new OdeFailure('dWorldStep failed (out of memory)');
  }

  /** How many warnings ODE has given while stepping this world (e.g. "LCP internal error"): the oracle reports them too. */
  warnings(): number {
    this.live();
    return this.inst.x.owx_messages(this.h);
  }

  free(): void {
    if (this.freed) return;
    this.freed = true;
    // a poisoned instance's heap is not touched again
    if (!this.inst.broken) this.inst.x.owx_destroy(this.h);
  }
}
