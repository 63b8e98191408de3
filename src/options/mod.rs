//! Options: temporally extended actions, and learning them from demonstrations (§3).

pub mod option;

pub use option::{build_options, OptionDef, NO_ACTION};
