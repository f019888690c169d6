// Validates .glb or .gltf files with the Khronos glTF validator; prints the issue counts and the
// errors and warnings. Exit 0 with no errors, 1 with errors, 77 when the validator is not installed.
import fs from 'node:fs';
import path from 'node:path';

let validator;
try {
  validator = await import('gltf-validator');
} catch {
  process.exit(77);
}
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node gltf-validate.mjs FILE...');
  process.exit(2);
}
let errors = 0;
for (const file of files) {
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
  errors += i.numErrors;
}
process.exit(errors === 0 ? 0 : 1);
