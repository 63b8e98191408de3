//! Options Playground: learning options for an MDP from expert demonstrations
//! (Tamassia, Zambetta, Raffe & Li, 2015).
//!
//! The modules follow the pipeline, each using only what is upstream of it:
//!
//! ```text
//! grid ─► mdp ─► plan ─► demos ─► options ─► agents ─► experiment
//!                                                          │
//!                          api (JSON stages) ◄─────────────┘ ─► cli (main.rs), wasm.rs
//! ```
//!
//! `discover` sits beside `options`: other ways to find options (visit frequency,
//! diverse density, betweenness, eigenoptions, covering options), from the MDP and the
//! demonstrations, for the same agents.
//!
//! The whole pipeline on a tiny map (`#` wall, `~` pond, `.` free, `G` destination):
//!
//! ```
//! use options_playground::{demos, grid::Grid, mdp::{Dynamics, Mdp}, options, plan};
//!
//! let grid = Grid::from_ascii("G..#...\n...#...\n.......\n...#...").unwrap();
//! let mdp = Mdp::new(&grid, Dynamics::default()).unwrap();
//! let expert = plan::Planner::solve(&mdp, &plan::PlanParams::default()).unwrap();
//! assert!(expert.converged && expert.v[mdp.destination().idx()] == 0.0);
//!
//! let set = demos::generate(&mdp, &expert, &demos::DemoParams::default(), 7).unwrap();
//! assert!(set.demos.iter().all(|d| d.reached(&mdp)));
//!
//! let learned = options::learn(&mdp, &set.demos, &options::LearnParams::default(), 7).unwrap();
//! // Without ponds the expert is the destination's own option: it explains everything.
//! assert_eq!(learned.chosen, vec![mdp.destination()]);
//! ```
//!
//! The core is plain Rust; `wasm.rs` alone holds the `#[wasm_bindgen]` exports and the
//! command line (`src/cli`, called by `src/main.rs`) calls the same [`api`] functions
//! with the same JSON.
// The page's build has only the stages it calls; what only the others use is unused there.
#![cfg_attr(not(feature = "all-stages"), allow(dead_code, unused_imports))]

pub mod de;
pub mod error;
pub mod json;
pub mod numtext;
pub mod rng;
pub mod schema;
pub(crate) mod simd;
pub(crate) mod sort;

pub mod demos;
pub mod grid;
pub mod mdp;
pub mod options;
pub mod plan;
pub mod quality;

pub mod discover;

pub mod agents;
pub mod experiment;

pub mod api;
pub mod bench;
/// The command line (native builds only).
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
pub mod link;

pub use error::{Error, Result};

#[cfg(target_arch = "wasm32")]
pub mod wasm;

/// The allocator in wasm: talc, for the page's module size (the standard library's
/// dlmalloc runs no faster here; docs/perf-history.md). The page's modules are
/// single-threaded (no `atomics`): each worker has its own instance.
#[cfg(all(target_arch = "wasm32", not(target_feature = "atomics")))]
#[global_allocator]
static ALLOCATOR: talc::wasm::WasmDynamicTalc = talc::wasm::new_wasm_dynamic_allocator();
