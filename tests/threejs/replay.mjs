// Replays a .glb in three.js (GLTFLoader + AnimationMixer, in Node) and prints the world
// transforms of the named nodes at the given times as JSON.
//
//   node tests/threejs/replay.mjs NODE_MODULES FILE.glb T1,T2,... NAME1,NAME2,... [local]
//
// With `local`, node-local transforms (relative to the parent) are printed instead.
//
// NODE_MODULES is the folder `three` is installed in (imported by path, so this script needs
// no package.json of its own).
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [modules, file, timeList, nameList, space] = process.argv.slice(2);
const url = (p) => pathToFileURL(join(modules, p)).href;
const THREE = await import(url('three/build/three.module.js'));
const { GLTFLoader } = await import(url('three/examples/jsm/loaders/GLTFLoader.js'));
// No DOM in Node: images are not decoded (the motion does not need them).
globalThis.self ??= globalThis;
THREE.ImageLoader.prototype.load = function (_url, _onLoad, _onProgress, onError) {
  setTimeout(() => onError?.(new Error('images are not decoded in Node')));
  return {};
};
THREE.TextureLoader.prototype.load = function (_url, _onLoad, _onProgress, onError) {
  setTimeout(() => onError?.(new Error('images are not decoded in Node')));
  return new THREE.Texture();
};
console.error = () => {}; // GLTFLoader reports each texture it could not load

const bytes = readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
const mixer = new THREE.AnimationMixer(gltf.scene);
for (const clip of gltf.animations) mixer.clipAction(clip).play();

const times = timeList.split(',').map(Number);
const names = nameList.split(',');
const objects = {};
for (const name of names) {
  const object = gltf.scene.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(name));
  if (!object) {
    console.error(`replay.mjs: no node named ${name}`);
    process.exit(2);
  }
  objects[name] = { object, poses: [] };
}
const p = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
for (const t of times) {
  mixer.setTime(t);
  gltf.scene.updateMatrixWorld(true);
  for (const name of names) {
    const o = objects[name].object;
    (space === 'local' ? o.matrix : o.matrixWorld).decompose(p, q, s);
    objects[name].poses.push({ time: t, translation: p.toArray(), rotation: q.toArray(), scale: s.toArray() });
  }
}
const out = {};
for (const name of names) out[name] = objects[name].poses;
process.stdout.write(JSON.stringify({ duration: gltf.animations[0]?.duration ?? 0, objects: out }));
