// Skinned vertex positions as three.js computes them (GLTFLoader + AnimationMixer +
// SkinnedMesh.getVertexPosition, in Node), in world space, as JSON.
//
//   node crates/gltf/tests/threejs/skin.mjs NODE_MODULES FILE.glb ANIMATION_INDEX T1,T2,... STRIDE
//
// Prints {"primitives":[{"node":N,"mesh":M,"primitive":P,"vertices":[i,...],"positions":[[[x,y,z],...] per time]}]}
// for every skinned primitive, every STRIDE-th vertex.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [modules, file, animation, timeList, strideText] = process.argv.slice(2);
const url = (p) => pathToFileURL(join(modules, p)).href;
const THREE = await import(url('three/build/three.module.js'));
const { GLTFLoader } = await import(url('three/examples/jsm/loaders/GLTFLoader.js'));
// No DOM in Node: images are not decoded (the geometry does not need them).
THREE.ImageLoader.prototype.load = function (_url, _onLoad, _onProgress, onError) {
  setTimeout(() => onError?.(new Error('images are not decoded in Node')));
  return {};
};
console.error = () => {}; // GLTFLoader reports each texture it could not load
globalThis.self ??= globalThis;
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) { super(type); Object.assign(this, init); }
};

const bytes = readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const loader = new GLTFLoader();
const gltf = await new Promise((resolve, reject) => loader.parse(buffer, '', resolve, reject));
const mixer = new THREE.AnimationMixer(gltf.scene);
const clip = gltf.animations[Number(animation)];
if (clip) mixer.clipAction(clip).play();
const times = timeList.split(',').map(Number);
const stride = Number(strideText);

const meshes = [];
gltf.scene.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
const out = [];
for (const mesh of meshes) {
  const assoc = gltf.parser.associations.get(mesh) ?? {};
  // A one-primitive mesh is its node's object; a multi-primitive one is a child of it.
  const node = assoc.nodes ?? gltf.parser.associations.get(mesh.parent)?.nodes;
  const count = mesh.geometry.attributes.position.count;
  const vertices = [];
  for (let i = 0; i < count; i += stride) vertices.push(i);
  out.push({ node, mesh: assoc.meshes, primitive: assoc.primitives, vertices, positions: [], object: mesh });
}
const v = new THREE.Vector3();
for (const t of times) {
  mixer.setTime(t);
  gltf.scene.updateMatrixWorld(true);
  for (const p of out) {
    p.object.skeleton.update();
    p.positions.push(p.vertices.map((i) => p.object.getVertexPosition(i, v).applyMatrix4(p.object.matrixWorld).toArray()));
  }
}
for (const p of out) delete p.object;
process.stdout.write(JSON.stringify({ primitives: out }));
