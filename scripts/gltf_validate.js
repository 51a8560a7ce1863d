#!/usr/bin/env node
// The Khronos glTF validator on GLB/glTF files: one JSON line per file (errors, warnings,
// infos, the first messages). Exit status 1 when any file has an error, 2 on bad use.
// The validator is the npm package gltf-validator, installed into .node/ by scripts/bootstrap.sh.
"use strict";
const fs = require("fs");
const path = require("path");

const root = path.resolve(__dirname, "..");
let validator;
try {
  validator = require(path.join(root, ".node", "node_modules", "gltf-validator"));
} catch (e) {
  console.error("gltf_validate: the npm package gltf-validator is not in " + path.join(root, ".node") +
                "; run scripts/bootstrap.sh");
  process.exit(2);
}
const files = process.argv.slice(2);
if (!files.length) {
  console.error("usage: node scripts/gltf_validate.js FILE.glb...");
  process.exit(2);
}

(async () => {
  let failed = false;
  for (const file of files) {
    const data = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(data, {
      uri: path.basename(file),
      maxIssues: 200,
      externalResourceFunction: (uri) => Promise.reject("external resources are not read: " + uri),
    });
    const issues = report.issues;
    failed = failed || issues.numErrors > 0;
    console.log(JSON.stringify({
      file: file, validator: report.validatorVersion, errors: issues.numErrors, warnings: issues.numWarnings,
      infos: issues.numInfos, messages: issues.messages.slice(0, 20),
      materials: (report.info || {}).materialCount, textures: ((report.info || {}).resources || [])
        .filter((r) => r.storage === "buffer-view" && r.pointer.startsWith("/images/")).length,
    }));
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => {
  console.error("gltf_validate: " + e);
  process.exit(2);
});
