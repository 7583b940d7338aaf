/**
 * The command line's declarations (server/commands/) against what is said
 * about them: the usage `upright help` writes from them, and the README's
 * command list.
 */
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { COMMANDS } from '../server/commands/index.ts';

const BIN = join(__dirname, '../bin/upright');
const upright = (args: string[]) => spawnSync(BIN, args, { encoding: 'utf8', timeout: 60_000 });

/** The README's command list: each `./bin/upright NAME ...` line of its "Command line" section, with the options it uses. */
function readmeCommands(): { name: string; options: string[] }[] {
  const readme = readFileSync(join(__dirname, '../README.md'), 'utf8');
  const section = readme.slice(readme.indexOf('## Command line'), readme.indexOf('\n## ', readme.indexOf('## Command line') + 1));
  const block = /```sh\n([\s\S]*?)```/.exec(section)![1];
  return block
    .split('\n')
    .flatMap((line) => line.split('|'))
    .map((part) => /\.\/bin\/upright (\S+)(.*)/.exec(part.replace(/#.*$/, '')))
    .filter((m): m is RegExpExecArray => m !== null)
    .map((m) => ({ name: m[1], options: [...m[2].matchAll(/--([a-z-]+)/g)].map((o) => o[1]) }));
}

describe('the command declarations', () => {
  it('are what `upright help` lists: every command and every option', () => {
    const r = upright(['help']);
    expect(r.status).toBe(0);
    const lines = r.stdout.split('\n');
    for (const c of COMMANDS) {
      // a command's entry: its synopsis lines up to the next command's
      const start = lines.findIndex((l) => l.startsWith(`  ${c.name} `) || l === `  ${c.name}`);
      expect(start, c.name).toBeGreaterThan(0);
      const text = lines.slice(start, start + 12).join('\n');
      for (const o of Object.keys(c.options)) expect(text, `${c.name} --${o}`).toContain(`--${o}`);
      for (const h of c.help) expect(r.stdout, c.name).toContain(h);
    }
  });

  it("give each command its own help, every option with what it does", () => {
    for (const c of COMMANDS) {
      const r = upright(['help', c.name]);
      expect(r.status, c.name).toBe(0);
      for (const [o, spec] of Object.entries(c.options)) {
        expect(r.stdout, `${c.name} --${o}`).toContain(`--${o}`);
        expect(spec.help, `${c.name} --${o}`).not.toBe('');
        // the help generator says "(repeatable)" itself
        if (spec.multiple) expect(spec.help, `${c.name} --${o}`).not.toMatch(/repeatable/);
      }
    }
    expect(upright(['help', 'fly']).status).toBe(2);
  }, 120_000);

  it("match the README's command list: every command is in it, and each line uses only its command's options", () => {
    const listed = readmeCommands();
    const names = new Set(COMMANDS.map((c) => c.name));
    for (const l of listed) {
      expect(names.has(l.name), `README names ./bin/upright ${l.name}, which is no command`).toBe(true);
      const c = COMMANDS.find((x) => x.name === l.name)!;
      for (const o of l.options) expect(Object.keys(c.options), `README: ${l.name} --${o}`).toContain(o);
    }
    for (const c of COMMANDS) expect(listed.map((l) => l.name), `the README's command list lacks ${c.name}`).toContain(c.name);
  });
});
