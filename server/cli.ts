/**
 * `./bin/upright <command>`. Each command is a module of server/commands/
 * that declares its options; this file parses them, writes the usage from
 * the declarations, and turns bad input into a message and exit code 2.
 */
import { parseArgs } from 'node:util';
import { GenomeError } from '../shared/genome.ts';
import { PRESET_NAMES, PRESETS } from '../shared/evolution.ts';
import { type Command, DEFAULT_DB, UsageError } from './commands/common.ts';
import { COMMANDS } from './commands/index.ts';

/** The command's name, arguments and options as its usage shows them, for one of its forms. */
function synopsis(c: Command, form?: 1): string[] {
  const parts = [c.name, ...(form === undefined && c.args ? [c.args] : [])];
  for (const [name, o] of Object.entries(c.options)) {
    if (o.form !== form) continue;
    const flag = o.type === 'boolean' ? `--${name}` : `--${name} ${o.value ?? 'VALUE'}`;
    parts.push(`${o.required ? flag : `[${flag}]`}${o.multiple ? '...' : ''}`);
  }
  return parts;
}

const HELP_COLUMN = 40;
/** Where an option's help starts in `help COMMAND`, after the two-space indent. */
const OPTION_COLUMN = 24;
const WIDTH = 110;

/** A usage entry: the synopsis, broken between options and continued under the first one, then what it does. */
function entry(parts: readonly string[], help: readonly string[]): string[] {
  const indent = ' '.repeat(parts[0].length + 3);
  const heads: string[] = [];
  let cur = `  ${parts[0]}`;
  for (const p of parts.slice(1)) {
    if (cur.length + 1 + p.length > WIDTH) {
      heads.push(cur);
      cur = indent + p;
    } else cur += ` ${p}`;
  }
  heads.push(cur);
  const pad = ' '.repeat(HELP_COLUMN);
  if (heads.length === 1 && cur.length + 2 <= HELP_COLUMN && help.length) return [cur.padEnd(HELP_COLUMN) + help[0], ...help.slice(1).map((h) => pad + h)];
  return [...heads, ...help.map((h) => pad + h)];
}

/** The forms of a command: one, or two when some option is of the second (gallery --import). */
const formsOf = (c: Command) => (Object.values(c.options).some((o) => o.form === 1) ? [undefined, 1 as const] : [undefined]);

export function usage(): string {
  const lines = ['usage: upright <command> [options]', '', 'commands:'];
  for (const c of COMMANDS) {
    for (const f of formsOf(c)) lines.push(...entry(synopsis(c, f), f === 1 ? (c.formHelp ?? []) : c.help));
  }
  lines.push(...entry(['help', '[COMMAND]'], ["this text, or a command's options one by one (also: upright COMMAND --help)"]));
  lines.push('', `presets: ${PRESET_NAMES.map((p) => `${p} (${PRESETS[p].description})`).join('\n         ')}`, `default database: ${DEFAULT_DB}`);
  return lines.join('\n');
}

function commandUsage(c: Command): string {
  const lines = formsOf(c).map((f, i) => `${i === 0 ? 'usage:' : '      '} upright ${synopsis(c, f).join(' ')}`);
  lines.push('', ...[...c.help, ...(c.formHelp ?? [])].map((h) => `  ${h}`), '', 'options:');
  for (const [name, o] of Object.entries(c.options)) {
    const flag = o.type === 'boolean' ? `--${name}` : `--${name} ${o.value ?? 'VALUE'}`;
    const text = `${o.help}${o.multiple ? ' (repeatable)' : ''}`;
    // a flag too long for its column gets its help on the next line, so the two never run together
    if (flag.length + 2 > OPTION_COLUMN) lines.push(`  ${flag}`, `  ${''.padEnd(OPTION_COLUMN)}${text}`);
    else lines.push(`  ${flag.padEnd(OPTION_COLUMN)}${text}`);
  }
  return lines.join('\n');
}

function find(name: string): Command {
  const c = COMMANDS.find((x) => x.name === name);
  if (!c) throw new UsageError(`unknown command "${name}"\n${usage()}`);
  return c;
}

async function main(argv: string[]): Promise<void> {
  const [cmd, ...rest] = argv;
  if (cmd === undefined || cmd === 'help' || cmd === '--help' || cmd === '-h') {
    process.stdout.write((cmd === 'help' && rest.length ? commandUsage(find(rest[0])) : usage()) + '\n');
    return;
  }
  const c = find(cmd);
  // `upright evolve --help` as `upright help evolve` (no command declares a --help of its own)
  if (rest.some((a) => a === '--help' || a === '-h') && !('help' in c.options)) {
    process.stdout.write(commandUsage(c) + '\n');
    return;
  }
  // parseArgs is given only what it reads of each option; the rest is for the usage
  const options = Object.fromEntries(Object.entries(c.options).map(([k, o]) => [k, { type: o.type, multiple: o.multiple ?? false }]));
  const { values, positionals } = parseArgs({ args: rest, options, allowPositionals: true, strict: true });
  if (!c.args && positionals.length) throw new UsageError(`${c.name} takes no positional arguments (got "${positionals[0]}")`);
  await c.run(values as never, positionals);
}

// A reader that stops early (`| head`) closes the pipe: stop quietly, as Unix tools do, instead of
// dying on an unhandled EPIPE. Output to stdout is finished, so the command exits 0 at once; a closed
// stderr only loses messages nobody reads (an evolution goes on, and its archive says how it went).
process.stdout.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code === 'EPIPE') process.exit(0);
  throw e;
});
process.stderr.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code !== 'EPIPE') throw e;
});

main(process.argv.slice(2)).catch((e: unknown) => {
  const parse = (e as { code?: string })?.code?.startsWith?.('ERR_PARSE_ARGS') === true;
  const known = e instanceof UsageError || e instanceof GenomeError || parse;
  // parseArgs' own message says what is wrong; say where the right options are listed
  const hint = parse && process.argv[2] ? ` (upright ${process.argv[2]} --help lists its options)` : '';
  process.stderr.write(`upright: ${known ? (e as Error).message + hint : (e as Error)?.stack ?? String(e)}\n`);
  process.exit(known ? 2 : 1);
});
