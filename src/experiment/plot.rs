//! CSV tables and SVG line charts of experiment results, written by hand (no plotting
//! dependency). The chart shows each set's smoothed curve on a log-scale steps axis, as
//! the paper's figures do.

use std::fmt::Write;

use super::stats::Results;

/// One row per episode: `episode`, then per set `<name> mean`, `<name> stderr`,
/// `<name> smoothed`. Episodes are numbered from 1.
pub fn csv(r: &Results) -> String {
    let mut out = String::from("episode");
    for s in &r.sets {
        let _ = write!(out, ",{0} mean,{0} stderr,{0} smoothed", s.name);
    }
    out.push('\n');
    for e in 0..r.episodes as usize {
        let _ = write!(out, "{}", e + 1);
        for s in &r.sets {
            let _ = write!(out, ",{},{},{}", s.mean[e], s.stderr[e], s.smoothed[e]);
        }
        out.push('\n');
    }
    out
}

/// A colour per set, in order (Tableau 10).
const COLOURS: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// An SVG chart of the smoothed curves: x = episode (linear), y = steps per episode
/// (log10, whole decades), a legend with each set's final smoothed value.
pub fn svg(r: &Results, title: &str) -> String {
    let (w, h) = (760.0, 440.0);
    let (l, rt, t, b) = (70.0, 150.0, 40.0, 50.0);
    let (pw, ph) = (w - l - rt, h - t - b);
    let vals = r.sets.iter().flat_map(|s| s.smoothed.iter().copied());
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in vals.filter(|v| *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (lo, hi) = (1.0, 10.0);
    }
    let d0 = lo.log10().floor().max(0.0);
    let d1 = hi.log10().ceil().max(d0 + 1.0);
    let n = r.episodes.max(2) as f64;
    let x = |e: f64| l + pw * (e - 1.0) / (n - 1.0);
    let y = |v: f64| t + ph * (1.0 - (v.max(1e-9).log10() - d0) / (d1 - d0));
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
        l + pw / 2.0,
        escape(title)
    );
    // Decades and their minor ticks.
    let mut d = d0;
    while d <= d1 + 1e-9 {
        let yy = y(10f64.powf(d));
        let _ = writeln!(
            o,
            r##"<line x1="{l}" x2="{}" y1="{yy:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
            l + pw,
            l - 6.0,
            yy + 4.0,
            10f64.powf(d)
        );
        if d < d1 {
            for m in 2..10 {
                let ym = y(m as f64 * 10f64.powf(d));
                let _ = writeln!(
                    o,
                    r##"<line x1="{l}" x2="{}" y1="{ym:.1}" y2="{ym:.1}" stroke="#f3f3f3"/>"##,
                    l + pw
                );
            }
        }
        d += 1.0;
    }
    // Episode ticks: 5 intervals on a round step.
    let raw = (n - 1.0) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let mut e = 0.0;
    while e <= n {
        let xx = x(e.max(1.0));
        let _ = writeln!(
            o,
            r##"<line x1="{xx:.1}" x2="{xx:.1}" y1="{t}" y2="{}" stroke="#eee"/><text x="{xx:.1}" y="{}" text-anchor="middle">{}</text>"##,
            t + ph,
            t + ph + 18.0,
            e.max(1.0)
        );
        e += step;
    }
    let _ = writeln!(
        o,
        r##"<rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##
    );
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle">episode</text>"#,
        l + pw / 2.0,
        h - 12.0
    );
    let _ = writeln!(
        o,
        r#"<text transform="translate(18,{}) rotate(-90)" text-anchor="middle">steps per episode (log, window {})</text>"#,
        t + ph / 2.0,
        r.window
    );
    for (i, s) in r.sets.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        // At most ~2 points per pixel column.
        let stride = (s.smoothed.len() / (2 * pw as usize)).max(1);
        let mut pts = String::new();
        for (e, v) in s.smoothed.iter().enumerate() {
            if e % stride == 0 || e + 1 == s.smoothed.len() {
                let _ = write!(pts, "{:.1},{:.1} ", x(e as f64 + 1.0), y(*v));
            }
        }
        let _ = writeln!(
            o,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
            pts.trim_end()
        );
        let ly = t + 14.0 + 20.0 * i as f64;
        let last = s.smoothed.last().copied().unwrap_or(0.0);
        let _ = writeln!(
            o,
            r#"<line x1="{0}" x2="{1}" y1="{ly}" y2="{ly}" stroke="{c}" stroke-width="3"/><text x="{2}" y="{3}">{4} ({5:.0})</text>"#,
            l + pw + 12.0,
            l + pw + 32.0,
            l + pw + 38.0,
            ly + 4.0,
            escape(&s.name),
            last
        );
    }
    o.push_str("</svg>\n");
    o
}
