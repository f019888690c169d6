// The presets as thumbnails (rendered by the project's own renderer); a click opens one in the
// procedural panel.
import { getJson } from './api.js';

export class GalleryPanel {
  constructor(root, onChoose) { this.root = root; this.onChoose = onChoose; }

  async init() {
    const presets = await getJson('/api/presets');
    const grid = document.createElement('div');
    grid.className = 'gallery';
    for (const p of presets) {
      const f = document.createElement('figure');
      f.dataset.preset = p.name;
      f.title = p.description;
      const img = new Image(192, 192);
      img.alt = p.name;
      img.loading = 'lazy';
      img.src = `/api/presets/${p.name}/thumbnail.png`;
      const cap = document.createElement('figcaption');
      cap.textContent = p.name;
      f.append(img, cap);
      f.addEventListener('click', () => this.onChoose(p.name));
      grid.append(f);
    }
    this.root.append(grid);
  }

  /// Resolves when every thumbnail has loaded (the tests wait for it).
  loaded() {
    return Promise.all([...this.root.querySelectorAll('img')].map((i) => (i.complete && i.naturalWidth ? 1 : new Promise((r) => { i.onload = r; i.onerror = r; }))));
  }
}
