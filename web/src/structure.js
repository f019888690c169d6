// The structure panel (paper 002): the inflorescence diagram in 3D with its gestures (drag a
// stem, branch or flower to change a length, angle or size; drop a named diagram on a branch to
// engraft it) and the derived type named as it changes; the floral diagram in 2D (drag an
// element out or round to change its ring's distance or rotation, with Shift its size, with
// Alt its down angle); organs sketched from strokes on a drawing plane.
import * as THREE from 'three';
import { postJson, postGlb, getJson, base64ToBuffer } from './api.js';

const SVG = 'http://www.w3.org/2000/svg';
const svg = (tag, attrs = {}) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
};
const html = (s) => { const t = document.createElement('template'); t.innerHTML = s.trim(); return t.content.firstChild; };

// What a drag on each part of an inflorescence diagram sets (Fig. 3b).
const GESTURES = {
  stem: { param: 'Hs', label: 'stem height (H)', scale: 1 },
  branch: { param: 'Lb', label: 'branch length (D)', scale: 1, perBranch: true },
  flower: { param: 'Rb', label: 'flower size (E)', scale: 0.2, perBranch: true },
};
// Strokes each organ needs (sketch.h): the organ is built when the last one ends.
const STROKES = { petal: 2, sepal: 2, pistil: 2, stamen: 2, stem: 1 };

export class StructurePanel {
  constructor(root, viewer, status) {
    this.root = root;
    this.viewer = viewer;
    this.status = status;
    this.inflorescence = null;  // the last answer
    this.floral = null;
    this.edits = [];
    this.view = 'inflorescence';
    this.strokes = [];
    this.kind = 'petal';
    this.active = false;
  }

  async init() {
    const names = await getJson('/api/structure/inflorescences');
    this.root.append(html(`<div>
      <div class="row"><button id="view-inflorescence" class="primary">inflorescence</button>
        <button id="view-floral">floral diagram</button><button id="view-sketch">sketch organs</button></div>
      <section id="sec-inflorescence">
        <div class="row"><label>start from</label><select id="inflorescence-name"></select></div>
        <div class="row">type: <span class="derived" id="derived-type"></span></div>
        <div class="hint">Drag the stem, a branch or a flower up or down in the view to change the stem's height,
          that branch's length or its flower's size; Shift-drag a branch changes its down angle.
          Drag a diagram below onto a branch to engraft it there.</div>
        <div class="chips" id="graft-chips"></div>
        <div class="row"><label>N</label><button id="degree-down">−</button><span id="degree"></span><button id="degree-up">+</button>
          <button id="inflorescence-undo">undo edit</button></div>
        <div class="hint" id="edit-log"></div>
      </section>
      <section id="sec-floral" hidden>
        <svg id="floral-svg" viewBox="-1 -1 2 2"></svg>
        <div class="hint">Drag an element outward or round: its ring's distance or rotation. Shift-drag: size; Alt-drag: down angle.</div>
        <div id="ring-counts"></div>
      </section>
      <section id="sec-sketch" hidden>
        <div class="row"><label>organ</label><select id="sketch-kind">
          <option value="petal">petal (two boundary strokes)</option><option value="sepal">sepal (two strokes)</option>
          <option value="pistil">pistil (two silhouette strokes)</option><option value="stamen">stamen (filament, then anther outline)</option>
          <option value="stem">stem (one stroke)</option></select></div>
        <div class="hint">Draw on the plane at the bottom right, base to tip (1 px = 0.25 mm). The organ is built when its last stroke ends.</div>
        <div class="row"><button id="sketch-clear">clear strokes</button><span id="sketch-info"></span></div>
      </section></div>`));
    const sel = this.root.querySelector('#inflorescence-name');
    for (const n of names) sel.append(new Option(n, n));
    sel.addEventListener('change', () => { this.edits = []; this.framedBox = null; this.loadInflorescence({ name: sel.value }); });
    const chips = this.root.querySelector('#graft-chips');
    for (const n of ['umbel', 'raceme', 'dichasium', 'spike']) {
      const c = html(`<span class="chip" draggable="true" data-diagram="${n}">${n}</span>`);
      c.addEventListener('dragstart', (e) => e.dataTransfer.setData('text/plain', n));
      chips.append(c);
    }
    const canvas = this.viewer.renderer.domElement;
    canvas.addEventListener('dragover', (e) => { if (this.active && this.view === 'inflorescence') e.preventDefault(); });
    canvas.addEventListener('drop', (e) => { e.preventDefault(); this.dropGraft(e.clientX, e.clientY, e.dataTransfer.getData('text/plain')); });
    this.installDiagramDrag(canvas);
    for (const v of ['inflorescence', 'floral', 'sketch']) this.root.querySelector('#view-' + v).addEventListener('click', () => this.show(v));
    this.root.querySelector('#degree-up').addEventListener('click', () => this.edit([`N=${this.inflorescence.diagram.N + 1}`]));
    this.root.querySelector('#degree-down').addEventListener('click', () => this.edit([`N=${Math.max(1, this.inflorescence.diagram.N - 1)}`]));
    this.root.querySelector('#inflorescence-undo').addEventListener('click', () => { this.edits.pop(); this.loadInflorescence(); });
    this.root.querySelector('#sketch-kind').addEventListener('change', (e) => { this.kind = e.target.value; this.clearStrokes(); });
    this.root.querySelector('#sketch-clear').addEventListener('click', () => this.clearStrokes());
    this.installSketch();
  }

  async activate() {
    this.active = true;
    await this.show(this.view);
  }

  deactivate() {
    this.active = false;
    this.viewer.clearOverlay();
    document.getElementById('sketch-plane').hidden = true;
  }

  async show(v) {
    this.view = v;
    for (const s of ['inflorescence', 'floral', 'sketch']) {
      this.root.querySelector('#sec-' + s).hidden = s !== v;
      this.root.querySelector('#view-' + s).classList.toggle('primary', s === v);
    }
    document.getElementById('sketch-plane').hidden = v !== 'sketch';
    this.viewer.clearOverlay();
    if (v === 'inflorescence') await this.loadInflorescence(this.inflorescence ? {} : { name: 'raceme' });
    if (v === 'floral') await this.loadFloral([]);
    if (v === 'sketch') { this.viewer.clear(); this.viewer.requestRender(); }
  }

  // ---- inflorescence

  async loadInflorescence({ name } = {}) {
    if (name) this.base = { name };
    try {
      const r = await postJson('/api/structure/inflorescence', { ...this.base, edits: this.edits });
      this.inflorescence = r;
      this.drawInflorescence(r);
      this.root.querySelector('#derived-type').textContent = r.type;
      this.root.querySelector('#degree').textContent = r.diagram.N;
      this.root.querySelector('#edit-log').textContent = this.edits.length ? 'edits: ' + this.edits.join('  ') : '';
      this.status.ok(`${r.type}: ${r.axes.length} axes, ${r.flowers.length} flowers`);
      return r;
    } catch (err) {
      this.status.error(err.message);
      return null;
    }
  }

  async edit(edits) {
    this.edits.push(...edits);
    const r = await this.loadInflorescence();
    if (!r) this.edits.splice(this.edits.length - edits.length);  // refused: the diagram stays
    return r;
  }

  drawInflorescence(r) {
    this.viewer.clear();
    this.viewer.clearOverlay();
    const v = (a) => new THREE.Vector3(a[0], a[1], a[2]);
    const branchIndex = new Map();  // axis id -> branch index within its level
    r.axes.forEach((a) => {
      if (a.stem) return;
      const m = /(?:^|\/)b(\d+)$/.exec(a.id);
      if (m) branchIndex.set(a.id, Number(m[1]));
    });
    for (const a of r.axes) {
      const s = v(a.start), e = v(a.end);
      const len = s.distanceTo(e);
      const geom = new THREE.CylinderGeometry(0.0022, 0.0022, len, 8);
      const mesh = new THREE.Mesh(geom, new THREE.MeshStandardMaterial({ color: a.stem ? 0x3e7a3a : 0x5e9a4a, roughness: 0.8 }));
      mesh.position.copy(s).add(e).multiplyScalar(0.5);
      mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), e.clone().sub(s).normalize());
      mesh.userData = { part: a.stem ? 'stem' : 'branch', id: a.id, level: levelOf(a.id), branch: branchIndex.get(a.id) };
      this.viewer.overlay.add(mesh);
    }
    for (const f of r.flowers) {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(f.size, 20, 14), new THREE.MeshStandardMaterial({ color: 0xe07ab0, roughness: 0.6 }));
      mesh.position.copy(v(f.base));
      mesh.userData = { part: 'flower', id: f.id, level: levelOf(f.id), branch: branchIndex.get(f.id) };
      this.viewer.overlay.add(mesh);
    }
    // Framed again when the diagram grows out of the framed box (a taller stem, a graft).
    const box = new THREE.Box3().setFromObject(this.viewer.overlay);
    if (!this.framedBox || !this.framedBox.containsBox(box)) {
      this.viewer.frame(this.viewer.overlay);
      this.framedBox = box.clone().expandByScalar(0.1 * box.getSize(new THREE.Vector3()).length());
    }
    this.viewer.requestRender();
  }

  pickDiagram(x, y) {
    const hit = this.viewer.hits(x, y, this.viewer.overlay.children)[0];
    return hit ? hit.object.userData : null;
  }

  installDiagramDrag(canvas) {
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => {
      if (!this.active || this.view !== 'inflorescence' || !this.inflorescence) return;
      const part = this.pickDiagram(e.clientX, e.clientY);
      if (!part) return;
      const g = GESTURES[part.part];
      if (g.perBranch && part.branch === undefined && part.part !== 'flower') return;
      this.viewer.controls.enabled = false;
      drag = { part, y0: e.clientY, shift: e.shiftKey, g };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      drag.dy = (drag.y0 - e.clientY) / canvas.clientHeight;
      this.status.ok(`${drag.shift && drag.part.part === 'branch' ? 'down angle (I)' : drag.g.label}: ${(drag.dy >= 0 ? '+' : '')}${(drag.dy * 100).toFixed(0)}%`);
    });
    canvas.addEventListener('pointerup', async () => {
      if (!drag) return;
      const d = drag;
      drag = null;
      this.viewer.controls.enabled = true;
      if (!d.dy) return;
      await this.edit([this.gestureEdit(d.part, d.dy, d.shift)]);
    });
  }

  /// The one-line edit (edits.h) a drag of `dy` (a fraction of the view's height) makes.
  gestureEdit(part, dy, shift) {
    const p = this.paramsAt(part.level);
    const level = part.level ? part.level + ':' : '';
    const at = part.branch !== undefined ? '@' + part.branch : '';
    const f = Math.exp(2 * dy);
    if (part.part === 'stem') return `${level}Hs=${(p.Hs * f).toFixed(4)}`;
    if (part.part === 'branch' && shift) return `${level}av${at}=${Math.min(180, Math.max(0, p.av - 90 * dy)).toFixed(1)}`;
    if (part.part === 'branch') return `${level}Lb${at}=${Math.max(0, p.Lb * f + (p.Lb === 0 ? 0.05 * Math.max(0, dy) : 0)).toFixed(4)}`;
    return `${level}Rb${at}=${(p.Rb * f).toFixed(4)}`;
  }

  paramsAt(level) {
    let d = this.inflorescence.diagram;
    for (const m of (level || '').matchAll(/b(\d+)\//g)) d = (d.grafts || []).find((g) => g.branch === Number(m[1]))?.diagram || d;
    return d;
  }

  async dropGraft(x, y, name) {
    if (!this.active || this.view !== 'inflorescence' || !name) return;
    const part = this.pickDiagram(x, y);
    if (!part || part.branch === undefined) { this.status.error('drop the diagram onto a branch'); return; }
    const level = part.level ? part.level + ':' : '';
    return this.edit([`${level}engraft@${part.branch}=${name}`]);
  }

  // ---- floral diagram

  async loadFloral(edits) {
    try {
      const r = await postJson('/api/structure/floral', { diagram: this.floral?.diagram, edits });
      this.floral = r;
      this.drawFloral(r);
      await this.viewer.show(base64ToBuffer(r.glb), { keepView: this.floralShown });
      if (!this.floralShown) { this.viewer.frame(); this.floralShown = true; }
      this.status.ok(`floral diagram: ${r.sites.length} elements`);
      return r;
    } catch (err) {
      this.status.error(err.message);
      return null;
    }
  }

  /// The plan as a botanist draws it: petals as arcs open to the centre, sepals as keeled arcs,
  /// stamens as two-lobed anthers, the pistil as a circled ovary; scaled to the outer ring.
  drawFloral(r) {
    const el = this.root.querySelector('#floral-svg');
    el.innerHTML = '';
    // Rings drawn by their distance from the centre (outer ring at 0.85 of the plan's radius).
    const maxD = Math.max(...r.sites.map((s) => Math.hypot(s.base[0], s.base[2])), 1e-6);
    const radius = (d) => 0.25 + 0.6 * (d / maxD);
    r.diagram.whorls.forEach((w) => {
      el.append(svg('circle', { cx: 0, cy: 0, r: radius(w.distance), fill: 'none', stroke: '#e3e5df', 'stroke-width': 0.004 }));
    });
    const maxSize = Math.max(...r.sites.map((s) => s.size), 1e-6);
    r.sites.forEach((s) => {
      const ang = Math.atan2(s.base[2], s.base[0]);
      const g = svg('g', { 'data-whorl': s.whorl, 'data-index': s.index, class: 'element', style: 'cursor:grab' });
      const rr = s.whorl < 0 ? 0 : radius(Math.hypot(s.base[0], s.base[2]));
      const x = rr * Math.cos(ang), y = rr * Math.sin(ang);
      const deg = (ang * 180) / Math.PI;
      const size = 0.06 + 0.16 * (s.size / maxSize);
      if (s.kind === 'pistil') {
        g.append(svg('circle', { cx: 0, cy: 0, r: 0.1, fill: '#f5e7c8', stroke: '#7a5b2a', 'stroke-width': 0.012 }));
        g.append(svg('path', { d: 'M -0.05 0 A 0.05 0.05 0 1 1 0.05 0 A 0.05 0.05 0 1 1 -0.05 0', fill: 'none', stroke: '#7a5b2a', 'stroke-width': 0.008 }));
      } else if (s.kind === 'stamen') {
        g.setAttribute('transform', `translate(${x} ${y}) rotate(${deg + 90})`);
        g.append(svg('ellipse', { cx: -size * 0.22, cy: 0, rx: size * 0.2, ry: size * 0.3, fill: '#f2c14e', stroke: '#8a6416', 'stroke-width': 0.008 }));
        g.append(svg('ellipse', { cx: size * 0.22, cy: 0, rx: size * 0.2, ry: size * 0.3, fill: '#f2c14e', stroke: '#8a6416', 'stroke-width': 0.008 }));
      } else {
        g.setAttribute('transform', `translate(${x} ${y}) rotate(${deg + 90})`);
        const w = size, h = size * 0.4;
        const fill = s.kind === 'sepal' ? '#8dbb73' : '#f0a6c8';
        g.append(svg('path', { d: `M ${-w} 0 Q 0 ${-2 * h} ${w} 0 Q 0 ${-h} ${-w} 0 Z`, fill, stroke: '#6d3b52', 'stroke-width': 0.008 }));
        if (s.kind === 'sepal') g.append(svg('line', { x1: 0, y1: -h, x2: 0, y2: -h * 1.5, stroke: '#466b33', 'stroke-width': 0.01 }));
      }
      el.append(g);
    });
    this.installFloralDrag(el);
    const counts = this.root.querySelector('#ring-counts');
    counts.innerHTML = '';
    r.diagram.whorls.forEach((w, i) => {
      const row = html(`<div class="row"><span>ring ${i} · ${w.kind}</span><button>−</button><span>${w.count}</span><button>+</button></div>`);
      const [minus, plus] = row.querySelectorAll('button');
      minus.addEventListener('click', () => this.loadFloral([`ring${i}.count=${Math.max(1, w.count - 1)}`]));
      plus.addEventListener('click', () => this.loadFloral([`ring${i}.count=${w.count + 1}`]));
      counts.append(row);
    });
  }

  installFloralDrag(el) {
    if (el.dataset.wired) return;
    el.dataset.wired = '1';
    let drag = null;
    const point = (e) => {
      const r = el.getBoundingClientRect();
      return [((e.clientX - r.left) / r.width) * 2 - 1, ((e.clientY - r.top) / r.height) * 2 - 1];
    };
    el.addEventListener('pointerdown', (e) => {
      const g = e.target.closest('g.element');
      if (!g) return;
      const whorl = Number(g.dataset.whorl);
      drag = { whorl, p0: point(e), shift: e.shiftKey, alt: e.altKey };
      el.setPointerCapture(e.pointerId);
    });
    el.addEventListener('pointerup', (e) => {
      if (!drag) return;
      const d = drag;
      drag = null;
      const p1 = point(e);
      const r0 = Math.hypot(...d.p0), r1 = Math.hypot(...p1);
      const turn = ((Math.atan2(p1[1], p1[0]) - Math.atan2(d.p0[1], d.p0[0])) * 180) / Math.PI;
      if (Math.hypot(p1[0] - d.p0[0], p1[1] - d.p0[1]) < 0.01) return;
      if (d.whorl < 0) return this.loadFloral([`pistil.size=${(this.floral.diagram.pistil_size * Math.exp(2 * (r1 - r0))).toFixed(5)}`]);
      const w = this.floral.diagram.whorls[d.whorl];
      const ring = `ring${d.whorl}`;
      if (d.shift) return this.loadFloral([`${ring}.size=${(w.size * Math.exp(2 * (r1 - r0))).toFixed(5)}`]);
      if (d.alt) return this.loadFloral([`${ring}.down_angle=${Math.max(-90, Math.min(90, w.down_angle + 90 * (r1 - r0))).toFixed(1)}`]);
      if (Math.abs(r1 - r0) > Math.abs(turn) / 180) return this.loadFloral([`${ring}.distance=${Math.max(0, w.distance * Math.exp(3 * (r1 - r0)) + 0.002 * Math.max(0, r1 - r0)).toFixed(5)}`]);
      return this.loadFloral([`${ring}.rotation=${(w.rotation - turn).toFixed(1)}`]);
    });
  }

  // ---- stroke sketching

  installSketch() {
    const c = document.getElementById('sketch-plane');
    this.plane = c;
    let current = null;
    const px = (e) => { const r = c.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
    c.addEventListener('pointerdown', (e) => { current = [px(e)]; c.setPointerCapture(e.pointerId); });
    c.addEventListener('pointermove', (e) => { if (current) { current.push(px(e)); this.drawStrokes(current); } });
    c.addEventListener('pointerup', () => {
      if (!current) return;
      if (current.length >= 2) this.strokes.push(current);
      current = null;
      this.drawStrokes();
      if (this.strokes.length >= STROKES[this.kind]) this.buildOrgan();
    });
  }

  drawStrokes(current = null) {
    const c = this.plane;
    c.width = c.clientWidth;
    c.height = c.clientHeight;
    const g = c.getContext('2d');
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = '#e3e5df';
    for (let x = 0; x <= c.width; x += 40) { g.beginPath(); g.moveTo(x, 0); g.lineTo(x, c.height); g.stroke(); }
    for (let y = 0; y <= c.height; y += 40) { g.beginPath(); g.moveTo(0, y); g.lineTo(c.width, y); g.stroke(); }
    g.lineWidth = 2;
    g.strokeStyle = '#b0306a';
    for (const s of [...this.strokes, ...(current ? [current] : [])]) {
      g.beginPath();
      s.forEach(([x, y], i) => (i ? g.lineTo(x, y) : g.moveTo(x, y)));
      g.stroke();
    }
    this.root.querySelector('#sketch-info').textContent = `${this.strokes.length} of ${STROKES[this.kind]} strokes`;
  }

  clearStrokes() { this.strokes = []; this.drawStrokes(); }

  /// Canvas pixels to the drawing plane's millimetres: x right, y up, 0.25 mm a pixel.
  strokeMm(s) { return s.map(([x, y]) => [(x - this.plane.clientWidth / 2) * 0.25, (this.plane.clientHeight - y) * 0.25]); }

  async buildOrgan() {
    const strokes = this.strokes.map((s) => this.strokeMm(s));
    this.strokes = [];
    try {
      const { bytes, info } = await postGlb('/api/structure/component', { kind: this.kind, strokes });
      await this.viewer.show(bytes, { keepView: false });
      this.lastOrgan = { kind: this.kind, triangles: Number(info.triangles), lengthMm: Number(info['length-mm']) };
      this.status.ok(`${this.kind}: ${info.triangles} triangles, ${Number(info['length-mm']).toFixed(1)} mm long`);
    } catch (err) {
      this.status.error(err.message);
    }
    this.drawStrokes();
  }
}

function levelOf(id) {
  const i = id.lastIndexOf('/');
  return i < 0 ? '' : id.slice(0, i + 1);
}
