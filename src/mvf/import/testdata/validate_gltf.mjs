// Validates a .glb with the Khronos glTF validator (npm gltf-validator), for the exporter's test
// (export/gltf_export_test.cc). Prints the report's issue counts and messages as JSON.
//
//   node validate_gltf.mjs FILE.glb
import fs from "node:fs";
import validator from "gltf-validator";

const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])), { maxIssues: 50 });
process.stdout.write(JSON.stringify({
  errors: report.issues.numErrors, warnings: report.issues.numWarnings,
  messages: report.issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`),
  info: report.info,
}));
