//! The crate's one error type. Every variant names what was wrong and what is allowed,
//! so the command line can print it as one line and the page can show it as is.

use thiserror::Error;

/// Everything that can go wrong on user input. No user input reaches a panic.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    #[error("grid size {width}×{height} is not allowed: width and height must each be between {min} and {max}")]
    GridSize {
        width: usize,
        height: usize,
        min: usize,
        max: usize,
    },

    #[error("map is empty: give one line per row, using # wall, ~ pond, . free, G destination")]
    EmptyMap,

    #[error("map row {row} has {len} cells but row 0 has {expected}: every row must have the same length")]
    RaggedMap {
        row: usize,
        len: usize,
        expected: usize,
    },

    #[error("map row {row}, column {col}: unknown character {ch:?}; use # wall, ~ pond, . free, G destination")]
    UnknownMapChar { row: usize, col: usize, ch: char },

    #[error("map has no destination: mark exactly one cell with G")]
    NoDestination,

    #[error("map has more than one destination (at ({first_row},{first_col}) and ({row},{col})): mark exactly one cell with G")]
    TwoDestinations {
        first_row: usize,
        first_col: usize,
        row: usize,
        col: usize,
    },

    #[error("cell ({row},{col}) is outside the {width}×{height} grid")]
    CellOutOfRange {
        row: i64,
        col: i64,
        width: usize,
        height: usize,
    },

    #[error("the destination cannot be {what}: {hint}")]
    DestinationCell {
        what: &'static str,
        hint: &'static str,
    },

    #[error("unknown preset {name:?}; presets are: {known}")]
    UnknownPreset { name: String, known: String },

    #[error("parameter {name} = {value} is out of range: {allowed}")]
    ParamOutOfRange {
        name: &'static str,
        value: String,
        allowed: String,
    },

    #[error("state {state} is out of range: the grid has {n_states} states (0..{n_states})")]
    StateOutOfRange { state: i64, n_states: usize },

    #[error("action {action} is out of range: actions are 0 N, 1 S, 2 E, 3 W")]
    ActionOutOfRange { action: i64 },

    #[error("no state can reach the destination at ({row},{col}): it is walled in")]
    DestinationUnreachable { row: usize, col: usize },

    #[error("{0}")]
    InvalidDemonstration(String),

    #[error("{0}")]
    InvalidRequest(String),

    #[error("unknown stage {name:?}; stages are: {known}")]
    UnknownStage { name: String, known: String },

    /// A valid request whose estimated work or memory exceeds a limit, refused before
    /// the work starts (see the "Limits" section of docs/api.md).
    #[error("{place}: {estimate} is over the limit of {limit}; lower {lower}")]
    TooLarge {
        place: &'static str,
        estimate: String,
        limit: String,
        lower: &'static str,
    },

    #[error("cancelled")]
    Cancelled,
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The message as the command line prints it and the page shows it: the display,
    /// with any quoted text of the user's over [`CLIP_CHARS`] characters (an unknown
    /// name, a string where a number belongs) cut to its start and its length, so a
    /// 200 KB paste in the wrong field gives a readable line.
    pub fn message(&self) -> String {
        clip_quoted(&self.to_string())
    }

    /// A parameter outside its allowed range.
    pub fn param(
        name: &'static str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::ParamOutOfRange {
            name,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// A request over a work or memory limit: where (`learn-options`, `experiment`),
    /// the estimate, the limit, and the parameter to lower.
    pub fn too_large(
        place: &'static str,
        estimate: impl Into<String>,
        limit: impl Into<String>,
        lower: &'static str,
    ) -> Self {
        Error::TooLarge {
            place,
            estimate: estimate.into(),
            limit: limit.into(),
            lower,
        }
    }

    /// An allocation of `bytes` for `what` that failed (a fallible `try_reserve`): an
    /// error instead of an abort.
    pub fn out_of_memory(what: &'static str, bytes: usize) -> Self {
        Error::too_large(
            what,
            format!("an allocation of {}", bytes_text(bytes as u64)),
            "the memory available",
            "the request's sizes",
        )
    }

    /// [`Error::param`] for a float, written short: a float's display writes every digit
    /// (1e300 as 301 of them), so a long one is written in its debug form, `1e300`.
    pub fn param_f64(name: &'static str, value: f64, allowed: impl Into<String>) -> Self {
        let shown = crate::numtext::Num(value).to_string();
        if shown.len() > 24 {
            Error::param(name, crate::numtext::Dbg(value).to_string(), allowed)
        } else {
            Error::param(name, shown, allowed)
        }
    }
}

/// Checks a finite float against an inclusive/exclusive range description.
pub(crate) fn check_f64(name: &'static str, value: f64, ok: bool, allowed: &str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::param_f64(name, value, allowed))
    }
}

/// A byte count as people read it: `512 B`, `3.4 MB`, `7.9 GB` (decimal units).
pub fn bytes_text(b: u64) -> String {
    use crate::numtext::Fixed;
    match b {
        0..1_000 => format!("{b} B"),
        1_000..1_000_000 => format!("{} kB", Fixed(b as f64 / 1e3, 1)),
        1_000_000..1_000_000_000 => format!("{} MB", Fixed(b as f64 / 1e6, 1)),
        _ => format!("{} GB", Fixed(b as f64 / 1e9, 1)),
    }
}

/// `v` reserved to hold `n` more elements, or the crate's error naming `what`.
pub fn try_vec<T>(n: usize, what: &'static str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| Error::out_of_memory(what, n.saturating_mul(std::mem::size_of::<T>())))?;
    Ok(v)
}

/// Quoted text longer than this is cut in messages ([`Error::message`]).
pub const CLIP_CHARS: usize = 60;

/// `msg` with every `"…"` or `` `…` `` literal of over [`CLIP_CHARS`] characters cut to
/// its first 40 and a note of its length. A quote inside a `"…"` literal is escaped
/// (`\"`, as `{:?}` writes it), so it does not end the literal.
fn clip_quoted(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(1024));
    let mut rest = msg;
    while let Some(i) = rest.find(['"', '`']) {
        let q = rest[i..].chars().next().unwrap_or('"');
        out.push_str(&rest[..=i]);
        let body = &rest[i + 1..];
        // The closing quote: the next one not escaped by a backslash.
        let mut end = None;
        let mut escaped = false;
        for (j, c) in body.char_indices() {
            match c {
                '\\' if q == '"' && !escaped => escaped = true,
                c if c == q && !escaped => {
                    end = Some(j);
                    break;
                }
                _ => escaped = false,
            }
        }
        let Some(end) = end else {
            out.push_str(body);
            return out;
        };
        let literal = &body[..end];
        let n = literal.chars().count();
        if n > CLIP_CHARS {
            out.extend(literal.chars().take(40));
            out.push('…');
            out.push(q);
            out.push_str(&format!(" ({n} characters)"));
        } else {
            out.push_str(literal);
            out.push(q);
        }
        rest = &body[end + q.len_utf8()..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 19, item 3: an allocation that cannot be had is the crate's error.
    #[test]
    fn a_failed_allocation_is_an_error_not_an_abort() {
        let e = try_vec::<u64>(usize::MAX / 4, "the distance matrix among L").unwrap_err();
        assert!(
            e.message()
                .starts_with("the distance matrix among L: an allocation of"),
            "{e}"
        );
        assert!(e.message().contains("lower the request's sizes"), "{e}");
        assert_eq!(try_vec::<u8>(10, "x").unwrap().capacity(), 10);
        assert_eq!(bytes_text(512), "512 B");
        assert_eq!(bytes_text(7_900_000_000), "7.9 GB");
    }

    #[test]
    fn long_quoted_text_is_cut_in_messages() {
        let long = "x".repeat(5000);
        let e = Error::UnknownPreset {
            name: long.clone(),
            known: "a, b".into(),
        };
        assert_eq!(
            e.message(),
            format!(
                "unknown preset \"{}…\" (5000 characters); presets are: a, b",
                "x".repeat(40)
            )
        );
        // Short ones, escaped quotes, backticks, an unclosed quote: as they were or cut
        // where they end.
        for (msg, want) in [
            (
                "unknown key \"speed\" in the plan request",
                "unknown key \"speed\" in the plan request",
            ),
            ("no quotes at all", "no quotes at all"),
            ("a \"b\\\"c\" d", "a \"b\\\"c\" d"),
            ("unclosed \"abc", "unclosed \"abc"),
        ] {
            assert_eq!(clip_quoted(msg), want);
        }
        // Huge and tiny floats are written short.
        assert_eq!(
            Error::param_f64("gamma", 1e300, "must be in [0, 1)").message(),
            "parameter gamma = 1e300 is out of range: must be in [0, 1)"
        );
        assert_eq!(
            Error::param_f64("eps", -1e-300, "> 0").message(),
            "parameter eps = -1e-300 is out of range: > 0"
        );
        assert_eq!(
            Error::param_f64("alpha", 2.5, "(0, 1]").message(),
            "parameter alpha = 2.5 is out of range: (0, 1]"
        );
        assert_eq!(
            Error::param_f64("alpha", 2.0, "(0, 1]").message(),
            "parameter alpha = 2 is out of range: (0, 1]"
        );
        let tick = format!(
            "invalid type: string `{}`, expected a number",
            "é".repeat(61)
        );
        assert_eq!(
            clip_quoted(&tick),
            format!(
                "invalid type: string `{}…` (61 characters), expected a number",
                "é".repeat(40)
            )
        );
        // An escaped quote inside a long literal does not end it early.
        let inner = format!("\"{}\\\"{}\" tail", "a".repeat(50), "b".repeat(50));
        assert_eq!(
            clip_quoted(&inner),
            format!("\"{}…\" (102 characters) tail", "a".repeat(40))
        );
    }
}
