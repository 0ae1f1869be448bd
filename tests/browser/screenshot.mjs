#!/usr/bin/env node
// Takes docs/screenshot.png: the viewer playing the recorded example (examples/data/recorded/;
// when absent, a 10 s match simulated by the native CLI into a temp folder), camera near the ball.
// Usage: node tests/browser/screenshot.mjs [OUT.png]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { root, cli, tempDir, startServer, launchBrowser, openViewer } from './support.mjs';

const out = path.resolve(process.argv[2] || path.join(root, 'docs', 'screenshot.png'));
let dataDir = path.join(root, 'examples', 'data');
if (!fs.existsSync(path.join(dataDir, 'recorded', 'manifest.json'))) {
  dataDir = tempDir();
  const r = spawnSync(cli, ['simulate', '--out', path.join(dataDir, 'recorded'), '--seconds', '10'], { stdio: 'inherit' });
  if (r.status !== 0) throw new Error(`rigstream simulate failed (${r.status})`);
}
const srv = await startServer(dataDir);
const browser = await launchBrowser();
try {
  const page = await openViewer(browser, srv.base, '/examples/data/recorded/manifest.json', 'quality=high', { width: 1280, height: 720 });
  await page.evaluate(async () => { const v = window.rigstreamViewer; v.pause(); await v.seek(150); });
  await page.evaluate(() => {
    const v = window.rigstreamViewer;
    const rigs = v.state().rigs;
    const ball = rigs.find((r) => r.type === 'ball') ?? rigs[0];
    // aim between the ball and its nearest player, from a low three-quarter view
    const near = rigs.filter((r) => r !== ball).sort((a, b) => Math.hypot(a.joints[0][0] - ball.joints[0][0], a.joints[0][2] - ball.joints[0][2])
      - Math.hypot(b.joints[0][0] - ball.joints[0][0], b.joints[0][2] - ball.joints[0][2]))[0] ?? ball;
    const x = (ball.joints[0][0] + near.joints[0][0]) / 2, z = (ball.joints[0][2] + near.joints[0][2]) / 2;
    v.view([x + 4, 2.6, z + 7], [x, 0.9, z]);
    // follow that player while playing, so the view stays on the action
    const menu = document.getElementById('camera-mode');
    menu.value = near.id;
    menu.dispatchEvent(new Event('change'));
  });
  await page.evaluate(() => window.rigstreamViewer.play());
  await page.waitForTimeout(1500);
  await page.screenshot({ path: out });
  const problems = page.problems;
  console.log(`wrote ${out}${problems.length ? `; page problems: ${problems.join('; ')}` : ''}`);
} finally {
  await browser.close();
  await srv.close();
}
