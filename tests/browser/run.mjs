#!/usr/bin/env node
// Browser test entry (called by tools/test-js.sh after the node tests): runs every
// tests/browser/*.test.mjs with node's test runner, one file at a time (each drives its own
// headless Chromium; the machine has few cores), and prints "N passed, N failed".
// Exit status: 0 when everything passed, 1 otherwise.
import { run } from 'node:test';
import { spec } from 'node:test/reporters';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const only = process.argv.slice(2);
const files = fs.readdirSync(here).filter((f) => f.endsWith('.test.mjs'))
  .filter((f) => !only.length || only.some((o) => f.includes(o))).sort().map((f) => path.join(here, f));

let passed = 0, failed = 0;
const stream = run({ files, concurrency: 1, timeout: 180000 });
stream.on('test:pass', (e) => { if (e.details.type !== 'suite' && !e.skip && !e.todo) passed++; });
stream.on('test:fail', (e) => { if (e.details.type !== 'suite') failed++; });
const report = stream.compose(spec);
report.pipe(process.stdout, { end: false });
report.on('end', () => {
  process.stdout.write(`\nbrowser tests: ${passed} passed, ${failed} failed\n`);
  process.exitCode = failed || !passed ? 1 : 0;
});
