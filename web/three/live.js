// Live pacing, shared by the 3D player and the 2D dashboard (no three.js here).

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
