// What the example apps report, compared with the native decoder (`rigstream dump`) and with
// the poses Node computes from the same package (node-reference.mjs). Each function returns a
// list of differences, empty when everything agrees.
import { spawnSync } from 'node:child_process';
import { segmentSummary } from './summary.mjs';

const POSE_TOLERANCE = 1e-4;
// The keys of segment.toArrays() (docs/npm.md), which the worker pool's results must have.
const COPY_KEYS = ['version', 'startFrame', 'endFrame', 'fps', 'rigs', 'buffer'];
const COPY_RIG_KEYS = ['id', 'type', 'name', 'startFrame', 'endFrame', 'frameCount', 'numRot', 'numOff', 'numLen',
  'loc', 'boneRot', 'boneOff', 'boneLen'];

/** The summary of `file` as the native CLI decodes it (`dump` prints float32 values exactly). */
export function nativeSummary(cli, file) {
  const dumped = spawnSync(cli, ['dump', file], { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (dumped.status !== 0) throw new Error(`rigstream dump ${file} failed (${dumped.status}): ${dumped.stderr}`);
  const segment = JSON.parse(dumped.stdout);
  for (const rig of segment.rigs) {
    rig.loc = rig.loc.map(Math.fround);
    rig.boneRot = rig.boneRot.map(Math.fround);
  }
  return segmentSummary(segment);
}

function differences(actual, expected, where) {
  if (Array.isArray(expected)) {
    if (!Array.isArray(actual) || actual.length !== expected.length) return [`${where}: ${JSON.stringify(actual)} instead of ${JSON.stringify(expected)}`];
    return expected.flatMap((value, i) => differences(actual[i], value, `${where}[${i}]`));
  }
  if (expected && typeof expected === 'object') {
    if (!actual || typeof actual !== 'object') return [`${where}: ${JSON.stringify(actual)} instead of an object`];
    return Object.keys(expected).flatMap((key) => differences(actual[key], expected[key], `${where}.${key}`));
  }
  // Object.is: NaN equals NaN; ===: 0 equals -0.
  return Object.is(actual, expected) || actual === expected ? [] : [`${where}: ${JSON.stringify(actual)} instead of ${JSON.stringify(expected)}`];
}

/** Differences between a decode the app reported and the native summary (all must be exact). */
export function compareSummary(actual, expected) {
  const { rigs, ...header } = expected;
  return [...differences(actual, header, 'segment'), ...differences(actual.rigs, rigs, 'rigs')].slice(0, 12);
}

/** Keys of the worker pool's result that segment.toArrays() has and it lacks. */
export function missingCopyKeys(reported) {
  const missing = COPY_KEYS.filter((key) => !reported.keys?.includes(key));
  const missingRig = COPY_RIG_KEYS.filter((key) => !reported.rigKeys?.includes(key));
  return [
    ...(missing.length ? [`result lacks ${missing.join(', ')} (has ${reported.keys?.join(', ')})`] : []),
    ...(missingRig.length ? [`rigs[0] lacks ${missingRig.join(', ')} (has ${reported.rigKeys?.join(', ')})`] : []),
  ];
}

const isPoint = (p) => Array.isArray(p) && p.length === 3 && p.every(Number.isFinite);

// A humanoid stands on the pitch: every joint within 3 m of its pelvis, none far below the ground.
function implausible(rig) {
  if (!rig.joints.every(isPoint)) return `${rig.id}: non-finite joint ${JSON.stringify(rig.joints.find((p) => !isPoint(p)))}`;
  const expectedCount = { humanoid: 20, ball: 1 }[rig.kind];
  if (expectedCount && rig.joints.length !== expectedCount) return `${rig.id}: ${rig.joints.length} joints for a ${rig.kind}`;
  if (rig.kind !== 'humanoid') return null;
  const [pelvis] = rig.joints;
  const far = rig.joints.find((p) => Math.hypot(p[0] - pelvis[0], p[1] - pelvis[1], p[2] - pelvis[2]) > 3 || p[1] < -0.5 || p[1] > 3);
  return far ? `${rig.id}: joint ${JSON.stringify(far)} is not where a player's body can be (pelvis ${JSON.stringify(pelvis)})` : null;
}

function poseDifference(rig, expected) {
  if (!expected) return `${rig.id}: not in the segment data at this frame`;
  const count = rig.kind === 'humanoid' || rig.kind === 'ball' ? rig.joints.length : 1;  // other rigs: the root
  if (count > expected.length) return `${rig.id}: ${rig.joints.length} joints, Node posed ${expected.length}`;
  let worst = 0, at = 0;
  for (let j = 0; j < count; j++) {
    for (let c = 0; c < 3; c++) {
      const d = Math.abs(rig.joints[j][c] - expected[j][c]);
      if (!(d <= worst)) { worst = d; at = j; }
    }
  }
  return worst > POSE_TOLERANCE
    ? `${rig.id}: joint ${at} at ${JSON.stringify(rig.joints[at])}, Node's rig.pose gives ${JSON.stringify(expected[at])} (off by ${worst.toExponential(2)})`
    : null;
}

/**
 * Differences in the player's states: the frame asked for, plausible joints, and (when Node's
 * poses are known: `reference` = {frame: {rigId: joints}}) the same rigs and positions.
 */
export function compareStates(states, frames, reference) {
  const problems = [];
  states.forEach((state, i) => {
    const where = `frame ${frames[i]}`;
    if (state.frame !== frames[i]) problems.push(`${where}: player is at frame ${state.frame}`);
    if (!state.rigs.length) problems.push(`${where}: no rigs shown`);
    for (const rig of state.rigs) {
      const bad = implausible(rig) ?? (reference ? poseDifference(rig, reference[frames[i]]?.[rig.id]) : null);
      if (bad) problems.push(`${where}: ${bad}`);
    }
    const expectedIds = reference ? Object.keys(reference[frames[i]] ?? {}) : [];
    const shown = new Set(state.rigs.map((rig) => rig.id));
    const hidden = expectedIds.filter((id) => !shown.has(id));
    if (hidden.length) problems.push(`${where}: rigs with data not shown: ${hidden.join(', ')}`);
  });
  return problems.slice(0, 12);
}
