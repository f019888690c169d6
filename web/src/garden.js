// A garden of N flowers from chosen presets (paper 004, Fig. 17), drawn instanced: one draw call
// a distinct mesh and material, however many flowers use it.
import { postGlb, getJson } from './api.js';

export class GardenPanel {
  constructor(root, viewer, status) { this.root = root; this.viewer = viewer; this.status = status; }

  async init() {
    const presets = await getJson('/api/presets');
    const info = await getJson('/api/info');
    this.root.innerHTML = `
      <div class="row"><label>flowers</label><input type="number" id="garden-count" value="200" min="1" max="${info.max_garden}" style="width:80px">
        <label>seed</label><input type="number" id="garden-seed" value="1" min="0" style="width:70px"></div>
      <div class="row" id="garden-presets"></div>
      <div class="row"><button class="primary" id="garden-make">make garden</button></div>
      <div class="hint" id="garden-info"></div>`;
    const box = this.root.querySelector('#garden-presets');
    for (const p of presets) {
      const checked = ['daisy', 'tulip', 'poppy', 'cosmos'].includes(p.name) ? 'checked' : '';
      box.insertAdjacentHTML('beforeend', `<label><input type="checkbox" value="${p.name}" ${checked}> ${p.name}</label>`);
    }
    this.root.querySelector('#garden-make').addEventListener('click', () => this.make());
  }

  async make() {
    const presets = [...this.root.querySelectorAll('#garden-presets input:checked')].map((i) => i.value);
    const count = Number(this.root.querySelector('#garden-count').value);
    const seed = Number(this.root.querySelector('#garden-seed').value);
    try {
      this.status.ok(`making a garden of ${count}…`);
      const { bytes, info } = await postGlb('/api/garden', { presets, count, seed });
      await this.viewer.show(bytes, { keepView: false, instanced: true });
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      const calls = this.viewer.renderer.info.render.calls;
      this.result = { flowers: Number(info.flowers), instances: Number(info.instances), prototypes: Number(info.prototypes), triangles: this.viewer.triangleCount(),
                      meshes: this.viewer.meshCount(), calls };
      const text = `${info.flowers} flowers of ${info.prototypes - 1} distinct ones and the ground · ${this.result.triangles.toLocaleString()} triangles · ${calls} draw calls · server ${info['server-ms']} ms`;
      this.root.querySelector('#garden-info').textContent = text;
      this.status.ok(text);
      return this.result;
    } catch (err) {
      this.status.error(err.message);
      return null;
    }
  }
}
