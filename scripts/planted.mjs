#!/usr/bin/env node
// Planted structure (issue 33): does a method that learns from demonstrations find the
// structure the expert followed? The waypoint expert (`demos.waypoints`) visits planted
// cells in order before the destination; per seed, each demonstration method's boundary
// F1 against the planted switch points and the share of waypoints recovered (a found
// subgoal within `recovery_radius` moves), from `learn-options` (L) and `discover` (the
// others), run by the native command line. Over the seeds: the mean with a 95 %
// percentile bootstrap interval (seeded), and a paired sign-flip test of each method
// against L (Holm-corrected per measure).
//
//   node scripts/planted.mjs [--seeds 200] [--out docs/beyond-the-paper.md]
//                            [--bin target/release/options-playground]
//
// With --out, the file's "## Planted structure" section is replaced (or appended);
// everything else in it is kept.
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';

const arg = (name, dflt) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : dflt; };
const seeds = Number(arg('--seeds', '200'));
const out = arg('--out', null);
const bin = arg('--bin', 'target/release/options-playground');
if (!Number.isInteger(seeds) || seeds < 2) { console.error('--seeds is a whole number of at least 2'); process.exit(2); }

const run = (stage, request) => {
  try {
    return JSON.parse(execFileSync(bin, [stage, '-'], { input: JSON.stringify(request), maxBuffer: 1 << 30, stdio: ['pipe', 'pipe', 'pipe'] }).toString());
  } catch (e) {
    throw new Error(`${stage}: ${e.stderr?.toString().trim() || e.message}`);
  }
};

// The worlds: four rooms through two hallways, a maze through two far corners, the four
// rooms at 64² through two hallways; the destination (1,1) in each.
export const WORLDS = [
  { title: 'Four rooms (13×13), through the east and north hallways', world: { preset: 'four-rooms-wall', destination: [1, 1] }, waypoints: [[7, 9], [3, 6]] },
  { title: 'Maze (21×21, maze seed 0), through two far corners', world: { preset: 'maze', destination: [1, 1] }, waypoints: [[1, 19], [19, 19]] },
  { title: 'Four rooms at 64×64, through the east and north hallways', world: { preset: 'four-rooms-wall', size: [64, 64], destination: [1, 1] }, waypoints: [[37, 47], [16, 32]] },
];
// The demonstration methods: L through learn-options, the others through discover.
export const METHODS = [
  ['L', null], ['V', 'visits'], ['DD', 'diverse-density'], ['BC', 'bc'], ['DDO', 'ddo'], ['CP', 'changepoint'], ['BPE', 'bpe'],
];
const COUNT = 50;

// A seeded generator (mulberry32) for the bootstrap and the sign flips.
const rng = (seed) => () => {
  seed = (seed + 0x6d2b79f5) | 0;
  let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
  t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
};
const mean = (v) => v.reduce((a, b) => a + b, 0) / v.length;
const interval = (v, seed) => {
  const r = rng(seed), n = v.length, means = [];
  for (let b = 0; b < 2000; b++) {
    let s = 0;
    for (let i = 0; i < n; i++) s += v[Math.floor(r() * n)];
    means.push(s / n);
  }
  means.sort((a, b) => a - b);
  return [means[Math.floor(0.025 * 2000)], means[Math.ceil(0.975 * 2000) - 1]];
};
// Two-sided paired sign-flip test of the mean difference, 9999 seeded flips.
const signFlip = (d, seed) => {
  const r = rng(seed), obs = Math.abs(mean(d));
  if (d.every((x) => x === 0)) return 1;
  let b = 0;
  for (let m = 0; m < 9999; m++) {
    let s = 0;
    for (const x of d) s += r() < 0.5 ? -x : x;
    if (Math.abs(s / d.length) >= obs - 1e-12) b++;
  }
  return (b + 1) / 10000;
};
const holm = (ps) => {
  const order = ps.map((p, i) => [p, i]).sort((a, b) => a[0] - b[0]);
  const adj = new Array(ps.length);
  let run = 0;
  order.forEach(([p, i], k) => { run = Math.max(run, Math.min(1, (ps.length - k) * p)); adj[i] = run; });
  return adj;
};

const t0 = Date.now();
const sections = [];
for (const [w, spec] of WORLDS.entries()) {
  const f1 = Object.fromEntries(METHODS.map(([m]) => [m, []]));
  const rec = Object.fromEntries(METHODS.map(([m]) => [m, []]));
  const t = Date.now();
  for (let seed = 0; seed < seeds; seed++) {
    const base = { ...spec.world, seed, demos: { count: COUNT, waypoints: spec.waypoints } };
    for (const [name, method] of METHODS) {
      const r = method ? run('discover', { ...base, method }) : run('learn-options', base);
      const p = r.planted;
      if (!p) throw new Error(`${name}: no planted report at seed ${seed}`);
      f1[name].push(p.boundaries.f1);
      rec[name].push(p.recovered / p.planted);
    }
  }
  const seconds = ((Date.now() - t) / 1000).toFixed(0);
  const lines = [`### ${spec.title}`, '',
    `Waypoints ${spec.waypoints.map(([r, c]) => `(${r},${c})`).join(' then ')}, destination (${spec.world.destination.join(',')}); ${COUNT} demonstrations per seed, seeds 0–${seeds - 1} (${seconds} s).`, '',
    '| method | boundary F1 | waypoints recovered |', '|---|---:|---:|'];
  const marks = {};
  for (const [measure, v] of [['f1', f1], ['rec', rec]]) {
    const others = METHODS.slice(1).map(([m]) => m);
    const ps = others.map((m, i) => signFlip(v[m].map((x, j) => x - v.L[j]), 1000 * w + 10 * i + (measure === 'f1' ? 1 : 2)));
    holm(ps).forEach((p, i) => { (marks[others[i]] ??= {})[measure] = p < 0.05 ? ' †' : ''; });
  }
  for (const [name] of METHODS) {
    const cellOf = (v, measure, s) => {
      const [lo, hi] = interval(v, s);
      return `${mean(v).toFixed(3)} [${lo.toFixed(3)}, ${hi.toFixed(3)}]${marks[name]?.[measure] ?? ''}`;
    };
    lines.push(`| ${name} | ${cellOf(f1[name], 'f1', 100 * w + 1)} | ${cellOf(rec[name], 'rec', 100 * w + 2)} |`);
  }
  lines.push('');
  sections.push(...lines);
  console.error(`${spec.title}: ${seconds} s`);
}
const head = [
  '## Planted structure', '',
  `Written by \`node scripts/planted.mjs --seeds ${seeds}\` (${((Date.now() - t0) / 1000).toFixed(0)} s). The waypoint expert (\`demos.waypoints\`) heads for each planted cell`,
  'in order, then for the destination; the methods read its demonstrations. Boundary F1: a method\'s boundaries (L\'s segment ends; DDO\'s option changes',
  'on its most probable option sequence; CP\'s changepoints; BPE\'s token starts; V\'s and DD\'s visits to their subgoals; BC has none) against the planted switch points, within `boundary_tolerance` = 2 steps, counts summed over a seed\'s',
  'demonstrations (docs/decisions.md row 103). Waypoints recovered: the share of planted cells with a found subgoal within `recovery_radius` = 1 move.',
  'Each mean over seeds carries its 95 % percentile bootstrap interval (2000 seeded resamples); † marks a method that differs significantly from L',
  '(paired sign-flip test over seeds, 9999 seeded flips, Holm-corrected per measure and world). A difference without a mark is not significant.', '',
];
const section = [...head, ...sections].join('\n');
if (out) {
  const text = existsSync(out) ? readFileSync(out, 'utf8') : '';
  const re = /\n## Planted structure\n[\s\S]*?(?=\n## |$)/;
  const next = re.test(text) ? text.replace(re, `\n${section}`) : `${text.trimEnd()}\n\n${section}`;
  writeFileSync(out, next.trimEnd() + '\n');
} else {
  process.stdout.write(section + '\n');
}
