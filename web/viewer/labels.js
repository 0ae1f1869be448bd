// Name labels for the viewer: only the followed rig and the `count` rigs nearest the camera get
// one (docs/player.md, "Labels"). A small pool of CSS2DObjects is reused; a label not in use is
// out of the scene, so CSS2DRenderer does no DOM work for it, and a label's text is written only
// when it moves to another rig. Nothing is allocated per frame.
import * as THREE from 'three';
import { CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

/** Labels shown besides the followed rig, unless ?labels=N says otherwise. */
export const DEFAULT_LABEL_COUNT = 12;
/** At most this many (?labels= is clamped). */
export const MAX_LABEL_COUNT = 200;

export class NearestLabels {
  /** @param scene where labels go @param player RigPlayer @param count nearest rigs labelled */
  constructor(scene, player, count = DEFAULT_LABEL_COUNT) {
    this.scene = scene;
    this.player = player;
    this.count = Math.min(MAX_LABEL_COUNT, Math.max(0, Math.floor(Number.isFinite(count) ? count : DEFAULT_LABEL_COUNT)));
    this.pool = Array.from({ length: this.count + 1 }, () => {
      const div = document.createElement('div');
      div.className = 'rig-label';
      div.style.display = 'none';
      return { object: new CSS2DObject(div), id: null };
    });
    // the chosen rigs this frame, nearest first (the followed one at 0 when it is drawn)
    this.chosen = new Array(this.count + 1).fill(null);
    this.distances = new Float64Array(this.count + 1);
    this.chosenCount = 0;
    this._anchor = new THREE.Vector3();
    this._camera = null;
    this._followed = null;
    this._first = 0;               // 1 when chosen[0] is the followed rig
    this._consider = (model, id) => this._offer(model, id);
  }

  /** Chooses and places this frame's labels (show false: none). */
  update(camera, followedId, show) {
    this.chosenCount = 0;
    this._first = 0;
    if (show) {
      const followed = this.player.models.get(followedId);
      if (followed && followed.object.visible) { this.chosen[0] = followedId; this.chosenCount = this._first = 1; }
      this._camera = camera;
      this._followed = followedId;
      this.player.models.forEach(this._consider);
    }
    this._release();
    for (let c = 0; c < this.chosenCount; c++) this._place(this.chosen[c]);
  }

  /** The rig ids labelled now (tests). */
  labelled() {
    return this.pool.filter((l) => l.id !== null).map((l) => l.id);
  }

  // Keeps model `id` among the nearest `count` (insertion into a sorted list).
  _offer(model, id) {
    if (id === this._followed || !model.object.visible || this.count === 0) return;
    const d = model.labelAnchor(this._anchor).distanceToSquared(this._camera.position);
    const first = this._first;
    const limit = first + this.count;
    if (this.chosenCount === limit && d >= this.distances[limit - 1]) return;
    let at = Math.min(this.chosenCount, limit - 1);
    while (at > first && this.distances[at - 1] > d) {
      this.chosen[at] = this.chosen[at - 1];
      this.distances[at] = this.distances[at - 1];
      at--;
    }
    this.chosen[at] = id;
    this.distances[at] = d;
    if (this.chosenCount < limit) this.chosenCount++;
  }

  // Labels whose rig was not chosen leave the scene.
  _release() {
    for (const label of this.pool) {
      if (label.id === null || this._isChosen(label.id)) continue;
      label.id = null;
      label.object.removeFromParent();
      label.object.element.style.display = 'none';
    }
  }

  _isChosen(id) {
    for (let c = 0; c < this.chosenCount; c++) if (this.chosen[c] === id) return true;
    return false;
  }

  // Rig `id`'s label: the one it has, else a free one (text written once).
  _place(id) {
    let free = null;
    for (const label of this.pool) {
      if (label.id === id) { this.player.models.get(id).labelAnchor(label.object.position); return; }
      if (label.id === null && !free) free = label;
    }
    if (!free) return;
    const info = this.player.rigInfo.get(id);
    free.id = id;
    free.object.element.textContent = (info && info.name) || id;
    free.object.name = `label:${id}`;
    this.scene.add(free.object);
    this.player.models.get(id).labelAnchor(free.object.position);
  }
}
