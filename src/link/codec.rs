//! The link codec (a port of `www/codec.js`): a page state as a URL fragment and back.
//!
//! ```text
//! #v1&g=13.13.<cells>&d=1.1&h=3.6_6.2_7.9_10.6&s=42&tr=20 …
//! ```
//!
//! `g` is width.height.cells: one mode byte, then either 2-bit packing (4 cells a byte)
//! or run lengths (LEB128 varints of (run − 1)·3 + code), whichever is shorter, in
//! base64url. `d` is the destination row.col, `h` the subgoals H joined by `_`, `hd` the
//! hand-drawn demonstrations (row.col.steps.<moves packed 2 bits each>, joined by `,`),
//! `tg` the test goals picked on the grid (row.col joined by `_`), `wp` the waypoint
//! expert's cells in their order (row.col joined by `_`);
//! every other field is a parameter of the page's table ([`super::Table`]), written only
//! when it differs from its default. Decoding checks sizes before it allocates and
//! refuses a bad link with the page's own message, word for word; it never returns a
//! half-valid state.

use super::js::{self, Units};
use super::table::{check, Kind, Param, Table, VERSION, WORLD_FIELDS};
use super::{HandDemo, LinkError, State, Val};

fn err(m: impl Into<String>) -> LinkError {
    LinkError(m.into())
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// Bytes → base64url without padding.
pub fn to_base64url(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..chunk.len() + 1 {
            out.push(B64[(n >> (18 - 6 * i) & 63) as usize] as char);
        }
    }
    out
}

/// Base64url (no padding) → bytes, as the page's `fromBase64url` (the browser's
/// forgiving `atob`: leftover bits are dropped); `what` names the field in messages.
pub fn from_base64url(text: &str, what: &str) -> Result<Vec<u8>, LinkError> {
    let units = Units::of(text);
    if units.len() % 4 == 1 {
        return Err(err(format!(
            "{what}: base64 text of length {} is truncated",
            units.len()
        )));
    }
    let value = |u: u16| B64.iter().position(|&b| b as u16 == u);
    if let Some(bad) = units.0.iter().position(|&u| value(u).is_none()) {
        return Err(err(format!(
            "{what}: character {} at position {bad} is not base64url (A–Z a–z 0–9 - _)",
            Units(vec![units.0[bad]]).quoted()
        )));
    }
    let mut out = Vec::with_capacity(units.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for &u in &units.0 {
        acc = acc << 6 | value(u).expect("checked above") as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits & 255) as u8);
        }
    }
    Ok(out)
}

fn push_varint(out: &mut Vec<u8>, mut n: u64) {
    while n >= 128 {
        out.push((n & 127) as u8 | 128);
        n >>= 7;
    }
    out.push(n as u8);
}

/// Cells (codes 0 free, 1 wall, 2 pond) → the bytes of `g`: mode 0 packed, mode 1 run
/// lengths, whichever is shorter (packed on a tie).
pub fn pack_cells(cells: &[u8]) -> Vec<u8> {
    let mut packed = vec![0u8];
    for chunk in cells.chunks(4) {
        packed.push(
            chunk
                .iter()
                .enumerate()
                .fold(0, |b, (j, &c)| b | (c & 3) << (2 * j)),
        );
    }
    let mut rle = vec![1u8];
    let mut i = 0;
    while i < cells.len() {
        let mut j = i + 1;
        while j < cells.len() && cells[j] == cells[i] {
            j += 1;
        }
        push_varint(&mut rle, (j - i - 1) as u64 * 3 + cells[i] as u64);
        i = j;
    }
    if rle.len() < packed.len() {
        rle
    } else {
        packed
    }
}

/// The inverse of [`pack_cells`] for a grid of `n` cells.
pub fn unpack_cells(bytes: &[u8], n: usize) -> Result<Vec<u8>, LinkError> {
    let Some(&mode) = bytes.first() else {
        return Err(err("grid: no cell data"));
    };
    let mut cells = vec![0u8; n];
    if mode == 0 {
        let need = n.div_ceil(4);
        if bytes.len() != 1 + need {
            return Err(err(format!(
                "grid: {} bytes of packed cells, but {n} cells need {need}",
                bytes.len() - 1
            )));
        }
        for (i, c) in cells.iter_mut().enumerate() {
            let v = bytes[1 + (i >> 2)] >> (2 * (i & 3)) & 3;
            if v == 3 {
                return Err(err(format!(
                    "grid: cell {i} has code 3; codes are 0 free, 1 wall, 2 pond"
                )));
            }
            *c = v;
        }
        return Ok(cells);
    }
    if mode != 1 {
        return Err(err(format!("grid: unknown cell encoding {mode}")));
    }
    let (mut at, mut k) = (0usize, 1usize);
    while k < bytes.len() {
        let (mut v, mut scale) = (0u64, 1u64);
        loop {
            let Some(&b) = bytes.get(k) else {
                return Err(err("grid: run-length data is truncated"));
            };
            k += 1;
            v += (b & 127) as u64 * scale;
            scale *= 128;
            if b & 128 == 0 {
                break;
            }
            if scale > 1 << 35 {
                return Err(err("grid: a run length is too large"));
            }
        }
        let code = (v % 3) as u8;
        let run = (v / 3) as usize + 1;
        if at + run > n {
            return Err(err(format!(
                "grid: the runs cover more than the {n} cells of the grid"
            )));
        }
        cells[at..at + run].fill(code);
        at += run;
    }
    if at != n {
        return Err(err(format!("grid: the runs cover {at} of {n} cells")));
    }
    Ok(cells)
}

/// A parameter's value as a link writes it (`formatParam`).
fn format_param(p: &Param, v: &Val) -> String {
    match (p.kind, v) {
        (Kind::Bool, Val::Bool(b)) => if *b { "1" } else { "0" }.into(),
        (_, Val::List(l)) => l.join(","),
        (_, Val::Num(x)) => js::number(*x),
        (_, Val::Text(t)) => t.clone(),
        (_, Val::Bool(b)) => b.to_string(),
        (_, Val::Undefined) => "undefined".into(),
    }
}

/// Encodes a state as fragment text (no `#`), exactly as `encodeState` writes it.
/// Refuses a state the page could not have made (cells that do not fill the grid, a
/// code or a move out of range, a parameter of the wrong type).
pub fn encode(table: &Table, s: &State) -> Result<String, LinkError> {
    if s.cells.len() != s.width * s.height {
        return Err(err(format!(
            "the state has {} cells for a {}×{} grid",
            s.cells.len(),
            s.width,
            s.height
        )));
    }
    if let Some(i) = s.cells.iter().position(|&c| c > 2) {
        return Err(err(format!(
            "cell {i} has code {}; codes are 0 free, 1 wall, 2 pond",
            s.cells[i]
        )));
    }
    if s.params.len() != table.params.len() {
        return Err(err("the state's parameters are not the table's"));
    }
    let mut parts = vec![format!("v{VERSION}")];
    parts.push(format!(
        "g={}.{}.{}",
        s.width,
        s.height,
        to_base64url(&pack_cells(&s.cells))
    ));
    parts.push(format!("d={}.{}", s.destination[0], s.destination[1]));
    if !s.subgoals.is_empty() {
        let l: Vec<String> = s.subgoals.iter().map(|[r, c]| format!("{r}.{c}")).collect();
        parts.push(format!("h={}", l.join("_")));
    }
    if !s.hand_demos.is_empty() {
        let mut l = Vec::new();
        for d in &s.hand_demos {
            let mut bytes = vec![0u8; d.actions.len().div_ceil(4)];
            for (i, &a) in d.actions.iter().enumerate() {
                if a > 3 {
                    return Err(err(format!(
                        "a hand-drawn demonstration has move {a}; moves are 0..3"
                    )));
                }
                bytes[i >> 2] |= a << (2 * (i & 3));
            }
            l.push(format!(
                "{}.{}.{}.{}",
                d.start[0],
                d.start[1],
                d.actions.len(),
                to_base64url(&bytes)
            ));
        }
        parts.push(format!("hd={}", l.join(",")));
    }
    if !s.test_goals.is_empty() {
        let l: Vec<String> = s
            .test_goals
            .iter()
            .map(|[r, c]| format!("{r}.{c}"))
            .collect();
        parts.push(format!("tg={}", l.join("_")));
    }
    if !s.waypoints.is_empty() {
        let l: Vec<String> = s
            .waypoints
            .iter()
            .map(|[r, c]| format!("{r}.{c}"))
            .collect();
        parts.push(format!("wp={}", l.join("_")));
    }
    for (p, v) in table.params.iter().zip(&s.params) {
        let ok = matches!(
            (p.kind, v),
            (_, Val::Undefined)
                | (Kind::Int | Kind::Float, Val::Num(_))
                | (Kind::Enum, Val::Text(_))
                | (Kind::Bool, Val::Bool(_))
                | (Kind::Multi, Val::List(_))
        );
        if !ok {
            return Err(err(format!(
                "{} ({}): {} is not a value of type {}",
                p.label,
                p.key,
                v.json_text(),
                p.kind.name()
            )));
        }
        if *v != Val::Undefined && !v.same(&p.def) {
            parts.push(format!("{}={}", p.key, format_param(p, v)));
        }
    }
    Ok(parts.join("&"))
}

/// `decodeURIComponent`, refusing a broken escape or bytes that are not UTF-8.
fn decode_uri_component(text: &str) -> Option<String> {
    let b = text.as_bytes();
    let hex = |i: usize| -> Option<u8> {
        let h = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
        Some(h(*b.get(i + 1)?)? << 4 | h(*b.get(i + 2)?)?)
    };
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'%' {
            // Copy the whole character (text is UTF-8; '%' is never inside one).
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push_str(&text[i..i + len]);
            i += len;
            continue;
        }
        let first = hex(i)?;
        let n = match first {
            0x00..=0x7f => 1,
            0xc0..=0xdf => 2,
            0xe0..=0xef => 3,
            0xf0..=0xf7 => 4,
            _ => return None,
        };
        let mut bytes = vec![first];
        for j in 1..n {
            let at = i + 3 * j;
            if b.get(at) != Some(&b'%') {
                return None;
            }
            let c = hex(at)?;
            if c & 0xc0 != 0x80 {
                return None;
            }
            bytes.push(c);
        }
        out.push_str(std::str::from_utf8(&bytes).ok()?);
        i += 3 * n;
    }
    Some(out)
}

fn all_digits(t: &str, min: usize, max: usize) -> bool {
    (min..=max).contains(&t.len()) && t.bytes().all(|c| c.is_ascii_digit())
}

/// `^(\d{1,a})\.(\d{1,b})…`: splits `t` at its first `n − 1` dots; each piece but the
/// last must be 1..=`max[i]` ASCII digits. JS's `.` never matches a line terminator.
fn dotted<'a>(t: &'a str, max: &[usize]) -> Option<Vec<&'a str>> {
    let mut out = Vec::new();
    let mut rest = t;
    for &m in max {
        let (head, tail) = rest.split_once('.')?;
        if !all_digits(head, 1, m) {
            return None;
        }
        out.push(head);
        rest = tail;
    }
    out.push(rest);
    Some(out)
}

fn is_line_terminator(c: char) -> bool {
    matches!(c, '\n' | '\r' | '\u{2028}' | '\u{2029}')
}

/// The float pattern of the page: `^-?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$`, case-insensitive.
fn float_text(t: &str) -> bool {
    let t = t.strip_prefix('-').unwrap_or(t);
    let (mant, exp) = match t.find(['e', 'E']) {
        Some(i) => (&t[..i], Some(&t[i + 1..])),
        None => (t, None),
    };
    let digits = |s: &str| s.bytes().all(|c| c.is_ascii_digit());
    let mant_ok = match mant.split_once('.') {
        Some((a, b)) => digits(a) && digits(b) && (!a.is_empty() || !b.is_empty()),
        None => !mant.is_empty() && digits(mant),
    };
    let exp_ok = exp.is_none_or(|e| {
        let e = e.strip_prefix(['-', '+']).unwrap_or(e);
        all_digits(e, 1, usize::MAX)
    });
    mant_ok && exp_ok
}

/// `Number(text)` for text of the int or float pattern: correctly rounded (the crate's
/// decimal reader, which the page's module already holds, rather than `str::parse`'s
/// tables), ±Infinity past the largest double.
pub(super) fn number(text: &str) -> f64 {
    let (negative, t) = match text.strip_prefix('-') {
        Some(t) => (true, t),
        None => (false, text),
    };
    let (mant, exp) = match t.find(['e', 'E']) {
        Some(i) => (&t[..i], &t[i + 1..]),
        None => (t, ""),
    };
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let digits: Vec<u8> = int.bytes().chain(frac.bytes()).collect();
    let (e_neg, e_digits) = match exp.strip_prefix('-') {
        Some(e) => (true, e),
        None => (false, exp.strip_prefix('+').unwrap_or(exp)),
    };
    // An exponent past ±10^12 is as good as infinite (the value is 0 or ±Infinity).
    let e: i64 = e_digits.bytes().fold(0i64, |acc, d| {
        (acc * 10 + (d - b'0') as i64).min(1_000_000_000_000)
    });
    let exp10 = if e_neg { -e } else { e } - frac.len() as i64;
    crate::json::decimal::to_f64(negative, &digits, exp10).unwrap_or(if negative {
        f64::NEG_INFINITY
    } else {
        f64::INFINITY
    })
}

fn parse_param(p: &Param, text: &str) -> Result<Val, LinkError> {
    let head = js::quoted_head(text, 30);
    let v = match p.kind {
        Kind::Int => {
            let t = text.strip_prefix('-').unwrap_or(text);
            if !all_digits(t, 1, 16) {
                return Err(err(format!(
                    "{} ({}): {head} is not an integer",
                    p.label, p.key
                )));
            }
            Val::Num(number(text))
        }
        Kind::Float => {
            if !float_text(text) || js::length(text) > 32 {
                return Err(err(format!(
                    "{} ({}): {head} is not a number",
                    p.label, p.key
                )));
            }
            Val::Num(number(text))
        }
        Kind::Bool => match text {
            "0" => Val::Bool(false),
            "1" => Val::Bool(true),
            _ => {
                return Err(err(format!(
                    "{} ({}): {head} must be 0 or 1",
                    p.label, p.key
                )))
            }
        },
        Kind::Multi if text.is_empty() => Val::List(vec![]),
        Kind::Multi => Val::List(text.split(',').map(str::to_string).collect()),
        Kind::Enum => Val::Text(text.to_string()),
    };
    check(p, &v).map_err(LinkError)
}

/// Decodes fragment text (with or without its leading `#`): `None` for an empty
/// fragment, the state for a valid one, the page's message for anything else.
pub fn decode(table: &Table, fragment: &str) -> Result<Option<State>, LinkError> {
    let limits = &table.limits;
    let len = js::length(fragment);
    if len > limits.max_fragment {
        return Err(err(format!(
            "the link's state is {len} characters long; the limit is {}",
            limits.max_fragment
        )));
    }
    let text = fragment.strip_prefix('#').unwrap_or(fragment);
    if text.is_empty() {
        return Ok(None);
    }
    let decoded;
    let text = if text.contains('%') {
        decoded =
            decode_uri_component(text).ok_or_else(|| err("the link has a broken %-escape"))?;
        decoded.as_str()
    } else {
        text
    };
    let mut parts = text.split('&');
    let version = parts.next().unwrap_or("");
    if !(version.starts_with('v') && all_digits(&version[1..], 1, 6)) {
        return Err(err(format!(
            "this is not an Options Playground link (it should start with v{VERSION})"
        )));
    }
    if version != format!("v{VERSION}") {
        return Err(err(format!(
            "the link was made by format {version}; this page reads format v{VERSION}"
        )));
    }
    let mut fields: Vec<(&str, &str)> = Vec::new();
    for part in parts {
        let eq = part.find('=').filter(|&i| i > 0);
        let Some(eq) = eq else {
            return Err(err(format!(
                "the link has a field without a name or value: {}",
                js::quoted_head(part, 30)
            )));
        };
        let key = &part[..eq];
        if fields.iter().any(|(k, _)| *k == key) {
            return Err(err(format!(
                "the field {} appears twice in the link",
                js::quoted_head(key, 20)
            )));
        }
        fields.push((key, &part[eq + 1..]));
    }
    let get = |k: &str| fields.iter().find(|(f, _)| *f == k).map(|(_, v)| *v);

    // The grid: size first, so a 10 000 × 10 000 claim is refused before any allocation.
    let g = get("g").ok_or_else(|| err("the link has no grid (field g)"))?;
    let gm = dotted(g, &[9, 9]).filter(|m| !m[2].contains(is_line_terminator));
    let Some(gm) = gm else {
        return Err(err("grid (g): expected width.height.cells"));
    };
    let (width, height): (usize, usize) = (
        gm[0].parse().expect("digits"),
        gm[1].parse().expect("digits"),
    );
    let (lo, hi) = (limits.min_side, limits.max_side);
    if width < lo || width > hi || height < lo || height > hi {
        return Err(err(format!(
            "grid size {width}×{height} is not allowed: width and height must each be between {lo} and {hi}"
        )));
    }
    let cells = unpack_cells(&from_base64url(gm[2], "grid")?, width * height)?;
    let inside = |r: i64, c: i64, what: &str| -> Result<(), LinkError> {
        if r >= height as i64 || c >= width as i64 {
            return Err(err(format!(
                "{what} ({r},{c}) is outside the {width}×{height} grid"
            )));
        }
        if cells[r as usize * width + c as usize] == 1 {
            return Err(err(format!("{what} ({r},{c}) is on a wall")));
        }
        Ok(())
    };
    let coord = |t: &str, what: &str| -> Result<[usize; 2], LinkError> {
        let m = dotted(t, &[4]).filter(|m| all_digits(m[1], 1, 4));
        let Some(m) = m else {
            return Err(err(format!(
                "{what}: {} should be row.col",
                js::quoted_head(t, 20)
            )));
        };
        let (r, c): (usize, usize) = (m[0].parse().expect("digits"), m[1].parse().expect("digits"));
        inside(r as i64, c as i64, what)?;
        Ok([r, c])
    };
    let d = get("d").ok_or_else(|| err("the link has no destination (field d)"))?;
    let destination = coord(d, "destination")?;

    // Cells joined by `_` (the subgoals H, the test goals, the waypoints), each on the
    // grid, open, once.
    let cell_list = |field: &str,
                     what: &str,
                     plural: &str,
                     limit: usize|
     -> Result<Vec<[usize; 2]>, LinkError> {
        let mut out = Vec::new();
        if let Some(h) = get(field).filter(|h| !h.is_empty()) {
            let list: Vec<&str> = h.split('_').collect();
            if list.len() > limit {
                return Err(err(format!(
                    "the link has {} {plural}; the limit is {limit}",
                    list.len()
                )));
            }
            for t in list {
                let rc = coord(t, what)?;
                if out.contains(&rc) {
                    return Err(err(format!("{what} ({},{}) is listed twice", rc[0], rc[1])));
                }
                out.push(rc);
            }
        }
        Ok(out)
    };
    let subgoals = cell_list("h", "subgoal", "subgoals", limits.max_subgoals)?;

    let mut hand_demos = Vec::new();
    if let Some(hd) = get("hd").filter(|h| !h.is_empty()) {
        let list: Vec<&str> = hd.split(',').collect();
        if list.len() > limits.max_hand_demos {
            return Err(err(format!(
                "the link has {} hand-drawn demonstrations; the limit is {}",
                list.len(),
                limits.max_hand_demos
            )));
        }
        for (i, t) in list.into_iter().enumerate() {
            let what = format!("hand-drawn demonstration {}", i + 1);
            let m = dotted(t, &[4, 4, 6]).filter(|m| {
                m[3].bytes()
                    .all(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b'-')
            });
            let Some(m) = m else {
                return Err(err(format!("{what}: expected row.col.steps.moves")));
            };
            let (mut r, mut c): (i64, i64) =
                (m[0].parse().expect("digits"), m[1].parse().expect("digits"));
            inside(r, c, &format!("{what} start"))?;
            let n: usize = m[2].parse().expect("digits");
            if n < 1 || n > limits.max_hand_steps {
                return Err(err(format!(
                    "{what} steps: {n} is outside 1..{}",
                    limits.max_hand_steps
                )));
            }
            let bytes = from_base64url(m[3], &what)?;
            if bytes.len() != n.div_ceil(4) {
                return Err(err(format!(
                    "{what}: {n} moves need {} bytes, the link has {}",
                    n.div_ceil(4),
                    bytes.len()
                )));
            }
            let start = [r as usize, c as usize];
            let mut actions = Vec::with_capacity(n);
            for k in 0..n {
                let a = bytes[k >> 2] >> (2 * (k & 3)) & 3;
                r += table.moves[a as usize][0];
                c += table.moves[a as usize][1];
                if r < 0 || c < 0 {
                    return Err(err(format!("{what}: move {} leaves the grid", k + 1)));
                }
                inside(r, c, &format!("{what} move {}", k + 1))?;
                actions.push(a);
            }
            hand_demos.push(HandDemo { start, actions });
        }
    }

    let test_goals = cell_list("tg", "test goal", "test goals", limits.max_test_goals)?;
    let waypoints = cell_list("wp", "waypoint", "waypoints", limits.max_waypoints)?;

    let mut params = table.defaults();
    for (key, value) in &fields {
        if WORLD_FIELDS.contains(key) {
            continue;
        }
        let Some((i, p)) = table.by_key(key) else {
            return Err(err(format!(
                "the link has an unknown field {}",
                js::quoted_head(key, 20)
            )));
        };
        params[i] = parse_param(p, value)?;
    }
    Ok(Some(State {
        width,
        height,
        cells,
        destination,
        subgoals,
        hand_demos,
        test_goals,
        waypoints,
        params,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_the_standard_librarys_parser_reads_them() {
        // The crate's decimal reader against str::parse (both correctly rounded), on the
        // forms the link's patterns let through.
        let mut x = 12345u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut cases: Vec<String> = [
            "0",
            "-0",
            "1.",
            ".5",
            "-.5",
            "1e5",
            "1E+5",
            "1.e-5",
            "4.9e-324",
            "2.4703282292062328e-324",
            "1e400",
            "-1e400",
            "1e-400",
            "0.1000000000000000055511151231257827",
            "9007199254740993",
            "179769313486231580793728971405301e276",
            "00001.5000",
            "1e99999999999999999",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for _ in 0..20_000 {
            let digits = (next() % 10u64.pow(1 + (next() % 17) as u32)).to_string();
            let cut = (next() as usize) % (digits.len() + 1);
            let e = (next() % 700) as i64 - 350;
            cases.push(format!("{}.{}e{e}", &digits[..cut], &digits[cut..]));
            cases.push(digits.clone());
        }
        for c in &cases {
            let want: f64 = c.parse().unwrap();
            assert_eq!(number(c).to_bits(), want.to_bits(), "{c}");
        }
    }
}
