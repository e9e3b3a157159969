#!/usr/bin/env node
// Headless preview renderer: loads a .glb into three.js inside Debian's
// chromium (software WebGL through ANGLE/SwiftShader) and writes a PNG.
//
//   node tools/preview/render.mjs IN.glb OUT.png [--size 960x600]
//        [--eye x,y,z --target x,y,z] [--fov 60] [--backfaces]
//
// --eye/--target are in the model's z-up convention (storey's glb has a root
// node rotating z-up to glTF's y-up, so z-up (x,y,z) is three.js (x, z, -y)).
// Without them the whole model is framed from an elevated 3/4 view from the
// -x/-y side, about 35 degrees down.

import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const THREE_DIR = path.join(HERE, 'node_modules', 'three');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--use-gl=angle',
  '--use-angle=swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  ...(process.env.PREVIEW_EXTRA_FLAGS ? process.env.PREVIEW_EXTRA_FLAGS.split(/\s+/).filter(Boolean) : []),
];
const TIMEOUT_MS = Number(process.env.PREVIEW_TIMEOUT_MS || 120000);

const USAGE = `usage: node tools/preview/render.mjs IN.glb OUT.png [--size WxH] [--eye x,y,z --target x,y,z] [--fov DEG] [--backfaces]
  --size WxH        image size in pixels (default 960x600)
  --eye x,y,z       camera position, model z-up coordinates (needs --target)
  --target x,y,z    point looked at, model z-up coordinates (needs --eye)
  --fov DEG         vertical field of view in degrees (default 60)
  --backfaces       draw back faces in magenta (shows inside-out / one-sided faces)`;

function fail(msg, code = 1) {
  process.stderr.write(`render.mjs: error: ${msg}\n`);
  process.exit(code);
}

function parseVec3(s, name) {
  const p = String(s).split(',').map(Number);
  if (p.length !== 3 || p.some((v) => !Number.isFinite(v))) fail(`${name} wants x,y,z (got '${s}')\n${USAGE}`, 2);
  return p;
}

function parseArgs(argv) {
  const opts = { width: 960, height: 600, fov: 60, eye: null, target: null, backfaces: false };
  const pos = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const val = () => {
      if (i + 1 >= argv.length) fail(`${a} needs a value\n${USAGE}`, 2);
      return argv[++i];
    };
    if (a === '-h' || a === '--help') { process.stdout.write(USAGE + '\n'); process.exit(0); }
    else if (a === '--size') {
      const m = /^(\d+)x(\d+)$/.exec(val());
      if (!m) fail(`--size wants WxH, e.g. 960x600\n${USAGE}`, 2);
      opts.width = Number(m[1]); opts.height = Number(m[2]);
      if (opts.width < 16 || opts.height < 16 || opts.width > 8192 || opts.height > 8192) fail('--size out of range (16..8192)', 2);
    } else if (a === '--eye') opts.eye = parseVec3(val(), '--eye');
    else if (a === '--target') opts.target = parseVec3(val(), '--target');
    else if (a === '--fov') {
      opts.fov = Number(val());
      if (!(opts.fov > 1 && opts.fov < 179)) fail('--fov wants degrees between 1 and 179', 2);
    } else if (a === '--backfaces') opts.backfaces = true;
    else if (a.startsWith('--')) fail(`unknown option ${a}\n${USAGE}`, 2);
    else pos.push(a);
  }
  if (pos.length !== 2) fail(`want IN.glb and OUT.png\n${USAGE}`, 2);
  if ((opts.eye === null) !== (opts.target === null)) fail('--eye and --target go together', 2);
  [opts.input, opts.output] = pos;
  return opts;
}

// The page: an import map points 'three' at the locally served module build.
const PAGE = `<!doctype html>
<html><head><meta charset="utf-8"><title>storey preview</title>
<style>html,body{margin:0;padding:0;background:#fff;overflow:hidden}canvas{display:block}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><script type="module" src="/page.mjs"></script></body></html>`;

const PAGE_JS = `
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// z-up model coordinates -> three.js world (y-up)
const zup = ([x, y, z]) => new THREE.Vector3(x, z, -y);
const tozup = (v) => [v.x, -v.z, v.y];

window.renderPreview = async (o) => {
  const canvas = document.createElement('canvas');
  canvas.width = o.width; canvas.height = o.height;
  canvas.style.width = o.width + 'px'; canvas.style.height = o.height + 'px';
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(o.width, o.height, false);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.setClearColor(0xdfe6ee, 1);

  const gl = renderer.getContext();
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  const glRenderer = dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);

  const buf = await (await fetch('/model.glb')).arrayBuffer();
  const gltf = await new GLTFLoader().parseAsync(buf, '/');
  const scene = new THREE.Scene();
  const model = gltf.scene;
  scene.add(model);
  model.updateMatrixWorld(true);

  let meshes = 0, tris = 0, textured = 0;
  const mats = new Set();
  model.traverse((n) => {
    if (!n.isMesh) return;
    meshes++;
    const g = n.geometry;
    tris += (g.index ? g.index.count : g.attributes.position.count) / 3;
    for (const m of Array.isArray(n.material) ? n.material : [n.material]) {
      if (mats.has(m)) continue;
      mats.add(m);
      if (m.map) textured++;
    }
  });
  if (o.backfaces) {
    // Back faces of one-sided materials in magenta: an inside-out or wrongly
    // wound face shows up as a magenta patch where a surface should be.
    const back = new THREE.MeshBasicMaterial({
      color: 0xff00ff, side: THREE.BackSide,
      // pushed back in depth so it never wins against a front face at a shared edge
      polygonOffset: true, polygonOffsetFactor: 4, polygonOffsetUnits: 4,
    });
    const extra = [];
    model.traverse((n) => {
      if (!n.isMesh) return;
      const m0 = Array.isArray(n.material) ? n.material[0] : n.material;
      if (m0.side === THREE.DoubleSide) return;
      const b = new THREE.Mesh(n.geometry, back);
      extra.push([n, b]);
    });
    for (const [n, b] of extra) n.add(b);
  }

  const box = new THREE.Box3().setFromObject(model);
  if (box.isEmpty()) throw new Error('model has no geometry (empty bounding box)');
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 1e-3);

  const aspect = o.width / o.height;
  const camera = new THREE.PerspectiveCamera(o.fov, aspect, 0.01, 1000);
  let eye, target;
  if (o.eye) {
    eye = zup(o.eye); target = zup(o.target);
    if (eye.distanceTo(target) < 1e-6) throw new Error('--eye and --target are the same point');
  } else {
    // Elevated 3/4 view from the -x,-y side, 35 degrees down. The view
    // direction is fixed; the eye is placed (and shifted sideways) so that
    // every vertex of the model fits the frame as tightly as the perspective
    // allows. Per axis this is a tiny closed-form problem: for points with
    // depth offset w and lateral offset l, need d*tan >= w*tan + |l - a|.
    const el = 35 * Math.PI / 180;
    const dir = zup([-Math.SQRT1_2 * Math.cos(el), -Math.SQRT1_2 * Math.cos(el), Math.sin(el)]).normalize();
    const tanV = Math.tan(o.fov * Math.PI / 360);
    const tanH = tanV * aspect;
    const right = new THREE.Vector3().crossVectors(new THREE.Vector3(0, 1, 0), dir).normalize();
    const up = new THREE.Vector3().crossVectors(dir, right).normalize();
    let uH = -Infinity, vH = -Infinity, uV = -Infinity, vV = -Infinity;
    const q = new THREE.Vector3();
    const visit = (v) => {
      q.copy(v).sub(center);
      const w = q.dot(dir), r = q.dot(right), u = q.dot(up);
      uH = Math.max(uH, w * tanH + r); vH = Math.max(vH, w * tanH - r);
      uV = Math.max(uV, w * tanV + u); vV = Math.max(vV, w * tanV - u);
    };
    model.traverse((n) => {
      if (!n.isMesh || !n.geometry.attributes.position) return;
      const pos = n.geometry.attributes.position;
      const step = Math.max(1, Math.floor(pos.count / 200000));
      const v = new THREE.Vector3();
      for (let i = 0; i < pos.count; i += step) visit(v.fromBufferAttribute(pos, i).applyMatrix4(n.matrixWorld));
    });
    const a = (uH - vH) / 2, b = (uV - vV) / 2;
    const dist = Math.max((uH + vH) / (2 * tanH), (uV + vV) / (2 * tanV)) * 1.05 + 1e-3;
    eye = center.clone().addScaledVector(right, a).addScaledVector(up, b).addScaledVector(dir, dist);
    // report the point on the view ray nearest the model centre as target
    target = eye.clone().addScaledVector(dir, -eye.clone().sub(center).dot(dir));
  }
  camera.position.copy(eye);
  // Looking (nearly) straight down or up: put the model's +y (north) at the
  // top of the picture instead of an arbitrary roll.
  const look = target.clone().sub(eye).normalize();
  if (Math.abs(look.y) > 0.999) camera.up.copy(zup([0, Math.sign(-look.y), 0]));
  else camera.up.set(0, 1, 0);
  camera.lookAt(target);
  const far = eye.distanceTo(center) + radius * 2 + 1;
  camera.near = o.eye ? 0.02 : Math.max(0.01, (eye.distanceTo(center) - radius) * 0.5);
  camera.far = far;
  camera.updateProjectionMatrix();

  // Lighting: sky/ground ambient + a sun from the south-west-ish, high up,
  // so walls facing different ways get visibly different shades.
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8070, 1.1));
  scene.add(new THREE.AmbientLight(0xffffff, 0.35));
  const sun = new THREE.DirectionalLight(0xfff4e0, 2.2);
  sun.position.copy(center.clone().add(zup([-0.45, -0.8, 1.1]).multiplyScalar(radius * 2 + 10)));
  sun.target.position.copy(center);
  scene.add(sun, sun.target);

  renderer.render(scene, camera);
  const err = gl.getError();
  const url = canvas.toDataURL('image/png');
  return {
    png: url.slice(url.indexOf(',') + 1),
    glRenderer, meshes, tris, materials: mats.size, textured, glError: err,
    bboxMin: [box.min.x, -box.max.z, box.min.y].map((v) => +v.toFixed(3)),
    bboxMax: [box.max.x, -box.min.z, box.max.y].map((v) => +v.toFixed(3)),
    eye: tozup(eye).map((v) => +v.toFixed(3)),
    target: tozup(target).map((v) => +v.toFixed(3)),
  };
};
window.previewReady = true;
`;

const MIME = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json' };

function startServer(glbBytes) {
  const threeRoot = path.resolve(THREE_DIR) + path.sep;
  const server = http.createServer(async (req, res) => {
    const send = (code, type, body) => {
      res.writeHead(code, { 'Content-Type': type, 'Cache-Control': 'no-store' });
      res.end(body);
    };
    try {
      const url = new URL(req.url, 'http://127.0.0.1');
      const p = decodeURIComponent(url.pathname);
      if (p === '/' || p === '/index.html') return send(200, 'text/html', PAGE);
      if (p === '/page.mjs') return send(200, 'text/javascript', PAGE_JS);
      if (p === '/favicon.ico') return send(204, 'text/plain', '');
      if (p === '/model.glb') return send(200, 'model/gltf-binary', glbBytes);
      if (p.startsWith('/three/')) {
        const file = path.resolve(THREE_DIR, '.' + p.slice('/three'.length));
        if (!file.startsWith(threeRoot)) return send(403, 'text/plain', 'forbidden');
        const body = await fsp.readFile(file);
        return send(200, MIME[path.extname(file)] || 'application/octet-stream', body);
      }
      return send(404, 'text/plain', 'not found');
    } catch (e) {
      return send(e.code === 'ENOENT' ? 404 : 500, 'text/plain', String(e));
    }
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => resolve(server));
  });
}

async function main() {
  const opts = parseArgs(process.argv.slice(2));
  if (!fs.existsSync(path.join(THREE_DIR, 'build', 'three.module.js'))) {
    fail(`three.js not found under ${THREE_DIR}; run 'npm install' in ${HERE}`);
  }
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch (e) {
    fail(`cannot load playwright-core (${e.message}); run 'npm install' in ${HERE}`);
  }
  if (!fs.existsSync(CHROMIUM)) fail(`${CHROMIUM} not found; install it with 'apt-get install -y chromium' (or set CHROMIUM=/path)`);

  let glb;
  try {
    glb = await fsp.readFile(opts.input);
  } catch (e) {
    fail(`cannot read ${opts.input}: ${e.message}`);
  }
  if (glb.length < 12 || glb.readUInt32LE(0) !== 0x46546c67) fail(`${opts.input} is not a binary glTF (.glb) file`);
  if (glb.readUInt32LE(8) > glb.length) fail(`${opts.input} is truncated (header says ${glb.readUInt32LE(8)} bytes, file has ${glb.length})`);

  const server = await startServer(glb);
  const port = server.address().port;
  let browser = null;
  let profile = null;
  const closeBrowser = async () => {
    if (browser) await browser.close().catch(() => {});
    browser = null;
    if (profile) await fsp.rm(profile, { recursive: true, force: true }).catch(() => {});
    profile = null;
  };
  const cleanup = async () => { await closeBrowser(); server.close(); };
  const timer = setTimeout(async () => {
    process.stderr.write(`render.mjs: error: timed out after ${TIMEOUT_MS} ms\n`);
    await cleanup();
    process.exit(1);
  }, TIMEOUT_MS);

  // One launch + render. A WebGL context failure is marked so that main can
  // retry with the fallback flags.
  const attempt = async (extraArgs) => {
    profile = await fsp.mkdtemp(path.join(os.tmpdir(), 'storey-preview-'));
    // playwright refuses --user-data-dir in launch(); a persistent context on
    // a fresh temporary directory is the same thing and is deleted afterwards.
    browser = await chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      timeout: 60000,
      viewport: { width: opts.width, height: opts.height },
      deviceScaleFactor: 1,
      args: [...CHROMIUM_ARGS, ...extraArgs],
    });
    const page = browser.pages()[0] || await browser.newPage();
    const pageErrors = [];
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
    await page.goto(`http://127.0.0.1:${port}/index.html`);
    try {
      await page.waitForFunction(() => window.previewReady === true, null, { timeout: 30000 });
    } catch {
      throw new Error(`page did not load three.js${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
    }
    let r;
    try {
      r = await page.evaluate((o) => window.renderPreview(o), {
        width: opts.width, height: opts.height, fov: opts.fov,
        eye: opts.eye, target: opts.target, backfaces: opts.backfaces,
      });
    } catch (e) {
      const err = new Error(`rendering failed: ${e.message.split('\n')[0]}${pageErrors.length ? ' (' + pageErrors.join('; ') + ')' : ''}`);
      err.webgl = /WebGL/i.test(e.message);
      throw err;
    }
    for (const e of pageErrors) process.stderr.write(`render.mjs: page: ${e}\n`);
    return r;
  };

  try {
    let r;
    try {
      r = await attempt([]);
    } catch (e) {
      if (!e.webgl) throw e;
      process.stderr.write(`render.mjs: ${e.message}; retrying with --enable-unsafe-swiftshader\n`);
      await closeBrowser();
      r = await attempt(['--enable-unsafe-swiftshader']);
    }
    if (r.glError) process.stderr.write(`render.mjs: warning: WebGL error 0x${r.glError.toString(16)}\n`);
    const png = Buffer.from(r.png, 'base64');
    if (png.length < 100) throw new Error('canvas produced no image');
    await fsp.writeFile(opts.output, png).catch((e) => { throw new Error(`cannot write ${opts.output}: ${e.message}`); });
    process.stderr.write(
      `render.mjs: wrote ${opts.output} (${opts.width}x${opts.height}) via ${r.glRenderer}\n` +
      `  ${r.meshes} meshes, ${Math.round(r.tris)} triangles, ${r.materials} materials (${r.textured} textured)\n` +
      `  bbox z-up min ${r.bboxMin.join(',')} max ${r.bboxMax.join(',')}\n` +
      `  eye ${r.eye.join(',')} target ${r.target.join(',')}\n`);
  } catch (e) {
    clearTimeout(timer);
    await cleanup();
    fail(e.message);
  }
  clearTimeout(timer);
  await cleanup();
}

main().catch((e) => fail(e.stack || String(e)));
