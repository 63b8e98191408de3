// The page's parameters take their ranges, defaults and choices from the core's
// `schema` stage (www/schema.js applyCoreSchema). The page reads it from the wasm core;
// these tests read the same stage from the native command line, which test.sh builds
// first (`cargo build --release`). Import this module before anything that reads PARAMS.
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { applyCoreSchema } from '../../www/schema.js';

const bin = fileURLToPath(new URL('../../target/release/options-playground', import.meta.url));
if (!existsSync(bin)) throw new Error(`${bin} is missing: run \`cargo build --release\` first (the page tests read the core's schema from it)`);
export const coreSchema = JSON.parse(execFileSync(bin, ['schema'], { input: '{}' }).toString());
export const described = applyCoreSchema(coreSchema);
