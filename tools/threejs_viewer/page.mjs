// The page: three.js's GLTFLoader and WebGLRenderer as an application uses them, with their
// defaults (output colour space sRGB, no tone mapping), drawing into a canvas that keeps its
// pixels for readPixels. render.mjs calls window.renderGlb.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
document.body.appendChild(renderer.domElement);

// A camera given in glTF's space (+Y up): position, target, up, and either ortho
// [left, right, bottom, top] or yfov in degrees; near, far.
function givenCamera(given, aspect) {
  const camera = given.ortho
    ? new THREE.OrthographicCamera(given.ortho[0], given.ortho[1], given.ortho[3],
                                   given.ortho[2], given.near, given.far)
    : new THREE.PerspectiveCamera(given.yfov, aspect, given.near, given.far);
  camera.position.fromArray(given.position);
  camera.up.fromArray(given.up);
  camera.lookAt(new THREE.Vector3().fromArray(given.target));
  camera.updateMatrixWorld(true);
  return camera;
}

function dispose(root) {
  root.traverse((node) => {
    if (!node.isMesh) return;
    node.geometry.dispose();
    for (const material of [node.material].flat()) {
      for (const value of Object.values(material)) if (value && value.isTexture) value.dispose();
      material.dispose();
    }
  });
}

// ShaderMaterials in place of the file's materials, by material name, as an application
// takes exported shaders: {name: {vertex, fragment, uniforms: {name: number | [x, y, z(, w)]}}}.
function uniformValue(value) {
  if (!Array.isArray(value)) return value;
  return value.length === 3 ? new THREE.Vector3(...value) : new THREE.Vector4(...value);
}

function useShaders(root, shaders) {
  root.traverse((node) => {
    if (!node.isMesh || !(node.material.name in shaders)) return;
    const shader = shaders[node.material.name];
    const uniforms = {};
    for (const [name, value] of Object.entries(shader.uniforms)) {
      uniforms[name] = { value: uniformValue(value) };
    }
    node.material.dispose();
    node.material = new THREE.ShaderMaterial({
      name: shader.name, vertexShader: shader.vertex, fragmentShader: shader.fragment,
      uniforms, side: THREE.DoubleSide });
  });
}

window.renderGlb = async (url, width, height, given, shaders) => {
  renderer.setSize(width, height, false);
  const gltf = await new GLTFLoader().loadAsync(url);
  gltf.scene.updateMatrixWorld(true);
  if (shaders) useShaders(gltf.scene, shaders);
  let camera;
  if (given) {
    camera = givenCamera(given, width / height);
  } else {
    camera = gltf.cameras[0];
    if (!camera) throw new Error('the file has no camera and none was given');
  }
  renderer.setClearColor(0x000000, 1);
  renderer.render(gltf.scene, camera);
  const gl = renderer.getContext();
  const pixels = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  dispose(gltf.scene);
  let text = '';
  for (let i = 0; i < pixels.length; i += 0x8000) {
    text += String.fromCharCode.apply(null, pixels.subarray(i, i + 0x8000));
  }
  return btoa(text);
};
const context = renderer.getContext();
const debug = context.getExtension('WEBGL_debug_renderer_info');
window.judgeInfo = {
  three: THREE.REVISION,
  webgl: context.getParameter(debug ? debug.UNMASKED_RENDERER_WEBGL : context.RENDERER),
};
