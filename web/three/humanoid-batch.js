// Many humanoids in one draw call (docs/player.md, "Many rigs"): every rig's pose is written
// straight into one Float32Array, the data of one float texture (row k: instance k's 20 bones);
// one InstancedMesh of one shared bone-space geometry (models.js, buildBoneSpaceHumanoidGeometry)
// is posed from it in the vertex shader. three's own standard and depth materials are used, with
// their skinning chunks swapped for this, so lighting and shadows are three's. A rig's own bone
// lengths and offsets are in its texture row, not in a geometry of its own. The per-rig handle
// (BatchedHumanoid) has the model interface the player and the viewer use.
import * as THREE from 'three';
import {
  HUMANOID_PARENTS, HUMANOID_REST_ROTATIONS, HUMANOID_JOINT_COUNT, OFFSET_JOINTS,
  HEAD_JOINT, boneLengthsOf, offsetJointPosition,
} from './skeleton.js';
import { colorForId, buildBoneSpaceHumanoidGeometry, skinScale, SKIN_MATERIAL, SKIN_RELATION, UNIFORM_SKIN_BONE } from './models.js';

const JOINTS = HUMANOID_JOINT_COUNT;
// Per bone, three RGBA texels: world rotation (x, y, z, w); world position and skin scale
// (x, y, z, s); position in the parent's frame (x, y, z, 0).
const BONE_FLOATS = 12;
const RIG_FLOATS = JOINTS * BONE_FLOATS;     // one texture row
const FIRST_CAPACITY = 32;                   // instances; doubled when full, up to the player's maxRigs
const PARENTS = Int32Array.from(HUMANOID_PARENTS);
const REST = Float64Array.from(HUMANOID_REST_ROTATIONS.flat());
const OFFSET_OF = Int32Array.from({ length: JOINTS }, (_, i) => OFFSET_JOINTS[i] ?? -1);
const OFFSET_COUNT = OFFSET_OF.reduce((n, k) => n + (k >= 0 ? 1 : 0), 0);

// GLSL: the vertex of piece rigSkin.x, blended with bone rigSkin.y (SKIN_RELATION rigSkin.z,
// weight rigSkin.w), posed from row gl_InstanceID of the bone texture. Under a neighbour the
// vertex rides rigidly on it as in the rest pose: a parent carries the piece at the bone's offset
// and rest rotation, a chain child carries it at the inverse of its own (docs/skeleton.md).
const R = SKIN_RELATION;
const SKIN_PARS = /* glsl */`
attribute vec4 rigSkin;
uniform highp sampler2D rigBones;
uniform vec4 rigRest[${JOINTS}];
vec4 rigTexel(const in int bone, const in int k) {
  return texelFetch(rigBones, ivec2(bone * 3 + k, gl_InstanceID), 0);
}
vec3 rigRotate(const in vec4 q, const in vec3 v) {
  vec3 t = 2.0 * cross(q.xyz, v);
  return v + q.w * t + cross(q.xyz, t);
}
void rigPose(inout vec3 position, inout vec3 normal) {
  int bone = int(rigSkin.x), other = int(rigSkin.y), relation = int(rigSkin.z);
  vec4 q = rigTexel(bone, 0), p = rigTexel(bone, 1);
  float s = relation == ${R.rigid} ? 1.0 : p.w;
  vec3 local = bone == ${UNIFORM_SKIN_BONE} ? position * s : vec3(position.x, position.y * s, position.z);
  vec3 posed = p.xyz + rigRotate(q, local);
  vec3 turned = rigRotate(q, normal);
  if (relation == ${R.parent} || relation == ${R.child}) {
    vec4 rest = relation == ${R.parent} ? rigRest[bone] : vec4(-rigRest[other].xyz, rigRest[other].w);
    vec3 inOther = relation == ${R.parent} ? rigTexel(bone, 2).xyz + rigRotate(rest, local)
      : rigRotate(rest, local - rigTexel(other, 2).xyz);
    vec4 qo = rigTexel(other, 0);
    posed = mix(posed, rigTexel(other, 1).xyz + rigRotate(qo, inOther), rigSkin.w);
    turned = mix(turned, rigRotate(qo, rigRotate(rest, normal)), rigSkin.w);
  }
  position = posed;
  normal = turned;
}
`;
// skinbase runs before both the normal and the position chunks in three's vertex shaders.
const SKIN_BASE = /* glsl */`
vec3 rigPosition = position;
vec3 rigNormal = normal;
rigPose(rigPosition, rigNormal);
`;
const SKIN_NORMAL = 'objectNormal = rigNormal;';
const SKIN_VERTEX = 'transformed = rigPosition;';

// Makes a three.js material pose by the bone texture in `uniform` ({value: texture}).
function skinnedByTexture(material, uniform, rest) {
  material.onBeforeCompile = (shader) => {
    shader.uniforms.rigBones = uniform;
    shader.uniforms.rigRest = rest;
    shader.vertexShader = shader.vertexShader
      .replace('#include <skinning_pars_vertex>', SKIN_PARS)
      .replace('#include <skinbase_vertex>', SKIN_BASE)
      .replace('#include <skinnormal_vertex>', SKIN_NORMAL)
      .replace('#include <skinning_vertex>', SKIN_VERTEX);
  };
  material.customProgramCacheKey = () => 'rigstream-humanoid-batch';
  return material;
}

/**
 * The batch: owns the shared geometry, the materials, the bone texture and the InstancedMesh
 * (`mesh`, added to `parent`). Per frame: beginFrame(), then setPose on each rig's handle (a
 * visible handle takes the next instance), then endFrame(). Nothing is allocated per frame.
 */
export class HumanoidBatch {
  /** @param parent THREE.Object3D the mesh goes into @param options {maxRigs} */
  constructor(parent, options = {}) {
    this.parent = parent;
    this.maxRigs = options.maxRigs ?? Infinity;
    this.geometry = buildBoneSpaceHumanoidGeometry();
    this._texture = { value: null }; // the shaders' uniform: the current bone texture
    const rest = { value: HUMANOID_REST_ROTATIONS.map((q) => new THREE.Vector4(...q)) };
    this.material = skinnedByTexture(new THREE.MeshStandardMaterial({ color: 0xffffff, ...SKIN_MATERIAL }), this._texture, rest);
    this.depthMaterial = skinnedByTexture(new THREE.MeshDepthMaterial(), this._texture, rest);
    this.distanceMaterial = skinnedByTexture(new THREE.MeshDistanceMaterial(), this._texture, rest);
    this.handles = new Set();
    this.count = 0;                 // instances drawn this frame
    this.frameNumber = 0;
    this._colorsChanged = false;
    this.capacity = 0;
    this.mesh = null;
    this.boneData = null;           // the bone texture's data: RIG_FLOATS per instance
    this._grow(FIRST_CAPACITY);
  }

  /** The bone texture (a DataTexture over boneData; replaced when the batch grows). */
  get texture() { return this._texture.value; }

  /** A handle for a new humanoid rig (options {color}). */
  create(rig, options = {}) {
    const handle = new BatchedHumanoid(this, rig, options);
    this.handles.add(handle);
    if (this.handles.size > this.capacity) this._grow(this.capacity * 2);
    return handle;
  }

  /** Starts a frame: instances are handed out again from 0. */
  beginFrame() {
    this.frameNumber++;
    this.count = 0;
  }

  /** Ends a frame: draws the instances posed since beginFrame(). */
  endFrame() {
    this.mesh.count = this.count;
    this.mesh.visible = this.count > 0;
    this._texture.value.needsUpdate = true;
    if (this._colorsChanged) this.mesh.instanceColor.needsUpdate = true;
    this._colorsChanged = false;
  }

  dispose() {
    for (const handle of [...this.handles]) handle.dispose();
    this.mesh.removeFromParent();
    this.mesh.dispose();
    this._texture.value.dispose();
    this.geometry.dispose();
    this.material.dispose();
    this.depthMaterial.dispose();
    this.distanceMaterial.dispose();
  }

  // The instance slot of `handle` this frame (a second setPose in one frame reuses its slot);
  // -1 when every slot is taken (more setPose calls than handles: not the player's protocol).
  _instanceFor(handle) {
    if (handle._frame === this.frameNumber) return handle._instance;
    if (this.count >= this.capacity) return -1;
    const k = this.count++;
    handle._frame = this.frameNumber;
    handle._instance = k;
    if (this._order[k] !== handle) {
      this._order[k] = handle;
      const c = this.mesh.instanceColor.array;
      c[k * 3] = handle.color.r; c[k * 3 + 1] = handle.color.g; c[k * 3 + 2] = handle.color.b;
      this._colorsChanged = true;
    }
    return k;
  }

  // A larger texture and mesh (rare: capacity doubles; may happen mid-frame, so what is already
  // written this frame is kept).
  _grow(capacity) {
    capacity = Math.max(FIRST_CAPACITY, Math.min(capacity, roundUpPowerOfTwo(this.maxRigs)));
    const old = this.mesh, oldData = this.boneData, oldOrder = this._order;
    this.capacity = capacity;
    this.boneData = new Float32Array(capacity * RIG_FLOATS);
    const texture = new THREE.DataTexture(this.boneData, RIG_FLOATS / 4, capacity, THREE.RGBAFormat, THREE.FloatType);
    texture.name = 'rigstream humanoid bones';
    const mesh = new THREE.InstancedMesh(this.geometry, this.material, capacity);
    mesh.name = 'rigstream humanoids';
    mesh.instanceColor = new THREE.InstancedBufferAttribute(new Float32Array(capacity * 3), 3);
    mesh.customDepthMaterial = this.depthMaterial;
    mesh.customDistanceMaterial = this.distanceMaterial;
    mesh.castShadow = true;
    mesh.receiveShadow = true;
    mesh.frustumCulled = false;  // the instances move with their poses; bounds would cost more than they save
    mesh.count = 0;
    mesh.visible = false;
    this._order = new Array(capacity).fill(null);
    if (old) {
      this.boneData.set(oldData);
      mesh.instanceColor.array.set(old.instanceColor.array);
      for (let k = 0; k < oldOrder.length; k++) this._order[k] = oldOrder[k];
      mesh.count = old.count;
      mesh.visible = old.visible;
      old.parent?.add(mesh);
      old.removeFromParent();
      old.dispose();
      this._texture.value.dispose();
    } else {
      this.parent.add(mesh);
    }
    this._texture.value = texture;
    this.mesh = mesh;
  }
}

function roundUpPowerOfTwo(n) {
  return Number.isFinite(n) ? 2 ** Math.ceil(Math.log2(Math.max(1, n))) : Infinity;
}

// --- the pose maths (docs/skeleton.md): per rig, world rotations W_i = W_parent * R_i * q_i and
// joint positions P_i = P_parent + W_parent t_i, in float64, written with t_i and the skin scale.

const worldQ = new Float64Array(JOINTS * 4);   // world rotations of the rig being posed
const localQ = new Float64Array(4);            // R_i * q_i of the joint being posed
const offsetIn = [0, 0, 0];
const offsetOut = [0, 0, 0];

// In place: v = W_frameJoint^-1 v (offsetJointPosition's frame change).
function applyFrameInverse(v, frameJoint) {
  const q = frameJoint * 4;
  rotateInto(-worldQ[q], -worldQ[q + 1], -worldQ[q + 2], worldQ[q + 3], v[0], v[1], v[2], v, 0);
}

// out[at..at+3] = a b (Hamilton product, xyzw).
function mulQuatInto(ax, ay, az, aw, bx, by, bz, bw, out, at) {
  out[at] = aw * bx + ax * bw + ay * bz - az * by;
  out[at + 1] = aw * by - ax * bz + ay * bw + az * bx;
  out[at + 2] = aw * bz + ax * by - ay * bx + az * bw;
  out[at + 3] = aw * bw - ax * bx - ay * by - az * bz;
}

// out[at..at+2] = q v for a unit quaternion q (v + w t + u x t with u = q.xyz, t = 2 u x v).
function rotateInto(qx, qy, qz, qw, vx, vy, vz, out, at) {
  const tx = 2 * (qy * vz - qz * vy), ty = 2 * (qz * vx - qx * vz), tz = 2 * (qx * vy - qy * vx);
  out[at] = vx + qw * tx + (qy * tz - qz * ty);
  out[at + 1] = vy + qw * ty + (qz * tx - qx * tz);
  out[at + 2] = vz + qw * tz + (qx * ty - qy * tx);
}

// Offset k of joint i from a pose that has all four, when finite (else null: the model default,
// as HumanoidModel does), in offsetIn.
function poseOffset(pose, i) {
  const k = OFFSET_OF[i];
  if (k < 0 || pose.boneOff.length < OFFSET_COUNT * 3) return null;
  const o = pose.boneOff;
  offsetIn[0] = o[k * 3]; offsetIn[1] = o[k * 3 + 1]; offsetIn[2] = o[k * 3 + 2];
  return Number.isFinite(offsetIn[0]) && Number.isFinite(offsetIn[1]) && Number.isFinite(offsetIn[2]) ? offsetIn : null;
}

// Poses `handle` by `pose`: joints into handle.joints, the bones into out[at..at + RIG_FLOATS)
// when `out` is given.
function poseHumanoid(handle, pose, out, at) {
  const P = handle.joints, T = handle._translations, scale = handle._scale, rot = pose.boneRot;
  for (let i = 0; i < JOINTS; i++) {
    const a = i * 4, c = i * 3;
    const rx = REST[a], ry = REST[a + 1], rz = REST[a + 2], rw = REST[a + 3];
    const qx = rot[a], qy = rot[a + 1], qz = rot[a + 2], qw = rot[a + 3];
    mulQuatInto(rx, ry, rz, rw, qx, qy, qz, qw, localQ, 0);  // local = R_i * q_i
    const p = PARENTS[i];
    let tx = 0, ty = 0, tz = 0;
    if (p < 0) {
      worldQ[a] = localQ[0]; worldQ[a + 1] = localQ[1]; worldQ[a + 2] = localQ[2]; worldQ[a + 3] = localQ[3];
      P[0] = pose.loc[0]; P[1] = pose.loc[1]; P[2] = pose.loc[2];
    } else {
      const b = p * 4;
      const px = worldQ[b], py = worldQ[b + 1], pz = worldQ[b + 2], pw = worldQ[b + 3];
      mulQuatInto(px, py, pz, pw, localQ[0], localQ[1], localQ[2], localQ[3], worldQ, a);
      // where joint i sits in its parent's frame: along the parent bone, or from the pose's offset
      const offset = poseOffset(pose, i);
      if (offset) {
        offsetJointPosition(i, offset, applyFrameInverse, handle.lengths, offsetOut);
        tx = offsetOut[0]; ty = offsetOut[1]; tz = offsetOut[2];
      } else {
        tx = T[c]; ty = T[c + 1]; tz = T[c + 2];
      }
      rotateInto(px, py, pz, pw, tx, ty, tz, P, c);
      P[c] += P[p * 3]; P[c + 1] += P[p * 3 + 1]; P[c + 2] += P[p * 3 + 2];
    }
    if (!out) continue;
    const o = at + i * BONE_FLOATS;
    out[o] = worldQ[a]; out[o + 1] = worldQ[a + 1]; out[o + 2] = worldQ[a + 2]; out[o + 3] = worldQ[a + 3];
    out[o + 4] = P[c]; out[o + 5] = P[c + 1]; out[o + 6] = P[c + 2]; out[o + 7] = scale[i];
    out[o + 8] = tx; out[o + 9] = ty; out[o + 10] = tz; out[o + 11] = 0;
  }
}

const tmpVector = new THREE.Vector3();

/**
 * One humanoid of a HumanoidBatch: the model interface (kind, id, object, color, setPose,
 * jointPositions, labelAnchor, dispose) reading from the batch. `object` is not in the scene: its
 * `visible` says whether the rig is drawn (the player sets it before setPose); `joints` holds the
 * 20 joint positions of the last pose (the batch mesh's frame), `lengths` the bone lengths.
 */
export class BatchedHumanoid {
  constructor(batch, rig, options = {}) {
    this.kind = 'humanoid';
    this.id = rig.id;
    this.batch = batch;
    this.lengths = boneLengthsOf(rig);
    this.color = new THREE.Color(options.color ?? colorForId(rig.id));
    this.object = new THREE.Object3D();
    this.object.name = `rig:${rig.id}`;
    this.joints = new Float64Array(JOINTS * 3);
    this._frame = -1;
    this._instance = -1;
    // Joint i in its parent's frame when the pose has no offsets (model default offsets).
    this._translations = new Float64Array(JOINTS * 3);
    for (let i = 1; i < JOINTS; i++) {
      const t = OFFSET_OF[i] < 0 ? [0, this.lengths[PARENTS[i]], 0]
        : offsetJointPosition(i, null, null, this.lengths, offsetOut);
      this._translations.set(t, i * 3);
    }
    this._scale = Float64Array.from(this.lengths, (length, i) => skinScale(i, length));
  }

  /** Poses the rig (a createPose/samplePair pose with normalised rotations) and, when
   *  object.visible, draws it this frame. */
  setPose(pose) {
    const k = this.object.visible ? this.batch._instanceFor(this) : -1;
    poseHumanoid(this, pose, k >= 0 ? this.batch.boneData : null, k * RIG_FLOATS);
  }

  /** World positions of the 20 joints of the last pose, as [[x,y,z], ...]. */
  jointPositions() {
    const mesh = this.batch.mesh;
    mesh.updateWorldMatrix(true, false);
    const out = [];
    for (let i = 0; i < JOINTS; i++) out.push(this._world(i, tmpVector).toArray());
    return out;
  }

  /** Where a label goes: above the head. */
  labelAnchor(target) {
    return this._world(HEAD_JOINT, target).add(tmpVector.set(0, this.lengths[HEAD_JOINT] + 0.25, 0));
  }

  dispose() {
    this.batch.handles.delete(this);
    this.object.visible = false;
  }

  _world(i, target) {
    return target.set(this.joints[i * 3], this.joints[i * 3 + 1], this.joints[i * 3 + 2]).applyMatrix4(this.batch.mesh.matrixWorld);
  }
}
