#!/usr/bin/env node
// `npm start` server: node web/server/main.mjs [options] (usage() lists them). Serves the viewer
// and examples/data/, and (unless --no-live) runs the match simulator
// `rigstream simulate --live --seconds 0 --out <data>/live/run-<id>` (restarted in a new run folder
// when it dies, relayed to <data>/live/manifest.json by live.mjs) so /live follows a live game. With
// --dir PATH it also serves a producer's folder of segment files at /dir/, listed by
// `rigstream manifest PATH --watch` (restarted if it dies). Children stop when the server exits.
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { createRigServer } from './server.mjs';
import { superviseChild } from './child.mjs';
import { LiveFolder } from './folder.mjs';
import { LiveRelay } from './live.mjs';

const SIMULATOR_MAX_RESTARTS = 5;    // in a row; a run that lasted a minute resets the count

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const USAGE = `usage: node web/server/main.mjs [--port N] [--host H] [--data DIR] [--cli PATH] [--no-live] [--log]
         [--live-segment S] [--trust-proxy ADDR[,ADDR]]
         [--dir PATH [--dir-end-after S] [--dir-latency S] [--dir-poll-ms N]]
  --live-segment S    seconds per segment of the live simulated game (the simulator's default: 1)
  --trust-proxy ADDR  reverse proxies (e.g. 127.0.0.1 for tools/nginx-cache.sh) whose X-Real-IP
                      header names the client, for the per-client cap of event streams
  --dir PATH          serve a producer's folder of segment files (seg_<startFrame>.json, no manifest)
                      at /dir/ as a live stream, listed by \`rigstream manifest PATH --watch\`
  --dir-end-after S   end that stream (endList true) after S seconds without a new file
                      (default 30; 0: only when the server stops or PATH/manifest.json
                      is ended by \`rigstream manifest PATH --end\`)
  --dir-latency S     target latency written into its manifest (the player's default otherwise)
  --dir-poll-ms N     how often the watcher looks at the folder (its default otherwise)`;

function parseArgs(argv) {
  const opts = { port: Number(process.env.PORT || 8080), host: '127.0.0.1', data: path.join(root, 'examples', 'data'),
    live: true, cli: process.env.RIGSTREAM_CLI || path.join(root, 'build', 'rigstream'), log: false,
    dir: null, dirEndAfter: 30, dirLatency: null, dirPollMs: null, liveSegment: null, trustProxy: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => { if (i + 1 >= argv.length) usage(`${a} needs a value`); return argv[++i]; };
    if (a === '--port') opts.port = Number(value());
    else if (a === '--host') opts.host = value();
    else if (a === '--data') opts.data = path.resolve(value());
    else if (a === '--cli') opts.cli = path.resolve(value());
    else if (a === '--no-live') opts.live = false;
    else if (a === '--log') opts.log = true;
    else if (a === '--live-segment') opts.liveSegment = number(a, value(), 0.1, 60);
    else if (a === '--trust-proxy') opts.trustProxy = value().split(',').map((v) => v.trim()).filter(Boolean);
    else if (a === '--dir') opts.dir = path.resolve(value());
    else if (a === '--dir-end-after') opts.dirEndAfter = number(a, value(), 0, 86400);
    else if (a === '--dir-latency') opts.dirLatency = number(a, value(), 0.1, 600);
    else if (a === '--dir-poll-ms') opts.dirPollMs = number(a, value(), 10, 60000);
    else if (a === '--help' || a === '-h') { process.stdout.write(`${USAGE}\n`); process.exit(0); }
    else usage(`unknown option ${a}`);
  }
  if (!Number.isInteger(opts.port) || opts.port < 0 || opts.port > 65535) usage('--port must be 0..65535');
  return opts;
}

function number(option, text, min, max) {
  const v = Number(text);
  if (!Number.isFinite(v) || v < min || v > max) usage(`${option} must be a number in [${min}, ${max}], not ${JSON.stringify(text)}`);
  return v;
}

function usage(message) {
  process.stderr.write(`rigstream server: ${message}\n${USAGE}\n`);
  process.exit(2);
}

const report = (line) => process.stderr.write(`rigstream server: ${line}\n`);

function startSimulator(opts) {
  const liveDir = path.join(opts.data, 'live');
  if (!fs.existsSync(opts.cli)) {
    report(`${opts.cli} not found: no live game (build it with tools/native-build.sh build)`);
    return null;
  }
  fs.rmSync(liveDir, { recursive: true, force: true }); // a previous run's stream would look live
  fs.mkdirSync(liveDir, { recursive: true });
  const relay = new LiveRelay({ dir: liveDir, report });
  relay.start();
  const segment = opts.liveSegment === null ? [] : ['--segment', String(opts.liveSegment)];
  // --seconds 0: play until stopped; --window: the manifest lists only the newest 2 minutes.
  // Each start gets a new run folder, so a restart never rewrites a segment URL.
  const child = superviseChild({ name: 'live simulator', command: opts.cli, report, restart: true,
    maxRestarts: SIMULATOR_MAX_RESTARTS, onGiveUp: () => relay.end(),
    args: () => ['simulate', '--live', '--seconds', '0', '--window', '120', ...segment, '--out', relay.newRun()] });
  return { stop: async () => { await child.stop(); relay.stop(); }, kill: () => child.kill() };
}

// --dir needs a folder and a CLI with `manifest`: both are checked before anything starts.
function startFolder(opts) {
  let stat = null;
  try { stat = fs.statSync(opts.dir); } catch { /* reported below */ }
  if (!stat || !stat.isDirectory()) usage(`--dir ${opts.dir}: not a folder`);
  const help = fs.existsSync(opts.cli) ? spawnSync(opts.cli, ['manifest', '--help'], { encoding: 'utf8', timeout: 10000 }) : null;
  if (!help || help.status !== 0) {
    report(`--dir needs \`rigstream manifest\`, which ${opts.cli} ${help ? 'does not have' : 'is not there to run'} (rebuild: tools/native-build.sh build, or pass --cli)`);
    process.exit(2);
  }
  const folder = new LiveFolder({ cli: opts.cli, dir: fs.realpathSync(opts.dir), urlPath: '/dir/', report,
    endAfterSeconds: opts.dirEndAfter, pollMs: opts.dirPollMs, targetLatency: opts.dirLatency });
  folder.start();
  return folder;
}

const opts = parseArgs(process.argv.slice(2));
const liveFolder = opts.dir ? startFolder(opts) : null;
const server = createRigServer({ root, dataDir: opts.data, cli: fs.existsSync(opts.cli) ? opts.cli : null, trustProxy: opts.trustProxy,
  folder: liveFolder ? { dir: liveFolder.dir, ready: (ms) => liveFolder.ready(ms) } : null,
  log: opts.log ? (line) => process.stderr.write(`${new Date().toISOString()} ${line}\n`) : null });
const simulator = opts.live ? startSimulator(opts) : null;

let stopping = false;
// Children first (the watcher writes its final manifest), then the server; at most 5 s.
async function stop() {
  if (stopping) return;
  stopping = true;
  setTimeout(() => process.exit(0), 5000).unref();
  await Promise.all([liveFolder?.stop(), simulator?.stop()]);
  server.close(() => process.exit(0));
}
process.on('SIGINT', stop);
process.on('SIGTERM', stop);
process.on('exit', () => { liveFolder?.kill(); simulator?.kill(); });

server.on('error', (err) => {
  report(err.message);
  process.exit(1);
});
server.listen(opts.port, opts.host, () => {
  const { port } = server.address();
  const base = `http://${opts.host}:${port}`;
  if (liveFolder) {
    const end = opts.dirEndAfter > 0 ? `ends after ${opts.dirEndAfter} s without a new file` : 'live until the server stops';
    process.stdout.write(`rigstream viewer (folder ${opts.dir}, ${end}): ${base}/  (= ${base}/?src=/dir/manifest.json)\n`);
    process.stdout.write(`rigstream viewer (recorded example): ${base}/?src=/examples/data/recorded/manifest.json\n`);
  } else {
    process.stdout.write(`rigstream viewer (recorded example): ${base}/\n`);
  }
  if (simulator) process.stdout.write(`rigstream viewer (live simulated game): ${base}/live  (= ${base}/?src=/examples/data/live/manifest.json)\n`);
  if (fs.existsSync(path.join(opts.data, 'clips'))) process.stdout.write(`motion-capture clips: ${base}/?src=/examples/data/clips/<name>/manifest.json\n`);
  process.stdout.write('press Ctrl+C to stop\n');
});
