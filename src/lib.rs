//! Options Playground: learning options for an MDP from expert demonstrations
//! (Tamassia, Zambetta, Raffe & Li, 2015).
//!
//! The modules follow the pipeline, each using only what is upstream of it:
//!
//! ```text
//! grid ─► mdp ─► plan ─► demos ─► options ─► agents ─► experiment
//!                                                          │
//!                          api (JSON stages) ◄─────────────┘ ─► main.rs (CLI), wasm.rs
//! ```
//!
//! The core is plain Rust; `wasm.rs` alone holds the `#[wasm_bindgen]` exports and the
//! command line (`src/main.rs`) calls the same [`api`] functions with the same JSON.

pub mod error;
pub mod rng;

pub mod demos;
pub mod grid;
pub mod mdp;
pub mod options;
pub mod plan;

pub mod agents;
pub mod experiment;

pub mod api;
pub mod bench;

pub use error::{Error, Result};

#[cfg(target_arch = "wasm32")]
pub mod wasm;
