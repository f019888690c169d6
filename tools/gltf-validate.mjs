// Validates a .glb or .gltf with the Khronos glTF validator; prints the issue counts and the
// errors. Exit 0 with no errors, 1 with errors, 77 when the validator is not installed.
import fs from 'node:fs';
import path from 'node:path';

let validator;
try {
  validator = await import('gltf-validator');
} catch {
  process.exit(77);
}
const file = process.argv[2];
if (!file) {
  console.error('usage: node gltf-validate.mjs FILE');
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
const report = await validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 200,
  externalResourceFunction: (uri) =>
    new Promise((resolve, reject) => {
      fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
        err ? reject(err.toString()) : resolve(new Uint8Array(data)));
    }),
});
const i = report.issues;
console.log(`${path.basename(file)}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
for (const m of i.messages.filter((m) => m.severity <= 1)) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer ?? ''})`);
process.exit(i.numErrors === 0 ? 0 : 1);
