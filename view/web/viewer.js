// viewer.js - the interactive part of a `transeg view` page (three.js WebGL).
//
// The page holds one <script type="application/json" id="tseg-data"> with the mesh and the
// results (typed arrays as little-endian base64, see view/page_view.c). Each result is drawn
// in its own panel; every panel shares one camera, so orbiting or zooming one moves all of
// them. Faces are coloured by their segment or label (the palette index is given per face);
// boundaries are the mesh edges whose two faces differ. Shading: flat (face normals), smooth
// (area-weighted vertex normals) or unlit (the palette colours exactly, as in the legend).
// The page's state goes into #status (data-status="ok" or "error: ..."), which the browser
// tests read; the URL hash can preset the controls and the viewing direction (from the
// mesh's centre towards the camera), and antialias=0 draws without multisampling, so that
// unlit pixels are exactly the legend's colours, and legend=0 hides the legends (whose
// swatches would show those colours too): #shading=unlit&boundaries=0&camera=0,0,1.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const statusEl = document.getElementById('status');
function setStatus(state, text) {
    statusEl.dataset.status = state;
    statusEl.textContent = text;
}
function fail(message) {
    setStatus('error: ' + message, 'error: ' + message);
}
window.addEventListener('error', (e) => fail(String(e.message)));
window.addEventListener('unhandledrejection', (e) => fail(String(e.reason)));
for (const level of ['error', 'warn']) {
    const original = console[level].bind(console);
    console[level] = (...args) => {
        const text = args.map(String).join(' ');
        // The GL driver's performance notes (e.g. a stall on ReadPixels) are not page errors.
        if (!/GL Driver Message|GPU stall/.test(text)) fail(level + ': ' + text);
        original(...args);
    };
}

function decode(b64, Type) {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    return new Type(bytes.buffer);
}

function hashOptions() {
    const out = {};
    for (const part of location.hash.replace(/^#/, '').split('&')) {
        const [k, v] = part.split('=');
        if (k) out[k] = v === undefined ? '1' : decodeURIComponent(v);
    }
    return out;
}

function vertexNormals(pos, idx) {
    // Sum of the unnormalised face normals (|n| = 2 area) at each corner: area-weighted.
    const n = new Float32Array(pos.length);
    const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
    for (let f = 0; f < idx.length; f += 3) {
        const i = idx[f] * 3, j = idx[f + 1] * 3, k = idx[f + 2] * 3;
        a.set(pos[j] - pos[i], pos[j + 1] - pos[i + 1], pos[j + 2] - pos[i + 2]);
        b.set(pos[k] - pos[i], pos[k + 1] - pos[i + 1], pos[k + 2] - pos[i + 2]);
        c.crossVectors(a, b);
        for (const v of [i, j, k]) {
            n[v] += c.x; n[v + 1] += c.y; n[v + 2] += c.z;
        }
    }
    for (let v = 0; v < n.length; v += 3) {
        const len = Math.hypot(n[v], n[v + 1], n[v + 2]) || 1;
        n[v] /= len; n[v + 1] /= len; n[v + 2] /= len;
    }
    return n;
}

function boundaryPositions(pos, idx, faceIds) {
    // Edge key a * nv + b (a < b) -> the first face seen on it; a second face with another
    // id makes the edge a boundary.
    const nv = pos.length / 3, first = new Map(), out = [];
    for (let f = 0; f < idx.length / 3; f++) {
        for (let e = 0; e < 3; e++) {
            let a = idx[3 * f + e], b = idx[3 * f + (e + 1) % 3];
            if (a > b) [a, b] = [b, a];
            const key = a * nv + b, g = first.get(key);
            if (g === undefined) first.set(key, f);
            else if (faceIds[g] !== faceIds[f])
                out.push(pos[3 * a], pos[3 * a + 1], pos[3 * a + 2],
                         pos[3 * b], pos[3 * b + 1], pos[3 * b + 2]);
        }
    }
    return new Float32Array(out);
}

function main() {
    const data = JSON.parse(document.getElementById('tseg-data').textContent);
    const pos = decode(data.positions, Float32Array);
    const idx = decode(data.indices, Uint32Array);
    const nFaces = idx.length / 3;
    const palette = data.palette.map((hex) => new THREE.Color(hex));
    const smoothNormals = vertexNormals(pos, idx);

    // Non-indexed copy: three corners per face, so each face has its own colour.
    const flatPos = new Float32Array(nFaces * 9), flatNormal = new Float32Array(nFaces * 9);
    for (let f = 0; f < nFaces; f++)
        for (let c = 0; c < 3; c++)
            for (let d = 0; d < 3; d++) {
                flatPos[9 * f + 3 * c + d] = pos[3 * idx[3 * f + c] + d];
                flatNormal[9 * f + 3 * c + d] = smoothNormals[3 * idx[3 * f + c] + d];
            }
    const box = new THREE.Box3().setFromArray(pos);
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-9);

    const opts = hashOptions();
    const direction = new THREE.Vector3(0.6, 0.5, 1);
    if (opts.camera) {
        const d = opts.camera.split(',').map(Number);
        if (d.length === 3 && d.every(Number.isFinite) && Math.hypot(...d) > 0)
            direction.set(d[0], d[1], d[2]);
    }
    direction.normalize();
    const camera = new THREE.PerspectiveCamera(35, 1, radius / 100, radius * 100);
    // Up is +y, unless the camera looks along it.
    if (Math.abs(direction.y) > 0.99) camera.up.set(0, 0, -1);
    function homeCamera() {
        camera.position.copy(center).addScaledVector(direction, radius * 2.6);
        camera.lookAt(center);
    }
    homeCamera();

    const shadingSel = document.getElementById('shading');
    const boundaryBox = document.getElementById('boundaries');
    if (opts.shading) shadingSel.value = opts.shading;
    if (opts.boundaries !== undefined) boundaryBox.checked = opts.boundaries !== '0';
    if (opts.legend === '0')
        for (const ul of document.querySelectorAll('.legend')) ul.style.display = 'none';

    const panels = [];
    const container = document.getElementById('panels');
    data.results.forEach((result, r) => {
        const el = document.getElementById('panel-' + r);
        const canvas = el.querySelector('canvas');
        const faceColor = decode(result.colors, Uint32Array);
        const colors = new Float32Array(nFaces * 9);
        for (let f = 0; f < nFaces; f++) {
            const col = palette[faceColor[f]];
            for (let c = 0; c < 3; c++) {
                colors[9 * f + 3 * c] = col.r; colors[9 * f + 3 * c + 1] = col.g;
                colors[9 * f + 3 * c + 2] = col.b;
            }
        }
        const geometry = new THREE.BufferGeometry();
        geometry.setAttribute('position', new THREE.BufferAttribute(flatPos, 3));
        geometry.setAttribute('normal', new THREE.BufferAttribute(flatNormal, 3));
        geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
        const lines = new THREE.BufferGeometry();
        lines.setAttribute('position',
                           new THREE.BufferAttribute(boundaryPositions(pos, idx, faceColor), 3));
        const renderer = new THREE.WebGLRenderer({ canvas, antialias: opts.antialias !== '0',
                                                   preserveDrawingBuffer: true });
        renderer.setPixelRatio(window.devicePixelRatio || 1);
        const scene = new THREE.Scene();
        scene.background = new THREE.Color(0xffffff);
        const mesh = new THREE.Mesh(geometry);
        const edges = new THREE.LineSegments(lines,
                                             new THREE.LineBasicMaterial({ color: 0x111111 }));
        scene.add(mesh, edges);
        scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
        // A headlight: render() puts it at the camera (one camera serves every scene, so it
        // cannot carry a child light into each of them).
        const light = new THREE.DirectionalLight(0xffffff, 1.4);
        light.target.position.copy(center);
        scene.add(light, light.target);
        const controls = new OrbitControls(camera, canvas);
        controls.target.copy(center);
        controls.update();
        panels.push({ el, canvas, renderer, scene, mesh, edges, controls, light });
    });

    function render() {
        for (const p of panels) {
            p.light.position.copy(camera.position);
            p.renderer.render(p.scene, camera);
        }
    }
    function applyOptions() {
        const shading = shadingSel.value;
        for (const p of panels) {
            const common = { vertexColors: true, side: THREE.DoubleSide, polygonOffset: true,
                             polygonOffsetFactor: 1, polygonOffsetUnits: 1 };
            if (p.mesh.material) p.mesh.material.dispose();
            p.mesh.material = shading === 'unlit'
                ? new THREE.MeshBasicMaterial(common)
                : new THREE.MeshLambertMaterial({ ...common, flatShading: shading === 'flat' });
            p.edges.visible = boundaryBox.checked;
        }
        render();
    }
    function resize() {
        const w = container.clientWidth, n = panels.length;
        const cols = n <= 1 ? 1 : w < 700 ? 1 : Math.min(n, w < 1100 ? 2 : 3);
        // A panel adds 14 px (padding, border) to its canvas; the panels are 12 px apart.
        const size = Math.max(200, Math.floor((w - 12 * (cols - 1)) / cols) - 14);
        const height = Math.min(size, Math.max(240, window.innerHeight - 160));
        for (const p of panels) p.renderer.setSize(size, height);
        camera.aspect = size / height;
        camera.updateProjectionMatrix();
        render();
    }
    for (const p of panels) {
        p.controls.addEventListener('change', () => {
            // All panels share the camera; keep the other controls' targets in step.
            for (const q of panels) if (q !== p) q.controls.target.copy(p.controls.target);
            render();
        });
    }
    shadingSel.addEventListener('change', applyOptions);
    boundaryBox.addEventListener('change', applyOptions);
    window.addEventListener('resize', resize);
    document.getElementById('reset').addEventListener('click', () => {
        homeCamera();
        for (const p of panels) { p.controls.target.copy(center); p.controls.update(); }
        render();
    });
    applyOptions();
    resize();
    if (!statusEl.dataset.status || statusEl.dataset.status === 'loading')
        setStatus('ok', `rendered ${panels.length} panel(s), ${nFaces} faces`);
}

try {
    main();
} catch (e) {
    fail(e && e.stack ? e.stack : String(e));
}
