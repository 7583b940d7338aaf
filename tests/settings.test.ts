import { describe, expect, it } from 'vitest';
import { PRESETS, PRESET_NAMES, applySettings, presetParams } from '../shared/evolution.ts';
import { scheduleFor } from '../shared/params.ts';


describe('evolve --set PATH=VALUE', () => {
  const base = presetParams('paper-b');

  it('overrides nested parameters, reading values as JSON when they parse', () => {
    const p = applySettings(base, ['fitness.variant=authors-code', 'minScore=0.11', 'sim.maxMotorForce=1000', 'minScore=0.2']);
    expect(p.fitness.variant).toBe('authors-code');
    expect(p.minScore).toBe(0.2); // the last setting wins
    expect(p.sim.maxMotorForce).toBe(1000);
    expect(p.population).toBe(base.population);
    expect(base.fitness.variant).toBe('paper'); // the input is not changed
  });

  it('sets null (no screening) and whole objects', () => {
    const p = applySettings(base, ['minScore=null', 'selection={"kind":"fixed-temperature","t0":4,"c":0}']);
    expect(p.minScore).toBeNull();
    expect(p.selection.kind).toBe('fixed-temperature');
  });

  it('sets an optional parameter the run leaves out, and checks it', () => {
    expect(base.sim).not.toHaveProperty('contactNaturalFrequency');
    expect(applySettings(base, ['sim.contactNaturalFrequency=10']).sim.contactNaturalFrequency).toBe(10);
    expect(applySettings(base, ['fitness.maxStepMotion=1']).fitness.maxStepMotion).toBe(1);
    expect(() => applySettings(base, ['sim.contactNaturalFrequency=-1'])).toThrow(/contactNaturalFrequency/);
    expect(() => applySettings(base, ['sim.contactNaturalFrequence=10'])).toThrow(/no parameter "sim.contactNaturalFrequence"/);
  });

  it('rejects unknown paths, malformed settings and invalid values with what is wrong', () => {
    expect(() => applySettings(base, ['fitness.varient=paper'])).toThrow(/no parameter "fitness.varient"/);
    expect(() => applySettings(base, ['population'])).toThrow(/path=value/);
    expect(() => applySettings(base, ['fitness.variant=best'])).toThrow(/variant/);
    expect(() => applySettings(base, ['elite=5000'])).toThrow(/elite must be smaller than population/);
  });
});

describe('POST /api/runs overrides', () => {
  it("a world: the authors' world's physics and printed f_min, the request's overrides on top", async () => {
    const { paramsFromRequest } = await import('../server/runs.ts');
    const { createRunSchema } = await import('../shared/api.ts');
    const p = paramsFromRequest(createRunSchema.parse({ preset: 'paper-b', world: 'authors', maxMotorForce: 500 }));
    expect(p.world).toBe('authors');
    expect(p.minScore).toBe(0.5);
    expect(p.sim.massLaw).toBe('authors');
    expect(p.sim.dt).toBe(0.001);
    expect(p.sim.maxMotorForce).toBe(500);
    expect(p.fitness.strictThreshold).toBe(true);
    expect(createRunSchema.safeParse({ preset: 'paper-b', world: 'mars' }).success).toBe(false);
  });

  it('map each request field onto the stored parameters, the upright rule included', async () => {
    const { paramsFromRequest } = await import('../server/runs.ts');
    const { createRunSchema } = await import('../shared/api.ts');
    const req = createRunSchema.parse({ preset: 'paper-b', fitnessVariant: 'authors-code', mustEndUpright: true, maxMotorForce: 500 });
    const p = paramsFromRequest(req);
    expect(p.fitness.variant).toBe('authors-code');
    expect(p.fitness.mustEndUpright).toBe(true);
    expect(p.sim.maxMotorForce).toBe(500);
    expect(paramsFromRequest(createRunSchema.parse({ preset: 'upright', mustEndUpright: false })).fitness.mustEndUpright).toBe(false);
    expect(paramsFromRequest(createRunSchema.parse({ preset: 'upright' })).fitness.mustEndUpright).toBe(true);
    expect(createRunSchema.safeParse({ preset: 'paper-b', mustEndUpright: 'yes' }).success).toBe(false);
  });
});

describe('preset descriptions', () => {
  // The dashboard shows them beside the form; they once said "3 generations of 2 s evaluations" for
  // generations 0–3 whose last creatures are evaluated for 3.5 s.
  it('say what their parameters are: creatures, elite, generations 0–G and any evaluation lengths given', () => {
    for (const name of PRESET_NAMES) {
      const d = PRESETS[name].description;
      const p = presetParams(name);
      if (/ creatures/.test(d)) expect(d, name).toContain(`${p.population} creatures, elite ${p.elite}, generations 0–${p.generations}`);
      const first = /evaluations of ([\d.]+) s/.exec(d);
      if (first) expect(Number(first[1]), name).toBe(scheduleFor(p.fitness, 0).seconds);
      const growing = /growing ([\d.]+) s a generation \(([\d.]+) s at generation (\d+)\)/.exec(d);
      if (first) expect(growing, `${name}: an evaluation length that grows says so`).not.toBeNull();
      if (growing) {
        expect(Number(growing[1]), name).toBe(p.fitness.perGenerationSeconds);
        expect(Number(growing[3]), name).toBe(p.generations);
        expect(Number(growing[2]), name).toBe(scheduleFor(p.fitness, p.generations).seconds);
      }
    }
  });
});
