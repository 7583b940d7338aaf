/**
 * The heads-up display over the canvas: simulated time, phase, speed and
 * the score parts as they accumulate — A (head-height-weighted travel), D
 * (damage) and f = A / (1 + μD) — read from Simulation.result() between steps.
 */
import { byTestId } from '../common/dom.ts';
import type { EvaluationResult } from '../../shared/simulate.ts';
import type { Replay } from './replay.ts';
import type { Speed } from './player.ts';

export function formatSpeed(s: Speed): string {
  return s === 'max' ? 'max' : `${s}×`;
}

const fmt = (x: number) => (x === 0 ? '0' : Math.abs(x) < 1e-3 || Math.abs(x) >= 1e4 ? x.toExponential(3) : x.toPrecision(5));

export class Hud {
  private readonly el: Record<'time' | 'phase' | 'speed' | 'area' | 'damage' | 'fitness' | 'flags', HTMLElement>;

  constructor(root: HTMLElement) {
    root.innerHTML = `
      <div class="hud-row"><span class="hud-time" data-testid="hud-time"></span><span class="hud-speed" data-testid="hud-speed"></span></div>
      <div class="hud-row hud-phase" data-testid="hud-phase"></div>
      <dl class="hud-score">
        <dt title="head-height-weighted travel (m²)">A</dt><dd data-testid="hud-area"></dd>
        <dt title="damage (after the head factor, the exempt feet and the scale)">D</dt><dd data-testid="hud-damage"></dd>
        <dt title="fitness f = A / (1 + μ D)">f</dt><dd data-testid="hud-fitness"></dd>
      </dl>
      <div class="hud-flags" data-testid="hud-flags"></div>`;
    const q = (id: string) => byTestId(`hud-${id}`, root);
    this.el = {
      time: q('time'),
      phase: q('phase'),
      speed: q('speed'),
      area: q('area'),
      damage: q('damage'),
      fitness: q('fitness'),
      flags: q('flags'),
    };
  }

  update(replay: Replay, result: EvaluationResult, speed: Speed, mode: string): void {
    this.el.time.textContent = `t ${replay.seconds.toFixed(2)} / ${replay.totalSeconds.toFixed(2)} s`;
    this.el.speed.textContent = formatSpeed(speed);
    const phase = replay.finished ? (replay.step < replay.totalSteps ? 'ended early' : 'finished') : replay.step < replay.settleSteps ? 'settling (not scored yet)' : 'scoring';
    this.el.phase.textContent = `step ${replay.step} / ${replay.totalSteps} · ${phase}${mode ? ` · ${mode}` : ''}`;
    this.el.area.textContent = fmt(result.area);
    this.el.damage.textContent = fmt(result.damage);
    this.el.fitness.textContent = fmt(result.fitness);
    // Simulation.result() reports 0 for a flagged evaluation; say why. Unflagged notes say why it ended early (endsOffFeet).
    this.el.flags.textContent = result.flags.length ? `flagged: ${result.flags.join(', ')} — ${result.notes.join('; ')}` : result.notes.join('; ');
  }
}
