// The photo panel (paper 001): fit a photo of a data folder and see what was found over it (the
// flower's outline, the valleys between petals and the traces from them to the centre, each
// petal's tip, the cone's ellipse and axis) and the flower in the 3D view. A session.json beside
// the photo (synth photo writes the careful user's) gives the centre and GrabCut's box; without
// one everything is found. A click on the photo moves the centre there and fits again.
import { postJson, base64ToBuffer } from './api.js';

const html = (s) => { const t = document.createElement('template'); t.innerHTML = s.trim(); return t.content.firstChild; };

export class PhotoPanel {
  constructor(root, viewer, status) {
    this.root = root;
    this.viewer = viewer;
    this.status = status;
    this.centre = null;   // the centre clicked, pixels; null: the session's or the one found
    this.result = null;   // /api/photo/fit's last answer
    this.fitting = false;
  }

  init() {
    this.root.append(html(`<div>
      <div class="row"><input id="photo-path" placeholder="folder/photo.png" style="flex:1"><button id="photo-fit" class="primary">fit</button></div>
      <div class="hint" id="photo-info">Fit a photo of a data folder (PNG, JPEG). A session.json beside it gives the centre and GrabCut's box; without one everything is found. Click the photo to move the centre.</div>
      <div class="row"><label title="The session.json beside the photo: the centre click and GrabCut's box"><input type="checkbox" id="photo-session" checked> session beside it</label>
        <label title="Petal sides as straight lines from the centre instead of along the photo's edges"><input type="checkbox" id="photo-straight"> straight sides</label></div>
      <div id="photo-box" hidden><img id="photo-overlay" alt="the photo with what was found" draggable="false"></div>
      <div class="hint" id="photo-result"></div>
    </div>`));
    const $ = (id) => this.root.querySelector('#' + id);
    $('photo-fit').addEventListener('click', () => { this.centre = null; this.fit(); });
    $('photo-path').addEventListener('keydown', (e) => { if (e.key === 'Enter') { this.centre = null; this.fit(); } });
    $('photo-straight').addEventListener('change', () => { if (this.result) this.fit(); });
    $('photo-session').addEventListener('change', () => { if (this.result) this.fit(); });
    $('photo-overlay').addEventListener('click', (e) => {
      const img = e.currentTarget;
      const r = img.getBoundingClientRect();
      this.centre = [(e.clientX - r.left) * img.naturalWidth / r.width, (e.clientY - r.top) * img.naturalHeight / r.height];
      this.fit();
    });
  }

  async fit() {
    const $ = (id) => this.root.querySelector('#' + id);
    const path = $('photo-path').value.trim();
    if (!path) { this.status.error('name a photo of a data folder, e.g. folder/photo.png'); return; }
    if (this.fitting) return;
    this.fitting = true;
    this.status.ok('fitting ' + path + ' ...');
    try {
      const body = { path, use_session_file: $('photo-session').checked, straight: $('photo-straight').checked };
      if (this.centre) body.centre = this.centre;
      const r = await postJson('/api/photo/fit', body);
      this.result = r;
      $('photo-overlay').src = 'data:image/png;base64,' + r.overlay_png;
      $('photo-box').hidden = false;
      const a = r.analysis;
      const c = a.cone;
      const centre = `centre (${a.centre[0].toFixed(0)}, ${a.centre[1].toFixed(0)}) ${this.centre ? 'clicked' : a.centre_found ? 'found' : 'from the session'}`;
      const cone = c ? `, seen ${c.tilt_degrees.toFixed(1)}° off the front (± ${c.axis_uncertainty_degrees.toFixed(1)}°)` : '';
      const surface = r.contour_error ? `; contour error ${r.contour_error[0].toFixed(1)} to ${r.contour_error[1].toFixed(1)} px` : '';
      $('photo-result').textContent = `${r.petals} petals, ${centre}${cone}${surface}; ${r.seconds.toFixed(2)} s`;
      await this.viewer.show(base64ToBuffer(r.glb), { keepView: false });
      this.status.ok(`${path}: ${r.petals} petals`);
    } catch (err) {
      this.status.error(err.message);
      $('photo-result').textContent = err.message;
    } finally {
      this.fitting = false;
    }
  }
}
