// SPDX-License-Identifier: Apache-2.0
// validate_glb.js GLB — runs Khronos' glTF validator (npm gltf-validator, pinned in config/npm) on a
// .glb and prints one line per fact for test_glb_validator.sh:
//   errors N / warnings N / infos N / message CODE SEVERITY POINTER / targets N / name I NAME
// The target names are read back from the GLB's own JSON chunk (mesh.extras.targetNames).
'use strict';
const fs = require('fs');
const path = require('path');
const npm = process.env.AVB_NPM || path.join(__dirname, '../../build/npm/node_modules');
const validator = require(path.join(npm, 'gltf-validator'));
const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, { uri: path.basename(file), maxIssues: 100 }).then((r) => {
    console.log('errors ' + r.issues.numErrors);
    console.log('warnings ' + r.issues.numWarnings);
    console.log('infos ' + r.issues.numInfos);
    for (const m of r.issues.messages) console.log('message ' + m.code + ' ' + m.severity + ' ' + (m.pointer || '-'));
    console.log('morph ' + (r.info && r.info.hasMorphTargets));
    const dv = new DataView(bytes.buffer);
    const jlen = dv.getUint32(12, true);
    const js = JSON.parse(Buffer.from(bytes.slice(20, 20 + jlen)).toString('utf8'));
    const mesh = js.meshes[0];
    const names = mesh.extras.targetNames;
    console.log('targets ' + mesh.primitives[0].targets.length + ' ' + names.length);
    names.forEach((n, i) => console.log('name ' + i + ' ' + n));
}).catch((e) => { console.log('exception ' + e); process.exit(1); });
