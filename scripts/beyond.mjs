#!/usr/bin/env node
// "Beyond the paper": the six experiments of §4.2 with every option set, the paper's
// (A, H, L and their unions with A) beside the option-discovery methods' (V visit
// frequency, DD diverse density, B betweenness, E eigenoptions, C covering options,
// alone and with A, and A∪BC behavioural cloning), run by the native command line under
// three protocols (issue 29): the paper's same task, held-out goals (options built for
// the training destination, agents trained and scored on drawn test destinations) and
// the goal switch (Bacon et al. 2017: the destination moves mid-run). Writes a markdown
// table per setup and protocol with each set's means, their intervals and the paired
// tests' marks, and, for the sets fixed across repetitions, their quality without
// learning (expected decisions between states with the primitives, from `discover`).
//
//   node scripts/beyond.mjs [--scale quick|full] [--out docs/beyond-the-paper.md]
//                           [--bin target/release/options-playground] [--threads N]
//                           [--protocols same-task,held-out,switch] [--sets paper|demo]
//
// Same task: quick 20 runs × 300 episodes (seconds), full the paper's 200 × 3000.
// Held-out: quick 20 × 300, full 200 × 1000, on 4 test destinations drawn with the seed.
// Switch: quick 20 × 300 switching at 150, full 200 × 2000 switching at 1000 (Bacon et
// al.'s), to one destination drawn with the seed in another room (Bacon et al.'s).
// With --protocols naming some of them and --out an existing file, only their sections
// (and their times in the header) are replaced.
// --sets demo runs instead, under the same protocols, the methods that learn options
// from demonstrations beside L (A∪BC, DDO and CP, and BPE where the build has it, each
// alone and with A; an experiment holds at most 16 sets) into sections of their own
// ("…: methods that learn from demonstrations"), replaced or appended in --out.
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';

const arg = (name, dflt) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : dflt; };
const scale = arg('--scale', 'quick');
const out = arg('--out', null);
const bin = arg('--bin', 'target/release/options-playground');
const threads = Number(arg('--threads', String(cpus().length)));
if (!['quick', 'full'].includes(scale)) { console.error('--scale is quick or full'); process.exit(2); }
const PROTOCOLS = {
  'same-task': { title: 'Same task (the paper\'s protocol)', extra: () => ({}) },
  'held-out': {
    title: 'Held-out goals',
    extra: () => (scale === 'full' ? { repetitions: 200, agent: { episodes: 1000 } } : {}),
    request: { protocol: 'held-out', test_goals: { draw: 4 } },
  },
  switch: {
    title: 'Goal switch',
    extra: () => (scale === 'full' ? { repetitions: 200, agent: { episodes: 2000 }, switch_episode: 1000 } : { switch_episode: 150 }),
    request: { protocol: 'switch', switch_goal: { room: 'other', draw: 1 } },
  },
};
const protocols = arg('--protocols', Object.keys(PROTOCOLS).join(',')).split(',');
for (const p of protocols) if (!PROTOCOLS[p]) { console.error(`--protocols: unknown protocol ${p}: use ${Object.keys(PROTOCOLS).join(', ')}`); process.exit(2); }

const run = (stage, request) => {
  try {
    return JSON.parse(execFileSync(bin, [stage, '-'], { input: JSON.stringify(request), maxBuffer: 1 << 30, stdio: ['pipe', 'pipe', 'pipe'] }).toString());
  } catch (e) {
    throw new Error(e.stderr?.toString().trim() || e.message);
  }
};

export const METHODS = [
  ['V', 'visits'], ['DD', 'diverse-density'], ['B', 'betweenness'], ['E', 'eigenoptions'], ['C', 'covering'],
];
const group = arg('--sets', 'paper');
if (!['paper', 'demo'].includes(group)) { console.error('--sets is paper or demo'); process.exit(2); }
const known = JSON.stringify(run('schema', {}));
const DEMO = ['DDO', 'CP', 'BPE'].filter((x) => known.includes(`"A+${x}"`));
const SETS = group === 'demo'
  ? ['A', 'L', 'A+L', 'A+BC', ...DEMO, ...DEMO.map((x) => `A+${x}`)]
  : ['A', 'H', 'L', ...METHODS.map(([s]) => s), 'A+H', 'A+L', ...METHODS.map(([s]) => `A+${s}`), 'A+BC'];
const titleOf = (p) => (group === 'demo' ? `${PROTOCOLS[p].title}: methods that learn from demonstrations` : PROTOCOLS[p].title);

const { setups } = run('paper-setups', { scale });
const fmt = (x, d = 1) => (Number.isFinite(x) ? x.toFixed(d) : '–');
// A mean with its interval and the paired tests' marks (src/experiment/intervals.rs):
// ↓ the best set, * differs from A, † differs from the best (Holm-corrected).
const withInterval = (iv) => (iv ? `${fmt(iv.mean)} [${fmt(iv.lower)}, ${fmt(iv.upper)}]${iv.best ? ' ↓' : ''}${iv.vs_a || iv.vs_best ? ' ' : ''}${iv.vs_a ? '*' : ''}${iv.vs_best ? '†' : ''}` : '–');
let how = null;
const t0 = Date.now();
// The variant each graph method ran (the `discover` result names it: its parameters as
// resolved, with the reading's name), the same in every setup: the defaults.
const variants = {};
const cell = ([r, c]) => `(${r},${c})`;
const sections = Object.fromEntries(protocols.map((p) => [p, []]));
const seconds = Object.fromEntries(protocols.map((p) => [p, 0]));
// CPU seconds of the command line's finished runs (the children this process waited
// for: /proc/self/stat's cutime + cstime, in ticks of 1/100 s; NaN off Linux): on idle
// cores the wall time of a run on T threads is about its CPU time / T.
const childCpu = () => {
  try {
    const f = readFileSync('/proc/self/stat', 'utf8').split(') ')[1].split(' ');
    return (Number(f[13]) + Number(f[14])) / 100;
  } catch {
    return NaN;
  }
};
const cpu = Object.fromEntries(protocols.map((p) => [p, 0]));
const timeText = (p) => `${p} ${seconds[p].toFixed(0)} s${Number.isFinite(cpu[p]) ? ` (CPU ${cpu[p].toFixed(0)} s)` : ''}`;
for (const setup of setups) {
  // Quality without learning of the world-fixed methods' options (B, E, C), and of A
  // (every discover result with quality carries the primitives alone too).
  const base = setup.request;
  const world = { preset: base.preset, destination: base.destination, seed: base.seed };
  const quality = {};
  for (const [set, method] of METHODS.filter(([s]) => group === 'paper' && ['B', 'E', 'C'].includes(s))) {
    const found = run('discover', { ...world, method, quality: true });
    variants[set] ??= found.variant;
    const q = found.quality;
    quality[`A+${set}`] = q.with_primitives.decisions.value;
    quality.A = q.primitives_only.decisions.value;
  }
  for (const protocol of protocols) {
    const spec = PROTOCOLS[protocol];
    const extra = spec.extra();
    const request = { ...base, ...spec.request, ...extra, agent: { ...base.agent, ...extra.agent }, sets: SETS, threads };
    const t = Date.now();
    const c0 = childCpu();
    // A set without the primitives whose method finds nothing in some run's
    // demonstrations cannot run there (as L could not): it is left out, and said so.
    const empty = [];
    let result;
    for (;;) {
      try {
        result = run('experiment', request);
        break;
      } catch (e) {
        const m = /option set (\S+) is empty in a repetition/.exec(e.message);
        if (!m) throw e;
        empty.push(m[1]);
        request.sets = request.sets.filter((x) => x !== m[1]);
      }
    }
    const took = (Date.now() - t) / 1000;
    seconds[protocol] += took;
    cpu[protocol] += childCpu() - c0;
    how ??= result.intervals;
    const lines = sections[protocol];
    const name = (n) => n.replace('+', '∪');
    let what = `${request.repetitions} runs × ${request.agent.episodes} episodes, seed ${request.seed} (${took.toFixed(0)} s).`;
    if (protocol === 'held-out') {
      what += ` Options built for the training destination ${cell(base.destination)}; every set trained and scored on each of the test destinations ${result.goals.map((g) => cell(g.destination)).join(', ')} (drawn with the seed); pooled over ${result.runs} runs (repetitions × destinations).`;
    }
    if (protocol === 'switch') {
      what += ` The destination moves from ${cell(base.destination)} to ${result.switch_goal ? cell(result.switch_goal) : '(not reported)'} (drawn with the seed in another room) after episode ${request.switch_episode}; the agent keeps its Q and its options.`;
    }
    lines.push(`### ${setup.title}`, '', what, '');
    if (protocol === 'switch') {
      lines.push('| set | mean steps, all episodes | before the switch | after the switch | last 20 | capped |', '|---|---:|---:|---:|---:|---:|');
      for (const s of result.sets) {
        const m = s.summary;
        lines.push(`| ${name(s.name)} | ${withInterval(m.intervals?.all)} | ${fmt(m.before_switch)} | ${fmt(m.after_switch)} | ${withInterval(m.intervals?.last)} | ${fmt(100 * m.capped_fraction, 2)} % |`);
      }
    } else {
      const withQuality = protocol === 'same-task' && group === 'paper';
      lines.push(`| set | mean steps, all episodes | last 20 | capped |${withQuality ? ' expected decisions between states (with A, no learning) |' : ''}`,
        `|---|---:|---:|---:|${withQuality ? '---:|' : ''}`);
      for (const s of result.sets) {
        const m = s.summary;
        const q = withQuality ? ` ${quality[s.name] !== undefined ? fmt(quality[s.name], 0) : ''} |` : '';
        lines.push(`| ${name(s.name)} | ${withInterval(m.intervals?.all)} | ${withInterval(m.intervals?.last)} | ${fmt(100 * m.capped_fraction, 2)} % |${q}`);
      }
    }
    for (const n of empty) lines.push(`| ${n} | (left out: its method found no subgoal in some run's demonstrations) | | |`);
    lines.push('');
    if (protocol === 'held-out') {
      // Per test destination: the mean steps over all episodes, with its own marks.
      lines.push(`Per test destination (mean steps, all episodes, ${request.repetitions} runs each):`, '',
        `| set | ${result.goals.map((g) => cell(g.destination)).join(' | ')} |`, `|---|${result.goals.map(() => '---:|').join('')}`);
      result.sets.forEach((s, i) => {
        lines.push(`| ${name(s.name)} | ${result.goals.map((g) => withInterval(g.sets[i].summary.intervals?.all)).join(' | ')} |`);
      });
      lines.push('');
    }
    console.error(`${setup.id} ${protocol}: ${took.toFixed(0)} s`);
  }
}
const lines = protocols.flatMap((p) => [`## ${titleOf(p)}`, '', ...sections[p]]);
if (out && existsSync(out) && (group === 'demo' || protocols.length < Object.keys(PROTOCOLS).length)) {
  let text = readFileSync(out, 'utf8');
  const escape = (x) => x.replace(/[.*+?^${}()|[\]\\]/g, '\\$&');
  for (const p of protocols) {
    const title = titleOf(p);
    const section = ['', `## ${title}`, '', ...(group === 'demo' ? [`Sets ${SETS.map((x) => x.replace('+', '∪')).join(', ')}: the demonstration methods beside L (docs/options.md), each run's from that run's demonstrations (${seconds[p].toFixed(0)} s in all).`, ''] : []), ...sections[p]].join('\n').trimEnd() + '\n';
    const re = new RegExp(`\\n## ${escape(title)}\\n[\\s\\S]*?(?=\\n## |$)`);
    text = re.test(text) ? text.replace(re, section) : `${text.trimEnd()}\n${section}`;
    if (group === 'paper') text = text.replace(new RegExp(`${escape(p)} \\d+ s( \\(CPU \\d+ s\\))?`), timeText(p));
  }
  // The header's total: the sum of the protocols' times as they now stand.
  const total = Object.keys(PROTOCOLS).reduce((t, p) => t + Number(new RegExp(`${escape(p)} (\\d+) s`).exec(text)?.[1] ?? 0), 0);
  text = text.replace(/\((\d+) s in all,/, `(${total} s in all,`);
  writeFileSync(out, text.trimEnd() + '\n');
  process.exit(0);
}
const head = [
  `# Beyond the paper: option sets found other ways (${scale} scale)`, '',
  `Written by \`node scripts/beyond.mjs --scale ${scale}\` from runs of the native command line (${((Date.now() - t0) / 1000).toFixed(0)} s in all, ${protocols.map(timeText).join(', ')};`,
  `${threads} threads). Sets: the paper's A, H, L, A∪H, A∪L and the option-discovery methods of \`src/discover\` (V visit frequency, DD diverse density,`,
  'B betweenness, E eigenoptions, C covering options; docs/options.md), alone and with the primitives, and A∪BC (behavioural cloning as one option). V, DD and BC use each run\'s demonstrations',
  '(the same as L\'s); B, E and C are the same in every run. Lower is better. The last column is the options\' quality without any learning',
  '(`discover` with `quality`: the mean over pairs of states of the expected decisions of a uniformly random walk over the set, exact here).', '',
  `Variants (the defaults; docs/options.md and docs/decisions.md): ${Object.entries(variants).map(([set, v]) => {
    const { name, ...rest } = v ?? {};
    return `${set} ${name ? `"${name}" ` : ''}(${Object.entries(rest).map(([k, x]) => `${k} ${x}`).join(', ')})`;
  }).join('; ')}. V and DD have no variants.`, '',
  `Each mean carries its ${how ? `${100 * how.level} % ${how.kind} interval over runs (${how.resamples} resamples)` : 'interval'}; runs share seeds across sets, so sets are`,
  `compared paired (${how ? how.test : 'paired tests'}${how ? `, exact up to ${how.exact_up_to} non-zero differences, else ${how.permutations} seeded flips` : ''}):`,
  '↓ marks the set with the fewest steps, * a set that differs significantly from A, † one that differs significantly from the best. A difference without a mark is not significant.', '',
  'Protocols (docs/agents.md, docs/decisions.md rows 90–96): *same task*, the paper\'s: the agents are scored on the destination the demonstrations went to.',
  '*Held-out goals*: L, V, DD and BC are built from demonstrations to the training destination, as under same task; every set is then trained and scored',
  'on each test destination, which no demonstration went to. The pooled means are over the repetitions × destinations runs; their intervals and tests',
  'resample and pair whole repetitions (row 92), whose runs share their demonstrations and options. *Goal switch* (Bacon et al. 2017): the destination moves',
  'to a cell of another room (one cell drawn with the seed for every run) after the switch episode, and the agent keeps its Q values and its options; before/after are plain means over the runs, the last 20 episodes (all after',
  'the switch) carry the interval.', '',
];
// The reading of the numbers is written by hand: kept from the file being replaced.
const kept = out && existsSync(out) ? /\n(## What it shows\n[\s\S]*?)(?=\n## (?:Fig|Same task)|$)/.exec(readFileSync(out, 'utf8'))?.[1] : null;
// The planted-structure section is scripts/planted.mjs's: kept as it is.
const planted = out && existsSync(out) ? /\n(## Planted structure\n[\s\S]*?)(?=\n## |$)/.exec(readFileSync(out, 'utf8'))?.[1] : null;
const text = [...head, ...(kept ? [kept.trimEnd(), ''] : []), ...lines, ...(planted ? [planted.trimEnd(), ''] : [])].join('\n');
if (out) writeFileSync(out, text + '\n'); else process.stdout.write(text + '\n');
