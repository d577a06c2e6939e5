// The page: a scene's TOML in an editor, rendered on WebGPU by the renderer compiled to wasm
// (sdf_vao_web.js), composed as the native viewer does (compare split, AO only, heat map). Files a
// scene names (height maps, environment maps) are fetched relative to the scene's URL. Test
// contract (web/test/browser.mjs): `?scene=URL&size=WxH&method=M&samples=N&split=R&heat=1
// &accumulate=K` (R: a method, or `reference`; K the most frames a still view averages, 1 for
// none), the canvas's `data-frames` counts the frames drawn and `data-accumulated` the frames
// its picture averages, and errors go into #errors. `?readback=1` reads frames back into a 2D
// canvas instead of presenting them (for checks of the pixels). `#share=…` holds a shared page (its scene,
// camera and controls, deflated); `window.sdfVao` has `share`, `savePng` and `record` for
// the buttons and the test.
import init, {
  start, parse, render, methods, View, add_asset, asset_failed, forget_assets, scene_values,
} from './sdf_vao_web.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
// The render's size: `?size=`, else the panel's width in device pixels (devicePixelRatio), at
// 4:3, at most 1600 wide, so that the picture is sharp rather than stretched.
const [width, height] = (() => {
  if (params.get('size')) return params.get('size').split('x').map(Number);
  const w = Math.min(1600, Math.max(160, Math.round($('view').clientWidth * devicePixelRatio)));
  return [w, Math.round((w * 3) / 4)];
})();
const canvas = $('canvas');
canvas.width = width;
canvas.height = height;
// Frames are presented on the canvas as a WebGPU context; `?readback=1` (the test's pixel
// checks) reads each back into a 2D canvas instead.
const readBack = params.get('readback') === '1';
const context = readBack ? canvas.getContext('2d', { willReadFrequently: true }) : null;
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
  v.samples = userSet('samples') ? Number($('samples').value) || 0 : 0;
  v.radius = userSet('radius') ? Number($('radius').value) || 0 : 0;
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
  v.read_back = readBack;
  return v;
}

// Whether the user set a field: until then it shows the scene's value and sends 0 (the scene's).
const userSet = (id) => $(id).dataset.set === '1';

// The n and R fields show the parsed scene's values where the user has not set them.
function showSceneValues() {
  const values = scene_values();
  if (values.length !== 2) return;
  if (!userSet('samples')) $('samples').value = String(values[0]);
  if (!userSet('radius')) $('radius').value = String(values[1]);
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
  const lines = [gpu, `${width}×${height} · ${ms.toFixed(1)} ms wall time (render, compose, ${readBack ? 'read-back' : 'present'}) · ${picture.frames} frame${picture.frames === 1 ? '' : 's'} accumulated`];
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
    showSceneValues();
    const picture = await render(view());
    if (context) {
      context.putImageData(new ImageData(new Uint8ClampedArray(picture.pixels), width, height), 0, 0);
    } else if (recording) {
      recording.requestFrame();
    }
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
    $('samples').dataset.set = '1';
  }
  for (const id of ['samples', 'radius']) {
    $(id).addEventListener('input', () => { $(id).dataset.set = $(id).value === '' ? '' : '1'; });
  }
  $('share').addEventListener('click', share);
  $('save').addEventListener('click', savePng);
  $('record').addEventListener('click', () => record(Number($('record-seconds').value) || 4));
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
    // Another scene: the fields show its values again.
    $('samples').dataset.set = '';
    $('radius').dataset.set = '';
    draw();
  });
}

// Bytes to base64url and back, for the link's fragment.
const toBase64 = (bytes) => {
  let text = '';
  for (let i = 0; i < bytes.length; i += 4096) {
    text += String.fromCharCode(...bytes.subarray(i, i + 4096));
  }
  return btoa(text).replaceAll('+', '-').replaceAll('/', '_').replaceAll('=', '');
};
const fromBase64 = (text) => Uint8Array.from(
  atob(text.replaceAll('-', '+').replaceAll('_', '/')), (c) => c.charCodeAt(0));

async function pipeThrough(bytes, stream) {
  return new Uint8Array(await new Response(new Blob([bytes]).stream().pipeThrough(stream))
    .arrayBuffer());
}

// The page's state: the editor's text byte for byte, where it came from (its files are
// fetched relative to it), the camera's orbit and the controls.
function state() {
  return {
    v: 1,
    name: sceneName,
    url: sceneUrl.href,
    text: $('editor').value,
    orbit: { ...orbit },
    method: $('method').value,
    samples: userSet('samples') ? $('samples').value : '',
    radius: userSet('radius') ? $('radius').value : '',
    aoOnly: $('ao-only').checked,
    compare: $('compare').value,
    heat: $('heat').checked,
  };
}

// Writes the state into the link's fragment (deflated JSON, base64url) and returns the link.
async function share() {
  const json = new TextEncoder().encode(JSON.stringify(state()));
  const packed = await pipeThrough(json, new CompressionStream('deflate-raw'));
  history.replaceState(null, '', `#share=${toBase64(packed)}`);
  $('link').value = location.href;
  try {
    await navigator.clipboard.writeText(location.href);
  } catch {
    // A page without clipboard access still shows the link.
  }
  return location.href;
}

// The state a `#share=` fragment holds; throws where the link is damaged.
async function sharedState(fragment) {
  let json;
  try {
    json = await pipeThrough(fromBase64(fragment), new DecompressionStream('deflate-raw'));
  } catch (e) {
    throw new Error(`the shared link is damaged (cut short or edited?): its scene does not inflate (${e.message || e})`);
  }
  const s = JSON.parse(new TextDecoder().decode(json));
  if (s.v !== 1 || typeof s.text !== 'string') throw new Error('the shared link holds no scene');
  return s;
}

function restore(s) {
  sceneName = s.name || 'scene.toml';
  sceneUrl = new URL(s.url || 'scenes/scene.toml', location.href);
  forget_assets();
  $('editor').value = s.text;
  Object.assign(orbit, s.orbit || {});
  $('method').value = s.method ?? '-1';
  for (const id of ['samples', 'radius']) {
    $(id).value = s[id] || '';
    $(id).dataset.set = s[id] ? '1' : '';
  }
  $('ao-only').checked = Boolean(s.aoOnly);
  $('compare').value = s.compare || 'off';
  $('heat').checked = Boolean(s.heat);
}

// Starts a download of `blob` as `name`.
function download(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

const baseName = () => sceneName.replace(/\.toml$/, '');

// The video track a recording pushes each presented frame to.
let recording = null;

// The canvas's picture as a 2D canvas: itself where frames are read back, else one frame
// rendered and read back for it (a WebGPU canvas keeps no copy of what it presented).
async function pictureCanvas() {
  if (context) return canvas;
  while (busy) await new Promise((done) => setTimeout(done, 20));
  busy = true;
  try {
    const v = view();
    v.read_back = true;
    const picture = await render(v);
    const copy = document.createElement('canvas');
    copy.width = width;
    copy.height = height;
    copy.getContext('2d').putImageData(
      new ImageData(new Uint8ClampedArray(picture.pixels), width, height), 0, 0);
    picture.free();
    return copy;
  } finally {
    busy = false;
  }
}

// The current frame at its size, as a PNG download; returns the blob.
async function savePng() {
  const source = await pictureCanvas();
  const blob = await new Promise((done) => source.toBlob(done, 'image/png'));
  download(blob, `${baseName()}.png`);
  return blob;
}

// Records `seconds` of an orbit of the camera, a full turn, as WebM (MediaRecorder on the
// canvas's stream, one video frame pushed for each frame drawn, stamped with its time); returns
// the blob and downloads it.
async function record(seconds) {
  const stream = canvas.captureStream(0);
  const track = stream.getVideoTracks()[0];
  // Presented frames push themselves (draw); read-back ones are pushed here.
  recording = context ? null : track;
  const recorder = new MediaRecorder(stream, { mimeType: 'video/webm' });
  const chunks = [];
  recorder.ondataavailable = (e) => { if (e.data.size > 0) chunks.push(e.data); };
  const stopped = new Promise((done) => { recorder.onstop = done; });
  const yaw0 = orbit.yaw;
  const t0 = performance.now();
  recorder.start();
  $('record').disabled = true;
  // Each frame at the turn's angle for its time; the last, once the time is up, at the full
  // turn, so that the video lasts the seconds asked (and at most one frame's drawing more).
  for (;;) {
    const t = Math.min(performance.now() - t0, seconds * 1000);
    orbit.yaw = yaw0 + (360 * t) / (seconds * 1000);
    await draw();
    if (context) track.requestFrame();
    if (t >= seconds * 1000) break;
    await new Promise((done) => requestAnimationFrame(done));
  }
  recorder.stop();
  await stopped;
  recording = null;
  orbit.yaw = yaw0;
  $('record').disabled = false;
  draw();
  const blob = new Blob(chunks, { type: 'video/webm' });
  download(blob, `${baseName()}.webm`);
  return blob;
}

window.sdfVao = { share, savePng, record };

async function main() {
  try {
    await init();
    $('adapter').textContent = await start(readBack ? undefined : canvas);
    controls();
    await examples();
    const shared = location.hash.startsWith('#share=') ? location.hash.slice(7) : null;
    if (shared) {
      try {
        restore(await sharedState(shared));
      } catch (e) {
        // A damaged link: its error, over the default scene.
        await load(params.get('scene') || 'scenes/showcase.toml');
        await draw();
        $('errors').textContent = String(e.message || e);
        return;
      }
    } else {
      await load(params.get('scene') || 'scenes/showcase.toml');
    }
    await draw();
  } catch (e) {
    $('errors').textContent = String(e);
  }
}

main();
