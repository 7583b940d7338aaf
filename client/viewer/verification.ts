/**
 * The replay's verdict on the page: data-testid="replay-status" reads
 * `replaying` until the replay first ends, then `verified` (every recorded
 * score part has the replayed bits), `mismatch`, or `replayed` (nothing was
 * recorded to check against). data-testid="replay-score" holds the replayed
 * fitness at full precision; the table shows recorded and replayed values side
 * by side, so a mismatch can be read off the page.
 */
import { byTestId } from '../common/dom.ts';
import type { EvaluationResult } from '../../shared/simulate.ts';
import { type Comparison, type ScoreParts, compareScores, float64Bits } from './verify.ts';

export class VerificationPanel {
  private readonly status: HTMLElement;
  private readonly score: HTMLElement;
  private readonly table: HTMLElement;
  private readonly note: HTMLElement;
  comparison: Comparison | null = null;

  constructor(
    root: HTMLElement,
    private readonly expected: ScoreParts | null,
    private readonly source: string,
  ) {
    root.innerHTML = `
      <h2>Replay</h2>
      <p><span class="status" data-testid="replay-status">replaying</span>
         fitness <code data-testid="replay-score"></code></p>
      <p class="note" data-testid="replay-note">${expected ? `checked against the ${source} when the replay ends` : `the ${source} carries no score to check against`}</p>
      <table class="scores" data-testid="score-table"></table>`;
    this.status = byTestId('replay-status', root);
    this.score = byTestId('replay-score', root);
    this.table = byTestId('score-table', root);
    this.note = byTestId('replay-note', root);
    this.renderTable(null);
  }

  /** While the check runs ahead of the picture: how far it is, and about how long it will take. */
  checking(done: number, total: number, etaSeconds: number | null): void {
    if (this.comparison || !this.expected) return;
    const eta = etaSeconds === null ? '' : `, about ${etaSeconds < 1 ? 'a second' : `${Math.ceil(etaSeconds)} s`} to go`;
    this.note.textContent = `checking against the ${this.source} ahead of the picture: ${Math.floor((100 * done) / total)} %${eta}`;
  }

  /** Records the verdict of a replay that has just ended. */
  ended(result: EvaluationResult): Comparison {
    const c = compareScores(this.expected, result);
    this.comparison = c;
    this.status.textContent = c.verdict;
    this.status.dataset.verdict = c.verdict;
    this.score.textContent = String(result.fitness);
    this.note.textContent =
      c.verdict === 'verified'
        ? `identical to the ${this.source}, bit for bit`
        : c.verdict === 'mismatch'
          ? `differs from the ${this.source}: ${c.rows.filter((r) => !r.same).map((r) => r.name).join(', ')}`
          : `the ${this.source} carries no score to check against`;
    this.renderTable(result);
    return c;
  }

  private renderTable(result: EvaluationResult | null): void {
    const parts = ['fitness', 'area', 'damage'] as const;
    const cell = (x: number | undefined) => (x === undefined ? '—' : `<code title="0x${float64Bits(x)}">${String(x)}</code>`);
    const rows = parts.map((k) => {
      const e = this.expected?.[k];
      const r = result?.[k];
      const same = e !== undefined && r !== undefined ? (this.comparison?.rows.find((x) => x.name === k)?.same ?? false) : null;
      return `<tr data-part="${k}"><th>${k}</th><td data-testid="expected-${k}">${cell(e)}</td><td data-testid="replayed-${k}">${cell(r)}</td><td>${same === null ? '' : same ? '✓' : '✗'}</td></tr>`;
    });
    this.table.innerHTML = `<thead><tr><th></th><th>${this.source}</th><th>replayed</th><th></th></tr></thead><tbody>${rows.join('')}</tbody>`;
  }
}
