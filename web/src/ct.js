// The CT panel (paper 000): open a volume of a data folder, page through its slices across
// x, y or z, or planes across the receptacle axis b1 and spheres about the receptacle top (Fig.
// 4e-g, in the session's frame), click control points for the stem, pistils and stamens and beam curves for the
// petals on them (each beam on the slice it was clicked on), tip points and head seeds, and fit
// the session; the flower appears in the 3D view. The session's frame and threshold come from a
// session file beside the volume when there is one (synth ct writes the careful user's), and the
// session can be saved as an anthesis-ct-session file. "auto" finds the session without clicks
// (the auto mode) and loads it for correction. With "fit as I click" on, each edit is fitted as
// it is made: the server keeps the volume's preprocessing and every organ an edit leaves as it
// was, so only the organ clicked (and those after it) is fitted again; the fitted organs are
// drawn over the section in their colours.
import { postJson, getJson, followJob } from './api.js';

const html = (s) => { const t = document.createElement('template'); t.innerHTML = s.trim(); return t.content.firstChild; };
const AXES = ['x', 'y', 'z'];

function emptySession() {
  return { format: 'anthesis-ct-session', version: 1, units: 'mm', voxel_mm: 0.2,
           frame: { receptacle_top: [0, 0, 0], b1: [0, 0, 1], b2: [1, 0, 0], b3: [0, 1, 0] },
           stem: { control_points: [] }, pistils: [], stamens: [], petals: [] };
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

export class CtPanel {
  constructor(root, viewer, status) {
    this.root = root;
    this.viewer = viewer;
    this.status = status;
    this.volume = null;   // /api/ct/open's answer
    this.section = null;  // the slice shown, with its pixel-to-mm map
    this.session = emptySession();
    this.kind = 'petal';
    this.current = null;  // the organ being clicked: { kind, organ, beam }
    this.history = [];    // session snapshots for undo
    this.fitted = null;   // the last fit's summary
    this.extra = false;   // the next click is a tip point or a head seed
    this.family = 'axis'; // the sections shown: volume axis slices, planes across b1, spheres about the top
    this.live = true;     // fit each edit as it is made
    this.fitting = false; // a fit is running
    this.pending = false; // an edit came while it ran
    this.again = false;   // the fit button was pressed while it ran
    this.fittedKey = null; // the session the last fit was of
    this.framedTriangles = 0; // the triangles of the fit the view was framed on
    this.liveTimer = null;
  }

  init() {
    this.root.append(html(`<div>
      <div class="row"><input id="ct-path" placeholder="folder/ct.nrrd" style="flex:1"><button id="ct-open" class="primary">open</button></div>
      <div class="hint" id="ct-info">Open a CT volume of a data folder (NRRD, NIfTI, MetaImage, TIFF, DICOM).</div>
      <div class="row"><label>sections</label><select id="ct-family" title="Slices across a volume axis, planes across the receptacle axis b1, or spheres about the receptacle top (Fig. 4e-g); the frame is the session's">
        <option value="axis">volume axis</option><option value="plane">planes across b1</option><option value="sphere">spheres about the top</option></select>
        <select id="ct-axis">${AXES.map((a, i) => `<option value="${i}" ${i === 2 ? 'selected' : ''}>${a}</option>`).join('')}</select></div>
      <div class="row"><input type="range" id="ct-index" min="0" max="0" value="0" style="flex:1"><span id="ct-index-label"></span></div>
      <div id="ct-slice-box"><img id="ct-slice" alt="CT slice" draggable="false"><img id="ct-labels" alt="" draggable="false"><svg id="ct-marks"></svg></div>
      <div class="row"><label>organ</label><select id="ct-kind">
        <option value="petal">petal or sepal: beams on slices</option><option value="stem">stem and receptacle: control points</option>
        <option value="pistil">pistil: control points</option><option value="stamen">stamen: control points</option></select></div>
      <div class="row"><button id="ct-new">new organ</button><button id="ct-end-beam">end beam</button>
        <button id="ct-extra" title="The next click is a petal's sheet-top point (a sharp tip) or a pistil's or stamen's head seed">tip / head seed</button>
        <button id="ct-undo">undo</button></div>
      <div class="hint" id="ct-session-info"></div>
      <div class="row"><label title="Fit each organ as it is clicked, and draw the fitted organs on the section"><input type="checkbox" id="ct-live" checked> fit as I click</label>
        <label title="Draw the fitted organs over the section"><input type="checkbox" id="ct-show-fit" checked> show fit</label></div>
      <div class="row"><button id="ct-fit" class="primary">fit</button><button id="ct-auto" title="Find the organs without clicks (stem, pistil, stamens, petals), fit them, and load the session to correct">auto</button>
        <button id="ct-load">load session beside</button>
        <button id="ct-clear">clear organs</button><button id="ct-save">save session</button></div>
      <div class="hint" id="ct-fit-info"></div></div>`));
    const q = (id) => this.root.querySelector('#' + id);
    q('ct-open').addEventListener('click', () => this.open(q('ct-path').value.trim()));
    q('ct-family').addEventListener('change', () => this.setFamily(q('ct-family').value));
    q('ct-axis').addEventListener('change', () => this.showSlice({ axis: Number(q('ct-axis').value) }));
    q('ct-index').addEventListener('input', () => (this.family === 'axis' ? this.showSlice({ index: Number(q('ct-index').value) })
                                                                          : this.showSection({ size: Number(q('ct-index').value) })));
    q('ct-kind').addEventListener('change', (e) => { this.kind = e.target.value; this.current = null; this.refresh(); });
    q('ct-new').addEventListener('click', () => { this.current = null; this.refresh(); });
    q('ct-end-beam').addEventListener('click', () => { if (this.current) this.current.beam = null; this.refresh(); });
    q('ct-extra').addEventListener('click', () => { this.extra = true; this.status.ok('the next click is a tip point or a head seed'); });
    q('ct-undo').addEventListener('click', () => this.undo());
    q('ct-fit').addEventListener('click', () => this.fitNow());
    q('ct-auto').addEventListener('click', () => this.auto());
    q('ct-load').addEventListener('click', () => this.loadSession());
    q('ct-clear').addEventListener('click', () => {
      this.snapshot();
      Object.assign(this.session, { stem: { control_points: [] }, pistils: [], stamens: [], petals: [] });
      this.current = null;
      this.refresh();
      this.scheduleFit();
    });
    q('ct-save').addEventListener('click', () => this.save());
    q('ct-slice').addEventListener('click', (e) => this.click(e));
    q('ct-live').addEventListener('change', (e) => {
      this.live = e.target.checked;
      if (this.live) this.scheduleFit();
      else clearTimeout(this.liveTimer);
    });
    q('ct-show-fit').addEventListener('change', () => this.redraw());
  }

  /// The section shown, asked for again (with the fitted organs over it).
  redraw() {
    const w = this.wanted;
    if (!w) return Promise.resolve();
    return w.family === 'plane' || w.family === 'sphere' ? this.showSection({ size: w.size }) : this.showSlice({ index: w.index });
  }

  /// Marks a section request as the newest; an answer that arrives after a newer request was
  /// made is dropped, so a slow answer (a refit's redraw, a fast slider) never replaces the
  /// section last asked for.
  ask(wanted) {
    this.wanted = wanted;
    this.asked = (this.asked || 0) + 1;
    return this.asked;
  }

  /// Shows the fit's organs over a section's answer, or clears them (also while the session
  /// shown has not been fitted: after auto, or when its last fit failed).
  showLabels(s) {
    const img = this.root.querySelector('#ct-labels');
    const on = this.root.querySelector('#ct-show-fit').checked && s.labels_png && this.fittedKey !== null;
    img.style.display = on ? 'block' : 'none';
    if (on) img.src = 'data:image/png;base64,' + s.labels_png;
  }

  /// A fit of the session as it now is, soon after the last edit (with "fit as I click" on); an
  /// edit made while a fit runs is fitted when it ends.
  scheduleFit() {
    if (!this.live || !this.volume) return;
    clearTimeout(this.liveTimer);
    this.liveTimer = setTimeout(() => this.liveFit(), 200);
  }

  async liveFit() {
    if (!this.live) return;
    if (this.fitting) { this.pending = true; return; }
    const s = this.fitSession();
    if (!s.stem.control_points.length && !s.pistils.length && !s.stamens.length && !s.petals.length) {
      // Nothing left to fit (cleared, or undone to nothing): nothing shown.
      this.fittedKey = null;
      this.viewer.clear();
      this.viewer.requestRender();
      this.showLabels({});
      return;
    }
    if (JSON.stringify(s) === this.fittedKey) return;
    await this.fit();
  }

  /// The fit button: at once, or after the fit that is running.
  fitNow() {
    if (this.fitting) { this.again = true; return; }
    this.fit();
  }

  async open(path) {
    try {
      this.volume = await postJson('/api/ct/open', { path });
      this.fittedKey = null;
      const v = this.volume;
      this.session.voxel_mm = Math.min(...v.spacing);
      this.session.volume = path.split('/').pop();
      this.root.querySelector('#ct-info').textContent =
        `${v.dims.join(' × ')} voxels of ${v.spacing.map((s) => s.toFixed(3)).join(' × ')} mm, ${v.type}, values ${v.min}–${v.max}` +
        (v.session ? ` · a session lies beside it` : '');
      this.viewer.clear();
      this.viewer.requestRender();
      await this.showSlice({ axis: 2, index: Math.floor(v.dims[2] / 2) });
      this.status.ok(`opened ${path}`);
    } catch (err) {
      this.status.error(err.message);
    }
  }

  /// The frame's axes (the session's, from the file beside the volume or the auto mode) and the
  /// largest distance from its top to a corner of the volume, mm.
  frameOf() {
    const f = this.session.frame, v = this.volume;
    const unit = (a) => { const n = Math.hypot(...a) || 1; return a.map((x) => x / n); };
    // b2 made orthogonal to b1, as the server's ellipsoidal sections make it.
    const b1 = unit(f.b1), d = f.b2[0] * b1[0] + f.b2[1] * b1[1] + f.b2[2] * b1[2];
    const b2 = unit(f.b2.map((x, k) => x - d * b1[k])), b3 = cross(b1, b2);
    let reach = 0;
    for (let c = 0; c < 8; ++c) {
      const corner = [0, 1, 2].map((k) => v.origin[k] + [0, 1, 2].reduce((t, a) => t + v.direction[a][k] * v.spacing[a] * ((c >> a) & 1 ? v.dims[a] - 1 : 0), 0));
      reach = Math.max(reach, Math.hypot(...sub(corner, f.receptacle_top)));
    }
    return { top: f.receptacle_top, b1, b2, b3, reach };
  }

  /// Slices across a volume axis, planes across b1, or spheres about the receptacle top.
  async setFamily(family) {
    if (!this.volume) return;
    this.family = family;
    const q = (id) => this.root.querySelector('#' + id);
    q('ct-family').value = family;
    q('ct-axis').disabled = family !== 'axis';
    if (family === 'axis') return this.showSlice({ axis: Number(q('ct-axis').value) });
    const f = this.frameOf(), voxel = Math.min(...this.volume.spacing);
    const slider = q('ct-index');
    slider.min = String(family === 'plane' ? -f.reach : voxel);
    slider.max = String(f.reach);
    slider.step = String(voxel);
    return this.showSection({ size: family === 'plane' ? 0 : Math.min(f.reach, 40 * voxel) });
  }

  /// A plane across b1 at height `size` above the top, or the sphere of radius `size` about it.
  async showSection({ size }) {
    const q = (id) => this.root.querySelector('#' + id);
    const f = this.frameOf(), voxel = Math.min(...this.volume.spacing);
    q('ct-index').value = String(size);
    const labels = q('ct-show-fit').checked;
    q('ct-index-label').textContent = `${this.family === 'plane' ? 'height' : 'radius'} ${Number(size).toFixed(2)} mm`;
    let request;
    if (this.family === 'plane') {
      const pixels = Math.min(512, Math.ceil(2 * f.reach / voxel));
      const center = f.top.map((t, k) => t + size * f.b1[k]);
      request = { plane: { center, right: f.b2, down: f.b3, width: pixels, height: pixels, pitch: 2 * f.reach / pixels } };
    } else {
      request = { ellipsoid: { center: f.top, b1: f.b1, b2: f.b2, radii: [size, size, size], width: 720, height: 180, max_polar: 150 } };
    }
    const family = this.family, ticket = this.ask({ family, size });
    const s = await postJson('/api/ct/section', { path: this.volume.path, labels, ...request });
    if (ticket !== this.asked) return;
    this.section = { ...s, family, size, frame: f, max_polar: 150 };
    q('ct-slice').src = 'data:image/png;base64,' + s.png;
    this.showLabels(s);
    this.drawMarks();
  }

  async showSlice({ axis, index }) {
    if (!this.volume) return;
    this.family = 'axis';
    this.root.querySelector('#ct-family').value = 'axis';
    this.root.querySelector('#ct-axis').disabled = false;
    const q = (id) => this.root.querySelector('#' + id);
    q('ct-index').min = '0';
    q('ct-index').step = '1';
    if (axis !== undefined) {
      q('ct-axis').value = String(axis);
      q('ct-index').max = String(this.volume.dims[axis] - 1);
      if (index === undefined) index = Math.floor(this.volume.dims[axis] / 2);
    }
    const a = Number(q('ct-axis').value);
    q('ct-index').value = String(index);
    q('ct-index-label').textContent = `${index} / ${this.volume.dims[a] - 1}`;
    const ticket = this.ask({ family: 'axis', index });
    const s = await postJson('/api/ct/section', { path: this.volume.path, axis: a, index, labels: q('ct-show-fit').checked });
    if (ticket !== this.asked) return;
    this.section = { ...s, axis: a, index };
    q('ct-slice').src = 'data:image/png;base64,' + s.png;
    this.showLabels(s);
    this.drawMarks();
  }

  /// The mm point of a click on the section: its pixel through a slice's or plane's affine map,
  /// or a sphere's azimuth (columns, from b2 towards b3) and polar angle (rows, from b1).
  pointOf(e) {
    const img = this.root.querySelector('#ct-slice'), r = img.getBoundingClientRect();
    const s = this.section;
    const x = Math.floor((e.clientX - r.left) / r.width * s.width), y = Math.floor((e.clientY - r.top) / r.height * s.height);
    if (s.family === 'sphere') {
      const f = s.frame, az = 2 * Math.PI * (x + 0.5) / s.width, polar = (s.max_polar * Math.PI / 180) * y / (s.height - 1);
      return [0, 1, 2].map((k) => f.top[k] + s.size * (Math.cos(polar) * f.b1[k] + Math.sin(polar) * (Math.cos(az) * f.b2[k] + Math.sin(az) * f.b3[k])));
    }
    return [0, 1, 2].map((k) => s.origin[k] + x * s.right[k] + y * s.down[k]);
  }

  /// The section a beam clicked now lies on, as the session writes it.
  beamSection() {
    const sec = this.section;
    if (sec.family === 'plane') return { type: 'plane', point: sec.frame.top.map((t, k) => t + sec.size * sec.frame.b1[k]), normal: sec.frame.b1 };
    if (sec.family === 'sphere') return { type: 'ellipsoid', center: sec.frame.top, radii: [sec.size, sec.size, sec.size] };
    return { type: 'plane', point: sec.origin, normal: cross(sec.right, sec.down) };
  }

  snapshot() { this.history.push(JSON.stringify(this.session)); if (this.history.length > 200) this.history.shift(); }

  undo() {
    if (!this.history.length) return;
    this.session = JSON.parse(this.history.pop());
    this.current = null;
    this.refresh();
    this.scheduleFit();
  }

  click(e) {
    if (!this.section) return;
    const p = this.pointOf(e);
    this.snapshot();
    const s = this.session;
    const extra = this.extra;
    this.extra = false;
    if (extra && this.current && this.current.kind !== 'stem') {
      // A sheet-top point (Fig. 9) of the petal, or a seed inside the head of the pistil or stamen.
      if (this.current.kind === 'petal') (this.current.organ.sheet_top_points ||= []).push(p);
      else this.current.organ.head_seeds.push(p);
    } else if (this.kind === 'stem') {
      s.stem.control_points.push(p);
    } else if (this.kind === 'pistil' || this.kind === 'stamen') {
      const list = this.kind === 'pistil' ? s.pistils : s.stamens;
      if (!this.current || this.current.kind !== this.kind) {
        list.push({ organ: `${this.kind}.${list.length}`, control_points: [], head_seeds: [] });
        this.current = { kind: this.kind, organ: list[list.length - 1] };
      }
      this.current.organ.control_points.push(p);
    } else {
      if (!this.current || this.current.kind !== 'petal') {
        s.petals.push({ organ: `petal.${s.petals.length}`, kind: 'petal', beam_curves: [] });
        this.current = { kind: 'petal', organ: s.petals[s.petals.length - 1], beam: null };
      }
      if (!this.current.beam) {
        // The beam lies on the section it is clicked on.
        this.current.beam = { section: this.beamSection(), points: [] };
        this.current.organ.beam_curves.push(this.current.beam);
      }
      this.current.beam.points.push(p);
    }
    this.refresh();
    this.scheduleFit();
  }

  /// The clicks that lie on the slice shown, as marks over it.
  drawMarks() {
    const marks = this.root.querySelector('#ct-marks'), s = this.section;
    if (!s) return;
    marks.setAttribute('viewBox', `0 0 ${s.width} ${s.height}`);
    marks.innerHTML = '';
    const all = [...this.session.stem.control_points];
    for (const o of [...this.session.pistils, ...this.session.stamens]) all.push(...o.control_points);
    for (const o of [...this.session.pistils, ...this.session.stamens]) all.push(...(o.head_seeds || []));
    for (const o of this.session.petals) {
      for (const b of o.beam_curves) all.push(...b.points);
      all.push(...(o.sheet_top_points || []));
    }
    const radius = Math.max(1, s.width / 120);
    if (s.family === 'sphere') {
      // Points within a voxel of the sphere, at their azimuth and polar angle.
      const f = s.frame, voxel = Math.min(...this.volume.spacing);
      for (const p of all) {
        const d = sub(p, f.top), n = Math.hypot(...d);
        if (!(Math.abs(n - s.size) <= voxel)) continue;
        const dot = (a) => d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
        let az = Math.atan2(dot(f.b3), dot(f.b2));
        if (az < 0) az += 2 * Math.PI;
        const polar = Math.acos(Math.max(-1, Math.min(1, dot(f.b1) / n)));
        const x = az / (2 * Math.PI) * s.width - 0.5, y = polar / (s.max_polar * Math.PI / 180) * (s.height - 1);
        marks.insertAdjacentHTML('beforeend', `<circle cx="${x + 0.5}" cy="${y + 0.5}" r="${radius}" class="ct-mark"/>`);
      }
      return;
    }
    const r2 = s.right.reduce((t, x) => t + x * x, 0), d2 = s.down.reduce((t, x) => t + x * x, 0);
    const n = cross(s.right, s.down), nn = Math.hypot(...n);
    for (const p of all) {
      const d = sub(p, s.origin);
      const off = Math.abs(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / nn;
      if (off > Math.sqrt(Math.min(r2, d2))) continue;  // not on this slice
      const x = (d[0] * s.right[0] + d[1] * s.right[1] + d[2] * s.right[2]) / r2, y = (d[0] * s.down[0] + d[1] * s.down[1] + d[2] * s.down[2]) / d2;
      marks.insertAdjacentHTML('beforeend', `<circle cx="${x + 0.5}" cy="${y + 0.5}" r="${radius}" class="ct-mark"/>`);
    }
  }

  refresh() {
    const s = this.session;
    const beams = s.petals.reduce((t, p) => t + p.beam_curves.length, 0);
    const clicks = s.stem.control_points.length + [...s.pistils, ...s.stamens].reduce((t, o) => t + o.control_points.length, 0) +
                   s.petals.reduce((t, p) => t + p.beam_curves.reduce((u, b) => u + b.points.length, 0), 0);
    this.root.querySelector('#ct-session-info').textContent =
      `stem ${s.stem.control_points.length} points · ${s.pistils.length} pistils · ${s.stamens.length} stamens · ${s.petals.length} petals, ${beams} beams · ${clicks} clicks` +
      (this.current ? ` · clicking ${this.current.organ ? this.current.organ.organ || 'the stem' : 'the stem'}${this.current.beam ? ', a beam' : ''}` : '');
    this.drawMarks();
  }

  /// The session as the server reads it: organs that cannot be fitted yet are left out.
  fitSession() {
    const s = JSON.parse(JSON.stringify(this.session));
    if (s.stem.control_points.length < 2) s.stem.control_points = [];
    s.pistils = s.pistils.filter((o) => o.control_points.length >= 2);
    s.stamens = s.stamens.filter((o) => o.control_points.length >= 2);
    for (const p of s.petals) p.beam_curves = p.beam_curves.filter((b) => b.points.length >= 2);
    s.petals = s.petals.filter((p) => p.beam_curves.length >= 1);
    return s;
  }

  async fit() {
    if (!this.volume) { this.status.error('open a volume first'); return null; }
    const info = this.root.querySelector('#ct-fit-info');
    const session = this.fitSession();
    this.fitting = true;
    try {
      const { id } = await postJson('/api/jobs/ct-fit', { path: this.volume.path, session });
      const last = await followJob(id, (st) => { info.textContent = `fitting… ${Math.round(100 * st.progress)}%`; });
      if (last.state !== 'done') throw new Error(last.message || last.state);
      const res = await fetch(`/api/jobs/${id}/result`);
      // The view is framed on the first fit, and again when the flower has grown by a third
      // since (a petal beam by beam); otherwise the user's view is kept.
      await this.viewer.show(await res.arrayBuffer(), { keepView: this.fittedKey !== null });
      const triangles = this.viewer.triangleCount();
      if (this.fittedKey === null || !(triangles <= 1.33 * this.framedTriangles)) {
        this.viewer.frame();
        this.viewer.requestRender();
        this.framedTriangles = triangles;
      }
      this.fittedKey = JSON.stringify(session);
      this.fitted = { summary: last.message, seconds: last.seconds, triangles, meshes: this.viewer.meshCount() };
      info.textContent = `${last.message} in ${last.seconds.toFixed(2)} s · ${this.fitted.triangles.toLocaleString()} triangles`;
      this.status.ok(last.message);
      await this.redraw();
      return this.fitted;
    } catch (err) {
      info.textContent = err.message;
      this.status.error(err.message);
      this.fittedKey = null;  // the server has taken the failed fit's labels off
      this.showLabels({});
      return null;
    } finally {
      this.fitting = false;
      if (this.again) { this.again = false; this.pending = false; this.fit(); }
      else if (this.pending) { this.pending = false; this.scheduleFit(); }
    }
  }

  /// The auto mode: the session it finds replaces the clicked one (undo brings that back), the
  /// fitted flower is shown, and the organs it is least sure of are named for checking.
  async auto() {
    if (!this.volume) { this.status.error('open a volume first'); return null; }
    const info = this.root.querySelector('#ct-fit-info');
    try {
      const { id } = await postJson('/api/jobs/ct-auto', { path: this.volume.path });
      const last = await followJob(id, (st) => { info.textContent = `finding the organs… ${Math.round(100 * st.progress)}%`; });
      if (last.state !== 'done') throw new Error(last.message || last.state);
      const result = await (await fetch(`/api/jobs/${id}/result`)).json();
      this.snapshot();
      this.session = { ...emptySession(), ...result.session };
      this.current = null;
      this.fittedKey = null;  // its organs go on the sections when the session has been fitted for editing
      this.showLabels({});
      this.refresh();
      this.scheduleFit();
      const glb = Uint8Array.from(atob(result.glb), (c) => c.charCodeAt(0));
      await this.viewer.show(glb.buffer, { keepView: false });
      // The sections its first petal's beams lie on, with their clicks marked.
      const first = this.session.petals[0] && this.session.petals[0].beam_curves[0];
      if (first) {
        const sphere = first.section.type === 'ellipsoid';
        await this.setFamily(sphere ? 'sphere' : 'plane');
        const f = this.frameOf(), d = sub(first.section.point || first.section.center, f.top);
        await this.showSection({ size: sphere ? first.section.radii[0] : d[0] * f.b1[0] + d[1] * f.b1[1] + d[2] * f.b1[2] });
      }
      const doubtful = result.found.filter((o) => o.confidence < 0.5);
      this.found = { summary: last.message, seconds: last.seconds, organs: result.found, notes: result.notes,
                     triangles: this.viewer.triangleCount() };
      info.textContent = `${last.message} in ${last.seconds.toFixed(1)} s` +
        (doubtful.length ? ` · check ${doubtful.map((o) => `${o.name} (${o.confidence.toFixed(2)})`).join(', ')}` : ' · every organ found with confidence') +
        (result.notes.length ? ` · ${result.notes.join('; ')}` : '');
      this.status.ok(last.message);
      return this.found;
    } catch (err) {
      info.textContent = err.message;
      this.status.error(err.message);
      return null;
    }
  }

  /// The session file beside the volume: its frame, threshold and organs.
  async loadSession() {
    if (!this.volume || !this.volume.session) { this.status.error('no session lies beside this volume'); return; }
    try {
      const s = await getJson('/api/files/raw?path=' + encodeURIComponent(this.volume.session));
      this.snapshot();
      this.session = { ...emptySession(), ...s };
      this.current = null;
      this.fittedKey = null;
      this.showLabels({});
      this.refresh();
      this.scheduleFit();
      this.status.ok(`loaded ${this.volume.session}`);
    } catch (err) {
      this.status.error(err.message);
    }
  }

  save() {
    const blob = new Blob([JSON.stringify(this.fitSession(), null, 1)], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = 'session.json';
    document.body.appendChild(a);
    a.click();
    a.remove();
  }
}
