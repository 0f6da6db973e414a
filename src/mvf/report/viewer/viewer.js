// The scene viewer of OUT/index.html. The page holds the scene as JSON in
// <script id="mvf-scene" type="application/json"> (written by report/viewer.cc; arrays are base64
// of little-endian float32 / uint32 / uint8) and this script, bundled with three.js by esbuild so
// that the page opens offline from disk. World frame: the robot's, z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const status = document.getElementById('mvf-status');

function report(text) {
  status.textContent = text;
}

window.addEventListener('error', (event) => report('error: ' + event.message));

function decode(base64, Type) {
  const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
  return new Type(bytes.buffer);
}

function colour(rgb) {
  return new THREE.Color(rgb[0], rgb[1], rgb[2]);
}

// A checkbox in the panel calling `change(checked)` and redrawing.
function addToggle(panel, name, label, checked, change) {
  const row = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = checked;
  box.id = 'toggle-' + name;
  box.addEventListener('change', () => {
    change(box.checked);
    window.mvfRender();
  });
  row.appendChild(box);
  row.appendChild(document.createTextNode(' ' + label));
  panel.appendChild(row);
}

// One toggle per layer in the panel; returns the group its objects go in.
function addLayer(scene, panel, name, label, visible) {
  const group = new THREE.Group();
  group.name = name;
  group.visible = visible;
  scene.add(group);
  addToggle(panel, name, label, visible, (on) => {
    group.visible = on;
  });
  return group;
}

function meshObject(item) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(decode(item.positions, Float32Array), 3));
  geometry.setIndex(new THREE.BufferAttribute(decode(item.indices, Uint32Array), 1));
  geometry.computeVertexNormals();
  if (item.wireframe) {
    const edges = new THREE.EdgesGeometry(geometry, 20);
    return new THREE.LineSegments(edges, new THREE.LineBasicMaterial({ color: colour(item.colour) }));
  }
  const material = new THREE.MeshStandardMaterial({
    color: colour(item.colour),
    roughness: 0.7,
    transparent: item.opacity < 1,
    opacity: item.opacity,
    side: THREE.DoubleSide,
  });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = item.name;
  return mesh;
}

function main() {
  const data = JSON.parse(document.getElementById('mvf-scene').textContent);
  document.getElementById('mvf-title').textContent = data.title;
  const panel = document.getElementById('mvf-layers');
  const canvas = document.getElementById('mvf-canvas');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setClearColor(0xf4f4f4);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(1, 2, 3);
  scene.add(sun);

  const bounds = new THREE.Box3();
  let points = 0;
  if (data.cloud) {
    const group = addLayer(scene, panel, 'cloud', 'Level 1: point cloud', true);
    const geometry = new THREE.BufferGeometry();
    const positions = decode(data.cloud.positions, Float32Array);
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(decode(data.cloud.colours, Uint8Array), 3, true));
    geometry.computeBoundingBox();
    bounds.union(geometry.boundingBox);
    points = positions.length / 3;
    group.add(new THREE.Points(geometry, new THREE.PointsMaterial({ size: data.point_size, vertexColors: true })));
    if (data.cloud.labels) {
      // Colour by label (integration/cloud_labels.h): none red, table grey, primitive orange, known object green.
      const palette = [[0.85, 0.1, 0.1], [0.6, 0.6, 0.6], [0.95, 0.55, 0.1], [0.1, 0.7, 0.3]];
      const labels = decode(data.cloud.labels, Uint8Array);
      const byLabel = new Float32Array(3 * labels.length);
      labels.forEach((label, i) => byLabel.set(palette[Math.min(label, 3)], 3 * i));
      const photo = geometry.getAttribute('color');
      const labelled = new THREE.BufferAttribute(byLabel, 3);
      // index.html#labels opens with the labels shown.
      const shown = window.location.hash.includes('labels');
      if (shown) geometry.setAttribute('color', labelled);
      addToggle(panel, 'labels', 'colour the cloud by label (red: unexplained)', shown, (on) => {
        geometry.setAttribute('color', on ? labelled : photo);
      });
    }
  }
  if (data.surface) {
    // Level 1's surface mesh (recon/surface_mesh.h) with its vertex colours, unlit like the
    // photographs it comes from; off at first, as it hides the cloud.
    const group = addLayer(scene, panel, 'surface', 'Level 1: surface mesh', false);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(decode(data.surface.positions, Float32Array), 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(decode(data.surface.colours, Uint8Array), 3, true));
    geometry.setIndex(new THREE.BufferAttribute(decode(data.surface.indices, Uint32Array), 1));
    geometry.computeBoundingBox();
    bounds.union(geometry.boundingBox);
    const material = new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide });
    group.add(new THREE.Mesh(geometry, material));
  }
  if (data.cameras.length > 0) {
    const group = addLayer(scene, panel, 'cameras', 'camera path', true);
    const path = [];
    for (const camera of data.cameras) {
      const centre = new THREE.Vector3(...camera.position);
      path.push(centre);
      bounds.expandByPoint(centre);
      // A small arrow along the optical axis (the camera's z).
      const axis = new THREE.Vector3(...camera.axis);
      group.add(new THREE.ArrowHelper(axis, centre, data.camera_size, 0x333333, data.camera_size * 0.3));
    }
    const line = new THREE.BufferGeometry().setFromPoints(path);
    group.add(new THREE.Line(line, new THREE.LineBasicMaterial({ color: 0x1f77b4 })));
  }
  const layers = {
    primitives: 'Level 2: primitives',
    objects: 'Level 3: known objects',
    grasps: 'grasps: the best per object (gripper wireframes)',
    truth: 'ground truth (wireframes)',
  };
  let meshes = 0;
  for (const [name, label] of Object.entries(layers)) {
    const items = data.meshes.filter((item) => item.layer === name);
    if (items.length === 0) continue;
    const group = addLayer(scene, panel, name, label + ' (' + items.length + ')', name !== 'grasps');
    for (const item of items) {
      const object = meshObject(item);
      group.add(object);
      bounds.expandByObject(object);
      ++meshes;
    }
  }
  if (data.focus) bounds.set(new THREE.Vector3(...data.focus.min), new THREE.Vector3(...data.focus.max));
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-0.5, -0.5, 0), new THREE.Vector3(0.5, 0.5, 0.5));

  const size = bounds.getSize(new THREE.Vector3()).length();
  const centre = bounds.getCenter(new THREE.Vector3());
  const view = new THREE.PerspectiveCamera(50, 1, size / 1000, size * 20);
  view.up.set(0, 0, 1);
  view.position.copy(centre).add(new THREE.Vector3(-0.45, -0.6, 0.55).multiplyScalar(size));
  const controls = new OrbitControls(view, canvas);
  controls.target.copy(centre);
  controls.update();

  window.mvfRender = () => {
    const width = canvas.clientWidth, height = canvas.clientHeight;
    if (canvas.width !== width || canvas.height !== height) {
      renderer.setSize(width, height, false);
      view.aspect = width / Math.max(1, height);
      view.updateProjectionMatrix();
    }
    renderer.render(scene, view);
  };
  controls.addEventListener('change', window.mvfRender);
  window.addEventListener('resize', window.mvfRender);
  window.mvfRender();
  report('ready: ' + points + ' points, ' + meshes + ' meshes, ' + data.cameras.length + ' cameras');
}

try {
  main();
} catch (error) {
  report('error: ' + error.message);
  throw error;
}
