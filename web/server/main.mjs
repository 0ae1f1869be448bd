#!/usr/bin/env node
// `npm start` server: node web/server/main.mjs [--port N] [--host H] [--data DIR] [--no-live]
//   [--cli PATH]. Serves the viewer and examples/data/, and (unless --no-live) runs the match
// simulator `rigstream simulate --live --seconds 0 --out <data>/live` so /live follows a live
// game; the simulator is stopped when the server exits.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRigServer } from './server.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

function parseArgs(argv) {
  const opts = { port: Number(process.env.PORT || 8080), host: '127.0.0.1', data: path.join(root, 'examples', 'data'),
    live: true, cli: process.env.RIGSTREAM_CLI || path.join(root, 'build', 'rigstream'), log: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => { if (i + 1 >= argv.length) usage(`${a} needs a value`); return argv[++i]; };
    if (a === '--port') opts.port = Number(value());
    else if (a === '--host') opts.host = value();
    else if (a === '--data') opts.data = path.resolve(value());
    else if (a === '--cli') opts.cli = path.resolve(value());
    else if (a === '--no-live') opts.live = false;
    else if (a === '--log') opts.log = true;
    else usage(`unknown option ${a}`);
  }
  if (!Number.isInteger(opts.port) || opts.port < 0 || opts.port > 65535) usage('--port must be 0..65535');
  return opts;
}

function usage(message) {
  process.stderr.write(`rigstream server: ${message}\nusage: node web/server/main.mjs [--port N] [--host H] [--data DIR] [--cli PATH] [--no-live] [--log]\n`);
  process.exit(2);
}

function startSimulator(opts) {
  const liveDir = path.join(opts.data, 'live');
  if (!fs.existsSync(opts.cli)) {
    process.stderr.write(`rigstream server: ${opts.cli} not found: no live game (build it with tools/native-build.sh build)\n`);
    return null;
  }
  fs.rmSync(liveDir, { recursive: true, force: true }); // a previous run's stream would look live
  fs.mkdirSync(liveDir, { recursive: true });
  // --seconds 0: play until stopped; --window: the manifest lists only the newest 2 minutes.
  const child = spawn(opts.cli, ['simulate', '--live', '--seconds', '0', '--window', '120', '--out', liveDir],
    { stdio: ['ignore', 'ignore', 'inherit'] });
  child.on('exit', (code, signal) => {
    if (!stopping) process.stderr.write(`rigstream server: live simulator exited (${signal || code})\n`);
  });
  child.on('error', (err) => process.stderr.write(`rigstream server: cannot start the simulator: ${err.message}\n`));
  return child;
}

let stopping = false;
const opts = parseArgs(process.argv.slice(2));
const server = createRigServer({ root, dataDir: opts.data, log: opts.log ? (line) => process.stderr.write(`${line}\n`) : null });
const simulator = opts.live ? startSimulator(opts) : null;

function stop() {
  if (stopping) return;
  stopping = true;
  if (simulator && simulator.exitCode === null) simulator.kill('SIGTERM');
  server.close(() => process.exit(0));
  setTimeout(() => process.exit(0), 2000).unref();
}
process.on('SIGINT', stop);
process.on('SIGTERM', stop);
process.on('exit', () => { if (simulator && simulator.exitCode === null) simulator.kill('SIGTERM'); });

server.on('error', (err) => {
  process.stderr.write(`rigstream server: ${err.message}\n`);
  if (simulator) simulator.kill('SIGTERM');
  process.exit(1);
});
server.listen(opts.port, opts.host, () => {
  const { port } = server.address();
  const base = `http://${opts.host}:${port}`;
  process.stdout.write(`rigstream viewer (recorded example): ${base}/\n`);
  if (simulator) process.stdout.write(`rigstream viewer (live simulated game): ${base}/live  (= ${base}/?src=/examples/data/live/manifest.json)\n`);
  if (fs.existsSync(path.join(opts.data, 'clips'))) process.stdout.write(`motion-capture clips: ${base}/?src=/examples/data/clips/<name>/manifest.json\n`);
  process.stdout.write('press Ctrl+C to stop\n');
});
