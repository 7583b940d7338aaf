/** A creature fixture of tests/fixtures/NAME.json: the archived genome, its evaluation parameters and score. */
import { readFileSync } from 'node:fs';
import { parseGenome } from '../../shared/genome.ts';
import { evaluationParamsSchema } from '../../shared/params.ts';

export function loadFixture(name: string) {
  const fx = JSON.parse(readFileSync(new URL(`../fixtures/${name}.json`, import.meta.url), 'utf8'));
  return { fx, genome: parseGenome(fx.genome), params: evaluationParamsSchema.parse(fx.evaluation) };
}
