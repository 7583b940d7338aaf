/**
 * Playback controls and keyboard shortcuts: play/pause, restart, speed,
 * the timeline (scrubbing seeks the replay), and the overlay toggles.
 *
 *   space  play / pause       r  restart        + / −  faster / slower
 *   ← / →  back / on 1 s      shift + ← / →  one step     Home / End  start / end
 */
import { byTestId } from '../common/dom.ts';
import type { Overlays } from './scene.ts';
import { type Player, SPEEDS, type Speed } from './player.ts';
import { formatSpeed } from './hud.ts';

export class Controls {
  readonly overlays: { -readonly [K in keyof Overlays]: Overlays[K] } = { damage: true, contacts: true, axes: false };
  private readonly playButton: HTMLButtonElement;
  private readonly speedSelect: HTMLSelectElement;
  private readonly timeline: HTMLInputElement;
  private readonly timeLabel: HTMLElement;
  private dragging = false;

  constructor(
    root: HTMLElement,
    private readonly player: Player,
  ) {
    const r = player.replay;
    root.innerHTML = `
      <button type="button" data-testid="play" title="play / pause (space)"></button>
      <button type="button" data-testid="restart" title="restart (r)">⟲ restart</button>
      <label title="faster / slower (+ / −)">speed
        <select data-testid="speed">${SPEEDS.map((s) => `<option value="${s}">${formatSpeed(s)}</option>`).join('')}</select>
      </label>
      <input type="range" data-testid="timeline" min="0" max="${r.totalSteps}" step="1" value="0"
        aria-label="simulated time" title="scrub (← / →, shift for one step)">
      <span class="time" data-testid="timeline-time"></span>
      <span class="toggles">
        <label><input type="checkbox" data-testid="toggle-damage" checked> damage shading</label>
        <label><input type="checkbox" data-testid="toggle-contacts" checked> ground contacts</label>
        <label><input type="checkbox" data-testid="toggle-axes"> joint axes</label>
      </span>
      <span class="keys">space play · r restart · + − speed · ← → scrub</span>`;
    const q = <T extends HTMLElement>(id: string) => byTestId<T>(id, root);
    this.playButton = q('play');
    this.speedSelect = q('speed');
    this.timeline = q('timeline');
    this.timeLabel = q('timeline-time');

    this.playButton.addEventListener('click', () => player.toggle());
    q('restart').addEventListener('click', () => player.restart());
    this.speedSelect.addEventListener('change', () => {
      const v = this.speedSelect.value;
      player.setSpeed((v === 'max' ? 'max' : Number(v)) as Speed);
      this.speedSelect.blur(); // so + / − and arrows keep working as shortcuts
    });
    this.timeline.addEventListener('pointerdown', () => (this.dragging = true));
    window.addEventListener('pointerup', () => (this.dragging = false));
    this.timeline.addEventListener('input', () => void player.seek(Number(this.timeline.value)));
    for (const k of ['damage', 'contacts', 'axes'] as const) {
      const box = q<HTMLInputElement>(`toggle-${k}`);
      box.addEventListener('change', () => (this.overlays[k] = box.checked));
    }
    window.addEventListener('keydown', (e) => this.onKey(e));
    // a clicked button or box keeps no focus, so space and the arrows stay shortcuts rather than pressing it again
    root.addEventListener('click', (e) => {
      const t = e.target as HTMLElement;
      if (t instanceof HTMLButtonElement || (t instanceof HTMLInputElement && t.type === 'checkbox')) t.blur();
    });
  }

  private onKey(e: KeyboardEvent): void {
    const t = e.target as HTMLElement | null;
    if (t && (t.tagName === 'TEXTAREA' || (t.tagName === 'INPUT' && (t as HTMLInputElement).type === 'text'))) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const p = this.player;
    const second = Math.max(1, Math.round(1 / p.replay.dt));
    switch (e.key) {
      case ' ':
        p.toggle();
        break;
      case 'r':
      case 'R':
        p.restart();
        break;
      case '+':
      case '=':
        p.nudgeSpeed(1);
        break;
      case '-':
      case '_':
        p.nudgeSpeed(-1);
        break;
      case 'ArrowLeft':
        void p.seek(p.position - (e.shiftKey ? 1 : second));
        break;
      case 'ArrowRight':
        void p.seek(p.position + (e.shiftKey ? 1 : second));
        break;
      case 'Home':
        void p.seek(0);
        break;
      case 'End':
        void p.seek(p.replay.totalSteps);
        break;
      default:
        return;
    }
    // the shortcut replaces the focused control's own handling (a button's space click, a range's arrows)
    e.preventDefault();
  }

  /** Reflects the player's state; called every frame. */
  update(): void {
    const p = this.player;
    const label = p.playing ? '❚❚ pause' : p.replay.finished ? '▶ replay' : '▶ play';
    if (this.playButton.textContent !== label) this.playButton.textContent = label;
    if (this.speedSelect.value !== String(p.speed)) this.speedSelect.value = String(p.speed);
    if (!this.dragging) this.timeline.value = String(p.position);
    this.timeLabel.textContent = `${(p.position * p.replay.dt).toFixed(2)} s`;
  }
}
