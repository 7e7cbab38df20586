#!/usr/bin/env node
// Runs the Khronos glTF validator (npm package `gltf-validator`) on scene
// files and exits non-zero when any has an error.
//
//   node scenes/validate_gltf.mjs FILE.gltf|FILE.glb ...
//
// The package is looked up in $SHAFTS_GLTF_VALIDATOR_DIR (a node_modules
// folder), then in each folder of $NODE_PATH, then the usual way from this
// script. Install it with: npm install --prefix DIR gltf-validator
// (then SHAFTS_GLTF_VALIDATOR_DIR=DIR/node_modules).
//
// Exit status: 0 no errors, 1 errors (or a file could not be read),
// 2 usage, 3 the validator package was not found.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const require = createRequire(import.meta.url);

function findValidator() {
  const dirs = [];
  if (process.env.SHAFTS_GLTF_VALIDATOR_DIR) dirs.push(process.env.SHAFTS_GLTF_VALIDATOR_DIR);
  if (process.env.NODE_PATH) dirs.push(...process.env.NODE_PATH.split(path.delimiter).filter(Boolean));
  for (const dir of dirs) {
    try {
      return require(require.resolve('gltf-validator', { paths: [path.resolve(dir)] }));
    } catch {}
  }
  try {
    return require('gltf-validator');
  } catch {
    return null;
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: validate_gltf.mjs FILE.gltf|FILE.glb ...');
  process.exit(2);
}
const validator = findValidator();
if (!validator) {
  console.error('gltf-validator not found: npm install --prefix DIR gltf-validator, ' +
                'then set SHAFTS_GLTF_VALIDATOR_DIR=DIR/node_modules');
  process.exit(3);
}

const severities = ['ERROR', 'WARNING', 'INFO', 'HINT'];
let failed = false;
for (const file of files) {
  let bytes;
  try {
    bytes = new Uint8Array(fs.readFileSync(file));
  } catch (e) {
    console.log(`${file}: cannot be read (${e.message})`);
    failed = true;
    continue;
  }
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,  // no limit
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const issues = report.issues;
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints`);
  for (const m of issues.messages)
    console.log(`  ${severities[m.severity] ?? m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  if (issues.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
