/**
 * The viewer's stage where WebGL is missing: the creature drawn with the 2D
 * canvas (../common/sketch.ts), from the 3D camera's starting side, following
 * the creature. Everything else of the viewer (the replay, its check against
 * the archive, the gait panel, the HUD, the controls) is the same: only the
 * drawing differs.
 */
import type { Phenotype } from '../../shared/develop.ts';
import { drawSketch, sketchCentre, sketchExtent } from '../common/sketch.ts';
import { type Overlays, type Pose, damageShade } from './scene.ts';

/** What main.ts draws on: the three.js CreatureScene, or this. */
export interface Stage {
  readonly frames: number;
  draw(pose: Pose, overlays: Overlays, changed: boolean): boolean;
}

/** Whether this browser gives a page WebGL at all (without leaving a context behind). */
export function webglAvailable(): boolean {
  try {
    const gl = document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
    if (!gl) return false;
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return true;
  } catch {
    return false;
  }
}

export class FlatScene implements Stage {
  frames = 0;
  private scale = 0;
  private focus: [number, number, number] | null = null;
  private resized = true;
  private readonly resizeObserver: ResizeObserver;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly body: Phenotype,
  ) {
    this.resizeObserver = new ResizeObserver(() => (this.resized = true));
    this.resizeObserver.observe(canvas);
  }

  draw(pose: Pose, overlays: Overlays, changed: boolean): boolean {
    if (!changed && !this.resized) return false;
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(1, this.canvas.clientWidth);
    const h = Math.max(1, this.canvas.clientHeight);
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return false;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const limbs = this.body.limbs;
    const centre = sketchCentre(limbs, pose.state);
    // framed on the first pose with room to sprawl, then following the creature
    if (this.focus === null || this.resized) this.scale = Math.min(w, h) / (2 * Math.max(0.4, 1.6 * sketchExtent(limbs, pose.state, centre)));
    this.focus = centre;
    drawSketch(ctx, w, h, limbs, pose.state, {
      focus: centre,
      scale: this.scale,
      shade: overlays.damage ? limbs.map((_, i) => damageShade(pose.damageByLimb[i] ?? 0)) : undefined,
      touching: overlays.contacts ? pose.touching : undefined,
    });
    this.resized = false;
    this.frames++;
    return true;
  }

  dispose(): void {
    this.resizeObserver.disconnect();
  }
}
