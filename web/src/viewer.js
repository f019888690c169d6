// The 3D view: orbit controls, the preview's lighting (a sky light and a warm key light from
// the upper front, as the project's renderer lights a flower), organ picking, wireframe and
// texture toggles, bloom playback, and instanced gardens.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

export class Viewer {
  constructor(container) {
    this.container = container;
    // Multisampling, unless the browser draws in software (SwiftShader, llvmpipe: a machine or
    // virtual machine without a GPU), where it triples a frame's time.
    this.software = softwareRenderer();
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color().setRGB(0.96, 0.96, 0.94, THREE.SRGBColorSpace);
    this.camera = new THREE.PerspectiveCamera(30, 1, 0.001, 100);
    this.camera.position.set(0.25, 0.22, 0.4);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.requestRender());
    this.scene.add(new THREE.HemisphereLight(0xf4f6ff, 0x6a665e, 1.6));
    const key = new THREE.DirectionalLight(0xfff3e6, 2.2);
    key.position.set(0.6, 1.0, 0.8);
    this.scene.add(key);
    const fill = new THREE.DirectionalLight(0xe6eeff, 0.5);
    fill.position.set(-0.8, 0.3, -0.5);
    this.scene.add(fill);
    // Textures by the bytes of their PNG: while a slider moves most textures stay the same, and
    // decoding and uploading them again would be most of a preview's time.
    this.textureCache = new Map();  // key -> { texture, used }
    this.generation = 0;
    this.loader = new GLTFLoader();
    this.loader.register((parser) => new TextureCachePlugin(parser, this));
    this.trash = [];  // models replaced, disposed after the next frame (their programs stay warm)
    this.model = null;
    this.overlay = new THREE.Group();  // diagram drawings
    this.scene.add(this.overlay);
    this.mixer = null;
    this.clip = null;
    this.wireframe = false;
    this.textures = true;
    this.onPick = null;
    this.onFrame = null;  // called after each render with the time of the frame
    this.pending = false;
    this.framed = false;
    this.resize();
    new ResizeObserver(() => this.resize()).observe(container);
    this.installPicking();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = w + 'px';
    this.renderer.domElement.style.height = h + 'px';
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((t) => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
      this.emptyTrash();
      if (this.onFrame) this.onFrame(t);
    });
  }

  /// Parses a GLB and shows it in place of the current model; resolves when it is in the scene.
  async show(bytes, { keepView = true, instanced = false } = {}) {
    this.generation += 1;
    const gltf = await this.loader.parseAsync(bytes, '');
    const root = instanced ? instance(gltf.scene) : gltf.scene;
    this.clear();
    this.model = root;
    this.scene.add(root);
    this.applyLook();
    this.mixer = null;
    this.clip = gltf.animations[0] || null;
    if (this.clip) {
      this.mixer = new THREE.AnimationMixer(root);
      // Played but never advanced by a clock: the timeline sets its time (a paused action
      // would ignore setTime).
      const action = this.mixer.clipAction(this.clip);
      action.setLoop(THREE.LoopOnce, 1);
      action.clampWhenFinished = true;  // the end of the timeline is the open flower, not frame 0 again
      action.play();
      this.action = action;
      this.setTime(0);
    }
    if (!keepView || !this.framed) this.frame();
    // Drawn at the next animation frame (drawing at once measured slower here: the frame's
    // rasterisation then competes with the compositor's).
    this.requestRender();
    return root;
  }

  clear() {
    if (this.model) {
      this.scene.remove(this.model);
      this.trash.push(this.model);
    }
    this.model = null;
    this.clip = null;
    this.mixer = null;
  }

  /// Frees the replaced models once the new one has been drawn with the same shader programs,
  /// and the cached textures the newest model does not use.
  emptyTrash() {
    for (const old of this.trash) {
      old.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        for (const m of materials(o)) m.dispose();
      });
    }
    this.trash = [];
    for (const [key, entry] of this.textureCache) {
      if (entry.used < this.generation - 1) { entry.texture.dispose(); this.textureCache.delete(key); }
    }
  }

  clearOverlay() {
    for (const c of [...this.overlay.children]) {
      this.overlay.remove(c);
      c.traverse((o) => { if (o.geometry) o.geometry.dispose(); for (const m of materials(o)) m.dispose(); });
    }
  }

  /// Bloom time in [0, 1] of the clip.
  setTime(f) {
    if (!this.mixer || !this.clip) return;
    // Reaching the end pauses a LoopOnce action, which would then ignore the next setTime.
    this.action.paused = false;
    this.action.enabled = true;
    this.mixer.setTime(f * this.clip.duration);
    this.requestRender();
  }

  frame(object = null) {
    const target = object || (this.model && !isEmpty(this.model) ? this.model : this.overlay);
    const box = new THREE.Box3().setFromObject(target);
    if (box.isEmpty()) return;
    const size = box.getSize(new THREE.Vector3()).length();
    const centre = box.getCenter(new THREE.Vector3());
    const dir = new THREE.Vector3(0.45, 0.38, 0.8).normalize();
    this.camera.near = size / 200;
    this.camera.far = size * 50;
    this.camera.position.copy(centre).addScaledVector(dir, size * 2.0);
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
    this.framed = true;
    this.requestRender();
  }

  setWireframe(on) { this.wireframe = on; this.applyLook(); }
  setTextures(on) { this.textures = on; this.applyLook(); }

  applyLook() {
    const visit = (root) => root && root.traverse((o) => {
      for (const m of materials(o)) {
        if (m.userData.map === undefined) m.userData.map = m.map || null;
        m.wireframe = this.wireframe;
        const map = this.textures ? m.userData.map : null;
        if (m.map !== map) { m.map = map; m.needsUpdate = true; }
      }
    });
    visit(this.model);
    this.requestRender();
  }

  triangleCount() {
    let n = 0;
    if (!this.model) return 0;
    this.model.traverse((o) => {
      if (!o.isMesh) return;
      const g = o.geometry;
      const t = (g.index ? g.index.count : g.attributes.position.count) / 3;
      n += t * (o.isInstancedMesh ? o.count : 1);
    });
    return n;
  }

  meshCount() {
    let n = 0;
    if (this.model) this.model.traverse((o) => { if (o.isMesh) n += 1; });
    return n;
  }

  /// Objects of the overlay and model under a pointer position (client pixels), nearest first.
  hits(clientX, clientY, objects) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.params.Line.threshold = 0.004;
    ray.setFromCamera(ndc, this.camera);
    return ray.intersectObjects(objects, true);
  }

  installPicking() {
    const el = this.renderer.domElement;
    let down = null;
    el.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    el.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4 || !this.model || !this.onPick) return;
      const hit = this.hits(e.clientX, e.clientY, [this.model])[0];
      this.onPick(hit ? organOf(hit.object) : null, hit);
    });
  }
}

/// True when WebGL is drawn by a software rasteriser.
function softwareRenderer() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}

/// Serves a texture whose PNG bytes were seen before from the viewer's cache (GLTFLoader plugin).
class TextureCachePlugin {
  constructor(parser, viewer) { this.parser = parser; this.viewer = viewer; this.name = 'anthesis_texture_cache'; }

  loadTexture(index) {
    const parser = this.parser, json = parser.json;
    const def = json.textures[index];
    const source = json.images[def.source];
    if (source.bufferView === undefined) return null;
    const cache = this.viewer.textureCache;
    return parser.getDependency('bufferView', source.bufferView).then((buffer) => {
      const key = fnv(new Uint8Array(buffer)) + ':' + buffer.byteLength + ':' + (def.sampler ?? '');
      const hit = cache.get(key);
      if (hit) { hit.used = this.viewer.generation; return hit.texture; }
      return parser.loadTextureImage(index, def.source, parser.textureLoader).then((texture) => {
        if (texture) cache.set(key, { texture, used: this.viewer.generation });
        return texture;
      });
    });
  }
}

function fnv(bytes) {
  let h = 0x811c9dc5;
  for (let i = 0; i < bytes.length; ++i) h = Math.imul(h ^ bytes[i], 0x01000193);
  return (h >>> 0).toString(16);
}

function materials(o) { return !o.material ? [] : Array.isArray(o.material) ? o.material : [o.material]; }
function isEmpty(o) { let n = 0; o.traverse((c) => { if (c.isMesh) n += 1; }); return n === 0; }

/// The organ node of a hit: the nearest ancestor with Anthesis's extras (its kind, attributes);
/// three.js drops the dot of `petal.3` from node names, so the index is the name's digits.
export function organOf(object) {
  for (let o = object; o; o = o.parent) {
    const a = o.userData && o.userData.anthesis;
    if (!a) continue;
    const m = /(\d+)$/.exec(o.userData.name || o.name || '');  // GLTFLoader keeps the original name there
    const index = m ? Number(m[1]) : 0;
    return { name: `${a.kind}.${index}`, kind: a.kind, index, attributes: a.attributes || {} };
  }
  return null;
}

/// A garden's scene with every mesh that several nodes share drawn as one InstancedMesh.
function instance(root) {
  root.updateMatrixWorld(true);
  const groups = new Map();
  root.traverse((o) => {
    if (!o.isMesh) return;
    const key = o.geometry.uuid + '|' + o.material.uuid;
    if (!groups.has(key)) groups.set(key, []);
    groups.get(key).push(o);
  });
  const out = new THREE.Group();
  out.name = root.name;
  for (const meshes of groups.values()) {
    const m = new THREE.InstancedMesh(meshes[0].geometry, meshes[0].material, meshes.length);
    meshes.forEach((mesh, i) => m.setMatrixAt(i, mesh.matrixWorld));
    m.instanceMatrix.needsUpdate = true;
    m.computeBoundingSphere();
    m.name = meshes[0].name;
    out.add(m);
  }
  return out;
}
