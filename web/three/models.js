// Scene objects for decoded rigs: a skinned humanoid (20-bone Skeleton + procedurally generated
// SkinnedMesh in the rest pose of docs/skeleton.md), a ball, and a generic rig drawn as points and lines so
// that no rig type is silently dropped. Each model exposes the same small interface:
//   object (THREE.Object3D to add to a scene), setPose(pose), jointPositions(), dispose().
import * as THREE from 'three';
import { idGroup, groupColor, numberShade } from './colors.js';
import {
  HUMANOID_PARENTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINTS, HUMANOID_JOINT_COUNT,
  OFFSET_JOINTS, DEFAULT_OFFSETS, DEFAULT_BONE_LENGTHS, boneLengthsOf, isHumanoidRig, isBallRig,
  offsetJointPosition, worldRotations, HEAD_JOINT,
} from './skeleton.js';

// Next joint along each chain: the skin around a joint blends with it.
const CHAIN_CHILD = { 0: 9, 1: 2, 2: 3, 3: 4, 5: 6, 6: 7, 7: 8, 9: 10, 10: 11, 11: 18,
  12: 13, 13: 14, 15: 16, 16: 17, 18: 19 };

// Radius of the skin around each bone at its start and its end (metres), x/z scale for the torso.
const BONE_SHAPE = [
  { r0: 0.13, r1: 0.13, sx: 1.25, sz: 0.75 },           // pelvis
  { r0: 0.08, r1: 0.055 }, { r0: 0.055, r1: 0.042 },    // right thigh, shin
  { r0: 0.045, r1: 0.04, sz: 0.6 }, { r0: 0.038, r1: 0.03, sz: 0.6 }, // right foot, toe
  { r0: 0.08, r1: 0.055 }, { r0: 0.055, r1: 0.042 },    // left
  { r0: 0.045, r1: 0.04, sz: 0.6 }, { r0: 0.038, r1: 0.03, sz: 0.6 },
  { r0: 0.13, r1: 0.135, sx: 1.25, sz: 0.75 },          // spine2
  { r0: 0.135, r1: 0.145, sx: 1.3, sz: 0.75 },          // spine3
  { r0: 0.145, r1: 0.12, sx: 1.35, sz: 0.7 },           // spine4 (chest)
  { r0: 0.05, r1: 0.042 }, { r0: 0.04, r1: 0.032 }, { r0: 0.035, r1: 0.03, sz: 0.5 }, // right arm
  { r0: 0.05, r1: 0.042 }, { r0: 0.04, r1: 0.032 }, { r0: 0.035, r1: 0.03, sz: 0.5 }, // left arm
  { r0: 0.045, r1: 0.045 },                              // neck
  null,                                                  // head: a sphere, see headPiece
];
const BLEND = 0.25; // fraction of a bone's length over which its skin blends with a neighbour

/** The humanoids' material settings (besides colour): the batched player uses them too. */
export const SKIN_MATERIAL = Object.freeze({ roughness: 0.7, metalness: 0.05 });

const tmpQ = new THREE.Quaternion();
const tmpQ2 = new THREE.Quaternion();
const tmpV = new THREE.Vector3();

/** A stable colour per rig id: ids that differ only by a trailing number ("home-3", "home-7")
 *  share a hue (a team), the number varies the lightness a little. */
export function colorForId(id) {
  const { group, number } = idGroup(id);
  return new THREE.Color(groupColor(group)).offsetHSL(0, 0, 0.03 * numberShade(number));
}

/**
 * A humanoid rig: `bones` (20 THREE.Bone in seed order, named after the joints), a `skeleton`, a
 * skinned `mesh`, all under `object`. Sized from the rig's boneLen (per joint, when present and
 * valid) and its first frame of boneOff (when present), the model defaults otherwise.
 */
export class HumanoidModel {
  /** @param rig a decoded humanoid rig (numRot 20) @param options {color} */
  constructor(rig, options = {}) {
    this.kind = 'humanoid';
    this.id = rig.id;
    this.lengths = boneLengthsOf(rig);
    this.object = new THREE.Group();
    this.object.name = `rig:${rig.id}`;
    this.bones = HUMANOID_JOINTS.map((name, i) => {
      const bone = new THREE.Bone();
      bone.name = name;
      bone.quaternion.fromArray(HUMANOID_REST_ROTATIONS[i]);
      return bone;
    });
    for (let i = 1; i < HUMANOID_JOINT_COUNT; i++) this.bones[HUMANOID_PARENTS[i]].add(this.bones[i]);
    this._localRotations = this.bones.map((bone) => bone.quaternion);  // the bones' own objects
    // The bind pose: the first frame's offsets, taken into the T-pose frames (identity rotations).
    this._placeBones(firstFrameOffsets(rig), Array.from({ length: HUMANOID_JOINT_COUNT }, () => new THREE.Quaternion()));
    this.skeleton = new THREE.Skeleton(this.bones);
    const material = new THREE.MeshStandardMaterial({ color: options.color ?? colorForId(rig.id), ...SKIN_MATERIAL });
    this.color = material.color;
    this.mesh = new THREE.SkinnedMesh(buildHumanoidGeometry(this.bones, this.lengths), material);
    this.mesh.name = `skin:${rig.id}`;
    this.mesh.castShadow = true;
    this.mesh.receiveShadow = true;
    this.mesh.frustumCulled = false; // bounds move with the pose; recomputing them per frame costs more
    this.mesh.add(this.bones[0]);
    this.object.add(this.mesh);
    this.object.updateMatrixWorld(true);
    this.mesh.bind(this.skeleton);
    this._pose = null;
  }

  // Local positions of every bone: along the parent's bone, or from an offset
  // (docs/skeleton.md, "Positions"). offsets[k] is boneOff entry k (world space) or null for the
  // model default; frames[j] is the world rotation of joint j for the joints offsets hang from.
  _placeBones(offsets, frames) {
    const applyFrameInverse = (v, frameJoint) => {
      tmpV.fromArray(v).applyQuaternion(tmpQ2.copy(frames[frameJoint]).invert()).toArray(v);
    };
    for (let i = 1; i < HUMANOID_JOINT_COUNT; i++) {
      const bone = this.bones[i];
      const k = OFFSET_JOINTS[i];
      if (k === undefined) { bone.position.set(0, this.lengths[HUMANOID_PARENTS[i]], 0); continue; }
      const offset = offsets && frames ? offsets[k] : null;
      bone.position.fromArray(offsetJointPosition(i, offset, applyFrameInverse, this.lengths, tmpPosition));
    }
  }

  /** Applies a sampled pose (rigstream's createPose/samplePair shape: loc, boneRot normalised
   *  xyzw, boneOff): W_i = W_parent * R_i * q_i, root at loc, offset joints from boneOff when
   *  the rig has all four (as rig.pose() does), the model defaults otherwise. */
  setPose(pose) {
    const b = this.bones;
    b[0].position.set(pose.loc[0], pose.loc[1], pose.loc[2]);
    for (let i = 0; i < HUMANOID_JOINT_COUNT; i++) {
      tmpQ.fromArray(pose.boneRot, i * 4);
      b[i].quaternion.fromArray(HUMANOID_REST_ROTATIONS[i]).multiply(tmpQ);
    }
    if (pose.boneOff.length >= OFFSET_COUNT * 3) {
      for (let k = 0; k < OFFSET_COUNT; k++) poseOffsets[k] = finiteTriple(pose.boneOff, k * 3, poseOffsetValues[k]);
      this._placeBones(poseOffsets, worldRotations(this._localRotations, poseFrames));
    } else {
      this._placeBones(null, null);
    }
  }

  /** World positions of the 20 joints, read from the scene graph, as [[x,y,z], ...]. */
  jointPositions() {
    this.object.updateMatrixWorld(true);
    return this.bones.map((bone) => bone.getWorldPosition(tmpV).toArray());
  }

  /** Where a label goes: above the head. */
  labelAnchor(target) {
    return this.bones[HEAD_JOINT].getWorldPosition(target).add(tmpV.set(0, this.lengths[HEAD_JOINT] + 0.25, 0));
  }

  dispose() {
    this.mesh.geometry.dispose();
    this.mesh.material.dispose();
    this.skeleton.dispose();
    this.object.removeFromParent();
  }
}

const OFFSET_COUNT = DEFAULT_OFFSETS.length;
const tmpPosition = [0, 0, 0];
const poseFrames = Array.from({ length: HUMANOID_JOINT_COUNT }, () => new THREE.Quaternion());
const poseOffsets = new Array(OFFSET_COUNT).fill(null);
const poseOffsetValues = Array.from({ length: OFFSET_COUNT }, () => [0, 0, 0]);

// values[at..at+2] into out, or null (the model default) when one is not finite (hostile input).
function finiteTriple(values, at, out) {
  out[0] = values[at]; out[1] = values[at + 1]; out[2] = values[at + 2];
  return out.every(Number.isFinite) ? out : null;
}

// The bind pose: the first frame's offsets (the rig's proportions) when it has all four.
function firstFrameOffsets(rig) {
  if (!rig.boneOff || !(rig.numOff >= OFFSET_COUNT) || rig.boneOff.length < rig.numOff * 3) return null;
  return Array.from({ length: OFFSET_COUNT }, (_, k) => finiteTriple(rig.boneOff, k * 3, [0, 0, 0]));
}

// --- geometry: tubes around the bones in the bind pose, merged, with smooth skin weights.

function buildHumanoidGeometry(bones, lengths) {
  bones[0].updateMatrixWorld(true);
  const parts = [];
  for (let i = 0; i < HUMANOID_JOINT_COUNT; i++) parts.push(skinPiece(bonePiece(i, lengths[i]), i, lengths[i], bones));
  parts.push(skinPiece(hipsPiece(bones[1].position.toArray(), bones[5].position.toArray()), 0, lengths[0], bones, true));
  return mergeParts(parts, ['position', 'normal', 'skinIndex', 'skinWeight']);
}

/** Relations of a vertex to the neighbour bone it blends with (the batched skin's `rigSkin.z`). */
export const SKIN_RELATION = Object.freeze({ none: 0, parent: 1, child: 2, rigid: 3 });

/**
 * The humanoid skin in bone space, for drawing many rigs with one geometry (humanoid-batch.js):
 * every piece stays in its own bone's frame, built at the model's default lengths, and each
 * vertex carries `rigSkin` = (its bone i, the neighbour bone it blends with, the SKIN_RELATION
 * of that neighbour to i, the neighbour's weight). A rig's own lengths then only scale the
 * pieces (skinScale), and posing needs each bone's world rotation, position and local offset.
 */
export function buildBoneSpaceHumanoidGeometry() {
  const lengths = DEFAULT_BONE_LENGTHS;
  const parts = [];
  for (let i = 0; i < HUMANOID_JOINT_COUNT; i++) parts.push(boneSpacePiece(bonePiece(i, lengths[i]), i, lengths[i], false));
  const hip = (joint) => offsetJointPosition(joint, null, null, lengths, [0, 0, 0]);
  parts.push(boneSpacePiece(hipsPiece(hip(1), hip(5)), 0, lengths[0], true));
  return mergeParts(parts, ['position', 'normal', 'rigSkin']);
}

function boneSpacePiece(geometry, i, length, rigidToPelvis) {
  const n = geometry.attributes.position.count;
  const skin = new Float32Array(n * 4);
  forEachBlend(geometry, i, length, rigidToPelvis, (v, other, weight) => {
    skin[v * 4] = i;
    skin[v * 4 + 1] = other < 0 ? i : other;
    skin[v * 4 + 2] = rigidToPelvis ? SKIN_RELATION.rigid : other < 0 ? SKIN_RELATION.none
      : other === HUMANOID_PARENTS[i] ? SKIN_RELATION.parent : SKIN_RELATION.child;
    skin[v * 4 + 3] = weight;
  });
  geometry.setAttribute('rigSkin', new THREE.Float32BufferAttribute(skin, 4));
  return geometry;
}

// The length of the skin piece around bone i: tubes and head never shrink to nothing.
function skinLength(i, length) {
  return Math.max(length, i === HEAD_JOINT ? 0.05 : 0.02);
}

/** How much the skin piece of bone i built for bone length `length` is larger than the one built
 *  for the default length: along the bone (+Y) for tubes, in every direction for the head. One
 *  geometry built at the default lengths, scaled so, is the piece of any rig's (humanoid-batch.js). */
export function skinScale(i, length) {
  return skinLength(i, length) / skinLength(i, DEFAULT_BONE_LENGTHS[i]);
}

/** Does bone i's piece scale in every direction (the head) rather than along the bone? */
export const UNIFORM_SKIN_BONE = HEAD_JOINT;

function bonePiece(i, length) {
  return i === HEAD_JOINT ? headPiece(length) : tubePiece(i, length);
}

function tubePiece(i, length) {
  const s = BONE_SHAPE[i];
  const len = skinLength(i, length);
  // Cylinder's radiusTop is at +Y: the end of the bone.
  const g = new THREE.CylinderGeometry(s.r1, s.r0, len, 10, 3, false);
  g.translate(0, len / 2, 0);
  g.scale(s.sx ?? 1, 1, s.sz ?? 1);
  return g;
}

// A sphere slightly forward: all of it in proportion to the head's length.
function headPiece(length) {
  const r = skinLength(HEAD_JOINT, length) * 0.5;
  const g = new THREE.SphereGeometry(r, 12, 8);
  g.scale(0.85, 1, 0.95);
  g.translate(0, r, 0.1 * r);
  return g;
}

// A wide block across both hips (positions in the pelvis frame) so the legs join the torso.
function hipsPiece(right, left) {
  const width = Math.max(0.18, Math.hypot(right[0] - left[0], right[1] - left[1], right[2] - left[2]) + 0.12);
  const g = new THREE.CylinderGeometry(0.11, 0.11, width, 10, 1, false);
  g.rotateZ(Math.PI / 2);
  g.scale(1, 1, 0.85);
  g.translate((right[0] + left[0]) / 2, -0.02, 0);
  return g;
}

// visit(v, other, weight) per vertex of bone i's piece: near the start of the bone it blends with
// the parent, near the end with the next joint of the chain (other -1: no blend).
function forEachBlend(geometry, i, length, rigidToPelvis, visit) {
  const pos = geometry.attributes.position;
  const parent = HUMANOID_PARENTS[i];
  const child = CHAIN_CHILD[i];
  const len = skinLength(i, length);
  for (let v = 0; v < pos.count; v++) {
    const t = THREE.MathUtils.clamp(pos.getY(v) / len, 0, 1);
    if (!rigidToPelvis && parent >= 0 && t < BLEND) visit(v, parent, 0.5 * smooth(1 - t / BLEND));
    else if (!rigidToPelvis && child !== undefined && t > 1 - BLEND) visit(v, child, 0.5 * smooth((t - (1 - BLEND)) / BLEND));
    else visit(v, -1, 0);
  }
}

// Moves a piece from bone i's local frame into the bind pose and gives it skin weights.
function skinPiece(geometry, i, length, bones, rigidToPelvis = false) {
  const n = geometry.attributes.position.count;
  const skinIndex = new Uint16Array(n * 4);
  const skinWeight = new Float32Array(n * 4);
  forEachBlend(geometry, i, length, rigidToPelvis, (v, other, weight) => {
    skinIndex[v * 4] = i;
    skinWeight[v * 4] = 1 - weight;
    if (other >= 0) { skinIndex[v * 4 + 1] = other; skinWeight[v * 4 + 1] = weight; }
  });
  geometry.applyMatrix4(bones[i].matrixWorld);
  geometry.setAttribute('skinIndex', new THREE.Uint16BufferAttribute(skinIndex, 4));
  geometry.setAttribute('skinWeight', new THREE.Float32BufferAttribute(skinWeight, 4));
  return geometry;
}

function smooth(x) {
  return x * x * (3 - 2 * x);
}

// Concatenates indexed pieces into one indexed geometry (few vertices: software rasterisers
// skin every vertex on the CPU side of the GPU emulation, twice with shadows).
function mergeParts(parts, names) {
  let vertices = 0, indices = 0;
  for (const p of parts) { vertices += p.attributes.position.count; indices += p.index.count; }
  const merged = new THREE.BufferGeometry();
  for (const name of names) {
    const size = parts[0].attributes[name].itemSize;
    const out = new (name === 'skinIndex' ? Uint16Array : Float32Array)(vertices * size);
    let at = 0;
    for (const p of parts) { out.set(p.attributes[name].array, at); at += p.attributes[name].array.length; }
    merged.setAttribute(name, new THREE.BufferAttribute(out, size));
  }
  const index = new (vertices > 65535 ? Uint32Array : Uint16Array)(indices);
  let at = 0, base = 0;
  for (const p of parts) {
    const src = p.index.array;
    for (let k = 0; k < src.length; k++) index[at + k] = src[k] + base;
    at += src.length;
    base += p.attributes.position.count;
    p.dispose();
  }
  merged.setIndex(new THREE.BufferAttribute(index, 1));
  return merged;
}

/** A ball: a sphere with dark patches (so spin is visible) at loc, oriented by q_0. */
export class BallModel {
  constructor(rig, options = {}) {
    this.kind = 'ball';
    this.id = rig.id;
    const radius = options.radius ?? 0.11;
    const geometry = new THREE.IcosahedronGeometry(radius, 2);
    const colors = new Float32Array(geometry.attributes.position.count * 3);
    const p = geometry.attributes.position;
    for (let v = 0; v < p.count; v++) {
      const dark = (p.getX(v) > 0) !== (p.getY(v) > 0) !== (p.getZ(v) > 0);
      colors.fill(dark ? 0.15 : 0.95, v * 3, v * 3 + 3);
    }
    geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    this.mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.5 }));
    this.mesh.castShadow = true;
    this.mesh.name = `ball:${rig.id}`;
    this.object = this.mesh;
  }
  setPose(pose) {
    this.mesh.position.set(pose.loc[0], pose.loc[1], pose.loc[2]);
    if (pose.boneRot.length >= 4) this.mesh.quaternion.fromArray(pose.boneRot, 0);
  }
  jointPositions() {
    this.mesh.updateMatrixWorld(true);
    return [this.mesh.getWorldPosition(tmpV).toArray()];
  }
  labelAnchor(target) { return this.mesh.getWorldPosition(target).add(tmpV.set(0, 0.35, 0)); }
  dispose() {
    this.mesh.geometry.dispose();
    this.mesh.material.dispose();
    this.mesh.removeFromParent();
  }
}

/** Offsets drawn (and reported as joints) per generic rig. */
export const MAX_GENERIC_POINTS = 256;

/** Any other rig: a sphere at loc (oriented by q_0 when it has rotations) and one point per
 *  offset at loc + boneOff[k], joined to the root by lines. Joints: [root, ...offset points]. */
export class GenericRigModel {
  constructor(rig, options = {}) {
    this.kind = 'generic';
    this.id = rig.id;
    // a hostile numOff must not create millions of meshes: the first MAX_GENERIC_POINTS are drawn
    this.numOff = Math.min(MAX_GENERIC_POINTS, Math.max(0, rig.numOff | 0));
    const color = options.color ?? colorForId(rig.id);
    this.object = new THREE.Group();
    this.object.name = `generic:${rig.id}`;
    this.root = new THREE.Mesh(new THREE.SphereGeometry(0.06, 12, 8), new THREE.MeshStandardMaterial({ color }));
    this.color = this.root.material.color;
    this.root.add(new THREE.AxesHelper(0.2));
    this.object.add(this.root);
    this.points = [];
    const pointGeometry = new THREE.SphereGeometry(0.035, 8, 6);
    for (let k = 0; k < this.numOff; k++) {
      const m = new THREE.Mesh(pointGeometry, this.root.material);
      this.points.push(m);
      this.object.add(m);
    }
    this.lineGeometry = new THREE.BufferGeometry();
    this.lineGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.numOff * 6), 3));
    this.lines = new THREE.LineSegments(this.lineGeometry, new THREE.LineBasicMaterial({ color }));
    this.lines.frustumCulled = false;
    this.object.add(this.lines);
  }
  setPose(pose) {
    this.root.position.set(pose.loc[0], pose.loc[1], pose.loc[2]);
    if (pose.boneRot.length >= 4) this.root.quaternion.fromArray(pose.boneRot, 0);
    const line = this.lineGeometry.attributes.position;
    for (let k = 0; k < this.numOff; k++) {
      const x = pose.loc[0] + pose.boneOff[k * 3], y = pose.loc[1] + pose.boneOff[k * 3 + 1], z = pose.loc[2] + pose.boneOff[k * 3 + 2];
      this.points[k].position.set(x, y, z);
      line.setXYZ(k * 2, pose.loc[0], pose.loc[1], pose.loc[2]);
      line.setXYZ(k * 2 + 1, x, y, z);
    }
    line.needsUpdate = true;
  }
  jointPositions() {
    this.object.updateMatrixWorld(true);
    return [this.root, ...this.points].map((m) => m.getWorldPosition(tmpV).toArray());
  }
  labelAnchor(target) { return this.root.getWorldPosition(target).add(tmpV.set(0, 0.3, 0)); }
  dispose() {
    this.root.geometry.dispose();
    this.root.material.dispose();
    if (this.points[0]) this.points[0].geometry.dispose();
    this.lineGeometry.dispose();
    this.lines.material.dispose();
    this.object.removeFromParent();
  }
}

/** The model for a decoded rig: humanoid when it has 20 rotations, ball for type "ball",
 *  generic otherwise. */
export function createRigModel(rig, options = {}) {
  if (isHumanoidRig(rig)) return new HumanoidModel(rig, options);
  if (isBallRig(rig)) return new BallModel(rig, options);
  return new GenericRigModel(rig, options);
}

/** Convenience: a humanoid in the rest pose with the model defaults (or the given rig's sizes). */
export function createHumanoid(rig = { id: 'humanoid', numRot: 20, numOff: 0, numLen: 0 }, options = {}) {
  return new HumanoidModel(rig, options);
}

