// The procedural panel (paper 004): every parameter of the schema as a control, grouped as the
// paper's tables, presets, seed, random, undo/redo, a live preview while a slider moves, bloom
// playback, exports and the solid with its progress.
import { postGlb, postJson, getJson, download, followJob } from './api.js';

const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k.startsWith('on')) e.addEventListener(k.slice(2), v); else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
};

// Linear RGB (the schema's colours) to and from the sRGB of <input type=color>.
const toSrgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
const toLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const hex = (rgb) => '#' + rgb.map((c) => Math.round(Math.min(1, Math.max(0, toSrgb(c))) * 255).toString(16).padStart(2, '0')).join('');
const unhex = (h) => [1, 3, 5].map((i) => toLinear(parseInt(h.slice(i, i + 2), 16) / 255));

// Shape groups the random button varies (colours and textures too); the rest stay.
const RANDOM_GROUPS = ['petal', 'petals', 'receptacle', 'stamen', 'stamens', 'petal_texture', 'leaf'];

export class ProceduralPanel {
  constructor(root, viewer, status) {
    this.root = root;
    this.viewer = viewer;
    this.status = status;
    this.schema = null;
    this.values = {};      // name -> value (number, bool, [r,g,b] or list)
    this.defaults = {};
    this.seed = 1;
    this.preset = 'default';
    this.history = [];
    this.future = [];
    this.controls = {};    // name -> {set(value)}
    this.inflight = false;
    this.queued = false;
    this.latencies = [];   // ms from a control's change to the new mesh on screen
    this.stages = [];      // the same, by stage: server, fetch (with the server), parse, frame
    this.lastInfo = {};
    this.mode = 'flower';  // or 'bloom'
    this.job = null;
  }

  async init() {
    this.schema = await getJson('/api/schema');
    for (const g of this.schema.groups) for (const p of g.params) this.defaults[p.name] = structuredClone(p.default);
    this.presets = await getJson('/api/presets');
    this.build();
    await this.loadPreset('default');
  }

  spec(name) {
    for (const g of this.schema.groups) for (const p of g.params) if (p.name === name) return p;
    return null;
  }

  groupsOfKind(kind) {
    const plural = { leaf: 'leaves', petal: 'petals', stamen: 'stamens', sepal: 'sepals' }[kind];
    return this.schema.groups.filter((g) => g.name === kind || g.name === plural || g.name.startsWith(kind + '_'));
  }

  build() {
    const r = this.root;
    r.innerHTML = '';
    const presetSel = el('select', { id: 'preset', 'aria-label': 'preset' });
    for (const p of this.presets) presetSel.append(el('option', { value: p.name, title: p.description }, p.name));
    presetSel.addEventListener('change', () => this.loadPreset(presetSel.value, true));
    this.presetSel = presetSel;
    const seed = el('input', { type: 'number', id: 'seed', min: 0, max: 4294967295, value: 1, style: 'width:80px' });
    seed.addEventListener('change', () => { this.remember(); this.seed = Number(seed.value) || 0; this.update(); });
    this.seedInput = seed;
    r.append(
      el('div', { class: 'row' }, el('label', {}, 'preset'), presetSel, el('label', {}, 'seed'), seed,
         el('button', { id: 'random', title: 'Random values within the paper\'s ranges', onclick: () => this.randomize() }, 'random')),
      el('div', { class: 'row' },
         el('button', { id: 'undo', onclick: () => this.undo(), title: 'Undo (Ctrl+Z)' }, 'undo'),
         el('button', { id: 'redo', onclick: () => this.redo(), title: 'Redo (Ctrl+Shift+Z)' }, 'redo'),
         el('button', { id: 'bloom', onclick: () => this.toggleBloom() }, 'bloom'),
         el('button', { id: 'save-params', onclick: () => this.saveParams() }, 'save'),
         el('button', { id: 'load-params', onclick: () => this.fileInput.click() }, 'load')),
      el('div', { class: 'row' }, el('label', {}, 'export'),
         ...['glb', 'obj', 'stl'].map((f) => el('button', { id: 'export-' + f, onclick: () => this.exportAs(f) }, f.toUpperCase())),
         el('button', { id: 'export-3mf', class: 'primary', onclick: () => this.solid('3mf'), title: 'One watertight solid, colours per organ' }, '3MF solid')),
      el('div', { class: 'row', id: 'job-row', hidden: '' }, el('span', { id: 'job-label' }, 'solid'),
         el('div', { class: 'progress' }, el('div', { id: 'job-bar' })),
         el('button', { id: 'job-cancel', onclick: () => this.cancelJob() }, 'cancel')),
      el('div', { class: 'hint', id: 'export-note' }, this.schema.note));
    this.fileInput = el('input', { type: 'file', accept: '.json,application/json', hidden: '' });
    this.fileInput.addEventListener('change', () => this.loadParamsFile());
    r.append(this.fileInput);
    for (const g of this.schema.groups) r.append(this.groupElement(g));
    document.addEventListener('keydown', (e) => {
      if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z') { e.preventDefault(); e.shiftKey ? this.redo() : this.undo(); }
    });
  }

  groupElement(g) {
    const d = el('details', { 'data-group': g.name });
    if (g.name === 'petal' || g.name === 'petals') d.open = true;
    d.append(el('summary', {}, g.name + ' ', el('small', {}, `${g.meaning} (${g.source})`)));
    for (const p of g.params) d.append(this.control(p));
    return d;
  }

  control(p) {
    const id = 'p-' + p.name.replace('.', '-');
    const label = el('span', { class: 'name', title: `${p.help} [${p.min}, ${p.max}] ${p.unit || ''} (${p.source})` }, p.name.split('.')[1]);
    const step = p.type === 'int' || p.type === 'int[5]' ? 1 : (p.max - p.min) / 200;
    const commit = () => this.update();
    if (p.type === 'bool') {
      const c = el('input', { type: 'checkbox', id });
      c.addEventListener('change', () => { this.remember(); this.values[p.name] = c.checked; commit(); });
      this.controls[p.name] = { set: (v) => { c.checked = !!v; } };
      return el('div', { class: 'param' }, label, c, el('span'));
    }
    if (p.type === 'color') {
      const c = el('input', { type: 'color', id });
      c.addEventListener('input', () => { this.values[p.name] = unhex(c.value); commit(); });
      c.addEventListener('focus', () => this.remember());
      this.controls[p.name] = { set: (v) => { c.value = hex(v); } };
      return el('div', { class: 'param' }, label, c, el('span'));
    }
    if (p.type.endsWith('[5]')) {
      const cells = el('div', { class: 'cells' });
      const inputs = [0, 1, 2, 3, 4].map((i) => {
        const c = el('input', { type: 'range', min: p.min, max: p.max, step, id: `${id}-${i}`, title: `layer ${i + 1}` });
        c.addEventListener('pointerdown', () => this.remember());
        c.addEventListener('keydown', () => this.remember());
        c.addEventListener('input', () => { const v = [...this.values[p.name]]; v[i] = Number(c.value); this.values[p.name] = v; commit(); });
        cells.append(c);
        return c;
      });
      this.controls[p.name] = { set: (v) => inputs.forEach((c, i) => { c.value = v[i]; }) };
      return el('div', { class: 'param list' }, label, cells);
    }
    const c = el('input', { type: 'range', min: p.min, max: p.max, step, id });
    const shown = el('span', { class: 'value' });
    const fmt = (v) => (p.type === 'int' ? String(v) : Number(v).toPrecision(3));
    c.addEventListener('pointerdown', () => this.remember());
    c.addEventListener('keydown', () => this.remember());
    c.addEventListener('input', () => {
      this.values[p.name] = p.type === 'int' ? Math.round(Number(c.value)) : Number(c.value);
      shown.textContent = fmt(this.values[p.name]);
      this.changedAt = performance.now();
      commit();
    });
    this.controls[p.name] = { set: (v) => { c.value = v; shown.textContent = fmt(v); } };
    return el('div', { class: 'param' }, label, c, shown);
  }

  setAll(values) {
    this.values = structuredClone(values);
    for (const [name, ctl] of Object.entries(this.controls)) if (name in this.values) ctl.set(this.values[name]);
  }

  async loadPreset(name, remember = false) {
    if (remember) this.remember();
    const p = await getJson('/api/presets/' + name);
    const values = structuredClone(this.defaults);
    flatten(p.params, '', values);
    this.preset = name;
    this.presetSel.value = name;
    this.setAll(values);
    this.changedAt = performance.now();
    await this.update({ reframe: true });
  }

  /// The values that differ from the defaults, flat ("petal.width": 0.3).
  changed() {
    const out = {};
    for (const [k, v] of Object.entries(this.values)) if (JSON.stringify(v) !== JSON.stringify(this.defaults[k])) out[k] = v;
    return out;
  }

  request() { return { params: this.changed(), seed: this.seed }; }

  remember() {
    this.history.push({ values: structuredClone(this.values), seed: this.seed });
    if (this.history.length > 200) this.history.shift();
    this.future = [];
  }

  restore(state) {
    this.seed = state.seed;
    this.seedInput.value = state.seed;
    this.setAll(state.values);
    this.changedAt = performance.now();
    this.update();
  }

  undo() { if (this.history.length) { this.future.push({ values: structuredClone(this.values), seed: this.seed }); this.restore(this.history.pop()); } }
  redo() { if (this.future.length) { this.history.push({ values: structuredClone(this.values), seed: this.seed }); this.restore(this.future.pop()); } }

  /// Regenerates; while a request is in flight the newest change waits and goes next, so the
  /// preview follows a moving slider without a queue of stale meshes.
  async update({ reframe = false } = {}) {
    if (this.inflight) { this.queued = true; return; }
    this.inflight = true;
    const started = this.changedAt ?? performance.now();
    this.changedAt = undefined;
    try {
      const { bytes, info } = await postGlb(this.mode === 'bloom' ? '/api/bloom' : '/api/flower', this.request());
      const fetched = performance.now();
      await this.viewer.show(bytes, { keepView: !reframe });
      document.getElementById('pick').hidden = true;  // the picked organ was of the old mesh
      const parsed = performance.now();
      // On screen: the frame that draws the new mesh has run, and the next one has begun.
      await new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
      const ms = performance.now() - started;
      this.latencies.push(ms);
      this.stages.push({ server: Number(info['server-ms']), fetch: fetched - started, parse: parsed - fetched, frame: started + ms - parsed });
      this.lastInfo = info;
      this.status.ok(`${Number(info.triangles).toLocaleString()} triangles · ${info.organs} organs · server ${info['server-ms']} ms · on screen ${ms.toFixed(0)} ms`);
      document.getElementById('timeline').hidden = this.mode !== 'bloom';
    } catch (err) {
      this.status.error(err.message);
    } finally {
      this.inflight = false;
      if (this.queued) { this.queued = false; this.update(); }
    }
  }

  async randomize() {
    this.randomizing = true;
    try {
      return await this.drawRandom();
    } finally {
      this.randomizing = false;
    }
  }

  async drawRandom() {
    this.remember();
    const rnd = (a, b) => a + Math.random() * (b - a);
    for (let attempt = 0; attempt < 6; ++attempt) {
      const v = structuredClone(this.values);
      for (const g of this.schema.groups) {
        if (!RANDOM_GROUPS.includes(g.name)) continue;
        for (const p of g.params) {
          if (p.type === 'float') v[p.name] = rnd(p.min, p.max);
          else if (p.type === 'int') v[p.name] = Math.round(rnd(p.min, Math.min(p.max, p.min + 12)));
          else if (p.type === 'color') v[p.name] = [Math.random(), Math.random(), Math.random()];
        }
      }
      this.seed = Math.floor(Math.random() * 100000);
      this.seedInput.value = this.seed;
      try {
        await postGlb('/api/flower', { params: diff(v, this.defaults), seed: this.seed });
        this.setAll(v);
        this.changedAt = performance.now();
        return this.update();
      } catch { /* values that contradict each other: draw again */ }
    }
    this.status.error('no random flower was valid in 6 draws');
  }

  toggleBloom() {
    this.mode = this.mode === 'bloom' ? 'flower' : 'bloom';
    document.getElementById('bloom').classList.toggle('primary', this.mode === 'bloom');
    this.update();
  }

  async exportAs(format) {
    try {
      const r = await postJson('/api/export', { ...this.request(), format, name: this.preset });
      this.status.ok(`exported ${r.files.join(', ')} (${(r.bytes / 1024).toFixed(0)} kB)`);
      download(r.main);
      return r;
    } catch (err) { this.status.error(err.message); return null; }
  }

  async solid(format) {
    const row = document.getElementById('job-row'), bar = document.getElementById('job-bar');
    try {
      const { id } = await postJson('/api/jobs/solid', { ...this.request(), format, name: this.preset + '-solid' });
      this.job = id;
      row.hidden = false;
      bar.style.width = '0%';
      const last = await followJob(id, (s) => {
        bar.style.width = (100 * s.progress).toFixed(1) + '%';
        document.getElementById('job-label').textContent = `solid ${(100 * s.progress).toFixed(0)}%`;
      });
      this.job = null;
      row.hidden = true;
      if (last.state === 'done') {
        this.status.ok(last.message);
        const path = last.message.match(/uploads\/\S+/)?.[0];
        if (path) download(path);
      } else if (last.state === 'cancelled') this.status.ok('solid cancelled');
      else this.status.error(last.message);
      return last;
    } catch (err) { this.status.error(err.message); row.hidden = true; return null; }
  }

  async cancelJob() { if (this.job) await postJson(`/api/jobs/${this.job}/cancel`, {}); }

  async saveParams() {
    const name = (this.preset || 'flower') + '-params.json';
    const res = await fetch('/api/params/save?name=' + encodeURIComponent(name), { method: 'POST', body: JSON.stringify(this.changed()) });
    const j = await res.json();
    if (res.ok) { this.status.ok('saved ' + j.path); download(j.path); } else this.status.error(j.error);
    return j;
  }

  async loadParamsFile() {
    const f = this.fileInput.files[0];
    if (!f) return;
    try { this.applyParams(JSON.parse(await f.text())); } catch (err) { this.status.error(`${f.name}: ${err.message}`); }
    this.fileInput.value = '';
  }

  applyParams(json) {
    this.remember();
    const values = structuredClone(this.defaults);
    flatten(json, '', values);
    this.setAll(values);
    this.changedAt = performance.now();
    return this.update();
  }
}

/// Nested {"petal": {"width": 0.3}} or flat {"petal.width": 0.3} into flat values.
function flatten(obj, prefix, out) {
  for (const [k, v] of Object.entries(obj)) {
    const name = prefix ? prefix + '.' + k : k;
    if (v && typeof v === 'object' && !Array.isArray(v)) flatten(v, name, out); else out[name] = v;
  }
}

function diff(values, defaults) {
  const out = {};
  for (const [k, v] of Object.entries(values)) if (JSON.stringify(v) !== JSON.stringify(defaults[k])) out[k] = v;
  return out;
}
