// The viewer under Content-Security-Policy: script-src 'self' 'wasm-unsafe-eval' (no
// 'unsafe-eval', no inline scripts) still decodes (in its worker) and plays; a control page shows
// the policy is really enforced.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, humanoidRig, ballRig, startServer, launchBrowser } from './support.mjs';

const CSP = "script-src 'self' 'wasm-unsafe-eval'";
let srv, browser;
before(async () => {
  const data = tempDir();
  encodeSegment(rawSegment(0, 59, [humanoidRig('A', 0, 59), ballRig('ball', 0, 59)]), path.join(data, 'seg.json'));
  fs.writeFileSync(path.join(data, 'probe.html'), '<!doctype html><script>window.inlineRan = true</script>');
  srv = await startServer(data, { csp: CSP });
  browser = await launchBrowser();
});
after(async () => { await browser?.close(); await srv?.close(); });

async function newPage() {
  const page = await browser.newPage();
  await page.addInitScript(() => {
    window.__violations = [];
    document.addEventListener('securitypolicyviolation', (e) => window.__violations.push(`${e.violatedDirective} ${e.blockedURI}`));
  });
  return page;
}

test('the policy is enforced (control: an inline script is blocked)', async () => {
  const page = await newPage();
  const response = await page.goto(`${srv.base}/examples/data/probe.html`);
  assert.equal(response.headers()['content-security-policy'], CSP);
  assert.equal(await page.evaluate(() => window.inlineRan), undefined);
  assert.ok((await page.evaluate(() => window.__violations)).length >= 1);
  await page.close();
});

test('the viewer plays under the policy, decoding in a worker, with no violation', async () => {
  const page = await newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  const response = await page.goto(`${srv.base}/?src=/examples/data/seg.json`);
  assert.equal(response.headers()['content-security-policy'], CSP);
  await page.waitForFunction(() => window.rigstreamViewer && window.rigstreamViewer.ready);
  await page.evaluate(() => window.rigstreamViewer.ready);
  const start = await page.evaluate(() => window.rigstreamViewer.state());
  await page.waitForFunction((f) => window.rigstreamViewer.state().frame > f + 5, start.frame, { timeout: 20000 });
  const state = await page.evaluate(() => window.rigstreamViewer.state());
  assert.equal(state.playing, true);
  assert.deepEqual(state.rigs.map((r) => r.id).sort(), ['A', 'ball']);
  assert.equal(await page.evaluate(() => window.rigstreamViewer.player.loader._worker !== null), true, 'decoded in the worker');
  assert.deepEqual(await page.evaluate(() => window.__violations), []);
  assert.deepEqual(problems, []);
  await page.close();
});
