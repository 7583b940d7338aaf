/**
 * The gait panel: the gait class (shared/gait.ts) and the figures that decide
 * it, which limbs touch the ground when (one row per limb), the head height
 * against the threshold (1 − δ)·z0 of the fitness, and the gait figures of
 * the result. Drawn from the replay's recorded traces up to the current
 * step; the class is final once the replay has passed every step (until
 * then it reads "…" and the figures are those so far).
 */
import { byTestId } from '../common/dom.ts';
import type { LimbType } from '../../shared/genome.ts';
import type { EvaluationResult } from '../../shared/simulate.ts';
import type { GaitSummary } from '../../shared/gait.ts';
import type { Replay } from './replay.ts';

const TYPE_COLOUR: Record<LimbType, string> = { HEAD: '#c000c0', TORSO: '#6b6b6b', LIMB: '#1c9a3e' };
const TYPE_LETTER: Record<LimbType, string> = { HEAD: 'H', TORSO: 'T', LIMB: 'L' };
const ROW = 11;
const LEFT = 34;
const TRACE_H = 96;
const GAP = 22;

export class GaitPanel {
  private readonly canvas: HTMLCanvasElement;
  private readonly figures: HTMLElement;
  private readonly gaitClass: HTMLElement;
  private readonly classFigures: HTMLElement;
  private readonly types: readonly LimbType[];

  constructor(root: HTMLElement, types: readonly LimbType[]) {
    this.types = types;
    root.innerHTML = `
      <h2>Gait</h2>
      <p class="gait-class">class <strong data-testid="gait-class" data-gait="">…</strong> <span class="muted" data-testid="gait-class-note"></span></p>
      <dl class="gait-figures" data-testid="gait-class-figures"></dl>
      <canvas class="gait-canvas" data-testid="gait-canvas"></canvas>
      <dl class="gait-figures" data-testid="gait-figures"></dl>`;
    this.canvas = root.querySelector('canvas')!;
    this.figures = byTestId('gait-figures', root);
    this.gaitClass = byTestId('gait-class', root);
    this.classFigures = byTestId('gait-class-figures', root);
    this.canvas.style.height = `${this.height()}px`;
  }

  private height(): number {
    return 14 + this.types.length * ROW + GAP + TRACE_H + 16;
  }

  draw(replay: Replay, result: EvaluationResult): void {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const cssW = Math.max(120, this.canvas.clientWidth);
    const cssH = this.height();
    if (this.canvas.width !== Math.round(cssW * dpr) || this.canvas.height !== Math.round(cssH * dpr)) {
      this.canvas.width = Math.round(cssW * dpr);
      this.canvas.height = Math.round(cssH * dpr);
    }
    const ctx = this.canvas.getContext('2d')!;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, cssW, cssH);
    ctx.font = '9px system-ui, sans-serif';
    ctx.textBaseline = 'middle';

    const plotW = cssW - LEFT - 6;
    const total = Math.max(1, replay.totalSteps);
    const xOf = (s: number) => LEFT + (s / total) * plotW;
    const now = replay.step;
    const n = this.types.length;

    // contact timeline
    const top = 14;
    ctx.fillStyle = '#555';
    ctx.fillText('ground contact', LEFT, 6);
    ctx.fillStyle = 'rgba(0,0,0,0.06)';
    ctx.fillRect(LEFT, top, xOf(replay.settleSteps) - LEFT, n * ROW);
    for (let i = 0; i < n; i++) {
      const y = top + i * ROW;
      ctx.fillStyle = TYPE_COLOUR[this.types[i]];
      ctx.fillText(`${i} ${TYPE_LETTER[this.types[i]]}`, 2, y + ROW / 2);
      let start = -1;
      for (let s = 0; s <= now + 1; s++) {
        const on = s <= now && replay.contacts[s * n + i] === 1;
        if (on && start < 0) start = s;
        else if (!on && start >= 0) {
          const x0 = xOf(start);
          ctx.fillRect(x0, y + 1, Math.max(1, xOf(s) - x0), ROW - 2);
          start = -1;
        }
      }
    }

    // head height against the threshold
    const t0 = top + n * ROW + GAP;
    const threshold = replay.threshold;
    const z0 = replay.z0;
    let maxH = z0 ?? 0;
    for (let s = 0; s <= now; s++) maxH = Math.max(maxH, replay.headHeight[s]);
    maxH = Math.max(0.05, maxH * 1.15);
    const yOf = (h: number) => t0 + TRACE_H - (Math.max(0, h) / maxH) * TRACE_H;
    ctx.fillStyle = '#555';
    ctx.fillText(`head height (max ${maxH.toFixed(2)} m)`, LEFT, t0 - 8);
    ctx.strokeStyle = '#bbb';
    ctx.lineWidth = 1;
    ctx.strokeRect(LEFT, t0, plotW, TRACE_H);
    if (threshold !== null) {
      ctx.setLineDash([4, 3]);
      ctx.strokeStyle = '#d2382b';
      ctx.beginPath();
      ctx.moveTo(xOf(replay.settleSteps), yOf(threshold));
      ctx.lineTo(LEFT + plotW, yOf(threshold));
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = '#d2382b';
      ctx.fillText('(1−δ)z0', 2, yOf(threshold));
    }
    ctx.strokeStyle = TYPE_COLOUR.HEAD;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (let s = 0; s <= now; s++) {
      const x = xOf(s);
      const y = yOf(replay.headHeight[s]);
      if (s === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    }
    ctx.stroke();

    // now
    ctx.strokeStyle = '#222';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(xOf(now) + 0.5, top);
    ctx.lineTo(xOf(now) + 0.5, t0 + TRACE_H);
    ctx.stroke();
    ctx.fillStyle = '#555';
    ctx.fillText('0 s', LEFT, t0 + TRACE_H + 8);
    const end = `${replay.totalSeconds.toFixed(1)} s`;
    ctx.fillText(end, LEFT + plotW - ctx.measureText(end).width, t0 + TRACE_H + 8);

    this.drawFigures(result, replay);
    this.drawClass(replay.gaitSummary(), replay.complete);
  }

  private drawClass(g: GaitSummary, complete: boolean): void {
    const name = complete ? g.class : '…';
    if (this.gaitClass.textContent !== name) {
      this.gaitClass.textContent = name;
      this.gaitClass.dataset.gait = complete ? g.class : '';
      const note = byTestId('gait-class-note', this.gaitClass.parentElement!);
      note.textContent = complete ? '' : '(when the replay has passed every step; the figures so far)';
    }
    const pct = (x: number) => `${(100 * x).toFixed(1)} %`;
    const pair = g.pair.length ? g.pair.join(' + ') : '—';
    const rows: [string, string, string][] = [
      ['head on top', pct(g.headHighest), 'share of scored steps with the head the highest box (by its centre); a biped needs ≥ 80 %'],
      ['on ≤ 2 limbs only', pct(g.limbsOnly), 'share of grounded steps with only LIMB boxes on the ground, at most two; a biped needs ≥ 80 %'],
      [`carried by ${pair}`, pct(g.carried), 'share of grounded steps whose ground set is within the two limbs most often on the ground; a biped needs ≥ 80 %'],
      ['… on both / one alone', `${pct(g.pairBoth)} / ${pct(g.pairSingle)}`, 'of the grounded steps: both limbs of the pair down and nothing else, or one of them alone; a biped that steps stands on one alone in turn (these decide no class)'],
      ['torso or head down', pct(g.bodyDown), 'share of grounded steps with the torso or the head on the ground; a crawler has ≥ 50 %'],
      ['airborne', pct(g.airborne), 'share of scored steps with nothing on the ground; a hopper has ≥ 30 %'],
      ['torso turned over', String(g.torsoFlips), 'times the torso turned over; a biped 0, a tumbler ≥ 2'],
      ['travelled', `${(g.bodyLength > 0 ? g.distance / g.bodyLength : 0).toFixed(1)} body lengths`, `net horizontal head displacement ${g.distance.toFixed(2)} m over the body length ${g.bodyLength.toFixed(2)} m (the initial pose's largest horizontal extent); under one: a stander`],
      ['head low at the end', g.lastQuarterBelow ? 'the last quarter' : g.endsBelow ? 'the last step' : 'no', 'the head below (1 − δ)·z0 through the last quarter (a toppler), or at the last step (a toppler if counted < 50 %)'],
    ];
    const html = rows.map(([k, v, t]) => `<dt title="${t}">${k}</dt><dd>${v}</dd>`).join('');
    if (this.classFigures.innerHTML !== html) this.classFigures.innerHTML = html;
  }

  private drawFigures(r: EvaluationResult, replay: Replay): void {
    const g = r.gait;
    const pct = (x: number) => `${(100 * x).toFixed(1)} %`;
    const rows: [string, string, string][] = [
      ['steps counted', pct(g.headAboveFraction), "share of scored steps the fitness counted: the head at or above (1 − δ)·z0 and, where the run's fitness has them, its rules on footing, the head on top and a step's motion"],
      ['limbs touched', String(g.limbsTouched), 'distinct limbs that touched the ground while scored'],
      ['two-limb support', pct(g.twoLimbSupportFraction), 'share of scored steps on at most two LIMB contacts and no torso or head contact'],
      ['head speed', `${g.headSpeed.toFixed(3)} m/s`, 'net horizontal head displacement per scored second'],
      ['distance', `${g.distance.toFixed(3)} m`, 'net horizontal head displacement'],
      ['mean head height', `${g.meanHeadHeightRatio.toFixed(3)} z0`, 'mean head height over z0'],
      ['z0', replay.z0 === null ? '—' : `${replay.z0.toFixed(3)} m`, 'head height when scoring starts'],
    ];
    const html = rows.map(([k, v, t]) => `<dt title="${t}">${k}</dt><dd>${v}</dd>`).join('');
    if (this.figures.innerHTML !== html) this.figures.innerHTML = html;
  }
}
