// Runs the same seeded requests through the native command line and through the wasm
// module under Node, and checks the two outputs are byte-identical.
//   node tests/node/cross.mjs <path/to/native/binary> <path/to/pkg-node/options_playground.js>
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const [binary, pkg] = process.argv.slice(2);
const wasm = createRequire(import.meta.url)(pkg);
const requests = JSON.parse(readFileSync(new URL('../data/cross-requests.json', import.meta.url), 'utf8'));
let failed = 0;
for (const [i, { stage, request }] of requests.entries()) {
  const json = JSON.stringify(request);
  // A request may be bad on purpose: then both must fail with the same message.
  let native, fromWasm;
  try {
    native = execFileSync(binary, [stage], { input: json, maxBuffer: 1 << 30, stdio: ['pipe', 'pipe', 'pipe'] }).toString().trimEnd();
  } catch (e) {
    native = `error: ${e.stderr.toString().trim().replace(/^options-playground: /, '')}`;
  }
  try {
    fromWasm = wasm.run(stage, json);
  } catch (e) {
    fromWasm = `error: ${e.message}`;
  }
  if (native === fromWasm) {
    console.log(`ok   ${i} ${stage} (${native.length} bytes identical)`);
  } else {
    failed++;
    let at = 0;
    while (native[at] === fromWasm[at]) at++;
    console.log(`FAIL ${i} ${stage}: outputs differ at byte ${at}:\n  native ${native.slice(Math.max(0, at - 40), at + 40)}\n  wasm   ${fromWasm.slice(Math.max(0, at - 40), at + 40)}`);
  }
}
console.log(`${requests.length - failed}/${requests.length} requests byte-identical natively and in wasm under Node`);
process.exit(failed ? 1 : 0);
