#!/usr/bin/env node
// The example apps of examples/, tested the way a user gets them (called by tools/test-js.sh
// after the browser tests):
//   1. builds dist/ when stale, lints the package (publint, attw) and packs it (npm pack);
//   2. makes data with the native CLI (rigstream simulate) and computes references: the native
//      decode (rigstream dump) and the poses Node computes with the packed package;
//   3. copies each example to a temporary folder, points its rigstream dependency at the
//      tarball, installs, builds and serves it (Vite: also its dev server), opens it in
//      headless Chromium and checks what the page reports against the references, and that no
//      page error, console error or failed request happened.
// Prints one line per check (details indented below a failure) and finally "N passed, N failed".
// Exit status 0 when every check passed. Arguments pick apps by name (`run.mjs vite esbuild`);
// RIGSTREAM_KEEP_EXAMPLES=1 keeps the temporary folder.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { run, start, killGroup, tail } from './commands.mjs';
import { serveDirectory, freePort } from './static-server.mjs';
import { launchBrowser, openExample } from './browser.mjs';
import { nativeSummary, compareSummary, missingCopyKeys, compareStates } from './compare.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const cli = process.env.RIGSTREAM_CLI || path.join(root, 'build', 'rigstream');
const started = Date.now();

// Where each app expects its data (it fetches data/segment.json and data/manifest.json next to
// its page) and which pages to open: a folder served by the static server, or the dev server.
const EXAMPLES = [
  { name: 'vite', data: 'public/data', dashboard: true, pages: [{ label: 'vite build', serve: 'dist' }, { label: 'vite dev', dev: true }] },
  { name: 'webpack', data: 'data', pages: [{ label: 'webpack', serve: '.' }] },
  { name: 'esbuild', data: 'data', pages: [{ label: 'esbuild', serve: '.' }] },
  { name: 'importmap', data: 'data', pages: [{ label: 'importmap', serve: '.' }] },
];

// `node tests/examples/run.mjs esbuild vite` tests only those apps (the package checks always run).
const only = process.argv.slice(2);
const chosen = EXAMPLES.filter((example) => !only.length || only.includes(example.name));
const unknown = only.filter((name) => !EXAMPLES.some((example) => example.name === name));
if (unknown.length) {
  console.error(`unknown example ${unknown.join(', ')} (there are ${EXAMPLES.map((e) => e.name).join(', ')})`);
  process.exit(2);
}

// --- reporting

const tally = { passed: 0, failed: 0 };

class CheckFailure extends Error {
  constructor(message, details = []) {
    super(message);
    this.details = details;
  }
}

/** Runs one check; prints its line. Resolves to the body's value, or undefined when it failed. */
async function check(name, body) {
  const t0 = Date.now();
  try {
    const value = await body();
    tally.passed++;
    console.log(`ok   ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
    return value ?? true;
  } catch (error) {
    tally.failed++;
    console.log(`FAIL ${name}: ${error.message}`);
    for (const line of (error.details ?? []).flatMap((detail) => String(detail).split('\n'))) console.log(`       ${line}`);
    return undefined;
  }
}

/** Runs a command and fails the check with its output's tail when it exits non-zero. */
async function mustRun(command, args, options) {
  const result = await run(command, args, options);
  if (!result.ok) throw new CheckFailure(`\`${command} ${args.join(' ')}\` exited with ${result.code}`, tail(result.output));
  return result;
}

// --- the package

const work = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-examples-'));
const children = new Set();
process.on('exit', () => {
  for (const child of children) killGroup(child);
  if (process.env.RIGSTREAM_KEEP_EXAMPLES === '1') console.log(`(kept ${work})`);
  else fs.rmSync(work, { recursive: true, force: true });
});
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => process.exit(130));

async function preparePackage() {
  if (!fs.existsSync(cli)) {
    return check('native CLI present', () => { throw new CheckFailure(`${cli} not found: run tools/native-build.sh build (or set RIGSTREAM_CLI)`); });
  }
  return check('package: dist/ is built (tools/build-wasm.sh --if-stale)',
    () => mustRun('bash', ['tools/build-wasm.sh', '--if-stale'], { cwd: root, timeoutMs: 900000 }));
}

async function lintPackage() {
  const bin = (name) => path.join(root, 'node_modules', '.bin', name);
  if (!fs.existsSync(bin('publint')) || !fs.existsSync(bin('attw'))) {
    await check('package: npm install (publint, attw)', () => mustRun('npm', ['install', '--no-audit', '--no-fund'], { cwd: root }));
  }
  // --strict: a warning is a failure too. Suggestions do not fail; they are printed after the line.
  const linted = await check('package: publint --strict', () => mustRun(bin('publint'), ['--strict'], { cwd: root }));
  const suggestions = linted ? tail(linted.output).filter((line) => !/^(Running publint|Packing files|Linting|All good)/.test(line)) : [];
  for (const line of suggestions) console.log(`       ${line}`);
  // The dashboard's stylesheet is an export without types by nature (CSS): not a module to type.
  await check('package: attw --pack . --profile esm-only',
    () => mustRun(bin('attw'), ['--pack', '.', '--profile', 'esm-only', '--exclude-entrypoints', 'dashboard.css',
      '--format', 'ascii', '--no-emoji', '--no-color'], { cwd: root }));
}

async function packPackage() {
  return check('package: npm pack', async () => {
    const dir = path.join(work, 'pack');
    fs.mkdirSync(dir);
    const result = await mustRun('npm', ['pack', '--json', '--pack-destination', dir], { cwd: root });
    const [info] = JSON.parse(result.stdout);
    const packed = new Set(info.files.map((file) => file.path));
    const missing = exportedFiles().filter((file) => !packed.has(file));
    if (missing.length) throw new CheckFailure(`the tarball lacks files that package.json exports: ${missing.join(', ')}`);
    return path.join(dir, info.filename);
  });
}

// Every file the exports map names (patterns with * left out), as paths inside the package.
function exportedFiles() {
  const { exports } = JSON.parse(fs.readFileSync(path.join(root, 'package.json'), 'utf8'));
  const targets = [];
  const walk = (value) => {
    if (typeof value === 'string') targets.push(value);
    else if (value && typeof value === 'object') Object.values(value).forEach(walk);
  };
  walk(exports);
  return [...new Set(targets.filter((target) => !target.includes('*')).map((target) => target.replace(/^\.\//, '')))];
}

// --- data and references

/** Simulated data: a 4 s stream of 1 s segments; data/segment.json is its second segment. */
async function makeData() {
  return check('data: rigstream simulate', async () => {
    const dir = path.join(work, 'data');
    await mustRun(cli, ['simulate', '--seed', '1', '--seconds', '4', '--segment', '1', '--out', dir]);
    const manifest = JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
    fs.copyFileSync(path.join(dir, manifest.segments[1].uri), path.join(dir, 'segment.json'));
    const first = manifest.segments[0].startFrame, last = manifest.segments.at(-1).endFrame;
    // The frames the apps pose: the stream's first, middle and last (examples/*/main.js).
    const metrics = await mustRun(cli, ['metrics', path.join(dir, 'manifest.json')]);
    return { dir, frames: [first, Math.round((first + last) / 2), last], native: nativeSummary(cli, path.join(dir, 'segment.json')),
      metrics: JSON.parse(metrics.stdout) };
  });
}

/** Poses computed in Node by the packed package (a package of its own with just rigstream). */
async function nodeReference(tarball, data) {
  return check('node: the packed rigstream decodes like the native CLI and poses the stream', async () => {
    const dir = path.join(work, 'node-reference');
    fs.mkdirSync(dir);
    for (const file of ['node-reference.mjs', 'summary.mjs']) fs.copyFileSync(path.join(here, file), path.join(dir, file));
    writePackage(dir, { name: 'rigstream-node-reference', private: true, type: 'module', dependencies: { rigstream: `file:${tarball}` } });
    await npmInstall(dir);
    const result = await mustRun('node', ['node-reference.mjs', data.dir, ...data.frames.map(String)], { cwd: dir, timeoutMs: 60000 });
    const reference = JSON.parse(result.stdout);
    const wrong = compareSummary(reference.summary, data.native);
    if (wrong.length) throw new CheckFailure('Node decodes data/segment.json differently from rigstream dump', wrong);
    return reference.poses;
  });
}

// --- the apps

function writePackage(dir, manifest) {
  fs.writeFileSync(path.join(dir, 'package.json'), `${JSON.stringify(manifest, null, 2)}\n`);
}

function npmInstall(dir) {
  // --prefer-offline: the npm cache answers for packages seen before, so reruns stay quick.
  return mustRun('npm', ['install', '--no-audit', '--no-fund', '--prefer-offline', '--loglevel=error'], { cwd: dir, timeoutMs: 300000 });
}

// A copy of examples/NAME as a user would clone it: no local installs, builds or data.
function copyExample(name) {
  const source = path.join(root, 'examples', name);
  const dest = path.join(work, 'apps', name);
  const skipped = new Set(['node_modules', 'dist', 'data', 'public/data', 'package-lock.json']);
  fs.cpSync(source, dest, { recursive: true, filter: (file) => !skipped.has(path.relative(source, file).split(path.sep).join('/')) });
  const manifest = JSON.parse(fs.readFileSync(path.join(dest, 'package.json'), 'utf8'));
  return { dest, manifest };
}

function copyData(data, dir) {
  fs.mkdirSync(dir, { recursive: true });
  for (const file of fs.readdirSync(data.dir)) fs.copyFileSync(path.join(data.dir, file), path.join(dir, file));
}

async function testExample(example, context) {
  const { dest, manifest } = copyExample(example.name);
  manifest.dependencies.rigstream = `file:${context.tarball}`;
  writePackage(dest, manifest);
  if (!await check(`${example.name}: npm install`, () => npmInstall(dest))) return;
  copyData(context.data, path.join(dest, example.data));  // before the build: Vite copies public/
  if (manifest.scripts?.build && !await check(`${example.name}: npm run build`, () => mustRun('npm', ['run', 'build'], { cwd: dest }))) return;
  const appContext = { ...context, dashboard: !!example.dashboard };
  for (const page of example.pages) {
    if (page.dev) await testDevServer(page.label, dest, appContext);
    else await testServed(page.label, path.join(dest, page.serve), appContext);
  }
}

async function testServed(label, dir, context) {
  const server = await serveDirectory(dir);
  try {
    await testPage(label, server.url, context);
  } finally {
    await server.close();
  }
}

// `vite` as a developer runs it: its dependency pre-bundling rewrites the package's files.
async function testDevServer(label, dir, context) {
  const port = await freePort();
  const server = start(path.join(dir, 'node_modules', '.bin', 'vite'), ['--host', '127.0.0.1', '--port', String(port), '--strictPort'], { cwd: dir });
  children.add(server);
  try {
    const url = `http://127.0.0.1:${port}/`;
    const up = await check(`${label}: server starts`, () => waitForHttp(url, server));
    if (up) await testPage(label, url, context);
  } finally {
    killGroup(server);
    children.delete(server);
  }
}

async function waitForHttp(url, child, timeoutMs = 30000) {
  const deadline = Date.now() + timeoutMs;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new CheckFailure(`exited with ${child.exitCode}`, tail(child.output));
    try {
      if ((await fetch(url)).ok) return;
    } catch {
      // not listening yet
    }
    await new Promise((resolve) => setTimeout(resolve, 250));
  }
  throw new CheckFailure(`no answer at ${url} after ${timeoutMs / 1000} s`, tail(child.output));
}

// --- one page in the browser

function stepResult(report, step) {
  const value = report.result?.[step];
  if (!value) throw new CheckFailure('the page reported nothing for this step', report.error ? [`exampleError: ${report.error}`] : []);
  if (value.error) throw new CheckFailure(value.error);
  return value;
}

async function testPage(label, url, context) {
  let report;
  await check(`${label}: page reports a result`, async () => {
    report = await openExample(context.browser, url);
    const problems = report.problems.length ? ['page/console problems:', ...report.problems.slice(0, 15)] : [];
    if (report.timedOut) throw new CheckFailure('no window.exampleResult or exampleError in time', [`status: ${report.status}`, ...problems]);
    if (!report.result) throw new CheckFailure(`window.exampleError = ${report.error}`, problems);
  });
  if (!report) return;
  if (report.result) await checkReport(label, report, context);
  await check(`${label}: no page errors, console errors or failed requests`, () => {
    if (report.problems.length) throw new CheckFailure(`${report.problems.length} problem(s)`, report.problems.slice(0, 15));
  });
}

async function checkReport(label, report, context) {
  await check(`${label}: main-thread decode equals rigstream dump`, () => {
    const wrong = compareSummary(stepResult(report, 'decode'), context.data.native);
    if (wrong.length) throw new CheckFailure('values differ', wrong);
  });
  await check(`${label}: worker pool decode equals rigstream dump`, () => {
    const workers = stepResult(report, 'workers');
    const wrong = [...missingCopyKeys(workers), ...compareSummary(workers, context.data.native)];
    if (wrong.length) throw new CheckFailure('the result differs', wrong);
  });
  await checkPlayer(label, report, context);
  if (context.dashboard) await checkDashboard(label, report, context);
}

// The dashboard's figures at the last frame are those of `rigstream metrics` over the stream.
async function checkDashboard(label, report, context) {
  await check(`${label}: dashboard figures equal rigstream metrics`, () => {
    const shown = stepResult(report, 'dashboard');
    const expected = context.data.metrics;
    const row = (r) => `${r.id} ${r.distance} ${r.topSpeed} ${r.sprints}`;
    const want = expected.rigs.map(row).sort(), got = shown.rigs.map(row).sort();
    const wrong = want.filter((line, i) => line !== got[i]);
    if (got.length !== want.length || wrong.length) throw new CheckFailure('figures differ', [`want ${want.slice(0, 3).join('; ')}`, `got  ${got.slice(0, 3).join('; ')}`]);
    if (shown.figuresFrame !== context.data.frames[2]) throw new CheckFailure(`figures up to frame ${shown.figuresFrame}, not the last (${context.data.frames[2]})`);
  });
}

async function checkPlayer(label, report, context) {
  const against = context.poses ? "Node's rig.pose" : 'plausibility only (no Node reference)';
  const player = await check(`${label}: player poses at frames ${context.data.frames.join(', ')} (${against})`, () => {
    const reported = stepResult(report, 'player');
    const wrong = compareStates(reported.states, context.data.frames, context.poses);
    if (wrong.length) throw new CheckFailure('poses differ', wrong);
    return reported;
  });
  if (!player) return;
  await check(`${label}: three.js scene rendered`, () => {
    if (!(player.render?.triangles > 0)) throw new CheckFailure(`renderer.info.render = ${JSON.stringify(player.render)}`);
  });
}

// --- main

async function main() {
  if (!await preparePackage()) return;
  await lintPackage();
  const tarball = await packPackage();
  const data = await makeData();
  if (!tarball || !data) return;
  const poses = await nodeReference(tarball, data);
  const browser = await check('browser: launch Chromium', launchBrowser);
  if (!browser) return;
  try {
    for (const example of chosen) await testExample(example, { tarball, data, poses, browser });
  } finally {
    await browser.close();
  }
}

try {
  await main();
} catch (error) {
  tally.failed++;
  console.log(`FAIL harness: ${error.stack}`);
}
console.log(`example apps: ${((Date.now() - started) / 1000).toFixed(0)} s`);
console.log(`${tally.passed} passed, ${tally.failed} failed`);
process.exitCode = tally.failed || !tally.passed ? 1 : 0;
