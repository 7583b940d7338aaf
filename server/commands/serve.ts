/** `upright serve`: the dashboard and the API. */
import { DEFAULT_DB, UsageError, command, intOption, workersOption } from './common.ts';

export default command({
  name: 'serve',
  help: [
    'serve the dashboard and API (default http://127.0.0.1:3000);',
    'builds the client first when it is missing or stale; imports',
    'public/gallery.json.gz into an empty archive on its first start',
  ],
  options: {
    host: { type: 'string', value: 'H', help: 'the address to listen on (default 127.0.0.1; beyond loopback it needs UPRIGHT_TOKEN)' },
    port: { type: 'string', value: 'P', help: 'the port (default 3000)' },
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    workers: { type: 'string', value: 'W', help: 'threads of the local pool (default: one per core)' },
    'no-build': { type: 'boolean', help: 'do not build the client' },
    'no-gallery': { type: 'boolean', help: 'do not import the gallery' },
  },
  async run(values) {
    const port = intOption(values.port, 'port', 3000, 0, 65535);
    const workers = workersOption(values.workers);
    const db = values.db ?? DEFAULT_DB;
    const { createServer, DEFAULT_CLIENT_DIR } = await import('../app.ts');
    const { DEFAULT_GALLERY } = await import('../gallery.ts');
    const { ensureClientBuilt } = await import('../build-client.ts');
    if (!values['no-build']) {
      try {
        await ensureClientBuilt(DEFAULT_CLIENT_DIR);
      } catch (e) {
        // the API and the runs matter more than the pages: serve them anyway
        process.stderr.write(`upright: the client build failed, serving the API only: ${(e as Error).message}\n`);
      }
    }
    let server;
    try {
      server = await createServer({ db, host: values.host ?? '127.0.0.1', port, workers, gallery: values['no-gallery'] ? null : DEFAULT_GALLERY });
    } catch (e) {
      throw new UsageError((e as Error).message);
    }
    process.stderr.write(`upright: serving ${server.url} (archive ${db})\n`);
    const shutdown = () => {
      process.stderr.write('upright: shutting down; running runs resume on the next start\n');
      server.close().then(() => process.exit(0));
    };
    process.on('SIGINT', shutdown);
    process.on('SIGTERM', shutdown);
  },
});
