/**
 * The three.js view of one creature: a box per limb in the paper's colours
 * (head magenta, torso white, limbs green) darkening with the limb's damage
 * so far, a metre grid with labelled distances, shadows, optional contact
 * marks and hinge axes, and a camera that follows the creature while
 * leaving the orbit (angle, distance) to the user.
 *
 * It draws poses it is given; it holds no reference to the simulation.
 * Axes are Rapier's: y is up.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { Phenotype } from '../../shared/develop.ts';
import type { LimbType } from '../../shared/genome.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { GroundGrid, GroundLabels } from './ground.ts';

export const LIMB_COLOURS: Record<LimbType, number> = { HEAD: 0xff00ff, TORSO: 0xffffff, LIMB: 0x21b84a };
export const SKY = 0xcfdbe8;

export interface Pose {
  readonly state: Float64Array;
  readonly touching: Uint8Array;
  /** Unweighted damage per limb so far (FitnessResult.damageByLimb). */
  readonly damageByLimb: readonly number[];
}

export interface Overlays {
  readonly damage: boolean;
  readonly contacts: boolean;
  readonly axes: boolean;
}

/**
 * How dark a limb gets for its damage: d / (d + 1), at most 85 %. Raw damage
 * (impulse units over θ) has no natural top, so the shade saturates instead
 * of being scaled to the worst limb, which would make one knock look fatal.
 */
export function damageShade(d: number): number {
  return d > 0 ? (0.85 * d) / (d + 1) : 0;
}

const CAMERA_OFFSET = new THREE.Vector3(1.5, 0.9, 1.9);
/**
 * Fraction of the way the camera closes on the creature per 1/60 s of wall
 * time (smooths scrub jumps). By time, not per frame: at a software
 * renderer's few frames a second a fast creature would otherwise outrun it.
 */
const FOLLOW = 0.12;
/** Most wall time (ms) one frame catches up on: the first frame after a pause still glides to a scrubbed pose, not jumps. */
const FOLLOW_MAX_GAP_MS = 100;

export class CreatureScene {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  /** Frames drawn so far. */
  frames = 0;

  private readonly meshes: THREE.Mesh<THREE.BoxGeometry, THREE.MeshStandardMaterial>[] = [];
  private readonly baseColours: THREE.Color[] = [];
  private readonly marks: THREE.Mesh[] = [];
  /** Hinge axes: a rod per joint, a child of the limb mesh, since the axis is fixed in the limb's frame. */
  private readonly axes: THREE.Mesh[] = [];
  private readonly light: THREE.DirectionalLight;
  private readonly grid: GroundGrid;
  private readonly labels: GroundLabels;
  private readonly focus = new THREE.Vector3();
  private readonly masses: number[];
  private placed = false;
  /** Wall time of the last camera move (ms), for the follow rate. */
  private followedAt = 0;
  private following = false;
  private resized = true;
  private readonly resizeObserver: ResizeObserver;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly body: Phenotype,
  ) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.scene.background = new THREE.Color(SKY);
    // the haze ends the world before the grid (±30 m around the creature) does
    this.scene.fog = new THREE.Fog(SKY, 14, 28);

    this.camera = new THREE.PerspectiveCamera(45, 1, 0.02, 200);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = true;
    this.controls.maxPolarAngle = Math.PI * 0.495; // stay above the ground
    this.controls.minDistance = 0.3;
    this.controls.maxDistance = 40;

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8a80, 1.4));
    this.light = new THREE.DirectionalLight(0xffffff, 2.2);
    this.light.castShadow = true;
    this.light.shadow.mapSize.set(1024, 1024); // ±4 m at 1024 px: ~8 mm a texel, enough for limbs of 1 cm and up
    const sc = this.light.shadow.camera;
    sc.left = sc.bottom = -4;
    sc.right = sc.top = 4;
    sc.near = 0.5;
    sc.far = 25;
    this.light.shadow.bias = -0.0005;
    this.scene.add(this.light, this.light.target);

    // pushed back in depth so the grid lines and labels drawn on it never fight it
    const groundMaterial = new THREE.MeshStandardMaterial({ color: 0xf1efe9, roughness: 1, polygonOffset: true, polygonOffsetFactor: 2, polygonOffsetUnits: 2 });
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400), groundMaterial);
    ground.rotation.x = -Math.PI / 2;
    ground.receiveShadow = true;
    this.scene.add(ground);
    this.grid = new GroundGrid();
    this.labels = new GroundLabels();
    this.scene.add(this.grid.object, this.labels.object);

    const markGeometry = new THREE.CircleGeometry(1, 20).rotateX(-Math.PI / 2);
    const markMaterial = new THREE.MeshBasicMaterial({ color: 0xff3b1f, transparent: true, opacity: 0.7, depthWrite: false });
    // drawn over the boxes: a hinge sits at the face where two limbs meet, half inside them
    const axisMaterial = new THREE.MeshBasicMaterial({ color: 0xff8c00, depthTest: false, transparent: true, opacity: 0.9 });
    const edgeMaterial = new THREE.LineBasicMaterial({ color: 0x2b2b2b, transparent: true, opacity: 0.55 });
    for (const limb of body.limbs) {
      const colour = new THREE.Color(LIMB_COLOURS[limb.type]);
      const geometry = new THREE.BoxGeometry(limb.size[0], limb.size[1], limb.size[2]);
      const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: colour.clone(), roughness: 0.55, metalness: 0 }));
      mesh.castShadow = mesh.receiveShadow = true;
      mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry), edgeMaterial));
      if (limb.parent >= 0) {
        const len = Math.max(0.1, 3 * Math.max(limb.half[1], limb.half[2]));
        const rod = new THREE.Mesh(new THREE.CylinderGeometry(0.007, 0.007, len, 8), axisMaterial);
        rod.position.set(limb.anchorChild[0], limb.anchorChild[1], limb.anchorChild[2]);
        rod.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3(limb.axis[0], limb.axis[1], limb.axis[2]).normalize());
        rod.renderOrder = 2;
        rod.visible = false;
        mesh.add(rod);
        this.axes.push(rod);
      }
      this.meshes.push(mesh);
      this.baseColours.push(colour);
      this.scene.add(mesh);
      const mark = new THREE.Mesh(markGeometry, markMaterial);
      // sized to the limb's footprint so a small foot gets a small mark
      mark.scale.setScalar(Math.max(0.02, Math.min(0.06, Math.min(limb.half[0], limb.half[2]) * 1.2)));
      mark.renderOrder = 1;
      mark.visible = false;
      this.marks.push(mark);
      this.scene.add(mark);
    }
    this.masses = body.limbs.map((l) => l.size[0] * l.size[1] * l.size[2]);

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(canvas);
    this.resize();
  }

  resize(): void {
    const w = Math.max(1, this.canvas.clientWidth);
    const h = Math.max(1, this.canvas.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.resized = true;
  }

  /** Mass-weighted centre of the limbs (boxes of one density). */
  private centre(state: Float64Array, out: THREE.Vector3): THREE.Vector3 {
    let m = 0;
    out.set(0, 0, 0);
    for (let i = 0; i < this.meshes.length; i++) {
      const o = i * STATE_STRIDE;
      out.x += state[o] * this.masses[i];
      out.y += state[o + 1] * this.masses[i];
      out.z += state[o + 2] * this.masses[i];
      m += this.masses[i];
    }
    return out.multiplyScalar(1 / m);
  }

  private readonly tmpV = new THREE.Vector3();
  private readonly tmpC = new THREE.Vector3();
  private readonly axisX = new THREE.Vector3();
  private readonly axisY = new THREE.Vector3();
  private readonly axisZ = new THREE.Vector3();

  /** Poses every limb and overlay from the state; moves the camera after the creature. */
  private update(pose: Pose, overlays: Overlays): void {
    const s = pose.state;
    for (let i = 0; i < this.meshes.length; i++) {
      const o = i * STATE_STRIDE;
      const mesh = this.meshes[i];
      mesh.position.set(s[o], s[o + 1], s[o + 2]);
      mesh.quaternion.set(s[o + 3], s[o + 4], s[o + 5], s[o + 6]);
      const shade = overlays.damage ? damageShade(pose.damageByLimb[i] ?? 0) : 0;
      mesh.material.color.copy(this.baseColours[i]).multiplyScalar(1 - shade);

      const mark = this.marks[i];
      mark.visible = overlays.contacts && pose.touching[i] === 1;
      if (mark.visible) {
        // under the box's lowest corner, where it meets the ground
        const h = this.body.limbs[i].half;
        this.axisX.set(1, 0, 0).applyQuaternion(mesh.quaternion);
        this.axisY.set(0, 1, 0).applyQuaternion(mesh.quaternion);
        this.axisZ.set(0, 0, 1).applyQuaternion(mesh.quaternion);
        this.tmpV
          .copy(mesh.position)
          .addScaledVector(this.axisX, -Math.sign(this.axisX.y) * h[0])
          .addScaledVector(this.axisY, -Math.sign(this.axisY.y) * h[1])
          .addScaledVector(this.axisZ, -Math.sign(this.axisZ.y) * h[2]);
        mark.position.set(this.tmpV.x, 0.002, this.tmpV.z);
      }
    }

    for (const rod of this.axes) rod.visible = overlays.axes;

    const c = this.centre(s, this.tmpC);
    if (!this.placed) {
      this.placed = true;
      this.focus.copy(c);
      this.controls.target.copy(c);
      // more than the radius: room for the creature to sprawl or fall without leaving the view
      const size = Math.max(0.6, 1.4 * this.extent(c));
      this.camera.position.copy(c).addScaledVector(CAMERA_OFFSET, size);
      this.followedAt = performance.now();
    } else {
      const now = performance.now();
      const frames = Math.min(now - this.followedAt, FOLLOW_MAX_GAP_MS) / (1000 / 60);
      this.followedAt = now;
      const d = this.tmpV.copy(c).sub(this.focus);
      this.following = d.lengthSq() > 1e-8; // still more than 0.1 mm to close: keep drawing
      d.multiplyScalar(1 - (1 - FOLLOW) ** frames);
      this.focus.add(d);
      this.controls.target.add(d);
      this.camera.position.add(d);
    }
    this.light.target.position.copy(this.focus);
    this.light.position.copy(this.focus).add(this.tmpV.set(3, 7, 2));
    this.grid.follow(this.focus.x, this.focus.z);
    this.labels.follow(this.focus.x, this.focus.z);
  }

  /** Radius of a sphere around the starting pose's centre holding every limb (m): frames the creature at the start. */
  private extent(centre: THREE.Vector3): number {
    let r = 0;
    for (const l of this.body.limbs) {
      const d = Math.hypot(l.position[0] - centre.x, l.position[1] - centre.y, l.position[2] - centre.z);
      r = Math.max(r, d + Math.hypot(l.half[0], l.half[1], l.half[2]));
    }
    return r;
  }

  /**
   * Draws a frame if anything visible changed: the pose or overlays
   * (`changed`), the user's orbit, the canvas size, or the follow camera still
   * closing in. A paused replay costs nothing, which matters with a software
   * renderer. Returns whether it drew.
   */
  draw(pose: Pose, overlays: Overlays, changed: boolean): boolean {
    const orbited = this.controls.update();
    if (!changed && !orbited && !this.following && !this.resized) return false;
    this.update(pose, overlays);
    this.renderer.render(this.scene, this.camera);
    this.resized = false;
    this.frames++;
    return true;
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
  }
}
