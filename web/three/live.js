// Live pacing, shared by the 3D player and the 2D dashboard (no three.js here): how far behind
// the live edge to play, how to steer towards it, how long to wait for a segment announced early.

/**
 * The live controller: from the latency to the live edge and the seconds decoded ahead of the
 * playhead, the playback rate multiplier and a mode for the UI.
 *   'jumped'      more than max(10 s, 4 x target) behind: skip to the target (rate 1)
 *   'buffering'   nothing decoded ahead (or stalled): play on at 1, the jitter buffer holds us
 *   'catching-up' more than 1.25 x target + 0.25 s behind: rate 1.25
 *   'slowing'     closer than 0.6 x target: rate 0.9
 *   'live'        otherwise: rate 1
 */
export function liveControl(latency, buffered, target, stalled = false, fps = 30) {
  if (latency > target + Math.max(10, 4 * target)) return { rate: 1, mode: 'jumped' };
  if (buffered <= 1 / fps || stalled) return { rate: 1, mode: 'buffering' };
  if (latency > target * 1.25 + 0.25) return { rate: 1.25, mode: 'catching-up' };
  if (latency < target * 0.6) return { rate: 0.9, mode: 'slowing' };
  return { rate: 1, mode: 'live' };
}

/** Seconds a live client stays behind the live edge when neither it nor the manifest says:
 *  three segment durations, at least 1 s. */
export function defaultTargetLatency(segmentSeconds) {
  return Math.max(1, 3 * segmentSeconds);
}

const RETRY_STEP_SECONDS = 0.25;  // retries of a 404 live segment wait 0.25 s, 0.5 s, 0.75 s, ...
const MIN_RETRY_SECONDS = 0.05;   // a shorter last step is not worth a request

/** Seconds between the retries of a live segment that answers 404 (announced before its upload
 *  completed): growing steps whose sum stays within `budgetSeconds` (the last one cut to end
 *  there), at most `maxRetries` of them (docs/manifest.md, "Live streams"). */
export function liveRetryDelays(budgetSeconds, maxRetries) {
  const delays = [];
  let total = 0;
  for (let k = 1; k <= maxRetries; k++) {
    const delay = Math.min(RETRY_STEP_SECONDS * k, budgetSeconds - total);
    if (delay < MIN_RETRY_SECONDS) break;
    delays.push(delay);
    total += delay;
  }
  return delays;
}

/** The newest frame there is, between manifest updates: the newest listed frame, moved on with
 *  the clock since it was listed by at most one segment (segments arrive in steps). */
export function extrapolatedEdge(newestFrame, segmentFrames, secondsSinceListed, fps) {
  return newestFrame + Math.min(secondsSinceListed * fps, segmentFrames);
}
