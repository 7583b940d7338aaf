/** Every command of `./bin/upright`, in the order the usage lists them. */
import type { Command } from './common.ts';
import evaluate from './evaluate.ts';
import evolve from './evolve.ts';
import exportCommand from './export.ts';
import gallery from './gallery.ts';
import phenotype from './phenotype.ts';
import random from './random.ts';
import report from './report.ts';
import resume from './resume.ts';
import runs from './runs.ts';
import serve from './serve.ts';
import stats from './stats.ts';
import trace from './trace.ts';
import worker from './worker.ts';

export const COMMANDS: readonly Command[] = [random, evaluate, phenotype, evolve, resume, worker, serve, gallery, stats, runs, exportCommand, report, trace];
