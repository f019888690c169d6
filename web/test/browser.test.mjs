// The studio end to end in a real browser: playwright-core drives Debian's Chromium (headless,
// WebGL by SwiftShader) through the workflows of each panel, asserts what they make with real
// numbers, validates the exports with the project's own checks, measures (does not check) the
// live preview's latency over 50 slider moves, and takes a screenshot of every panel.
//   node web/test/browser.test.mjs --studio BIN --cli BIN --out DIR
// Exits 77 (ctest: skipped) when Chromium or playwright-core is missing.
import { spawn, spawnSync, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) => (i % 2 ? a : [...a, [v.replace(/^--/, ''), all[i + 1]]]), []));
const chromium = process.env.ANTHESIS_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(chromium)) { console.log(`SKIP: no browser at ${chromium} (apt install chromium)`); process.exit(77); }
let playwright;
try { playwright = await import('playwright-core'); } catch { console.log('SKIP: playwright-core is not installed (scripts/install-deps)'); process.exit(77); }

const out = args.out || fs.mkdtempSync(path.join(os.tmpdir(), 'studio-test-'));
fs.mkdirSync(out, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'studio-work-'));
const data = fs.mkdtempSync(path.join(os.tmpdir(), 'studio-data-'));
fs.writeFileSync(path.join(data, 'wide-petals.json'), JSON.stringify({ petal: { width: 0.34 } }));

let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures += 1; };
const results = {};

// The server on a free port; its first line names the URL.
const server = spawn(args.studio, ['--port', '0', '--work', work, '--data', data], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => { text += d; const m = /open (http:\S+)/.exec(text); if (m) resolve(m[1]); });
  server.on('exit', (c) => reject(new Error('the studio exited with ' + c)));
  setTimeout(() => reject(new Error('the studio did not start in 20 s')), 20000);
});

const browser = await playwright.chromium.launch({ executablePath: chromium, args: ['--use-gl=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox'] });
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const consoleErrors = [];
page.on('pageerror', (e) => consoleErrors.push(String(e)));
page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
const shot = (name) => page.screenshot({ path: path.join(out, `studio-${name}.png`) });
const waitIdle = () => page.waitForFunction(() => !window.studio.procedural.inflight && !window.studio.procedural.queued && !window.studio.procedural.randomizing);
const validate = (file, ...more) => execFileSync(args.cli, ['validate', file, '--json', ...more], { encoding: 'utf8' });

try {
  await page.goto(url);
  await page.waitForFunction(() => window.studio && window.studio.ready, null, { timeout: 60000 });
  await waitIdle();
  check((await page.evaluate(() => window.studio.viewer.triangleCount())) > 1000, 'the default flower is on screen');

  // Procedural: a preset, then the petal-count slider of layer 1 moved by the keyboard.
  await page.selectOption('#preset', 'lily');
  await page.waitForFunction(() => window.studio.procedural.preset === 'lily');
  await waitIdle();
  const before = await page.evaluate(() => window.studio.viewer.triangleCount());
  await page.focus('#p-petals-layer_x_num-0');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  await waitIdle();
  const after = await page.evaluate(() => window.studio.viewer.triangleCount());
  check(after > before, `two more petals in layer 1: ${before} -> ${after} triangles`);
  await page.click('#undo');
  await waitIdle();
  check((await page.evaluate(() => window.studio.viewer.triangleCount())) < after, 'undo takes a petal away again');

  // Organ picking: a click on a petal names it and lists its parameters.
  const target = await page.evaluate(() => {
    // The centre of a triangle half way through the first petal's mesh (morph targets applied).
    const v = window.studio.viewer;
    let mesh = null;
    v.model.traverse((o) => { if (!mesh && o.userData.anthesis?.kind === 'petal') o.traverse((m) => { if (!mesh && m.isMesh) mesh = m; }); });
    const index = mesh.geometry.index;
    const t = Math.floor(index.count / 6) * 3;
    const c = v.camera.position.clone().set(0, 0, 0), q = c.clone();
    for (let k = 0; k < 3; ++k) c.add(mesh.getVertexPosition(index.getX(t + k), q));
    c.multiplyScalar(1 / 3);
    mesh.localToWorld(c);
    c.project(v.camera);
    const r = v.renderer.domElement.getBoundingClientRect();
    const x = r.left + ((c.x + 1) / 2) * r.width, y = r.top + ((1 - c.y) / 2) * r.height;
    return { x, y, hits: v.hits(x, y, [v.model]).length, under: document.elementFromPoint(x, y)?.tagName };
  });
  await page.mouse.click(target.x, target.y);
  await page.waitForFunction(() => window.studio.picked, null, { timeout: 5000 }).catch(() => {});
  const picked = await page.evaluate(() => window.studio.picked);
  check(picked && ['petal', 'stamen', 'pistil', 'receptacle', 'sepal'].includes(picked.kind), `a click on a petal picks ${picked ? picked.name : 'nothing'} (${JSON.stringify(target)})`);
  check(await page.isVisible('#pick'), 'the pick box shows the organ');
  await shot('procedural');

  // Random: a new seed and new values within the ranges; a parameter file loaded from disk.
  const seed0 = await page.evaluate(() => window.studio.procedural.seed);
  await page.click('#random');
  await waitIdle();
  const seed1 = await page.evaluate(() => window.studio.procedural.seed);
  check(seed1 !== seed0 && (await page.evaluate(() => window.studio.viewer.triangleCount())) > 1000, `random drew seed ${seed1} and a flower`);
  await page.setInputFiles('input[type=file]', path.join(data, 'wide-petals.json'));
  await page.waitForFunction(() => window.studio.procedural.values['petal.width'] === 0.34);
  await waitIdle();
  check(true, 'a parameter file sets petal.width to 0.34');

  // Wireframe and textures toggles reach the materials.
  await page.check('#wireframe');
  check(await page.evaluate(() => { let w = true; window.studio.viewer.model.traverse((o) => { if (o.isMesh && !o.material.wireframe) w = false; }); return w; }), 'wireframe on every mesh');
  await page.uncheck('#wireframe');
  await page.uncheck('#textures');
  check(await page.evaluate(() => { let none = true; window.studio.viewer.model.traverse((o) => { if (o.isMesh && o.material.map) none = false; }); return none; }), 'textures off');
  await page.check('#textures');

  // Latency over 50 slider moves of petal.width: change -> new mesh on screen.
  await page.selectOption('#preset', 'default');
  await page.waitForFunction(() => window.studio.procedural.preset === 'default');
  await waitIdle();
  await page.evaluate(() => { window.studio.procedural.latencies = []; window.studio.procedural.stages = []; });
  await page.focus('#p-petal-width');
  for (let i = 0; i < 50; ++i) {
    await page.keyboard.press(i < 25 ? 'ArrowLeft' : 'ArrowRight');
    await waitIdle();
  }
  const lat = (await page.evaluate(() => window.studio.procedural.latencies)).sort((a, b) => a - b);
  const q = (f) => lat[Math.min(lat.length - 1, Math.floor(f * lat.length))];
  results.latency = { moves: lat.length, median_ms: q(0.5), p90_ms: q(0.9), max_ms: lat[lat.length - 1] };
  const stages = await page.evaluate(() => window.studio.procedural.stages);
  const median = (k) => { const v = stages.map((x) => x[k]).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
  results.latency.stages_median_ms = Object.fromEntries(['server', 'fetch', 'parse', 'frame'].map((k) => [k, median(k)]));
  console.log('latency', JSON.stringify(results.latency));
  check(lat.length === 50, `50 slider moves gave ${lat.length} new meshes`);
  // The latency is a measurement, not a check: on CI's shared two cores the same code measured
  // 64 ms idle and 205 ms under a parallel ctest, so a bound fails on load, not on the code. The
  // figure goes to results.json each run; `make bench-studio` runs this script alone on an idle
  // machine, and docs/PERFORMANCE.md keeps its figure beside issue 22's 33 ms.
  results.latency.software_renderer = await page.evaluate(() => window.studio.viewer.software);
  console.log(`measured: median latency ${q(0.5).toFixed(1)} ms, p90 ${q(0.9).toFixed(1)} ms (software WebGL: ${results.latency.software_renderer})`);

  // Bloom with the timeline scrubber.
  await page.click('#bloom');
  await waitIdle();
  check(await page.isVisible('#timeline'), 'bloom shows its timeline');
  const clip = await page.evaluate(() => ({ clip: window.studio.viewer.clip ? window.studio.viewer.clip.duration : 0 }));
  check(clip.clip > 0, `the bloom clip lasts ${clip.clip.toFixed(2)} s`);
  // Half way through the bloom the petals have opened part way: the flower is wider than the bud.
  const width = () => page.evaluate(() => {
    const v = window.studio.viewer;
    v.model.updateMatrixWorld(true);
    let lo = Infinity, hi = -Infinity;
    const p = v.camera.position.clone();
    v.model.traverse((o) => {
      if (!o.isMesh || !['petal', 'sepal'].includes(o.userData.anthesis?.kind)) return;
      const pos = o.geometry.attributes.position;
      for (let i = 0; i < pos.count; i += 7) { o.getVertexPosition(i, p); o.localToWorld(p); lo = Math.min(lo, p.x); hi = Math.max(hi, p.x); }
    });
    return hi - lo;
  });
  const closed = await width();
  await page.fill('#scrub', '500');
  await page.dispatchEvent('#scrub', 'input');
  const half = await width();
  await page.fill('#scrub', '1000');
  await page.dispatchEvent('#scrub', 'input');
  const open = await width();
  check(closed < half && half < open, `the bloom opens along the timeline: ${(closed * 1000).toFixed(0)} -> ${(half * 1000).toFixed(0)} -> ${(open * 1000).toFixed(0)} mm wide`);
  await page.fill('#scrub', '600');
  await page.dispatchEvent('#scrub', 'input');
  await shot('bloom');
  await page.click('#bloom');
  await waitIdle();

  // Exports: a GLB and a 3MF solid (with its progress), validated by the project's own checks.
  const glb = await page.evaluate(() => window.studio.procedural.exportAs('glb'));
  const glbFile = path.join(work, path.basename(glb.main));
  const glbReport = JSON.parse(validate(glbFile));
  check(fs.statSync(glbFile).size > 10000 && glbReport.faces > 1000, `exported GLB: ${glbReport.faces} triangles`);
  const solid = await page.evaluate(() => window.studio.procedural.solid('3mf'));
  check(solid && solid.state === 'done', `the 3MF solid job ended ${solid && solid.state}: ${solid && solid.message}`);
  const threeMf = path.join(work, 'default-solid.3mf');
  let solidReport = {};
  try { solidReport = JSON.parse(validate(threeMf, '--solid')); } catch (e) { solidReport = { error: String(e) }; }
  check(solidReport.closed === true && solidReport.edge_manifold === true && solidReport.components === 1 && solidReport.self_intersections === 0, `the 3MF is one closed manifold solid (${JSON.stringify(solidReport).slice(0, 160)})`);
  // Cancel a solid: the job ends cancelled and writes nothing.
  fs.rmSync(threeMf);
  const cancelled = page.evaluate(() => window.studio.procedural.solid('3mf'));
  await page.waitForFunction(() => window.studio.procedural.job !== null);
  await page.click('#job-cancel');
  const c = await cancelled;
  check(c && c.state === 'cancelled', `a cancelled solid ends ${c && c.state}`);
  check(!fs.existsSync(threeMf), 'a cancelled solid writes no file');

  // Structure: the inflorescence diagram, a drag on its stem and an engraft drop.
  await page.click('#tabs button[data-panel=structure]');
  await page.waitForFunction(() => window.studio.structure.inflorescence);
  const type0 = await page.textContent('#derived-type');
  const screenOf = (sel) => page.evaluate((want) => {
    const v = window.studio.viewer;
    const o = v.overlay.children.find((c) => c.userData.part === want.part && (want.branch === undefined || c.userData.branch === want.branch));
    const p = o.position.clone().project(v.camera);
    const r = v.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height };
  }, sel);
  const hs0 = await page.evaluate(() => window.studio.structure.inflorescence.diagram.Hs);
  const stem = await screenOf({ part: 'stem' });
  await page.mouse.move(stem.x, stem.y);
  await page.mouse.down();
  await page.mouse.move(stem.x, stem.y - 60, { steps: 5 });
  await page.mouse.up();
  await page.waitForFunction((h) => window.studio.structure.inflorescence.diagram.Hs > h, hs0);
  const hs1 = await page.evaluate(() => window.studio.structure.inflorescence.diagram.Hs);
  check(hs1 > hs0, `dragging the stem up: Hs ${hs0} -> ${hs1.toFixed(3)}`);
  const branch = await screenOf({ part: 'branch', branch: 1 });
  await page.dragAndDrop('.chip[data-diagram=umbel]', '#viewport canvas', { targetPosition: { x: branch.x - (await page.locator('#viewport canvas').boundingBox()).x, y: branch.y - (await page.locator('#viewport canvas').boundingBox()).y } });
  await page.waitForFunction((t) => document.querySelector('#derived-type').textContent !== t, type0, { timeout: 10000 }).catch(() => {});
  const type1 = await page.textContent('#derived-type');
  check(type0 === 'raceme' && type1 === 'raceme-of-umbels', `engrafting an umbel on a branch: ${type0} -> ${type1}`);
  await shot('structure-inflorescence');

  // The floral diagram in 2D: drag an element of the outer ring round, then outward.
  await page.click('#view-floral');
  await page.waitForFunction(() => window.studio.structure.floral);
  const rot0 = await page.evaluate(() => window.studio.structure.floral.diagram.whorls[0].rotation);
  const el = await page.locator('#floral-svg g.element[data-whorl="0"]').first().boundingBox();
  const svgBox = await page.locator('#floral-svg').boundingBox();
  const cx = svgBox.x + svgBox.width / 2, cy = svgBox.y + svgBox.height / 2;
  const ex = el.x + el.width / 2, ey = el.y + el.height / 2;
  const a = Math.atan2(ey - cy, ex - cx) + 0.35, rr = Math.hypot(ex - cx, ey - cy);
  await page.mouse.move(ex, ey);
  await page.mouse.down();
  await page.mouse.move(cx + rr * Math.cos(a), cy + rr * Math.sin(a), { steps: 6 });
  await page.mouse.up();
  await page.waitForFunction((r) => window.studio.structure.floral.diagram.whorls[0].rotation !== r, rot0);
  const rot1 = await page.evaluate(() => window.studio.structure.floral.diagram.whorls[0].rotation);
  check(Math.abs(rot1 - rot0) > 5, `turning the petal ring: rotation ${rot0} -> ${rot1}`);
  await page.click('#ring-counts .row:first-child button:last-child');
  await page.waitForFunction(() => window.studio.structure.floral.diagram.whorls[0].count === 7);
  check(true, 'a seventh petal added to ring 0');
  await shot('structure-floral');

  // Sketching: two strokes on the drawing plane make a petal as the second one ends.
  await page.click('#view-sketch');
  const plane = await page.locator('#sketch-plane').boundingBox();
  const stroke = async (side) => {
    const pts = [];
    for (let i = 0; i <= 16; ++i) { const t = i / 16; pts.push([plane.x + plane.width / 2 + side * 70 * Math.sin(Math.PI * t), plane.y + plane.height - 20 - t * 300]); }
    await page.mouse.move(...pts[0]);
    await page.mouse.down();
    for (const p of pts.slice(1)) await page.mouse.move(...p);
    await page.mouse.up();
  };
  await stroke(-1);
  await stroke(1);
  await page.waitForFunction(() => window.studio.structure.lastOrgan, null, { timeout: 20000 });
  const organ = await page.evaluate(() => window.studio.structure.lastOrgan);
  check(organ.kind === 'petal' && organ.triangles > 50 && Math.abs(organ.lengthMm - 75) < 10, `two strokes made a petal of ${organ.triangles} triangles, ${organ.lengthMm.toFixed(1)} mm`);
  await shot('structure-sketch');

  // Gallery: every preset's thumbnail, and a click opens it.
  await page.click('#tabs button[data-panel=gallery]');
  await page.evaluate(() => window.studio.gallery.loaded());
  const thumbs = await page.evaluate(() => [...document.querySelectorAll('.gallery img')].filter((i) => i.naturalWidth === 192).length);
  const presetCount = await page.evaluate(() => window.studio.procedural.presets.length);
  check(thumbs === presetCount, `${thumbs} of ${presetCount} thumbnails`);
  await shot('gallery');
  await page.click('.gallery figure[data-preset=tulip]');
  await page.waitForFunction(() => window.studio.procedural.preset === 'tulip');
  await waitIdle();
  check(true, 'a thumbnail opens its preset');

  // Garden: 300 flowers drawn instanced.
  await page.click('#tabs button[data-panel=garden]');
  await page.fill('#garden-count', '300');
  const g = await page.evaluate(() => window.studio.garden.make());
  results.garden = g;
  check(g && g.flowers === 300 && g.calls < 100, `a garden of ${g && g.flowers} flowers in ${g && g.calls} draw calls (${g && g.triangles} triangles)`);
  await shot('garden');
  // The CLI's garden as three.js's GLTFLoader loads it, without the viewer's own instancing:
  // EXT_mesh_gpu_instancing gives one InstancedMesh a distinct flower's primitive.
  // 60 flowers of 2 variants a preset: the 300-flower garden took 30 s more of this test.
  const gardenFile = path.join(work, 'garden-60.glb');
  execFileSync(args.cli, ['garden', '--count', '60', '--variants', '2', '-o', gardenFile], { stdio: 'ignore' });
  const ig = await page.evaluate(async (b64) => {
    const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    await window.studio.viewer.show(bin.buffer, { keepView: false });
    await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    let instanced = 0, copies = 0;
    window.studio.viewer.model.traverse((o) => { if (o.isInstancedMesh) { instanced += 1; copies += o.count; } });
    return { calls: window.studio.viewer.renderer.info.render.calls, meshes: window.studio.viewer.meshCount(), instanced, copies, triangles: window.studio.viewer.triangleCount() };
  }, fs.readFileSync(gardenFile).toString('base64'));
  results.instanced_garden = ig;
  // Issue 26 asks for under 200 draw calls for any garden: one a distinct flower's primitive.
  check(ig.instanced > 0 && ig.meshes === ig.instanced && ig.calls <= ig.instanced + 1 && ig.calls < 200,
        `the CLI's instanced garden of 60 flowers in three.js: ${ig.instanced} instanced meshes (${ig.copies} copies), ${ig.calls} draw calls, ${ig.triangles} triangles`);
  // The CLI's game-ready asset: GLTFLoader ignores MSFT_lod (used, not required) and draws the
  // full flower with its wind clip, every key of which turns its nodes and ends where it began.
  const assetFile = path.join(work, 'asset.glb');
  const assetRun = spawnSync(args.cli, ['generate', '--preset', 'daisy', '--lod-chain', '--impostor', '--wind', '-o', assetFile], { encoding: 'utf8' });
  const assetFull = Number((/\(flower (\d+) triangles,/.exec(assetRun.stderr) || [])[1]);
  const asset = await page.evaluate(async (b64) => {
    const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    await window.studio.viewer.show(bin.buffer, { keepView: false });
    const v = window.studio.viewer, clip = v.clip;
    let ends = 0;
    for (const t of clip ? clip.tracks : []) {
      const n = t.getValueSize(), k = t.values.length / n;
      let same = true;
      for (let i = 0; i < n; ++i) same = same && Math.abs(t.values[i] - t.values[(k - 1) * n + i]) < 1e-6;
      ends += same;
    }
    return { triangles: v.triangleCount(), clip: clip && clip.name, tracks: clip ? clip.tracks.length : 0, ends, duration: clip && clip.duration };
  }, fs.readFileSync(assetFile).toString('base64'));
  results.asset = asset;
  check(assetRun.status === 0 && asset.triangles === assetFull && asset.clip === 'wind' && asset.tracks > 10 && asset.ends === asset.tracks,
        `the game-ready asset in three.js: the full flower's ${asset.triangles} triangles (the CLI said ${assetFull}), its ${asset.clip} clip of ${asset.tracks} tracks over ${asset.duration} s, each ending where it began`);
  // Issue 26's check: the CLI's 10,000-flower garden with levels of detail and impostors under
  // a budget of 2 million triangles at its default camera, as three.js loads it: the triangles
  // and draw calls counted from the loaded scene.
  const levelsFile = path.join(work, 'garden-10000-levels.glb');
  const made = Date.now();
  const told = spawnSync(args.cli, ['garden', '--count', '10000', '--budget-triangles', '2000000', '-o', levelsFile], { encoding: 'utf8' });
  const levelsSeconds = (Date.now() - made) / 1000;
  const cliTriangles = Number((/: (\d+) triangles \(/.exec(told.stderr) || [])[1]);
  const lg = await page.evaluate(async (b64) => {
    const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    await window.studio.viewer.show(bin.buffer, { keepView: false });
    await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    let instanced = 0, copies = 0, primitives = 0, masked = 0;
    window.studio.viewer.model.traverse((o) => {
      if (!o.isMesh) return;
      primitives += 1;
      if (o.isInstancedMesh) { instanced += 1; copies += o.count; }
      if (o.material && o.material.alphaTest > 0 && o.material.normalMap) masked += 1;
    });
    return { primitives, instanced, copies, masked, calls: window.studio.viewer.renderer.info.render.calls, triangles: window.studio.viewer.triangleCount() };
  }, fs.readFileSync(levelsFile).toString('base64'));
  results.levels_garden = { ...lg, seconds: levelsSeconds, bytes: fs.statSync(levelsFile).size };
  check(told.status === 0 && lg.triangles === cliTriangles && lg.triangles < 2e6 && lg.primitives === lg.instanced && lg.primitives < 200 &&
        lg.calls < 200 && lg.masked > 0,
        `the CLI's 10,000-flower garden with levels in three.js: ${lg.triangles} triangles (the CLI said ${cliTriangles}), ${lg.primitives} instanced meshes (${lg.masked} impostors), ${lg.calls} draw calls (written in ${levelsSeconds.toFixed(2)} s)`);
  // Seen from the camera the levels were chosen for: a person at the garden's edge.
  await page.evaluate(() => {
    const v = window.studio.viewer;
    v.camera.fov = 50;
    v.camera.near = 0.05;
    v.camera.far = 200;
    v.camera.position.set(0, 1.7, 10.08);
    v.controls.target.set(0, 0, 0);
    v.camera.updateProjectionMatrix();
    v.controls.update();
    v.requestRender();
  });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await shot('garden-levels');
  // CT: a tulip's simulated scan in the data folder. The session beside it gives the frame and
  // threshold; its organs are cleared and one petal's three beams clicked on the slices across
  // the flower's axis they lie on, where the careful user clicked them; the fit gives that petal.
  execFileSync(args.cli, ['synth', 'ct', '--preset', 'tulip', '--voxel', '0.3', '-o', path.join(data, 'scan')], { stdio: 'ignore' });
  const careful = JSON.parse(fs.readFileSync(path.join(data, 'scan', 'session.json'), 'utf8'));
  await page.click('#tabs button[data-panel=ct]');
  await page.fill('#ct-path', `${path.basename(data)}/scan/ct.nrrd`);
  await page.click('#ct-open');
  await page.waitForFunction(() => window.studio.ct.section && window.studio.ct.volume.session);
  await page.click('#ct-load');
  await page.waitForFunction(() => window.studio.ct.session.petals.length > 0);
  await page.click('#ct-clear');
  // The index axis along the flower's axis b1: slices across it are the planes the beams lie on.
  const vol = await page.evaluate(() => window.studio.ct.volume);
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const b1 = careful.frame.b1;
  const axis = [0, 1, 2].reduce((best, k) => (Math.abs(dot(vol.direction[k], b1)) > Math.abs(dot(vol.direction[best], b1)) ? k : best), 0);
  const across = (b) => b.section.type === 'plane' && Math.abs(dot(b.section.normal, vol.direction[axis])) > 0.99 * Math.hypot(...b.section.normal);
  const petal = careful.petals.find((p) => p.beam_curves.length >= 3 && p.beam_curves.every(across));
  check(!!petal, `the careful session has a petal beamed on planes across index axis ${axis}`);
  let clicks = 0;
  for (const beam of petal ? petal.beam_curves : []) {
    const index = Math.round(dot([0, 1, 2].map((k) => beam.points[0][k] - vol.origin[k]), vol.direction[axis]) / vol.spacing[axis]);
    const info = await page.evaluate(async ([a, i]) => {
      await window.studio.ct.showSlice({ axis: a, index: i });
      return window.studio.ct.section;
    }, [axis, index]);
    const box = await page.locator('#ct-slice').boundingBox();
    for (const p of beam.points) {
      // The pixel whose centre is nearest the point, through the section's map.
      const d = [0, 1, 2].map((k) => p[k] - info.origin[k]);
      const r2 = info.right.reduce((t, x) => t + x * x, 0), d2 = info.down.reduce((t, x) => t + x * x, 0);
      const x = d.reduce((t, v, k) => t + v * info.right[k], 0) / r2, y = d.reduce((t, v, k) => t + v * info.down[k], 0) / d2;
      await page.mouse.click(box.x + (Math.round(x) + 0.5) / info.width * box.width, box.y + (Math.round(y) + 0.5) / info.height * box.height);
      clicks += 1;
    }
    await page.click('#ct-end-beam');
  }
  const session = await page.evaluate(() => window.studio.ct.fitSession());
  check(session.petals.length === 1 && session.petals[0].beam_curves.length === 3 && clicks === 9, `one petal of 3 beams from ${clicks} clicks`);
  // "Fit as I click": the petal is fitted as its beams are clicked, and drawn over the section.
  await page.waitForFunction(() => { const c = window.studio.ct; return !c.fitting && !c.pending && c.fittedKey === JSON.stringify(c.fitSession()); },
                             null, { timeout: 60000 });
  const live = await page.evaluate(() => window.studio.ct.fitted);
  const overlay = await page.evaluate(async () => {
    const img = document.querySelector('#ct-labels');
    if (img.style.display === 'none' || !img.complete || !img.naturalWidth) return { shown: false };
    const c = document.createElement('canvas');
    c.width = img.naturalWidth, c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let organ = 0;
    for (let i = 3; i < d.length; i += 4) organ += d[i] > 0;
    return { shown: true, organ, width: c.width };
  });
  check(live && /^1 organ \(/.test(live.summary) && live.triangles > 500 && overlay.shown && overlay.organ > 20,
        `the petal fitted as it was clicked (${live && live.summary}) and drawn on the section (${JSON.stringify(overlay)})`);
  await shot('ct-slice');
  // The fit button on the same session: the petal is kept, not fitted again.
  const fitted = await page.evaluate(() => window.studio.ct.fit());
  results.ct = { live, fitted };
  check(fitted && /^1 organ \(0 fitted now, 1 kept\)/.test(fitted.summary) && fitted.triangles === live.triangles,
        `the same session fitted again keeps its petal (${fitted && fitted.summary}, ${fitted && fitted.triangles} triangles, ${fitted && fitted.seconds} s)`);
  await shot('ct');
  // The auto mode on the same volume: the session it finds is loaded for correction, its flower shown.
  const found = await page.evaluate(() => window.studio.ct.auto());
  results.ct_auto = found && { summary: found.summary, seconds: found.seconds, triangles: found.triangles };
  const autoSession = await page.evaluate(() => window.studio.ct.session);
  check(found && autoSession.petals.length >= 6 && autoSession.stamens.length >= 1 && autoSession.pistils.length === 1 && found.triangles > 5000,
        `auto mode: ${found && found.summary} (${autoSession.petals.length} petals, ${autoSession.stamens.length} stamens in the session, ${found && found.seconds} s)`);
  // The panel shows the first petal's section (a plane across b1 or a sphere about the top) with
  // its beam's clicks.
  const autoMarks = await page.evaluate(() => ({ family: window.studio.ct.family, marks: document.querySelectorAll('#ct-marks circle').length }));
  const firstBeam = autoSession.petals[0] && autoSession.petals[0].beam_curves[0];
  const family = firstBeam && (firstBeam.section.type === 'ellipsoid' ? 'sphere' : 'plane');
  check(autoMarks.family === family && autoMarks.marks >= 5, `the auto session's beams marked on their section (${JSON.stringify(autoMarks)}, the first beam's: ${family})`);
  await shot('ct-auto');
  // Spheres about the receptacle top: a click there starts a beam on that sphere.
  await page.selectOption('#ct-family', 'sphere');
  // The section shown is the one last asked for (a refit's redraw may still be on its way).
  await page.waitForFunction(() => { const c = window.studio.ct; return c.section && c.wanted && c.wanted.family === 'sphere' && c.section.family === 'sphere' && c.section.size === c.wanted.size; });
  const sphere = await page.evaluate(() => ({ width: window.studio.ct.section.width, height: window.studio.ct.section.height, size: window.studio.ct.section.size }));
  await page.selectOption('#ct-kind', 'petal');
  await page.click('#ct-new');
  const sbox = await page.locator('#ct-slice').boundingBox();
  await page.mouse.click(sbox.x + sbox.width * 0.3, sbox.y + sbox.height * 0.5);
  const sphereBeam = await page.evaluate(() => { const p = window.studio.ct.session.petals; return p[p.length - 1].beam_curves[0]; });
  const r = sphereBeam && Math.hypot(...sphereBeam.points[0].map((x, k) => x - autoSession.frame.receptacle_top[k]));
  check(sphere.width === 720 && sphere.height === 180 && sphereBeam && sphereBeam.section.type === 'ellipsoid' && Math.abs(sphereBeam.section.radii[0] - sphere.size) < 1e-9 &&
        Math.abs(r - sphere.size) < 1e-6, `a click on a sphere of radius ${sphere.size} mm starts a beam on it, ${r} mm from the top`);
  await shot('ct-sphere');
  // Photo: a cosmos's simulated photo in the data folder; the session beside it gives the centre
  // and box. The fit gives its eight petals over the photo and in 3D; a click on the photo moves
  // the centre there.
  execFileSync(args.cli, ['synth', 'photo', '--preset', 'cosmos', '--elevation', '60', '--width', '400', '--height', '400',
                          '-o', path.join(data, 'photo')], { stdio: 'ignore' });
  await page.click('#tabs button[data-panel=photo]');
  await page.fill('#photo-path', `${path.basename(data)}/photo/photo.png`);
  const photoStart = Date.now();
  await page.click('#photo-fit');
  await page.waitForFunction(() => window.studio.photo.result && !window.studio.photo.fitting, null, { timeout: 60000 });
  const photoSeconds = (Date.now() - photoStart) / 1000;
  const fittedPhoto = await page.evaluate(() => ({ petals: window.studio.photo.result.petals, cone: window.studio.photo.result.analysis.cone,
                                                   triangles: window.studio.viewer.triangleCount(),
                                                   overlay: document.querySelector('#photo-overlay').naturalWidth }));
  results.photo = { ...fittedPhoto, seconds: photoSeconds };
  check(fittedPhoto.petals === 8 && fittedPhoto.cone && fittedPhoto.triangles > 500 && fittedPhoto.overlay === 400,
        `photo: ${fittedPhoto.petals} petals, tilt ${fittedPhoto.cone && fittedPhoto.cone.tilt_degrees.toFixed(1)} degrees, ${fittedPhoto.triangles} triangles in view (${photoSeconds} s)`);
  const pbox = await page.locator('#photo-overlay').boundingBox();
  await page.mouse.click(pbox.x + pbox.width * 0.52, pbox.y + pbox.height * 0.5);
  await page.waitForFunction(() => !window.studio.photo.fitting && window.studio.photo.centre && window.studio.photo.result.analysis.centre[0] > 200);
  const moved = await page.evaluate(() => window.studio.photo.result.analysis.centre);
  check(Math.abs(moved[0] - 208) < 2 && Math.abs(moved[1] - 200) < 2, `a click on the photo moves the centre to (${moved.map((x) => x.toFixed(1)).join(', ')})`);
  await shot('photo');
  check(consoleErrors.length === 0, `no errors in the page (${consoleErrors.slice(0, 3).join(' | ')})`);
} catch (err) {
  check(false, 'the workflow stopped: ' + (err.stack || err));
  await shot('failure').catch(() => {});
} finally {
  fs.writeFileSync(path.join(out, 'results.json'), JSON.stringify(results, null, 2));
  await browser.close();
  server.kill('SIGTERM');
}
// Off loopback only when --host names the address, and then with a warning.
const open = spawn(args.studio, ['--port', '0', '--host', '0.0.0.0'], { stdio: ['ignore', 'pipe', 'pipe'] });
const warned = await new Promise((resolve) => {
  let text = '';
  open.stderr.on('data', (d) => { text += d; if (/anyone who can reach/.test(text)) resolve(text); });
  setTimeout(() => resolve(text), 10000);
});
open.kill('SIGTERM');
check(/warning: listening on 0\.0\.0\.0/.test(warned), 'a non-loopback --host is warned about');
check(url.startsWith('http://127.0.0.1:'), `without --host the studio is at ${url}`);

console.log(failures ? `${failures} checks failed; screenshots in ${out}` : `every check passed; screenshots in ${out}`);
process.exit(failures ? 1 : 0);
