// The browser side of export/gltf_export_test.cc: three.js's GLTFLoader (the viewer's three.js,
// bundled by esbuild at build time) parses the GLB the page holds as base64 in
// <script id="glb" type="text/plain">, and #status reports what loaded.
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const status = document.getElementById("status");
try {
  const bytes = Uint8Array.from(atob(document.getElementById("glb").textContent.trim()), (c) => c.charCodeAt(0));
  new GLTFLoader().parse(bytes.buffer, "", (gltf) => {
    const names = [];
    let points = 0;
    let meshes = 0;
    gltf.scene.traverse((node) => {
      if (node.isPoints) points += node.geometry.attributes.position.count;
      else if (node.isMesh) meshes += 1;
      if (node.name && node.parent && node.parent.parent === gltf.scene) names.push(node.name);
    });
    status.textContent = `ready: ${names.sort().join(",")}; ${meshes} meshes, ${points} points`;
  }, (error) => { status.textContent = `error: ${error.message || error}`; });
} catch (error) {
  status.textContent = `error: ${error.message || error}`;
}
