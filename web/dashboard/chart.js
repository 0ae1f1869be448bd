// Speed over time of the selected players: a uPlot line chart of the core's smoothed speed at
// every frame (MatchFeed.speedSeries), up to the figures shown in the table.
import uPlot from 'uplot';
import { colorOf } from './pitch.js';

export class SpeedChart {
  /** @param container an element the chart fills (its width; height from options, default 200) */
  constructor(container, options = {}) {
    this.container = container;
    this.height = options.height ?? 200;
    this.plot = null;
    this.ids = [];
    this._observer = typeof ResizeObserver === 'function' ? new ResizeObserver(() => this._resize()) : null;
    this._observer?.observe(container);
  }

  /** Shows `data` ([seconds[], ...speeds per id]) for `ids`; `info` gives each id's team/type. */
  update(ids, data, info) {
    if (!this.plot || !sameIds(ids, this.ids)) this._build(ids, info);
    this.plot.setData(data);
  }

  destroy() {
    this._observer?.disconnect();
    this.plot?.destroy();
    this.plot = null;
  }

  _build(ids, info) {
    this.plot?.destroy();
    this.ids = [...ids];
    const width = Math.max(200, this.container.clientWidth);
    this.plot = new uPlot({
      width, height: this.height,
      scales: { x: { time: false }, y: { range: (u, min, max) => [0, Math.max(8, Math.ceil(max ?? 0))] } },
      axes: [
        { label: 'match time (s)', stroke: '#c9d1d9', grid: { stroke: 'rgba(255,255,255,0.08)' } },
        { label: 'speed (m/s)', stroke: '#c9d1d9', grid: { stroke: 'rgba(255,255,255,0.08)' } },
      ],
      legend: { show: true },
      series: [
        { label: 't' },
        ...this.ids.map((id) => ({ label: id, stroke: colorOf(id, info.get(id)), width: 1.5, spanGaps: false, points: { show: false },
          value: (u, v) => (v === null || v === undefined ? '–' : `${v.toFixed(2)} m/s`) })),
      ],
    }, [[], ...this.ids.map(() => [])], this.container);
  }

  _resize() {
    if (this.plot) this.plot.setSize({ width: Math.max(200, this.container.clientWidth), height: this.height });
  }
}

function sameIds(a, b) {
  return a.length === b.length && a.every((id, i) => id === b[i]);
}
