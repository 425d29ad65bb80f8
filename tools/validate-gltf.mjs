#!/usr/bin/env node
// validate-gltf.mjs FILE.gltf...: runs the Khronos glTF validator (the npm package
// gltf-validator, installed into tools/node_modules by `tools/lantern.sh setup`) on
// every file, with its .bin and images. Prints one summary line per file and every
// error and warning; exits 1 when any file has an error or cannot be read, 2 when the
// validator itself is missing (a test tool must never pass by not running).
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);

function loadValidator() {
  try {
    return require('gltf-validator');
  } catch (e) {
    console.error('validate-gltf: the gltf-validator package is not installed next to this ' +
                  'script (run tools/lantern.sh setup): ' + e.message);
    process.exit(2);
  }
}

const kSeverity = ['error', 'warning', 'info', 'hint'];

async function validateFile(validator, file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,  // all of them: a truncated list hides what broke
    externalResourceFunction: (uri) =>
      fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))
        .then((data) => new Uint8Array(data)),
  });
  const issues = report.issues;
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints`);
  for (const m of issues.messages) {
    if (m.severity > 1) continue;
    console.log(`  ${kSeverity[m.severity]} ${m.code} at ${m.pointer ?? '-'}: ${m.message}`);
  }
  return issues.numErrors;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: validate-gltf.mjs FILE.gltf...');
  process.exit(2);
}
const validator = loadValidator();
let failed = 0;
for (const file of files) {
  try {
    if (await validateFile(validator, file) > 0) ++failed;
  } catch (e) {
    console.log(`${file}: cannot validate: ${e}`);
    ++failed;
  }
}
process.exit(failed > 0 ? 1 : 0);
