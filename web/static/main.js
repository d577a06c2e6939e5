// The page: a scene's TOML in an editor, rendered on WebGPU by the renderer compiled to wasm
// (sdf_vao_web.js), composed as the native viewer does (compare split, AO only, heat map). Files a
// scene names (height maps, environment maps) are fetched relative to the scene's URL. Test
// contract (web/test/browser.mjs): `?scene=URL&size=WxH&method=M&samples=N&split=R&heat=1
// &accumulate=K` (R: a method, or `reference`; K the most frames a still view averages, 1 for
// none), the canvas's `data-frames` counts the frames drawn and `data-accumulated` the frames
// its picture averages, and errors go into #errors.
import init, {
  start, parse, render, methods, View, add_asset, asset_failed, forget_assets,
} from './sdf_vao_web.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const [width, height] = (params.get('size') || '480x360').split('x').map(Number);
const canvas = $('canvas');
canvas.width = width;
canvas.height = height;
const context = canvas.getContext('2d', { willReadFrequently: true });
const orbit = { yaw: 0, pitch: 0, zoom: 1, panX: 0, panY: 0 };
let sceneName = 'scene.toml';
let sceneUrl = new URL('scenes/scene.toml', location.href);
let busy = false;
let again = false;

function view() {
  const v = new View();
  v.width = width;
  v.height = height;
  v.method = Number($('method').value);
  v.samples = Number($('samples').value) || 0;
  v.radius = Number($('radius').value) || 0;
  v.ao_only = $('ao-only').checked;
  v.yaw = orbit.yaw;
  v.pitch = orbit.pitch;
  v.zoom = orbit.zoom;
  v.pan_x = orbit.panX;
  v.pan_y = orbit.panY;
  const right = $('compare').value;
  v.split = right !== 'off';
  v.right_method = right === 'off' || right === 'reference' ? -1 : Number(right);
  v.heat = $('heat').checked;
  v.accumulate = accumulateCap;
  return v;
}

// The most frames a still view accumulates (0: the renderer's default).
const accumulateCap = Number(params.get('accumulate')) || 0;

// Parses the editor's text, fetching the files it names (relative to the scene's URL) until
// the parse needs none it lacks; a file that cannot be fetched becomes the parse's located error.
async function parseEditor() {
  for (;;) {
    const path = parse(sceneName, $('editor').value);
    if (path === undefined) return;
    const url = new URL(path, sceneUrl);
    try {
      const response = await fetch(url);
      if (!response.ok) throw new Error(`HTTP ${response.status} for ${url}`);
      add_asset(path, new Uint8Array(await response.arrayBuffer()));
    } catch (e) {
      asset_failed(path, String(e.message || e));
    }
  }
}

// The HUD: GPU ms per pass from timestamp queries, when the adapter has them, and the frame's
// wall time, labelled as such.
function hud(picture, ms) {
  const names = picture.passes;
  const times = picture.pass_ms;
  const gpu = names.length > 0
    ? `GPU ms (timestamps): ${names.map((n, i) => `${n} ${times[i].toFixed(1)}`).join(' · ')}`
    : 'GPU ms per pass: this adapter has no timestamp queries';
  const lines = [gpu, `${width}×${height} · ${ms.toFixed(1)} ms wall time (render, compose, read-back) · ${picture.frames} frame${picture.frames === 1 ? '' : 's'} accumulated`];
  if (picture.right_label) lines.push(`right half: ${picture.right_label}`);
  if (picture.reference_rendered) lines.push('this frame rendered the reference (kept until the view changes)');
  if ($('heat').checked) lines.push('heat: |AO − reference| on magma, 0 to 0.1');
  return lines.join('\n');
}

// Renders the editor's text; one frame at a time, the latest edit last.
async function draw() {
  if (busy) {
    again = true;
    return;
  }
  busy = true;
  const t0 = performance.now();
  try {
    await parseEditor();
    const picture = await render(view());
    context.putImageData(new ImageData(new Uint8ClampedArray(picture.pixels), width, height), 0, 0);
    const ms = performance.now() - t0;
    canvas.dataset.frames = String(Number(canvas.dataset.frames) + 1);
    canvas.dataset.accumulated = String(picture.frames);
    $('errors').textContent = '';
    $('hud').textContent = hud(picture, ms);
    // While the view holds still the picture keeps improving: the next frame blends in.
    if (picture.accumulating && !again) {
      requestAnimationFrame(() => draw());
    }
    picture.free();
  } catch (e) {
    // The last good picture stays.
    $('errors').textContent = String(e);
  }
  busy = false;
  if (again) {
    again = false;
    draw();
  }
}

let debounce = 0;
function edited() {
  clearTimeout(debounce);
  debounce = setTimeout(draw, 250);
}

async function load(url) {
  const response = await fetch(url);
  if (!response.ok) {
    throw new Error(`cannot fetch ${url}: ${response.status}`);
  }
  sceneName = url.split('/').pop();
  sceneUrl = new URL(url, location.href);
  forget_assets();
  $('editor').value = await response.text();
  const example = [...$('example').options].find((o) => o.value.endsWith(`/${sceneName}`));
  if (example) {
    $('example').value = example.value;
  }
}

function controls() {
  methods().forEach((name, i) => $('method').add(new Option(name, String(i))));
  const method = params.get('method');
  if (method) {
    $('method').value = String(methods().indexOf(method));
  }
  if (params.get('samples')) {
    $('samples').value = params.get('samples');
  }
  methods().forEach((name, i) => $('compare').add(new Option(`right: ${name}`, String(i))));
  const split = params.get('split');
  if (split) {
    $('compare').value = split === 'reference' ? split : String(methods().indexOf(split));
  }
  $('heat').checked = params.get('heat') === '1';
  for (const id of ['method', 'samples', 'radius', 'ao-only', 'compare', 'heat']) {
    $(id).addEventListener('change', draw);
  }
  $('editor').addEventListener('input', edited);
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      orbit.panX -= dx / canvas.clientWidth;
      orbit.panY += dy / canvas.clientHeight;
    } else {
      orbit.yaw -= dx * 0.4;
      orbit.pitch += dy * 0.4;
    }
    draw();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.zoom *= Math.exp(e.deltaY * 0.001);
    draw();
  }, { passive: false });
  canvas.addEventListener('dblclick', () => {
    Object.assign(orbit, { yaw: 0, pitch: 0, zoom: 1, panX: 0, panY: 0 });
    draw();
  });
}

async function examples() {
  const names = await (await fetch('examples.json')).json();
  for (const name of names) {
    $('example').add(new Option(name, `scenes/${name}.toml`));
  }
  $('example').addEventListener('change', async () => {
    await load($('example').value);
    draw();
  });
}

async function main() {
  try {
    await init();
    $('adapter').textContent = await start();
    controls();
    await examples();
    await load(params.get('scene') || 'scenes/showcase.toml');
    await draw();
  } catch (e) {
    $('errors').textContent = String(e);
  }
}

main();
