// Validate one .gltf/.glb file with the Khronos glTF Validator and print its JSON report.
//   node tools/gltf_validator/validate.mjs FILE
// Exit code: 0 when the report has no errors, 1 when it has, 2 when the file cannot be read.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const file = process.argv[2];
if (!file) {
  console.error("usage: node validate.mjs FILE");
  process.exit(2);
}
let data;
try {
  data = new Uint8Array(await readFile(file));
} catch (error) {
  console.error(`cannot read ${file}: ${error.message}`);
  process.exit(2);
}
const report = await validator.validateBytes(data, {
  uri: path.basename(file),
  maxIssues: 1000,
  // Resources next to a .gltf (buffers, images) are read from its folder.
  externalResourceFunction: (uri) =>
    readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
});
console.log(JSON.stringify(report, null, 2));
process.exit(report.issues.numErrors > 0 ? 1 : 0);
