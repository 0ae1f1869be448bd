// The live table: one row per rig (balls apart), sortable by any column, rows selectable. It
// shows the figures MatchFeed.figuresAt() gives; formatting only.
import { colorOf } from './pitch.js';

/** The table's columns: key in the figures, header, unit, digits. */
export const TABLE_COLUMNS = [
  { key: 'id', label: 'rig' },
  { key: 'team', label: 'team' },
  { key: 'distance', label: 'dist.', unit: 'm', digits: 0, title: 'distance covered (m)' },
  { key: 'speed', label: 'speed', digits: 1, title: 'current smoothed speed (m/s)' },
  { key: 'topSpeed', label: 'top', digits: 1, title: 'top speed (m/s)' },
  { key: 'sprints', label: 'sprints', digits: 0, title: 'sprints (>= 7 m/s held >= 1 s by default)' },
  { key: 'highSpeedDistance', label: 'HSR', unit: 'm', digits: 0, title: 'high-speed running: distance in the run and sprint bands (m)' },
];

export class RigTable {
  /** @param table an HTMLTableElement; onSelect(id, additive) when a row is clicked */
  constructor(table, onSelect) {
    this.table = table;
    this.onSelect = onSelect;
    this.sortKey = 'distance';
    this.descending = true;
    this.rows = new Map();   // id -> tr
    this.table.replaceChildren();
    const head = this.table.createTHead().insertRow();
    for (const column of TABLE_COLUMNS) {
      const th = document.createElement('th');
      th.textContent = column.unit ? `${column.label} (${column.unit})` : column.label;
      if (column.title) th.title = column.title;
      th.dataset.key = column.key;
      th.tabIndex = 0;
      th.setAttribute('role', 'columnheader');
      const sort = () => this.sortBy(column.key);
      th.addEventListener('click', sort);
      th.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); sort(); } });
      head.append(th);
    }
    this.body = this.table.createTBody();
    this._markSorted();
  }

  /** Sorts by `key` (again: reverses). */
  sortBy(key) {
    if (this.sortKey === key) this.descending = !this.descending;
    else { this.sortKey = key; this.descending = key !== 'id' && key !== 'team'; }
    this._markSorted();
    if (this.last) this.update(this.last.rigs, this.last.selected);
  }

  /** Shows `rigs` (figures rows, players only) with `selected` (a Set of ids) highlighted. */
  update(rigs, selected) {
    this.last = { rigs, selected };
    const sorted = rigs.filter((r) => r.type !== 'ball').sort((a, b) => compare(a[this.sortKey], b[this.sortKey]) * (this.descending ? -1 : 1) || compare(a.id, b.id));
    const seen = new Set();
    sorted.forEach((rig, k) => {
      let tr = this.rows.get(rig.id);
      if (!tr) tr = this._row(rig);
      for (const [c, column] of TABLE_COLUMNS.entries()) {
        const text = format(rig[column.key], column);
        const span = tr.cells[c].lastChild;
        if (span.textContent !== text) span.textContent = text;
      }
      tr.classList.toggle('selected', selected.has(rig.id));
      if (this.body.rows[k] !== tr) this.body.insertBefore(tr, this.body.rows[k] ?? null);
      seen.add(rig.id);
    });
    for (const [id, tr] of this.rows) if (!seen.has(id)) { tr.remove(); this.rows.delete(id); }
  }

  // One cell per column, its text in a span (the first cell also holds the kit colour swatch).
  _row(rig) {
    const tr = document.createElement('tr');
    tr.dataset.id = rig.id;
    for (let c = 0; c < TABLE_COLUMNS.length; c++) tr.insertCell().append(document.createElement('span'));
    const swatch = document.createElement('i');
    swatch.className = 'swatch';
    swatch.style.background = colorOf(rig.id, rig);
    tr.cells[0].prepend(swatch);
    tr.addEventListener('click', (e) => this.onSelect(rig.id, e.shiftKey || e.ctrlKey || e.metaKey));
    this.rows.set(rig.id, tr);
    return tr;
  }

  _markSorted() {
    for (const th of this.table.tHead.rows[0].cells) {
      th.setAttribute('aria-sort', th.dataset.key === this.sortKey ? (this.descending ? 'descending' : 'ascending') : 'none');
    }
  }
}

function compare(a, b) {
  if (typeof a === 'number' && typeof b === 'number') return a - b;
  return String(a ?? '').localeCompare(String(b ?? ''));
}

function format(value, column) {
  if (value === null || value === undefined) return '–';
  if (typeof value !== 'number') return String(value);
  return value.toFixed(column.digits ?? 1);
}
