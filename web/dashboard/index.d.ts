// Types of rigstream/dashboard (web/dashboard/dashboard.js): the live-game dashboard component.
// docs/dashboard.md describes the page, the figures and how to embed it.
import type { Decoder, DecodeOptions, MotionMetricsOptions } from 'rigstream';

export interface RigDashboardOptions {
  /** A main-thread decoder (createDecoder()); default: one of its own. */
  decoder?: Decoder;
  /** Pitch size in metres (default 105 x 68), centred on x = z = 0. */
  pitch?: { length?: number; width?: number };
  /** Seconds of trail behind each rig (default 3; 0: none). */
  trailSeconds?: number;
  /** Player numbers on the pitch (default true). */
  labels?: boolean;
  /** The 3D viewer a selected player can be followed in (default '/'); null: no link. */
  viewerUrl?: string | null;
  /** Options of the motion metrics (default: 2 m heatmap cells bounded to the pitch + 10 m). */
  metrics?: MotionMetricsOptions;
  /** decoder.decode() options (default { fields: ['loc'], partial: true }: positions only, and a
   *  corrupt rig stream loses that rig for that segment only). */
  decode?: DecodeOptions;
  /** Start playing once loaded (default true). */
  autoplay?: boolean;
  /** Live: seconds behind the live edge (default the manifest's targetLatency, else 3 segments). */
  targetLatency?: number;
  /** Live: seconds without a new segment before the source counts as stalled (default 10). */
  stalledSeconds?: number;
  /** Seconds a source answering 404 or 503 (not written yet) is waited for (default 30). */
  openRetrySeconds?: number;
}

/** A rig's row: the core's figures after the last segment ending at or before the playhead. */
export interface DashboardRigRow {
  id: string;
  team: string | null;
  type: string;
  distance: number;
  speed: number;
  topSpeed: number;
  sprints: number;
  /** Distance in the run and sprint speed bands (m). */
  highSpeedDistance: number;
  accelerations: number;
  decelerations: number;
  lastFrame: number;
}

export interface DashboardTeamRow {
  id: string;
  players: number;
  centroidX: number;
  centroidZ: number;
  width: number;
  depth: number;
  meanDistance: number;
}

export interface DashboardState {
  src: string | null;
  frame: number;
  playing: boolean;
  speed: number;
  fps: number | null;
  startFrame: number | null;
  endFrame: number | null;
  loaded: number;
  total: number;
  complete: boolean;
  live: { live: boolean; mode: string; latency: number; rate: number; stalled: boolean; ended: boolean };
  figuresFrame: number | null;
  rigs: DashboardRigRow[];
  teams: DashboardTeamRow[];
  selected: string[];
  heatmap: string | null;
  errors: { message: string; count: number }[];
}

export class RigDashboard extends EventTarget {
  constructor(container: HTMLElement, options?: RigDashboardOptions);
  /** Loads a segment or manifest URL (recorded or live) and starts playing it. */
  load(src: string): Promise<this>;
  play(): void;
  pause(): void;
  seek(frame: number): void;
  setSpeed(speed: number): void;
  goLive(): void;
  select(id: string, additive?: boolean): void;
  /** A rig id or team id, or null for none. */
  setHeatmap(target: string | null): void;
  state(): DashboardState;
  closeSource(): void;
  dispose(): void;
}
