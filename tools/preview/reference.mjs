#!/usr/bin/env node
// A second renderer for checking and benchmarking storey's: three.js (GLTFLoader) in Debian's
// headless chromium, software WebGL through ANGLE on SwiftShader.
//
//   node tools/preview/reference.mjs references [--cases FILE] [--out DIR] [--storey BIN]
//       Renders every case of tests/renderer/references/cases.json unlit (MeshBasicMaterial,
//       no antialiasing) from the same camera as `storey render --unlit --msaa 1` and writes
//       NAME.png beside the cases file (or into --out).
//   node tools/preview/reference.mjs bench IN.glb|IN.scene [--size WxH] [--frames N]
//       [--view NAME] [--storey BIN]
//       Draws N frames lit (as GLTFLoader loads the materials, a sun and a sky light) and
//       reads each one back, then prints one JSON line with the frame rate.
//
// Cameras: a glTF camera node by name (storey's navigate views), or, without one, storey's
// fit_camera(): 45 deg vertical field of view, looking at the centre of the exact bounding
// box from the direction (1, 0.8, 1.3), at distance radius / sin(22.5 deg).

import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const REPO = path.resolve(HERE, '..', '..');
const SHARED = path.resolve(REPO, '..', 'shared', 'data');
const THREE_DIR = path.join(HERE, 'node_modules', 'three');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--use-gl=angle', '--use-angle=swiftshader',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--no-first-run',
];

function fail(msg, code = 2) {
  process.stderr.write(`reference.mjs: error: ${msg}\n`);
  process.exit(code);
}

function resolveInput(input) {
  return input.startsWith('shared:') ? path.join(SHARED, input.slice(7)) : path.resolve(REPO, input);
}

// A .scene is compiled by storey first; glTF files are served as they are.
function modelFile(input, storey, tmp) {
  if (/\.(glb|gltf)$/i.test(input)) return input;
  const out = path.join(tmp, path.basename(input).replace(/\.[^.]*$/, '') + '.glb');
  execFileSync(storey, ['compile', input, '-o', out], { stdio: 'inherit' });
  return out;
}

const PAGE = `<!doctype html><html><head><meta charset="utf-8">
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body style="margin:0"><script type="module" src="/page.mjs"></script></body></html>`;

const PAGE_JS = `
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

function cameraFor(gltf, o) {
  const aspect = o.width / o.height;
  gltf.scene.updateMatrixWorld(true);
  if (o.view) {
    let found = null;
    gltf.scene.traverse((n) => { if (n.isCamera && n.name === o.view) found = n; });
    if (!found) throw new Error('no camera ' + o.view);
    found.aspect = aspect;
    found.updateProjectionMatrix();
    return found;
  }
  const box = new THREE.Box3().setFromObject(gltf.scene, true);
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const fov = 45;
  const distance = radius / Math.sin(fov * Math.PI / 360);
  const back = new THREE.Vector3(1.0, 0.8, 1.3).normalize();
  const camera = new THREE.PerspectiveCamera(fov, aspect,
      Math.max(distance - radius, distance * 1e-3) * 0.5, (distance + radius) * 1.5);
  camera.position.copy(centre).addScaledVector(back, distance);
  camera.up.set(0, 1, 0);
  camera.lookAt(centre);
  camera.updateMatrixWorld(true);
  return camera;
}

async function setup(o) {
  const canvas = document.createElement('canvas');
  canvas.width = o.width; canvas.height = o.height;
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(o.width, o.height, false);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  const gltf = await new GLTFLoader().loadAsync(o.url);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color().setRGB(o.background[0], o.background[1], o.background[2], THREE.SRGBColorSpace);
  scene.add(gltf.scene);
  const camera = cameraFor(gltf, o);
  return { renderer, scene, camera, gltf, canvas };
}

window.renderReference = async (o) => {
  const { renderer, scene, camera, canvas } = await setup(o);
  scene.traverse((n) => {
    if (!n.isMesh) return;
    const unlit = (m) => new THREE.MeshBasicMaterial({
      color: m.color, map: m.map, transparent: m.transparent, opacity: m.opacity,
      alphaTest: m.alphaTest, side: m.side, vertexColors: m.vertexColors, depthWrite: m.depthWrite });
    n.material = Array.isArray(n.material) ? n.material.map(unlit) : unlit(n.material);
  });
  renderer.render(scene, camera);
  const url = canvas.toDataURL('image/png');
  return url.slice(url.indexOf(',') + 1);
};

window.benchReference = async (o) => {
  const { renderer, scene, camera } = await setup(o);
  scene.add(new THREE.HemisphereLight(0x8c99ad, 0x4d4742, 1.0));
  const sun = new THREE.DirectionalLight(0xfff4e0, 2.5);
  sun.position.set(0.47, 0.75, 0.47);
  scene.add(sun);
  const gl = renderer.getContext();
  const pixels = new Uint8Array(o.width * o.height * 4);
  let meshes = 0;
  scene.traverse((n) => { if (n.isMesh) meshes++; });
  renderer.render(scene, camera);  // warm up: shader compilation, uploads
  gl.readPixels(0, 0, o.width, o.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const start = performance.now();
  for (let i = 0; i < o.frames; ++i) {
    camera.position.x += 1e-4;  // a new view each frame
    camera.updateMatrixWorld(true);
    renderer.render(scene, camera);
    gl.readPixels(0, 0, o.width, o.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  }
  const seconds = (performance.now() - start) / 1000;
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  return { frames: o.frames, seconds, fps: o.frames / seconds, meshes,
           device: dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER) };
};
window.pageReady = true;
`;

const MIME = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json',
  '.gltf': 'model/gltf+json', '.glb': 'model/gltf-binary', '.png': 'image/png', '.jpg': 'image/jpeg' };

// Serves the page, three.js, and files under the allowed roots at /fs/ABSOLUTE/PATH.
function startServer(roots) {
  const allowed = roots.map((r) => path.resolve(r) + path.sep);
  const server = http.createServer(async (req, res) => {
    const send = (code, type, body) => {
      res.writeHead(code, { 'Content-Type': type, 'Cache-Control': 'no-store' });
      res.end(body);
    };
    try {
      const p = decodeURIComponent(new URL(req.url, 'http://127.0.0.1').pathname);
      if (p === '/' || p === '/index.html') return send(200, 'text/html', PAGE);
      if (p === '/page.mjs') return send(200, 'text/javascript', PAGE_JS);
      let file = null;
      if (p.startsWith('/three/')) file = path.resolve(THREE_DIR, '.' + p.slice(6));
      else if (p.startsWith('/fs/')) file = path.resolve('/' + p.slice(4));
      if (!file) return send(404, 'text/plain', 'not found');
      const inside = file.startsWith(path.resolve(THREE_DIR) + path.sep) || allowed.some((r) => file.startsWith(r));
      if (!inside) return send(403, 'text/plain', 'forbidden');
      return send(200, MIME[path.extname(file).toLowerCase()] || 'application/octet-stream', await fsp.readFile(file));
    } catch (e) {
      return send(e.code === 'ENOENT' ? 404 : 500, 'text/plain', String(e));
    }
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => resolve(server));
  });
}

async function withPage(roots, fn) {
  if (!fs.existsSync(path.join(THREE_DIR, 'build', 'three.module.js')))
    fail(`three.js is missing; run 'npm ci' in ${HERE}`);
  if (!fs.existsSync(CHROMIUM)) fail(`${CHROMIUM} is missing; apt-get install -y chromium`);
  const { chromium } = await import('playwright-core');
  const server = await startServer(roots);
  const profile = await fsp.mkdtemp(path.join(os.tmpdir(), 'storey-reference-'));
  const browser = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, timeout: 60000, args: CHROMIUM_ARGS,
  });
  try {
    const page = browser.pages()[0] || await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`http://127.0.0.1:${server.address().port}/index.html`);
    await page.waitForFunction(() => window.pageReady === true, null, { timeout: 30000 })
      .catch(() => { throw new Error('the page did not load: ' + errors.join('; ')); });
    return await fn(page);
  } finally {
    await browser.close().catch(() => {});
    server.close();
    await fsp.rm(profile, { recursive: true, force: true });
  }
}

function option(args, name, fallback) {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
}

async function main() {
  const [mode, ...args] = process.argv.slice(2);
  const storey = path.resolve(option(args, '--storey', path.join(REPO, 'build', 'cli', 'storey')));
  const tmp = await fsp.mkdtemp(path.join(os.tmpdir(), 'storey-ref-'));
  const roots = [REPO, SHARED, tmp, os.tmpdir()];
  try {
    if (mode === 'references') {
      const casesFile = path.resolve(option(args, '--cases', path.join(REPO, 'tests', 'renderer', 'references', 'cases.json')));
      const out = path.resolve(option(args, '--out', path.dirname(casesFile)));
      const spec = JSON.parse(await fsp.readFile(casesFile, 'utf8'));
      await withPage(roots, async (page) => {
        for (const c of spec.cases) {
          const input = resolveInput(c.input);
          if (!fs.existsSync(input)) { process.stderr.write(`skip ${c.name}: ${input} is missing\n`); continue; }
          const file = modelFile(input, storey, tmp);
          const png = await page.evaluate((o) => window.renderReference(o), {
            url: '/fs' + file, view: c.view || null, width: spec.size[0], height: spec.size[1],
            background: spec.background });
          await fsp.writeFile(path.join(out, c.name + '.png'), Buffer.from(png, 'base64'));
          process.stderr.write(`wrote ${path.join(out, c.name + '.png')}\n`);
        }
      });
    } else if (mode === 'bench') {
      const input = args.find((a, i) => !a.startsWith('--') && (i === 0 || !args[i - 1].startsWith('--')));
      if (!input) fail('bench needs IN.glb or IN.scene');
      const [w, h] = option(args, '--size', '1280x720').split('x').map(Number);
      const frames = Number(option(args, '--frames', '30'));
      const file = modelFile(path.resolve(input), storey, tmp);
      const r = await withPage(roots, (page) => page.evaluate((o) => window.benchReference(o), {
        url: '/fs' + file, view: option(args, '--view', null), width: w, height: h, frames,
        background: [0.82, 0.86, 0.91] }));
      process.stdout.write(JSON.stringify(r) + '\n');
    } else {
      fail('usage: reference.mjs references [--cases FILE] [--out DIR] [--storey BIN] | bench IN [--size WxH] [--frames N] [--view NAME]');
    }
  } finally {
    await fsp.rm(tmp, { recursive: true, force: true });
  }
}

main().catch((e) => fail(e.stack || String(e), 1));
