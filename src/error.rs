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

    #[error("cancelled")]
    Cancelled,
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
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
}

/// Checks a finite float against an inclusive/exclusive range description.
pub(crate) fn check_f64(name: &'static str, value: f64, ok: bool, allowed: &str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::param(name, value, allowed))
    }
}
