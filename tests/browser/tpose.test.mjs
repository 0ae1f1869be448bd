// T-pose silhouette: a humanoid with identity rotations (the rest pose) rendered from the front.
// The rig's pixels are found by diffing against the same view with the rig switched off; the
// arms must extend left and right of the torso at shoulder height, with background below them.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { tempDir, encodeSegment, rawSegment, startServer, launchBrowser, openViewer } from './support.mjs';

let srv, browser, page, data;
before(async () => {
  data = tempDir();
  const loc = [0, 1, 0, 0, 1, 0];
  const boneRot = Array.from({ length: 2 * 20 }, () => [0, 0, 0, 1]).flat();
  encodeSegment(rawSegment(0, 1, [{ id: 't', type: 'humanoid', name: 'T', startFrame: 0, endFrame: 1, numRot: 20, numOff: 0, numLen: 0,
    loc, boneRot, boneOff: [], boneLen: [] }]), path.join(data, 'tpose.json'));
  srv = await startServer(data);
  browser = await launchBrowser();
  page = await openViewer(browser, srv.base, '/examples/data/tpose.json', 'autoplay=0&shadows=0');
});
after(async () => { await browser?.close(); await srv?.close(); });

// Per-pixel colour difference of two PNG screenshots at the given CSS-pixel points, decoded by
// the browser itself (no image library needed).
async function differenceAt(pngA, pngB, points) {
  const blank = await browser.newPage();
  try {
    return await blank.evaluate(async ({ a, b, points }) => {
      const decode = async (b64) => {
        const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
        const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
        const ctx = canvas.getContext('2d');
        ctx.drawImage(bitmap, 0, 0);
        return ctx.getImageData(0, 0, bitmap.width, bitmap.height);
      };
      const [ia, ib] = [await decode(a), await decode(b)];
      return points.map(([x, y]) => {
        const i = (Math.round(y) * ia.width + Math.round(x)) * 4;
        return Math.abs(ia.data[i] - ib.data[i]) + Math.abs(ia.data[i + 1] - ib.data[i + 1]) + Math.abs(ia.data[i + 2] - ib.data[i + 2]);
      });
    }, { a: pngA.toString('base64'), b: pngB.toString('base64'), points });
  } finally {
    await blank.close();
  }
}

test('T-pose screenshot: arms out to the sides at shoulder height, legs down, gaps where expected', async () => {
  await page.evaluate(() => {
    document.getElementById('labels-toggle').click(); // labels off: only the mesh differs
    window.rigstreamViewer.view([0, 1.1, 4], [0, 1.1, 0]);
  });
  await page.waitForTimeout(300);
  const withRig = await page.screenshot();
  await page.locator('#rigs li[data-id="t"] input[type=checkbox]').click();
  await page.waitForTimeout(300);
  const withoutRig = await page.screenshot();
  await page.locator('#rigs li[data-id="t"] input[type=checkbox]').click();
  fs.writeFileSync(path.join(data, 'tpose.png'), withRig);

  // World points of the rest pose (docs/skeleton.md), with the core's default proportions
  // (src/pose/pose.cpp): pelvis at y = 1, hips at 0.92, shoulders at y 1.45, hands out to |x| 0.90,
  // ankles at y 0.05.
  const inside = { rightArm: [-0.6, 1.45, 0], leftArm: [0.6, 1.45, 0], chest: [0, 1.3, 0], head: [0, 1.72, 0],
    rightThigh: [-0.09, 0.8, 0], leftShin: [0.09, 0.4, 0] };
  const outside = { belowRightArm: [-0.6, 1.05, 0], belowLeftArm: [0.6, 1.05, 0], aboveRightArm: [-0.5, 1.75, 0],
    aboveLeftArm: [0.5, 1.75, 0], betweenShins: [0, 0.35, 0], besideKnee: [-0.4, 0.6, 0] };
  const names = [...Object.keys(inside), ...Object.keys(outside)];
  const screen = await page.evaluate((pts) => pts.map((p) => window.rigstreamViewer.project(p)), [...Object.values(inside), ...Object.values(outside)]);
  const diff = await differenceAt(withRig, withoutRig, screen);
  const report = Object.fromEntries(names.map((n, i) => [n, diff[i]]));
  for (const n of Object.keys(inside)) assert.ok(report[n] > 30, `${n} should be on the rig: ${JSON.stringify(report)}`);
  for (const n of Object.keys(outside)) assert.ok(report[n] < 8, `${n} should be background: ${JSON.stringify(report)}`);
  // the arms are left and right of the torso on screen, at the same height
  const [rArm, lArm, chest] = screen;
  assert.ok(rArm[0] < chest[0] - 50 && lArm[0] > chest[0] + 50);
  assert.ok(Math.abs(rArm[1] - lArm[1]) < 1);
});
