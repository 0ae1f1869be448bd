// The top-down pitch: a 2D canvas of the ground plane (x right, z down the screen, metres), with
// the markings of a football pitch, each team's shape, an optional heatmap, short trails and the
// rigs. Drawing only: every figure shown comes from MatchFeed (positions, the core's metrics).
import { idGroup, groupColor, numberShade, cssColor } from '../three/colors.js';

/** Pitch markings in metres (the laws of the game; length and width are options). */
const MARKINGS = { centreCircle: 9.15, penaltyDepth: 16.5, penaltyWidth: 40.32, goalAreaDepth: 5.5,
  goalAreaWidth: 18.32, penaltySpot: 11, goalWidth: 7.32, goalDepth: 1.5 };

export class PitchView {
  /** @param canvas an HTMLCanvasElement; options {length = 105, width = 68, margin = 4} */
  constructor(canvas, options = {}) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.length = options.length ?? 105;
    this.width = options.width ?? 68;
    this.margin = options.margin ?? 4;
    this.bounds = null;   // world rectangle shown: the pitch, grown to the data
    this.scale = 1;
  }

  /** Grows the world rectangle shown so that positions outside the pitch stay visible. */
  fit(positions) {
    const halfL = this.length / 2 + this.margin, halfW = this.width / 2 + this.margin;
    const b = this.bounds ?? { minX: -halfL, maxX: halfL, minZ: -halfW, maxZ: halfW };
    for (const [x, z] of positions.values()) {
      if (!Number.isFinite(x) || !Number.isFinite(z) || Math.abs(x) > 1e4 || Math.abs(z) > 1e4) continue;
      b.minX = Math.min(b.minX, x - 1); b.maxX = Math.max(b.maxX, x + 1);
      b.minZ = Math.min(b.minZ, z - 1); b.maxZ = Math.max(b.maxZ, z + 1);
    }
    this.bounds = b;
  }

  /** World (x, z) -> canvas pixels. */
  toCanvas(x, z) {
    return [(x - this.bounds.minX) * this.scale + this.offsetX, (z - this.bounds.minZ) * this.scale + this.offsetY];
  }

  /** Canvas pixels -> world (x, z). */
  toWorld(px, py) {
    return [(px - this.offsetX) / this.scale + this.bounds.minX, (py - this.offsetY) / this.scale + this.bounds.minZ];
  }

  /**
   * Draws one frame. scene: {positions: Map id -> [x, z], info: Map id -> {team, type},
   * trails: Map id -> [x0, z0, ...], hulls: [{team, points: [[x, z], ...], centroid}],
   * heatmap: {cell, min, nx, nz, seconds, max} | null, selected: Set of ids, labels: bool}
   */
  draw(scene) {
    this._resize();
    const ctx = this.ctx;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    this._drawGrass();
    if (scene.heatmap) this._drawHeatmap(scene.heatmap);
    this._drawMarkings();
    for (const hull of scene.hulls ?? []) this._drawHull(hull);
    for (const [id, points] of scene.trails ?? []) this._drawTrail(points, colorOf(id, scene.info.get(id)), scene.selected?.has(id));
    const order = [...scene.positions.keys()].sort((a, b) => (scene.selected?.has(a) ? 1 : 0) - (scene.selected?.has(b) ? 1 : 0));
    for (const id of order) this._drawRig(id, scene.positions.get(id), scene.info.get(id), scene.selected?.has(id), scene.labels !== false);
  }

  /** The id of the rig drawn nearest to canvas point (px, py) within `radius` pixels, or null. */
  pick(positions, px, py, radius = 12) {
    let best = null, bestD = radius * radius;
    for (const [id, [x, z]] of positions) {
      const [cx, cy] = this.toCanvas(x, z);
      const d = (cx - px) ** 2 + (cy - py) ** 2;
      if (d <= bestD) { best = id; bestD = d; }
    }
    return best;
  }

  _resize() {
    const dpr = globalThis.devicePixelRatio || 1;
    const rect = this.canvas.getBoundingClientRect();
    const w = Math.max(1, Math.round(rect.width * dpr)), h = Math.max(1, Math.round(rect.height * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
    if (!this.bounds) this.fit(new Map());
    const b = this.bounds;
    this.scale = Math.min(w / (b.maxX - b.minX), h / (b.maxZ - b.minZ));
    this.offsetX = (w - (b.maxX - b.minX) * this.scale) / 2;
    this.offsetY = (h - (b.maxZ - b.minZ) * this.scale) / 2;
    this.dpr = dpr;
  }

  _drawGrass() {
    const ctx = this.ctx, b = this.bounds;
    const [x0, y0] = this.toCanvas(b.minX, b.minZ), [x1, y1] = this.toCanvas(b.maxX, b.maxZ);
    ctx.fillStyle = '#2f6b3a';
    ctx.fillRect(x0, y0, x1 - x0, y1 - y0);
    const stripe = this.length / 10;   // mowing stripes, for a sense of distance
    ctx.fillStyle = '#2a6334';
    for (let i = 0; i < 10; i += 2) {
      const [a] = this.toCanvas(-this.length / 2 + i * stripe, 0), [c] = this.toCanvas(-this.length / 2 + (i + 1) * stripe, 0);
      const [, top] = this.toCanvas(0, -this.width / 2), [, bottom] = this.toCanvas(0, this.width / 2);
      ctx.fillRect(a, top, c - a, bottom - top);
    }
  }

  _drawMarkings() {
    const ctx = this.ctx, L = this.length / 2, W = this.width / 2, m = MARKINGS;
    ctx.strokeStyle = 'rgba(255,255,255,0.85)';
    ctx.lineWidth = Math.max(1, 0.12 * this.scale);
    const rect = (x0, z0, x1, z1) => {
      const [a, b] = this.toCanvas(x0, z0), [c, d] = this.toCanvas(x1, z1);
      ctx.strokeRect(a, b, c - a, d - b);
    };
    const circle = (x, z, r, fill = false) => {
      const [cx, cy] = this.toCanvas(x, z);
      ctx.beginPath();
      ctx.arc(cx, cy, r * this.scale, 0, 2 * Math.PI);
      if (fill) { ctx.fillStyle = 'rgba(255,255,255,0.85)'; ctx.fill(); } else ctx.stroke();
    };
    rect(-L, -W, L, W);
    const [hx, hy0] = this.toCanvas(0, -W), [, hy1] = this.toCanvas(0, W);
    ctx.beginPath(); ctx.moveTo(hx, hy0); ctx.lineTo(hx, hy1); ctx.stroke();
    circle(0, 0, m.centreCircle);
    circle(0, 0, 0.25, true);
    for (const side of [-1, 1]) {
      const goal = side * L;
      rect(Math.min(goal, goal - side * m.penaltyDepth), -m.penaltyWidth / 2, Math.max(goal, goal - side * m.penaltyDepth), m.penaltyWidth / 2);
      rect(Math.min(goal, goal - side * m.goalAreaDepth), -m.goalAreaWidth / 2, Math.max(goal, goal - side * m.goalAreaDepth), m.goalAreaWidth / 2);
      rect(Math.min(goal, goal + side * m.goalDepth), -m.goalWidth / 2, Math.max(goal, goal + side * m.goalDepth), m.goalWidth / 2);
      circle(goal - side * m.penaltySpot, 0, 0.25, true);
    }
  }

  _drawHeatmap(h) {
    const ctx = this.ctx;
    if (!h.max) return;
    for (let j = 0; j < h.nz; j++) {
      for (let i = 0; i < h.nx; i++) {
        const v = h.seconds[j * h.nx + i];
        if (!v) continue;
        const t = Math.sqrt(v / h.max);   // square root: a few long stays do not hide the rest
        const [x0, y0] = this.toCanvas(h.min[0] + i * h.cell, h.min[1] + j * h.cell);
        const [x1, y1] = this.toCanvas(h.min[0] + (i + 1) * h.cell, h.min[1] + (j + 1) * h.cell);
        ctx.fillStyle = heatColor(t);
        ctx.fillRect(x0, y0, x1 - x0 + 0.5, y1 - y0 + 0.5);
      }
    }
  }

  // The hull of the team's positions now, and the core's centroid (as of the figures shown).
  _drawHull({ team, points, centroid }) {
    if (points.length < 2) return;
    const ctx = this.ctx, color = cssColor(groupColor(team));
    ctx.beginPath();
    points.forEach(([x, z], k) => { const [px, py] = this.toCanvas(x, z); if (k) ctx.lineTo(px, py); else ctx.moveTo(px, py); });
    ctx.closePath();
    ctx.globalAlpha = 0.16; ctx.fillStyle = color; ctx.fill();
    ctx.globalAlpha = 0.7; ctx.strokeStyle = color; ctx.lineWidth = 1.5 * this.dpr; ctx.setLineDash([6 * this.dpr, 4 * this.dpr]); ctx.stroke();
    ctx.setLineDash([]); ctx.globalAlpha = 1;
    if (!centroid) return;
    const [cx, cy] = this.toCanvas(centroid[0], centroid[1]);
    const r = 5 * this.dpr;
    ctx.strokeStyle = color; ctx.lineWidth = 2 * this.dpr;
    ctx.beginPath(); ctx.moveTo(cx - r, cy); ctx.lineTo(cx + r, cy); ctx.moveTo(cx, cy - r); ctx.lineTo(cx, cy + r); ctx.stroke();
  }

  _drawTrail(points, color, selected) {
    const n = points.length / 2;
    if (n < 2) return;
    const ctx = this.ctx;
    ctx.strokeStyle = color;
    ctx.lineWidth = (selected ? 2.5 : 1.5) * this.dpr;
    for (let k = 1; k < n; k++) {   // fades towards the past
      ctx.globalAlpha = 0.1 + 0.6 * (k / n);
      const [a, b] = this.toCanvas(points[2 * k - 2], points[2 * k - 1]), [c, d] = this.toCanvas(points[2 * k], points[2 * k + 1]);
      ctx.beginPath(); ctx.moveTo(a, b); ctx.lineTo(c, d); ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }

  _drawRig(id, [x, z], info, selected, labels) {
    const ctx = this.ctx;
    const [cx, cy] = this.toCanvas(x, z);
    const ball = info?.type === 'ball';
    const r = (ball ? 0.45 : 0.9) * this.scale + (ball ? 2 : 3) * this.dpr;
    ctx.beginPath();
    ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    ctx.fillStyle = colorOf(id, info);
    ctx.fill();
    ctx.lineWidth = (selected ? 3 : 1) * this.dpr;
    ctx.strokeStyle = selected ? '#ffeb3b' : ball ? '#000000' : 'rgba(0,0,0,0.6)';
    ctx.stroke();
    if (!labels || ball) return;
    const { number } = idGroup(id);
    ctx.font = `${Math.round(10 * this.dpr)}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillStyle = '#ffffff';
    ctx.fillText(number === null ? id.slice(0, 3) : String(number), cx, cy);
    if (selected) {
      ctx.textBaseline = 'bottom';
      ctx.fillText(id, cx, cy - r - 2 * this.dpr);
    }
  }
}

// The ball in 2D: yellow with a black ring, apart from every kit colour (a white kit is common).
const BALL_COLOR = '#ffd21f';

/** A rig's CSS colour: its team's kit colour (the same as the 3D models'), a little lighter or
 *  darker by number. */
export function colorOf(id, info) {
  if (info?.type === 'ball') return BALL_COLOR;
  const { group, number } = idGroup(id);
  const base = groupColor(info?.team ?? group);
  return shade(base, 0.06 * numberShade(number));
}

function shade(hex, amount) {
  const channel = (v) => Math.round(Math.min(255, Math.max(0, v + amount * 255)));
  return `rgb(${channel(hex >> 16)}, ${channel((hex >> 8) & 255)}, ${channel(hex & 255)})`;
}

// Transparent yellow to opaque red.
function heatColor(t) {
  return `rgba(${255}, ${Math.round(230 - 200 * t)}, ${Math.round(60 - 60 * t)}, ${(0.15 + 0.6 * t).toFixed(3)})`;
}

/** The convex hull of points [[x, z], ...] (monotone chain), counter-clockwise. */
export function convexHull(points) {
  const p = points.filter(([x, z]) => Number.isFinite(x) && Number.isFinite(z)).sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [], upper = [];
  for (const q of p) { while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop(); lower.push(q); }
  for (let i = p.length - 1; i >= 0; i--) { const q = p[i]; while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop(); upper.push(q); }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}
