/**
 * Which Host headers the server answers (421 otherwise), so that a web page
 * cannot read it through DNS rebinding: the page's requests would carry its own
 * host name. Loopback servers answer to loopback names and their own address.
 * Beyond loopback also to any IP address (a page served from an address cannot
 * be rebound), this machine's name, the bound name, and the names allowed
 * explicitly (UPRIGHT_HOSTS); a name under which other people reach the server
 * (a DNS name, a proxy's) must be listed there.
 */
import type { RequestHandler } from 'express';
import { isIP } from 'node:net';
import { hostname } from 'node:os';
import { HttpError } from '../errors.ts';

export function hostPolicy(bound: string, extra: readonly string[] = []): { test(hostHeader: string): boolean; names: string } {
  const loopback = bound === 'localhost' || bound === '::1' || /^127\.\d+\.\d+\.\d+$/.test(bound);
  const names = new Set(['localhost', '127.0.0.1', '[::1]', bound.includes(':') ? `[${bound}]` : bound]);
  if (!loopback) {
    names.delete('0.0.0.0');
    names.delete('[::]');
    for (const n of [hostname(), ...extra]) if (n.trim()) names.add(n.trim().toLowerCase());
  }
  const list = [...names].join(', ') + (loopback ? '' : ' and IP addresses (more names: UPRIGHT_HOSTS)');
  return {
    names: list,
    test(hostHeader: string) {
      const name = hostHeader.replace(/:\d+$/, '').toLowerCase();
      if (names.has(name)) return true;
      return !loopback && (isIP(name) === 4 || (name.startsWith('[') && name.endsWith(']') && isIP(name.slice(1, -1)) === 6));
    },
  };
}

export function hostCheck(bound: string, extra: readonly string[]): RequestHandler {
  const allowed = hostPolicy(bound, extra);
  return (req, _res, next) => {
    const hostHeader = req.headers.host ?? '';
    if (!allowed.test(hostHeader)) {
      return next(new HttpError(421, `this server answers only to ${allowed.names}, not to Host "${hostHeader.slice(0, 100)}"`, 'Host'));
    }
    next();
  };
}
