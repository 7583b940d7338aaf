/** A WorkerPool thread (./pool.ts): evaluates the jobs it is sent several per Rapier world, with one engine per Rapier build. */
import { serveBatchedJobs } from './pool.ts';

serveBatchedJobs();
