// The studio's front end: a 3D view and one side panel per pipeline. Later pipelines (scan)
// add their panels here.
import { Viewer } from './viewer.js';
import { ProceduralPanel } from './procedural.js';
import { StructurePanel } from './structure.js';
import { GalleryPanel } from './gallery.js';
import { GardenPanel } from './garden.js';
import { CtPanel } from './ct.js';
import { PhotoPanel } from './photo.js';

const statusEl = document.getElementById('status');
const status = {
  ok(text) { statusEl.textContent = text; statusEl.classList.remove('error'); },
  error(text) { statusEl.textContent = text; statusEl.classList.add('error'); },
};

const viewer = new Viewer(document.getElementById('viewport'));
const procedural = new ProceduralPanel(document.getElementById('panel-procedural'), viewer, status);
const structure = new StructurePanel(document.getElementById('panel-structure'), viewer, status);
const gardenPanel = new GardenPanel(document.getElementById('panel-garden'), viewer, status);
const ctPanel = new CtPanel(document.getElementById('panel-ct'), viewer, status);
const photoPanel = new PhotoPanel(document.getElementById('panel-photo'), viewer, status);
let current = 'procedural';

async function switchTo(name) {
  if (name === current) return;
  document.querySelectorAll('#tabs button').forEach((b) => b.classList.toggle('active', b.dataset.panel === name));
  document.querySelectorAll('.panel').forEach((p) => { p.hidden = p.id !== 'panel-' + name; });
  if (current === 'structure') structure.deactivate();
  document.getElementById('timeline').hidden = true;
  document.getElementById('pick').hidden = true;
  current = name;
  if (name === 'structure') await structure.activate();
  if (name === 'procedural') { viewer.clearOverlay(); await procedural.update({ reframe: true }); }
}

const gallery = new GalleryPanel(document.getElementById('panel-gallery'), async (preset) => {
  await switchTo('procedural');
  await procedural.loadPreset(preset, true);
});

document.querySelectorAll('#tabs button').forEach((b) => b.addEventListener('click', () => switchTo(b.dataset.panel)));
document.getElementById('wireframe').addEventListener('change', (e) => viewer.setWireframe(e.target.checked));
document.getElementById('textures').addEventListener('change', (e) => viewer.setTextures(e.target.checked));
document.getElementById('reset-view').addEventListener('click', () => viewer.frame());

// Bloom playback: the scrubber sets the clip's time; play runs it once from the closed bud.
const scrub = document.getElementById('scrub');
const frameLabel = document.getElementById('frame-label');
const showTime = (f) => {
  viewer.setTime(f);
  const frames = viewer.clip ? Math.round(viewer.clip.duration * 30) + 1 : 0;
  frameLabel.textContent = `${Math.round(f * Math.max(0, frames - 1))} / ${Math.max(0, frames - 1)}`;
};
scrub.addEventListener('input', () => showTime(scrub.value / 1000));
document.getElementById('play').addEventListener('click', () => {
  if (!viewer.clip) return;
  const t0 = performance.now(), d = viewer.clip.duration * 1000;
  const step = (t) => {
    const f = Math.min(1, (t - t0) / d);
    scrub.value = f * 1000;
    showTime(f);
    if (f < 1) requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
});

// Organ picking: the organ's kind and index, its attributes, and the parameters that shape it.
viewer.onPick = (organ) => {
  const box = document.getElementById('pick');
  if (!organ || current !== 'procedural') { box.hidden = true; return; }
  const rows = [];
  const attrs = organ.attributes;
  for (const [k, v] of Object.entries(attrs)) if (typeof v !== 'object') rows.push(`<tr><td>${k}</td><td>${v}</td></tr>`);
  const params = [];
  for (const g of procedural.groupsOfKind(organ.kind))
    for (const p of g.params) params.push(`<tr><td>${p.name}</td><td>${JSON.stringify(procedural.values[p.name])}</td></tr>`);
  box.innerHTML = `<h3 id="pick-title">${organ.kind} ${organ.index}</h3><table>${rows.join('')}</table>` +
                  (params.length ? `<h3>parameters</h3><table>${params.join('')}</table>` : '');
  box.hidden = false;
  window.studio.picked = organ;
};

window.studio = { viewer, procedural, structure, gallery, garden: gardenPanel, ct: ctPanel, photo: photoPanel, switchTo, ready: false };
(async () => {
  try {
    await procedural.init();
    ctPanel.init();
    photoPanel.init();
    await Promise.all([structure.init(), gallery.init(), gardenPanel.init()]);
    window.studio.ready = true;
  } catch (err) {
    status.error('the studio could not start: ' + err.message);
  }
})();
