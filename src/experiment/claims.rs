//! The paper's claims about its six experiments (§4.2 and §5), each with the rule that
//! decides, from a run's results, whether it **holds**, holds **partly** or **does not
//! hold** for that run. Defined once: the page judges its paper view with these rules
//! (the `paper-verdicts` stage), the command line's `paper` stage writes them into its
//! summary, and docs/paper-results.md lists them (generated from [`CLAIMS`], checked by
//! a test).
//!
//! A rule reads only each set's summary (mean steps over the first and last 20 episodes
//! and over all, the capped fraction, the mean number of subgoals, in how many runs the
//! destination was a subgoal) and its **stable@**: the first episode after which the
//! smoothed curve stays at or below 1.25 × the mean of the last 100 episodes + 2 steps (a
//! flat curve scores 1). A set *converges* when stable@ is within the first half of the
//! episodes; it *performs well* when its last-20 mean is within 2× the best set's of the
//! same experiment. The thresholds are this playground's reading of the paper's words
//! (the paper gives none); with them, the full-size run (200 × 3000) gets the verdicts
//! written in docs/paper-results.md, which a test checks on that run's numbers.
//!
//! A claim that one set does better than another in the same experiment is judged with
//! the paired test the result tables use ([`paired_tests`]): "x below y" holds when x's mean is
//! lower and the paired sign-flip test of the runs' differences (the sets share their
//! runs' seeds), Holm-corrected over the claim's comparisons, gives p < [`ALPHA`]; "x
//! not above y" when no such test finds x significantly higher. Magnitudes ("within 2×
//! the best") stay thresholds on the means, and comparisons of two experiments (wall
//! against pond: different worlds, nothing paired) stay comparisons of means.

/// A claim's verdict for one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    Partly,
    DoesNotHold,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
        }
    }

    /// All of `parts` true: holds; some: partly; none: does not hold.
    fn of(parts: &[bool]) -> Verdict {
        let n = parts.iter().filter(|&&p| p).count();
        if n == parts.len() {
            Verdict::Holds
        } else if n > 0 {
            Verdict::Partly
        } else {
            Verdict::DoesNotHold
        }
    }
}

/// What a rule reads of one option set in one experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct SetOutcome {
    pub name: String,
    pub first: f64,
    pub last: f64,
    pub all: f64,
    pub capped_fraction: f64,
    pub mean_subgoals: f64,
    /// Share of the runs in which the destination was one of the set's subgoals.
    pub destination_share: f64,
    /// The stable@ episode ([`stable_at`]).
    pub stable_at: u32,
    /// Per repetition, Σ steps over the first 20, the last 20 and all episodes (the
    /// result's `per_run`), for the paired tests; None when the result lacks them.
    pub runs: Option<[Vec<u64>; 3]>,
}

/// The significance level of the claims' paired tests (after Holm's correction).
pub const ALPHA: f64 = 0.05;

/// The metrics a claim's paired test reads: the runs' means over the first 20, the last
/// 20 and all episodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    // The positions in `SetOutcome::runs`.
    First = 0,
    Last = 1,
    All = 2,
}

impl Metric {
    fn of(self, s: &SetOutcome) -> f64 {
        match self {
            Metric::First => s.first,
            Metric::Last => s.last,
            Metric::All => s.all,
        }
    }
}

/// One paired comparison of a claim: set x against set y of one experiment on one
/// metric.
#[derive(Clone, Debug, PartialEq)]
pub struct Compared {
    pub x: f64,
    pub y: f64,
    /// Holm-adjusted over the claim's comparisons.
    pub p: f64,
}

impl Compared {
    /// x significantly below y.
    pub fn below(&self) -> bool {
        self.x < self.y && self.p < ALPHA
    }

    /// x significantly above y.
    pub fn above(&self) -> bool {
        self.x > self.y && self.p < ALPHA
    }

    /// "x vs y (p …)", as a verdict's `because` gives it.
    fn text(&self) -> String {
        format!("{} vs {} ({})", num(self.x), num(self.y), p_text(self.p))
    }
}

/// A Holm-adjusted p as the verdicts write it.
fn p_text(p: f64) -> String {
    if p < 0.001 {
        "p < 0.001".into()
    } else {
        format!("p = {}", fixed(p, 3))
    }
}

/// A claim's paired comparisons, tested together: each (experiment, x, y, metric) gets
/// the two-sided paired sign-flip p-value of the runs' differences
/// ([`super::intervals::sign_flip_p`]; exact up to its enumeration limit, else random
/// sign vectors from the fixed stream (0, INTERVALS, SIGN_FLIPS, claim · 64 + i)), and
/// the family is Holm-corrected. None when an experiment or a set is missing, or a set
/// lacks its runs' values, or two sets' runs differ in number.
pub fn paired_tests(
    r: &Run,
    claim: u8,
    pairs: &[(&str, &str, &str, Metric)],
) -> Option<Vec<Compared>> {
    let mut raw = Vec::with_capacity(pairs.len());
    for (i, &(id, x, y, m)) in pairs.iter().enumerate() {
        let (sx, sy) = (r.set(id, x)?, r.set(id, y)?);
        let k = m as usize;
        let (rx, ry) = (&sx.runs.as_ref()?[k], &sy.runs.as_ref()?[k]);
        if rx.len() != ry.len() || rx.is_empty() {
            return None;
        }
        let d: Vec<i64> = rx
            .iter()
            .zip(ry)
            .map(|(&u, &v)| u as i64 - v as i64)
            .collect();
        let (p, _) = super::intervals::sign_flip_p(&d, 0, claim as u64 * 64 + i as u64);
        raw.push((m.of(sx), m.of(sy), p));
    }
    let adjusted = super::intervals::holm(&raw.iter().map(|t| t.2).collect::<Vec<_>>());
    Some(
        raw.into_iter()
            .zip(adjusted)
            .map(|((x, y, _), p)| Compared { x, y, p })
            .collect(),
    )
}

/// One experiment's outcome: its setup id (`pond-0`, …, `wall-47`) and its sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub id: String,
    pub episodes: u32,
    pub sets: Vec<SetOutcome>,
}

/// The first episode (1-based) after which `smoothed` stays ≤ 1.25 × the mean of the
/// last 100 values of `mean` + 2 (1 for a curve that is always below it).
pub fn stable_at(mean: &[f64], smoothed: &[f64]) -> u32 {
    let n = mean.len().min(smoothed.len());
    if n == 0 {
        return 1;
    }
    let tail = &mean[n - n.min(100)..n];
    let limit = 1.25 * tail.iter().sum::<f64>() / tail.len() as f64 + 2.0;
    match smoothed[..n].iter().rposition(|&v| v > limit) {
        Some(i) => i as u32 + 2,
        None => 1,
    }
}

/// One claim: its number in docs/paper-results.md, the figures it is about (empty: the
/// paper's general claims), the paper's words, and the rule, in words and as code.
pub struct Claim {
    pub number: u8,
    pub figures: &'static [u8],
    pub claim: &'static str,
    pub rule: &'static str,
    judge: fn(&Run) -> Option<(Verdict, String)>,
}

/// A claim judged on one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    pub number: u8,
    pub figures: &'static [u8],
    pub claim: &'static str,
    pub rule: &'static str,
    /// None when the run lacks an experiment or a set the rule reads.
    pub verdict: Option<Verdict>,
    /// The numbers the verdict rests on.
    pub because: String,
}

/// The outcomes of a run, by setup id.
pub struct Run<'a> {
    outcomes: &'a [Outcome],
}

impl<'a> Run<'a> {
    fn set(&self, id: &str, name: &str) -> Option<&'a SetOutcome> {
        self.outcomes
            .iter()
            .find(|o| o.id == id)?
            .sets
            .iter()
            .find(|s| s.name == name)
    }

    fn outcome(&self, id: &str) -> Option<&'a Outcome> {
        self.outcomes.iter().find(|o| o.id == id)
    }

    /// The lowest last-20 mean of the experiment's sets.
    fn best_last(&self, id: &str) -> Option<f64> {
        let o = self.outcome(id)?;
        o.sets.iter().map(|s| s.last).min_by(f64::total_cmp)
    }

    fn converges(&self, id: &str, s: &SetOutcome) -> Option<bool> {
        Some(s.stable_at <= self.outcome(id)?.episodes / 2)
    }

    fn well(&self, id: &str, s: &SetOutcome) -> Option<bool> {
        Some(s.last <= 2.0 * self.best_last(id)?)
    }
}

/// `v` with `decimals` decimals, by integer arithmetic (the page's module then needs no
/// float formatting, which would cost it more than all the rules).
fn fixed(v: f64, decimals: u32) -> String {
    let scale = 10i64.pow(decimals);
    let x = (v * scale as f64).round() as i64;
    let sign = if x < 0 { "-" } else { "" };
    let (q, r) = (x.abs() / scale, x.abs() % scale);
    if decimals == 0 {
        format!("{sign}{q}")
    } else {
        format!("{sign}{q}.{r:0width$}", width = decimals as usize)
    }
}

/// A mean as the docs write it: whole steps from 100 up, one decimal below.
fn num(v: f64) -> String {
    fixed(v, if v.abs() >= 100.0 { 0 } else { 1 })
}

/// "H very poorly": many episodes capped and far above the best set.
fn very_poorly(r: &Run, id: &str) -> Option<(Verdict, String)> {
    let h = r.set(id, "H")?;
    let best = r.best_last(id)?;
    let v = if h.capped_fraction >= 0.25 && h.last >= 5.0 * best {
        Verdict::Holds
    } else if h.last >= 2.0 * best {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    };
    let because = format!(
        "H: {} % capped, last 20 {} vs the best {}",
        fixed(100.0 * h.capped_fraction, 1),
        num(h.last),
        num(best)
    );
    Some((v, because))
}

/// "X unexpectedly poorly": last 20 at least 2× (partly 1.5×) the best of A∪L, A∪H, A.
fn unexpectedly_poorly(r: &Run, id: &str, set: &str) -> Option<(Verdict, String)> {
    let x = r.set(id, set)?;
    let best = ["A+L", "A+H", "A"]
        .iter()
        .map(|n| r.set(id, n).map(|s| s.last))
        .collect::<Option<Vec<_>>>()?
        .into_iter()
        .min_by(f64::total_cmp)?;
    let v = if x.last >= 2.0 * best {
        Verdict::Holds
    } else if x.last >= 1.5 * best {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    };
    Some((
        v,
        format!("{set}: last 20 {} vs {}", num(x.last), num(best)),
    ))
}

/// Every claim of docs/paper-results.md, in its order.
pub const CLAIMS: &[Claim] = &[
    Claim {
        number: 1,
        figures: &[2],
        claim: "A∪H and A∪L both converge.",
        rule: "both converge (stable@ within the first half of the episodes); partly: one",
        judge: |r| {
            let (h, l) = (r.set("pond-0", "A+H")?, r.set("pond-0", "A+L")?);
            let v = Verdict::of(&[r.converges("pond-0", h)?, r.converges("pond-0", l)?]);
            Some((v, format!("stable@ {} and {}", h.stable_at, l.stable_at)))
        },
    },
    Claim {
        number: 2,
        figures: &[2],
        claim: "A∪H is consistently better than A∪L.",
        rule: "A∪H significantly below A∪L over all episodes and over the last 20 (paired tests); partly: one",
        judge: |r| {
            let t = paired_tests(r, 2, &[("pond-0", "A+H", "A+L", Metric::All), ("pond-0", "A+H", "A+L", Metric::Last)])?;
            let v = Verdict::of(&[t[0].below(), t[1].below()]);
            Some((v, format!("all {}, last 20 {}", t[0].text(), t[1].text())))
        },
    },
    Claim {
        number: 3,
        figures: &[2],
        claim: "A is worse at the beginning but ends up the best.",
        rule: "A's first 20 significantly above the better of A∪H and A∪L, and no set's last 20 significantly below A's (paired tests); partly: one",
        judge: |r| {
            let id = "pond-0";
            let (h, l) = (r.set(id, "A+H")?, r.set(id, "A+L")?);
            let better = if h.first <= l.first { "A+H" } else { "A+L" };
            let others: Vec<&str> = r.outcome(id)?.sets.iter().map(|s| s.name.as_str()).filter(|&n| n != "A").collect();
            let mut pairs = vec![(id, "A", better, Metric::First)];
            pairs.extend(others.iter().map(|&o| (id, "A", o, Metric::Last)));
            let t = paired_tests(r, 3, &pairs)?;
            let beaten: Vec<String> = others.iter().zip(&t[1..]).filter(|(_, c)| c.above()).map(|(n, _)| n.replace('+', "∪")).collect();
            let v = Verdict::of(&[t[0].above(), beaten.is_empty()]);
            let last = if beaten.is_empty() { "no set significantly below A".to_string() } else { format!("significantly below A: {}", beaten.join(", ")) };
            Some((v, format!("first 20 {}; last 20: {last}", t[0].text())))
        },
    },
    Claim {
        number: 4,
        figures: &[2],
        claim: "H performs very poorly; the destination is very unlikely to be reached.",
        rule: "H: at least 25 % of episodes capped and last 20 at least 5× the best set's; partly: at least 2×",
        judge: |r| very_poorly(r, "pond-0"),
    },
    Claim {
        number: 5,
        figures: &[2],
        claim: "L performs quite poorly as well, with a slight advantage (over H).",
        rule: "L significantly above A over all episodes (poorly) and significantly below H (the advantage; paired tests); partly: poorly without the advantage",
        judge: |r| {
            let t = paired_tests(r, 5, &[("pond-0", "L", "A", Metric::All), ("pond-0", "L", "H", Metric::All)])?;
            let v = match (t[0].above(), t[1].below()) {
                (true, true) => Verdict::Holds,
                (true, false) => Verdict::Partly,
                _ => Verdict::DoesNotHold,
            };
            Some((v, format!("all: L vs A {}, L vs H {}", t[0].text(), t[1].text())))
        },
    },
    Claim {
        number: 6,
        figures: &[3],
        claim: "A∪L and L both outperform A∪H and A.",
        rule: "each of L and A∪L significantly below each of A∪H and A over all episodes (4 paired tests); partly: at least 2",
        judge: |r| {
            let id = "wall-0";
            let pairs: Vec<_> = ["L", "A+L"].iter().flat_map(|&x| ["A+H", "A"].map(|y| (id, x, y, Metric::All))).collect();
            let t = paired_tests(r, 6, &pairs)?;
            let wins = t.iter().filter(|c| c.below()).count();
            let v = match wins {
                4 => Verdict::Holds,
                2 | 3 => Verdict::Partly,
                _ => Verdict::DoesNotHold,
            };
            let worst = t.iter().map(|c| c.p).fold(0.0, f64::max);
            Some((v, format!("{wins} of 4 comparisons significant (the largest {})", p_text(worst))))
        },
    },
    Claim {
        number: 7,
        figures: &[3],
        claim: "Most of the time the only learned option is the destination.",
        rule: "L has at most 1.1 subgoals on average and the destination in at least half the runs; partly: one",
        judge: |r| {
            let l = r.set("wall-0", "L")?;
            let v = Verdict::of(&[l.mean_subgoals <= 1.1, l.destination_share >= 0.5]);
            Some((v, format!("|L| {}, destination in {} % of runs", fixed(l.mean_subgoals, 2), fixed(100.0 * l.destination_share, 0))))
        },
    },
    Claim {
        number: 8,
        figures: &[3],
        claim: "H performs very poorly.",
        rule: "as claim 4",
        judge: |r| very_poorly(r, "wall-0"),
    },
    Claim {
        number: 9,
        figures: &[4],
        claim: "H and A∪H are clearly the best.",
        rule: "H and A∪H each within 10 % of the lowest mean over all episodes; partly: one",
        judge: |r| {
            let o = r.outcome("pond-45")?;
            let best = o.sets.iter().map(|s| s.all).min_by(f64::total_cmp)?;
            let (h, ah) = (r.set("pond-45", "H")?, r.set("pond-45", "A+H")?);
            let v = Verdict::of(&[h.all <= 1.1 * best, ah.all <= 1.1 * best]);
            Some((v, format!("all: H {}, A∪H {}, the best {}", num(h.all), num(ah.all), num(best))))
        },
    },
    Claim {
        number: 10,
        figures: &[4],
        claim: "A performs well after an exploration phase.",
        rule: "A's last 20 at most a third of its first 20, and A converges; partly: one",
        judge: |r| {
            let a = r.set("pond-45", "A")?;
            let v = Verdict::of(&[a.last * 3.0 <= a.first, r.converges("pond-45", a)?]);
            Some((v, format!("first 20 {} → last 20 {}, stable@ {}", num(a.first), num(a.last), a.stable_at)))
        },
    },
    Claim {
        number: 11,
        figures: &[4],
        claim: "A∪L converges with a slight disadvantage with respect to A.",
        rule: "A∪L converges with its last 20 significantly above A's (a paired test) but within 1.5× of it; partly: significantly above A otherwise",
        judge: |r| {
            let (l, a) = (r.set("pond-45", "A+L")?, r.set("pond-45", "A")?);
            let conv = r.converges("pond-45", l)?;
            let t = paired_tests(r, 11, &[("pond-45", "A+L", "A", Metric::Last)])?;
            let v = if conv && t[0].above() && l.last <= 1.5 * a.last {
                Verdict::Holds
            } else if t[0].above() {
                Verdict::Partly
            } else {
                Verdict::DoesNotHold
            };
            Some((v, format!("last 20: A∪L vs A {}", t[0].text())))
        },
    },
    Claim {
        number: 12,
        figures: &[4],
        claim: "L is outperformed by all the others.",
        rule: "L significantly above every other set over all episodes and over the last 20 (paired tests); partly: one",
        judge: |r| {
            let id = "pond-45";
            let l = r.set(id, "L")?;
            let others: Vec<&str> = r.outcome(id)?.sets.iter().map(|s| s.name.as_str()).filter(|&n| n != "L").collect();
            let pairs: Vec<_> = others.iter().flat_map(|&o| [(id, "L", o, Metric::All), (id, "L", o, Metric::Last)]).collect();
            let t = paired_tests(r, 12, &pairs)?;
            let all = t.iter().step_by(2).all(Compared::above);
            let last = t.iter().skip(1).step_by(2).all(Compared::above);
            let short: Vec<String> = others
                .iter()
                .flat_map(|&o| [(o, "all"), (o, "last 20")])
                .zip(&t)
                .filter(|(_, c)| !c.above())
                .map(|((o, m), c)| format!("{} {m} {}", o.replace('+', "∪"), c.text()))
                .collect();
            let why = if short.is_empty() { "significantly above every other set".to_string() } else { format!("not significantly above {}", short.join(", ")) };
            Some((Verdict::of(&[all, last]), format!("L: all {}, last 20 {}; {why}", num(l.all), num(l.last))))
        },
    },
    Claim {
        number: 13,
        figures: &[5],
        claim: "H and A∪H both perform very well.",
        rule: "H and A∪H each perform well (last 20 within 2× the best set's); partly: one",
        judge: |r| {
            let (h, ah) = (r.set("wall-45", "H")?, r.set("wall-45", "A+H")?);
            let v = Verdict::of(&[r.well("wall-45", h)?, r.well("wall-45", ah)?]);
            Some((v, format!("last 20: H {}, A∪H {}, the best {}", num(h.last), num(ah.last), num(r.best_last("wall-45")?))))
        },
    },
    Claim {
        number: 14,
        figures: &[5],
        claim: "L and A∪L perform well too, the learned option being the destination.",
        rule: "L and A∪L each perform well, and L has the destination in at least half the runs; partly: some of the three",
        judge: |r| {
            let (l, al) = (r.set("wall-45", "L")?, r.set("wall-45", "A+L")?);
            let v = Verdict::of(&[r.well("wall-45", l)?, r.well("wall-45", al)?, l.destination_share >= 0.5]);
            Some((v, format!("last 20: L {}, A∪L {}; destination in {} % of runs", num(l.last), num(al.last), fixed(100.0 * l.destination_share, 0))))
        },
    },
    Claim {
        number: 15,
        figures: &[5],
        claim: "A performs well, but takes longer to converge.",
        rule: "A performs well, and its stable@ is later than H's and A∪H's; partly: one",
        judge: |r| {
            let (a, h, ah) = (r.set("wall-45", "A")?, r.set("wall-45", "H")?, r.set("wall-45", "A+H")?);
            let v = Verdict::of(&[r.well("wall-45", a)?, a.stable_at > h.stable_at && a.stable_at > ah.stable_at]);
            Some((v, format!("last 20 {}; stable@ {} vs {} and {}", num(a.last), a.stable_at, h.stable_at, ah.stable_at)))
        },
    },
    Claim {
        number: 16,
        figures: &[6],
        claim: "A∪L, A∪H and A perform very well.",
        rule: "A∪L, A∪H and A each perform well; partly: two of them",
        judge: |r| {
            let id = "pond-47";
            let n = ["A+L", "A+H", "A"]
                .iter()
                .map(|x| r.set(id, x).and_then(|s| r.well(id, s)))
                .collect::<Option<Vec<_>>>()?
                .into_iter()
                .filter(|&w| w)
                .count();
            let v = match n {
                3 => Verdict::Holds,
                2 => Verdict::Partly,
                _ => Verdict::DoesNotHold,
            };
            Some((v, format!("{n} of 3 within 2× the best last 20 ({})", num(r.best_last(id)?))))
        },
    },
    Claim {
        number: 17,
        figures: &[6],
        claim: "H performs unexpectedly poorly.",
        rule: "H's last 20 at least 2× the best of A∪L, A∪H and A; partly: at least 1.5×",
        judge: |r| unexpectedly_poorly(r, "pond-47", "H"),
    },
    Claim {
        number: 18,
        figures: &[6],
        claim: "L performs unexpectedly poorly.",
        rule: "as claim 17, for L",
        judge: |r| unexpectedly_poorly(r, "pond-47", "L"),
    },
    Claim {
        number: 19,
        figures: &[7],
        claim: "A∪L and L perform about as in the pond setting.",
        rule: "A∪L and L each within 25 % of their pond [47] means over all episodes; partly: one",
        judge: |r| {
            let near = |x: &str| -> Option<bool> {
                let (w, p) = (r.set("wall-47", x)?, r.set("pond-47", x)?);
                Some((w.all - p.all).abs() <= 0.25 * p.all)
            };
            let (al, l) = (near("A+L")?, near("L")?);
            let (w, p) = (r.set("wall-47", "L")?, r.set("pond-47", "L")?);
            Some((Verdict::of(&[al, l]), format!("all, wall vs pond: L {} vs {}", num(w.all), num(p.all))))
        },
    },
    Claim {
        number: 20,
        figures: &[7],
        claim: "A reaches convergence more quickly (than in the pond).",
        rule: "A's stable@ earlier and its mean over all episodes lower than at pond [47]; partly: one",
        judge: |r| {
            let (w, p) = (r.set("wall-47", "A")?, r.set("pond-47", "A")?);
            let v = Verdict::of(&[w.stable_at < p.stable_at, w.all < p.all]);
            Some((v, format!("stable@ {} vs {}, all {} vs {}", w.stable_at, p.stable_at, num(w.all), num(p.all))))
        },
    },
    Claim {
        number: 21,
        figures: &[7],
        claim: "A∪H performs better in general (than in the pond).",
        rule: "A∪H below its pond [47] means over all episodes and over the last 20; partly: one",
        judge: |r| {
            let (w, p) = (r.set("wall-47", "A+H")?, r.set("pond-47", "A+H")?);
            let v = Verdict::of(&[w.all < p.all, w.last < p.last]);
            Some((v, format!("all {} vs {}, last 20 {} vs {}", num(w.all), num(p.all), num(w.last), num(p.last))))
        },
    },
    Claim {
        number: 22,
        figures: &[7],
        claim: "H also performs better than in the pond, but reaching the destination takes luck.",
        rule: "H below its pond [47] mean over all episodes, and its last 20 still at least 2× the best set's; partly: one",
        judge: |r| {
            let (w, p) = (r.set("wall-47", "H")?, r.set("pond-47", "H")?);
            let luck = w.last >= 2.0 * r.best_last("wall-47")?;
            Some((Verdict::of(&[w.all < p.all, luck]), format!("all {} vs {}; last 20 {}", num(w.all), num(p.all), num(w.last))))
        },
    },
    Claim {
        number: 23,
        figures: &[],
        claim: "With primitives, learned options perform about as well as hand-crafted ones, with a slight advantage in most cases.",
        rule: "A∪L significantly below A∪H over all episodes (paired tests, Holm over the six) in at least 4 of the 6 setups, by at most 1.5× in each; partly: below in at least 4 but by more",
        judge: |r| {
            let t = paired_tests(r, 23, &SETUPS.map(|id| (id, "A+L", "A+H", Metric::All)))?;
            let mut below = 0;
            let mut slight = true;
            for c in t.iter().filter(|c| c.below()) {
                below += 1;
                slight &= c.y <= 1.5 * c.x;
            }
            let v = if below >= 4 && slight {
                Verdict::Holds
            } else if below >= 4 {
                Verdict::Partly
            } else {
                Verdict::DoesNotHold
            };
            Some((v, format!("A∪L significantly below A∪H in {below} of 6{}", if slight { "" } else { ", by more than 1.5× in some" })))
        },
    },
    Claim {
        number: 24,
        figures: &[],
        claim: "The options' bias speeds learning up: stable performance after a few tens of episodes.",
        rule: "A∪L and A∪H stable@ at most 50 in every setup; partly: in at least half of the 12",
        judge: |r| {
            let mut n = 0;
            for id in SETUPS {
                for s in ["A+L", "A+H"] {
                    n += u32::from(r.set(id, s)?.stable_at <= 50);
                }
            }
            let v = match n {
                12 => Verdict::Holds,
                6..=11 => Verdict::Partly,
                _ => Verdict::DoesNotHold,
            };
            Some((v, format!("{n} of 12 stable by episode 50")))
        },
    },
    Claim {
        number: 25,
        figures: &[],
        claim: "§5: when the topology constrains the experts, the learned options are the destination; when the rewards do, they are landmarks, but less efficient.",
        rule: "wall L: at most 1.1 subgoals and the destination in at least 90 % of runs in every wall setup; pond L: more than 1.3 subgoals and above wall L over all episodes in every pond setup; pond A∪L above wall A∪L in every setup; partly: some of the three",
        judge: |r| {
            let (mut wall, mut pond, mut prim) = (true, true, true);
            for d in ["0", "45", "47"] {
                let (w, p) = (format!("wall-{d}"), format!("pond-{d}"));
                let (wl, pl) = (r.set(&w, "L")?, r.set(&p, "L")?);
                wall &= wl.mean_subgoals <= 1.1 && wl.destination_share >= 0.9;
                pond &= pl.mean_subgoals > 1.3 && pl.all > wl.all;
                prim &= r.set(&p, "A+L")?.all > r.set(&w, "A+L")?.all;
            }
            Some((Verdict::of(&[wall, pond, prim]), format!("wall L the destination: {wall}; pond L landmarks, less efficient: {pond}; so with primitives too: {prim}")))
        },
    },
];

/// The six setups' ids.
pub const SETUPS: [&str; 6] = [
    "pond-0", "wall-0", "pond-45", "wall-45", "pond-47", "wall-47",
];

/// Every claim judged on `outcomes` (a claim whose experiments or sets are missing gets
/// no verdict).
pub fn judge(outcomes: &[Outcome]) -> Vec<Judged> {
    let run = Run { outcomes };
    CLAIMS
        .iter()
        .map(|c| {
            let (verdict, because) = match (c.judge)(&run) {
                Some((v, b)) => (Some(v), b),
                None => (None, "not run".to_string()),
            };
            Judged {
                number: c.number,
                figures: c.figures,
                claim: c.claim,
                rule: c.rule,
                verdict,
                because,
            }
        })
        .collect()
}

/// The outcome of setup `id` from its results (`destination`: the experiment's).
pub fn outcome(id: &str, r: &super::Results, destination: [u64; 2]) -> Outcome {
    let reps = f64::from(r.repetitions.max(1));
    Outcome {
        id: id.to_string(),
        episodes: r.episodes,
        sets: r
            .sets
            .iter()
            .map(|s| SetOutcome {
                name: s.name.clone(),
                first: s.summary.first,
                last: s.summary.last,
                all: s.summary.all,
                capped_fraction: s.summary.capped_fraction,
                mean_subgoals: s.summary.mean_subgoals,
                destination_share: super::runs_at(&s.summary.subgoal_runs, destination) as f64
                    / reps,
                stable_at: stable_at(&s.mean, &s.smoothed),
                runs: Some([
                    s.per_run.first.clone(),
                    s.per_run.last.clone(),
                    s.per_run.all.clone(),
                ]),
            })
            .collect(),
    }
}

/// Judged claims as a markdown table (the `paper` stage's summary).
pub fn verdicts_markdown(judged: &[Judged]) -> String {
    let mut s = String::from("| # | claim | verdict | because |\n|---:|---|---|---|\n");
    for j in judged {
        let v = j.verdict.map_or("not run", Verdict::as_str);
        s.push_str(&format!(
            "| {} | {} | **{v}** | {} |\n",
            j.number, j.claim, j.because
        ));
    }
    s
}

/// The claims and their rules as a markdown table (docs/paper-results.md's).
pub fn rules_markdown() -> String {
    let mut s = String::from("| # | figure | claim | rule |\n|---:|---|---|---|\n");
    for c in CLAIMS {
        let fig = if c.figures.is_empty() {
            "general".to_string()
        } else {
            c.figures
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            c.number, fig, c.claim, c.rule
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full-size run's numbers as docs/paper-results.md gives them (first 20, last
    /// 20, all, capped, stable@, |L|, destination share of L), and the verdicts that
    /// page reaches claim by claim: the rules must reach the same ones.
    #[test]
    #[allow(clippy::type_complexity)] // one row of the documented table per tuple
    fn the_rules_give_the_documented_verdicts_of_the_full_run() {
        #[rustfmt::skip]
        let table: &[(&str, &str, f64, f64, f64, f64, u32, f64, f64)] = &[
            ("pond-0", "A", 707.7, 29.5, 81.6, 0.0004, 690, 0.0, 0.0),
            ("pond-0", "H", 7977.1, 8155.8, 8170.9, 0.678, 3000, 4.0, 0.0),
            ("pond-0", "L", 54.8, 45.7, 54.5, 0.0015, 1, 2.73, 0.92),
            ("pond-0", "A+H", 804.6, 56.9, 71.5, 0.0, 254, 4.0, 0.0),
            ("pond-0", "A+L", 27.5, 22.9, 22.3, 0.0, 9, 2.73, 0.92),
            ("wall-0", "A", 371.6, 27.2, 32.3, 0.0, 179, 0.0, 0.0),
            ("wall-0", "H", 8710.6, 7930.2, 7927.7, 0.62, 3000, 4.0, 0.0),
            ("wall-0", "L", 20.1, 20.2, 20.2, 0.0, 1, 1.0, 1.0),
            ("wall-0", "A+H", 5151.5, 69.0, 119.3, 0.0028, 1033, 4.0, 0.0),
            ("wall-0", "A+L", 22.5, 21.3, 20.9, 0.0, 1, 1.0, 1.0),
            ("pond-45", "A", 203.6, 20.2, 39.8, 0.0001, 428, 0.0, 0.0),
            ("pond-45", "H", 25.2, 13.8, 14.7, 0.0, 79, 4.0, 1.0),
            ("pond-45", "L", 55.6, 54.0, 51.1, 0.0, 1, 1.69, 0.43),
            ("pond-45", "A+H", 27.0, 19.5, 18.3, 0.0, 21, 4.0, 1.0),
            ("pond-45", "A+L", 23.5, 14.7, 14.7, 0.0, 31, 1.69, 0.43),
            ("wall-45", "A", 233.7, 21.4, 25.1, 0.0, 202, 0.0, 0.0),
            ("wall-45", "H", 27.6, 16.5, 17.2, 0.0, 67, 4.0, 1.0),
            ("wall-45", "L", 14.8, 14.7, 14.7, 0.0, 1, 1.0, 1.0),
            ("wall-45", "A+H", 27.5, 22.3, 20.7, 0.0, 13, 4.0, 1.0),
            ("wall-45", "A+L", 17.3, 15.7, 15.3, 0.0, 1, 1.0, 1.0),
            ("pond-47", "A", 266.7, 22.1, 52.3, 0.0002, 453, 0.0, 0.0),
            ("pond-47", "H", 138.2, 82.4, 84.2, 0.0, 25, 4.0, 0.0),
            ("pond-47", "L", 126.0, 122.3, 118.7, 0.0057, 1, 1.99, 0.45),
            ("pond-47", "A+H", 96.4, 27.2, 29.4, 0.0, 172, 4.0, 0.0),
            ("pond-47", "A+L", 28.0, 16.1, 16.1, 0.0, 32, 1.99, 0.45),
            ("wall-47", "A", 253.7, 21.0, 25.0, 0.0, 211, 0.0, 0.0),
            ("wall-47", "H", 108.9, 62.7, 64.4, 0.0, 41, 4.0, 0.0),
            ("wall-47", "L", 14.7, 14.5, 14.7, 0.0, 1, 1.0, 1.0),
            ("wall-47", "A+H", 81.3, 30.2, 31.4, 0.0, 216, 4.0, 0.0),
            ("wall-47", "A+L", 17.2, 15.8, 15.3, 0.0, 1, 1.0, 1.0),
        ];
        // The same run's per-repetition sums (the `paper` stage's per-run.json), which
        // the paired tests read; their means are the table's.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper/per-run.json");
        let per: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let runs = |id: &str, name: &str| -> [Vec<u64>; 3] {
            ["first", "last", "all"].map(|k| {
                let list = per[id][name][k]
                    .as_array()
                    .unwrap_or_else(|| panic!("{id} {name} {k}"));
                list.iter().map(|v| v.as_u64().unwrap()).collect()
            })
        };
        let outcomes: Vec<Outcome> = SETUPS
            .iter()
            .map(|id| Outcome {
                id: id.to_string(),
                episodes: 3000,
                sets: table
                    .iter()
                    .filter(|t| t.0 == *id)
                    .map(|t| {
                        let r = runs(id, t.1);
                        for (k, (mean, per_run)) in
                            [(t.2, 20.0), (t.3, 20.0), (t.4, 3000.0)].iter().enumerate()
                        {
                            let m = r[k].iter().sum::<u64>() as f64 / (200.0 * per_run);
                            assert!(
                                r[k].len() == 200 && (m - mean).abs() <= 0.051,
                                "{id} {} metric {k}: {m} vs {mean}",
                                t.1
                            );
                        }
                        SetOutcome {
                            name: t.1.into(),
                            first: t.2,
                            last: t.3,
                            all: t.4,
                            capped_fraction: t.5,
                            stable_at: t.6,
                            mean_subgoals: t.7,
                            destination_share: t.8,
                            runs: Some(r),
                        }
                    })
                    .collect(),
            })
            .collect();
        // docs/paper-results.md: holds 1, 4, 6, 7, 8, 10, 13, 14, 15, 16, 17, 18, 20, 22;
        // partly 3, 9, 12, 19, 23, 24, 25; does not hold 2, 5, 11, 21.
        let holds = [1, 4, 6, 7, 8, 10, 13, 14, 15, 16, 17, 18, 20, 22];
        let partly = [3, 9, 12, 19, 23, 24, 25];
        for j in judge(&outcomes) {
            let want = if holds.contains(&j.number) {
                Verdict::Holds
            } else if partly.contains(&j.number) {
                Verdict::Partly
            } else {
                Verdict::DoesNotHold
            };
            assert_eq!(
                j.verdict,
                Some(want),
                "claim {}: {} ({})",
                j.number,
                j.claim,
                j.because
            );
        }
    }

    /// docs/paper-results.md lists the claims and their rules from [`CLAIMS`] (between
    /// `<!-- claims:rules -->` and `<!-- /claims -->`); `UPDATE_CLAIMS_DOCS=1` rewrites it.
    #[test]
    fn the_docs_list_the_rules_defined_here() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/paper-results.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let (open, close) = ("<!-- claims:rules -->\n", "<!-- /claims -->");
        let a = doc
            .find(open)
            .expect("the rules marker in docs/paper-results.md")
            + open.len();
        let b = a + doc[a..].find(close).expect("the closing marker");
        let want = rules_markdown();
        if doc[a..b] != want {
            if std::env::var_os("UPDATE_CLAIMS_DOCS").is_some() {
                std::fs::write(path, format!("{}{want}{}", &doc[..a], &doc[b..])).unwrap();
            } else {
                panic!("docs/paper-results.md's rules differ from experiment::claims::CLAIMS: run with UPDATE_CLAIMS_DOCS=1");
            }
        }
    }

    #[test]
    fn fixed_formats_like_the_float_formatter() {
        for v in [
            0.0, 0.04, 0.05, 1.25, 9.95, 22.9, 99.96, 100.4, 8155.8, -3.25, 1e6,
        ] {
            assert_eq!(
                fixed(v, 1),
                format!("{:.1}", (v * 10.0_f64).round() / 10.0),
                "{v}"
            );
            assert_eq!(fixed(v, 0), format!("{:.0}", v.round()), "{v}");
        }
        assert_eq!(fixed(2.731, 2), "2.73");
        assert_eq!(num(707.7), "708");
        assert_eq!(num(22.94), "22.9");
    }

    #[test]
    fn stable_at_is_the_first_episode_after_which_the_curve_stays_low() {
        // Tail mean 10 → limit 14.5: the smoothed curve is last above it at episode 3.
        let mean = [10.0; 200];
        let mut smoothed = [10.0; 200];
        smoothed[0] = 50.0;
        smoothed[2] = 15.0;
        assert_eq!(stable_at(&mean, &smoothed), 4);
        assert_eq!(stable_at(&mean, &mean), 1);
        assert_eq!(stable_at(&[], &[]), 1);
    }

    /// A set of `pond-0` with `n` runs of `steps` each (all three metrics), means to match.
    fn flat(name: &str, steps: &[u64]) -> SetOutcome {
        let mean = steps.iter().sum::<u64>() as f64 / steps.len() as f64;
        SetOutcome {
            name: name.into(),
            first: mean / 20.0,
            last: mean / 20.0,
            all: mean / 3000.0,
            capped_fraction: 0.0,
            mean_subgoals: 0.0,
            destination_share: 0.0,
            stable_at: 1,
            runs: Some([steps.to_vec(), steps.to_vec(), steps.to_vec()]),
        }
    }

    /// Claim 2 (A∪H below A∪L over all and over the last 20: two paired tests, one
    /// family) on hand-worked runs: A∪H lower in every one of n runs gives the exact
    /// sign-flip p = 2 / 2ⁿ for each metric, which Holm doubles for the smaller of two
    /// equal p-values. Six runs: 2/64 = 0.031 alone, 0.0625 adjusted (written 0.063), so nothing is
    /// significant and the claim does not hold although every run favours A∪H; seven:
    /// 0.031 adjusted, it holds. A∪H lower in five runs of seven and higher in two is not
    /// significant either.
    #[test]
    fn comparison_claims_hold_only_on_significant_paired_differences() {
        let judge2 = |h: &[u64], l: &[u64]| {
            let o = Outcome {
                id: "pond-0".into(),
                episodes: 3000,
                sets: vec![flat("A+H", h), flat("A+L", l)],
            };
            let j = judge(&[o]).into_iter().find(|j| j.number == 2).unwrap();
            (j.verdict, j.because)
        };
        let (v, why) = judge2(&[10; 6], &[11, 12, 13, 14, 15, 16]);
        assert_eq!(v, Some(Verdict::DoesNotHold), "{why}");
        assert!(why.contains("p = 0.063"), "{why}");
        let (v, why) = judge2(&[10; 7], &[11, 12, 13, 14, 15, 16, 17]);
        assert_eq!(v, Some(Verdict::Holds), "{why}");
        assert!(why.contains("p = 0.031"), "{why}");
        // Differences −1 −2 −3 −4 −5 +1 +2: |Σ| = 12 of 28; by enumeration 22 of the 128
        // sign vectors reach |Σ| ≥ 12 (p = 0.172 each, 0.344 after Holm).
        let (v, why) = judge2(&[10; 7], &[11, 12, 13, 14, 15, 9, 8]);
        assert_eq!(v, Some(Verdict::DoesNotHold), "{why}");
        assert!(why.contains("p = 0.344"), "{why}");
        // Without the runs' values the pairing claims get no verdict.
        let mut a = flat("A+H", &[10; 7]);
        a.runs = None;
        let o = Outcome {
            id: "pond-0".into(),
            episodes: 3000,
            sets: vec![a, flat("A+L", &[11; 7])],
        };
        let j = judge(&[o]).into_iter().find(|j| j.number == 2).unwrap();
        assert_eq!(j.verdict, None);
    }

    #[test]
    fn a_missing_experiment_leaves_its_claims_without_a_verdict() {
        let j = judge(&[]);
        assert_eq!(j.len(), CLAIMS.len());
        assert!(j.iter().all(|c| c.verdict.is_none()));
        let numbers: Vec<u8> = CLAIMS.iter().map(|c| c.number).collect();
        assert_eq!(numbers, (1..=25).collect::<Vec<u8>>());
    }
}
