//! The wasm boundary: every `#[wasm_bindgen]` export lives here and nowhere else.
//!
//! The ways in:
//! - [`run`]: the JSON stages of [`crate::api`], exactly as the command line runs them
//!   (the same request gives the same bytes natively and in wasm).
//! - [`KeptBankHandle`] (`KeptBank` in JS): the policy bank a Web Worker keeps between
//!   its calls, explicit and owned by it, with [`LearnRequestHandle`] (`LearnRequest`),
//!   a `learn-options` request parsed once for the split fill across workers.
//! - [`WorldHandle`] (`World` in JS): a long-lived grid the page edits cell by cell,
//!   with the plan of its current state cached until the next edit. Results come back
//!   as typed arrays or plain objects; nothing keeps a view into wasm memory.
//!
//! No export panics on user input: each returns `Result<_, JsError>` with the core's
//! error message. `console_error_panic_hook` stays for the bugs that remain, and
//! [`has_panicked`] lets the page replace a dead module with an error panel.

use std::sync::atomic::{AtomicBool, Ordering};

use js_sys::{Float64Array, Uint8Array};
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::api;
use crate::error::Error;
use crate::grid::{Cell, Grid, Preset};
use crate::mdp::{Dynamics, Mdp};
use crate::plan::{Plan, PlanParams, Planner};

static PANICKED: AtomicBool = AtomicBool::new(false);

fn js_err(e: Error) -> JsError {
    JsError::new(&e.message())
}

#[wasm_bindgen(start)]
fn start() {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        PANICKED.store(true, Ordering::SeqCst);
        hook(info);
    }));
    console_error_panic_hook::set_once();
}

/// Whether a bug made the module panic (it must then be reloaded).
#[wasm_bindgen(js_name = hasPanicked)]
pub fn has_panicked() -> bool {
    PANICKED.load(Ordering::SeqCst)
}

/// Runs a JSON stage (`mdp`, `plan`, `demos`, …) on a JSON request string and returns
/// the JSON result string. Throws an `Error` with the message on bad input. Nothing
/// outlives the call (a caller that learns again keeps a `KeptBank` and runs through
/// it).
#[wasm_bindgen]
pub fn run(stage: &str, request: &str) -> Result<String, JsError> {
    api::run(stage, request).map_err(js_err)
}

/// Runs a JSON stage as `run` does, calling `onProgress(episodes)` while a long
/// experiment runs (see `KeptBank.runWithProgress`).
#[wasm_bindgen(js_name = runWithProgress)]
pub fn run_with_progress(
    stage: &str,
    request: &str,
    on_progress: js_sys::Function,
) -> Result<String, JsError> {
    KeptBankHandle::new().run_with_progress(stage, request, on_progress)
}

/// Solves `groups` of a `learn-options` request's goal MDPs; the packed rows as a
/// Uint8Array (another worker imports them with `LearnRequest.importGroups`). Reads
/// only the request's world and options, and keeps nothing.
#[wasm_bindgen(js_name = solveGoalGroups)]
pub fn solve_goal_groups(request: &str, groups: &[u32]) -> Result<Vec<u8>, JsError> {
    api::solve_goal_groups(request, groups).map_err(js_err)
}

/// The policy bank a caller keeps between its calls (`KeptBank` in JS; one per Web
/// Worker in the page): the stages that learn options reuse what it holds when it fits
/// and keep what they solve in it. Results are the same bytes as `run`'s; only the work
/// differs. It lives until the caller frees it (`free()`) or its worker ends.
#[wasm_bindgen(js_name = KeptBank)]
pub struct KeptBankHandle {
    kept: api::KeptBank,
}

impl Default for KeptBankHandle {
    fn default() -> Self {
        Self::new()
    }
}

#[wasm_bindgen(js_class = KeptBank)]
impl KeptBankHandle {
    /// An empty bank: the first call that learns options fills it.
    #[wasm_bindgen(constructor)]
    pub fn new() -> KeptBankHandle {
        KeptBankHandle {
            kept: api::KeptBank::new(),
        }
    }

    /// Runs a JSON stage as the free `run` does, with this bank.
    pub fn run(&mut self, stage: &str, request: &str) -> Result<String, JsError> {
        api::run_kept(&mut self.kept, stage, request).map_err(js_err)
    }

    /// Runs a JSON stage with this bank, calling `onProgress(episodes)` while a long
    /// experiment runs, with the episodes it has finished so far in this call (as each
    /// set's repetition ends, and within one after every ≈ 10⁶ primitive steps), so the
    /// worker can tell the page. A callback that throws is ignored; it must not call
    /// into the module.
    #[wasm_bindgen(js_name = runWithProgress)]
    pub fn run_with_progress(
        &mut self,
        stage: &str,
        request: &str,
        on_progress: js_sys::Function,
    ) -> Result<String, JsError> {
        let report = move |n: u64| {
            let _ = on_progress.call1(&JsValue::NULL, &JsValue::from_f64(n as f64));
        };
        api::run_reporting(&mut self.kept, stage, request, Box::new(report)).map_err(js_err)
    }

    /// Drops what the bank holds (the next call starts cold).
    pub fn clear(&mut self) {
        self.kept.clear();
    }

    /// While `on`, keeps the bank between calls whatever its size (a fill over several
    /// `importGroups` calls, then `run`, at 128²); off drops a bank too large to keep.
    pub fn hold(&mut self, on: bool) {
        self.kept.hold(on);
    }
}

/// A `learn-options` request parsed once (`LearnRequest` in JS), for the split fill:
/// `groups(bank)` are the goal groups still to solve, `solveGroups` solves some (here
/// or, through `solveGoalGroups`, in another worker), `importGroups(bank, …)` adds
/// their rows to the bank, and `run(bank)` gives the stage's result, the same bytes as
/// `run('learn-options', request)`.
#[wasm_bindgen(js_name = LearnRequest)]
pub struct LearnRequestHandle {
    request: api::LearnRequest,
}

#[wasm_bindgen(js_class = LearnRequest)]
impl LearnRequestHandle {
    /// Parses the request (every key, as the stage does; the demonstrations are
    /// generated here if none are given). Throws the stage's error on a bad request.
    #[wasm_bindgen(constructor)]
    pub fn new(request: &str) -> Result<LearnRequestHandle, JsError> {
        Ok(LearnRequestHandle {
            request: api::LearnRequest::parse(request).map_err(js_err)?,
        })
    }

    /// The goal groups the stage would still solve with `bank`, ascending, as a
    /// Uint32Array.
    pub fn groups(&self, bank: &mut KeptBankHandle) -> Result<Vec<u32>, JsError> {
        self.request.groups(&mut bank.kept).map_err(js_err)
    }

    /// Solves `groups` (ascending, distinct); the packed rows as a Uint8Array.
    #[wasm_bindgen(js_name = solveGroups)]
    pub fn solve_groups(&self, groups: &[u32]) -> Result<Vec<u8>, JsError> {
        self.request.solve_groups(groups).map_err(js_err)
    }

    /// Imports packed rows of `groups` (from `solveGroups` or `solveGoalGroups` of the
    /// same request) into `bank`.
    #[wasm_bindgen(js_name = importGroups)]
    pub fn import_groups(
        &self,
        bank: &mut KeptBankHandle,
        groups: &[u32],
        rows: &[u8],
    ) -> Result<(), JsError> {
        self.request
            .import_groups(&mut bank.kept, groups, rows)
            .map_err(js_err)
    }

    /// The `learn-options` result (JSON text), learned with `bank`.
    pub fn run(&self, bank: &mut KeptBankHandle) -> Result<String, JsError> {
        self.request.result(&mut bank.kept).map_err(js_err)
    }
}

/// The stage names `run` accepts.
#[wasm_bindgen]
pub fn stages() -> Vec<String> {
    api::STAGES.iter().map(|s| s.name.to_string()).collect()
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// A grid the page edits, with its MDP and plan cached until the next edit.
#[wasm_bindgen(js_name = World)]
pub struct WorldHandle {
    grid: Grid,
    dynamics: Dynamics,
    params: PlanParams,
    cache: Option<(Mdp, Plan)>,
}

impl WorldHandle {
    fn edited(&mut self) {
        self.cache = None;
    }

    fn solved(&mut self) -> Result<&(Mdp, Plan), JsError> {
        if self.cache.is_none() {
            let mdp = Mdp::new(&self.grid, self.dynamics).map_err(js_err)?;
            let plan = Planner::solve(&mdp, &self.params).map_err(js_err)?;
            self.cache = Some((mdp, plan));
        }
        Ok(self.cache.as_ref().expect("just filled"))
    }
}

#[wasm_bindgen(js_class = World)]
impl WorldHandle {
    /// A world from a preset name (`four-rooms-pond`, …) at `width` × `height` (0 × 0:
    /// the preset's default size; four rooms scale), `seed` for the maze.
    #[wasm_bindgen(js_name = fromPreset)]
    pub fn from_preset(
        name: &str,
        width: u32,
        height: u32,
        seed: f64,
    ) -> Result<WorldHandle, JsError> {
        let preset = Preset::from_name(name).map_err(js_err)?;
        let size = if width == 0 && height == 0 {
            None
        } else {
            Some((width as usize, height as usize))
        };
        if let Some((w, h)) = size {
            Grid::new(w, h).map_err(js_err)?;
        }
        let seed = checked_seed(seed)?;
        Ok(Self::with_grid(preset.grid(size, seed).map_err(js_err)?))
    }

    /// The hand-made subgoals H that come with a preset at a size (0 × 0: its default
    /// size), as flat [row, col, row, col, …]: the four hallways of four rooms.
    #[wasm_bindgen(js_name = presetSubgoals)]
    pub fn preset_subgoals(name: &str, width: u32, height: u32) -> Result<Vec<u32>, JsError> {
        let preset = Preset::from_name(name).map_err(js_err)?;
        let size = (width != 0 || height != 0).then_some((width as usize, height as usize));
        Ok(preset
            .hand_subgoals(size)
            .iter()
            .flat_map(|c| [c.row as u32, c.col as u32])
            .collect())
    }

    /// A world from an ASCII map (`#` wall, `~` pond, `.` free, `G` destination).
    #[wasm_bindgen(js_name = fromAscii)]
    pub fn from_ascii(text: &str) -> Result<WorldHandle, JsError> {
        Ok(Self::with_grid(Grid::from_ascii(text).map_err(js_err)?))
    }

    fn with_grid(grid: Grid) -> WorldHandle {
        WorldHandle {
            grid,
            dynamics: Dynamics::default(),
            params: PlanParams::default(),
            cache: None,
        }
    }

    #[wasm_bindgen(getter)]
    pub fn width(&self) -> u32 {
        self.grid.width() as u32
    }

    #[wasm_bindgen(getter)]
    pub fn height(&self) -> u32 {
        self.grid.height() as u32
    }

    /// The cells, row-major: 0 free, 1 wall, 2 pond.
    pub fn cells(&self) -> Uint8Array {
        let codes: Vec<u8> = self.grid.cells().iter().map(|&c| c as u8).collect();
        Uint8Array::from(&codes[..])
    }

    /// The destination as `[row, col]`.
    pub fn destination(&self) -> Vec<u32> {
        let d = self.grid.destination();
        vec![d.row as u32, d.col as u32]
    }

    /// Sets a cell to 0 free, 1 wall or 2 pond. Returns whether anything changed.
    #[wasm_bindgen(js_name = setCell)]
    pub fn set_cell(&mut self, row: i32, col: i32, code: u32) -> Result<bool, JsError> {
        let at = self
            .grid
            .checked_coord(row as i64, col as i64)
            .map_err(js_err)?;
        let cell = Cell::from_code(code).map_err(js_err)?;
        if self.grid.cell(at).map_err(js_err)? == cell {
            return Ok(false);
        }
        self.grid.set_cell(at, cell).map_err(js_err)?;
        self.edited();
        Ok(true)
    }

    /// Replaces every cell at once (row-major codes 0 free, 1 wall, 2 pond; the
    /// destination's cell must not be a wall). All or nothing: on error nothing changes.
    #[wasm_bindgen(js_name = setCells)]
    pub fn set_cells(&mut self, codes: &[u8]) -> Result<(), JsError> {
        let (w, h) = (self.grid.width(), self.grid.height());
        if codes.len() != w * h {
            return Err(js_err(Error::InvalidRequest(format!(
                "setCells needs {} codes for the {w}×{h} grid, got {}",
                w * h,
                codes.len()
            ))));
        }
        let mut grid = self.grid.clone();
        let dest = grid.destination();
        for (i, &code) in codes.iter().enumerate() {
            let cell = Cell::from_code(code as u32).map_err(js_err)?;
            let at = grid.coord(i);
            if at == dest {
                if cell == Cell::Wall {
                    return Err(js_err(Error::DestinationCell {
                        what: "a wall",
                        hint: "move the destination first",
                    }));
                }
                continue;
            }
            grid.set_cell(at, cell).map_err(js_err)?;
        }
        self.grid = grid;
        self.edited();
        Ok(())
    }

    /// Moves the destination (onto a free or pond cell; a pond becomes free).
    #[wasm_bindgen(js_name = setDestination)]
    pub fn set_destination(&mut self, row: i32, col: i32) -> Result<(), JsError> {
        let at = self
            .grid
            .checked_coord(row as i64, col as i64)
            .map_err(js_err)?;
        if self.grid.cell(at).map_err(js_err)? == Cell::Pond {
            self.grid.set_cell(at, Cell::Free).map_err(js_err)?;
        }
        self.grid.set_destination(at).map_err(js_err)?;
        self.edited();
        Ok(())
    }

    /// Resizes, keeping the top-left part (refuses to cut off the destination); a
    /// walled-in world keeps its outer wall at the new edges (see `Grid::resize`).
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), JsError> {
        self.grid
            .resize(width as usize, height as usize)
            .map_err(js_err)?;
        self.edited();
        Ok(())
    }

    /// Replaces the grid with a preset's.
    #[wasm_bindgen(js_name = loadPreset)]
    pub fn load_preset(
        &mut self,
        name: &str,
        width: u32,
        height: u32,
        seed: f64,
    ) -> Result<(), JsError> {
        let fresh = Self::from_preset(name, width, height, seed)?;
        self.grid = fresh.grid;
        self.edited();
        Ok(())
    }

    /// Replaces the grid with an ASCII map's.
    #[wasm_bindgen(js_name = importAscii)]
    pub fn import_ascii(&mut self, text: &str) -> Result<(), JsError> {
        self.grid = Grid::from_ascii(text).map_err(js_err)?;
        self.edited();
        Ok(())
    }

    /// The grid as an ASCII map (one line per row).
    #[wasm_bindgen(js_name = exportAscii)]
    pub fn export_ascii(&self) -> String {
        self.grid.to_ascii()
    }

    /// Sets the dynamics: p_intended in [0, 1], γ in [0, 1), rewards finite.
    #[wasm_bindgen(js_name = setDynamics)]
    pub fn set_dynamics(
        &mut self,
        p_intended: f64,
        gamma: f64,
        free: f64,
        pond: f64,
        destination: f64,
    ) -> Result<(), JsError> {
        let mut d = Dynamics {
            p_intended,
            gamma,
            ..Dynamics::default()
        };
        d.rewards.free = free;
        d.rewards.pond = pond;
        d.rewards.destination = destination;
        d.validate().map_err(js_err)?;
        self.dynamics = d;
        self.edited();
        Ok(())
    }

    /// Number of states (non-wall cells).
    #[wasm_bindgen(js_name = stateCount)]
    pub fn state_count(&mut self) -> Result<u32, JsError> {
        Ok(self.solved()?.0.n_states() as u32)
    }

    /// Per cell (row-major, walls NaN): the optimal value V.
    pub fn values(&mut self) -> Result<Float64Array, JsError> {
        let cells = self.grid.width() * self.grid.height();
        let (mdp, plan) = self.solved()?;
        let mut out = vec![f64::NAN; cells];
        for (s, c) in mdp.coords().iter().enumerate() {
            out[c.row * mdp.width() + c.col] = plan.v[s];
        }
        Ok(Float64Array::from(&out[..]))
    }

    /// Per cell (row-major): the greedy action 0..4, 255 on walls and the destination.
    pub fn policy(&mut self) -> Result<Uint8Array, JsError> {
        let cells = self.grid.width() * self.grid.height();
        let (mdp, plan) = self.solved()?;
        let mut out = vec![255u8; cells];
        for (s, c) in mdp.coords().iter().enumerate() {
            if s != mdp.destination().idx() {
                out[c.row * mdp.width() + c.col] = plan.policy[s] as u8;
            }
        }
        Ok(Uint8Array::from(&out[..]))
    }

    /// Per cell (row-major): the optimal actions as a 4-bit mask (bit a for action a).
    pub fn optimal(&mut self) -> Result<Uint8Array, JsError> {
        let cells = self.grid.width() * self.grid.height();
        let (mdp, plan) = self.solved()?;
        let mut out = vec![0u8; cells];
        for (s, c) in mdp.coords().iter().enumerate() {
            if s != mdp.destination().idx() {
                out[c.row * mdp.width() + c.col] = plan.optimal[s].0;
            }
        }
        Ok(Uint8Array::from(&out[..]))
    }

    /// Sweeps, residual and convergence of the cached plan, as a plain object.
    #[wasm_bindgen(js_name = planInfo)]
    pub fn plan_info(&mut self) -> Result<JsValue, JsError> {
        let (mdp, plan) = self.solved()?;
        let info = serde_json::json!({
            "n_states": mdp.n_states(),
            "sweeps": plan.sweeps,
            "residual": plan.residual,
            "relative_residual": plan.relative_residual,
            "converged": plan.converged,
        });
        info.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
            .map_err(|e| JsError::new(&e.to_string()))
    }
}

fn checked_seed(seed: f64) -> Result<u64, JsError> {
    if seed.is_finite() && seed >= 0.0 && seed.fract() == 0.0 && seed <= crate::rng::MAX_SEED as f64
    {
        Ok(seed as u64)
    } else {
        Err(js_err(Error::param_f64(
            "seed",
            seed,
            "must be an integer between 0 and 2^53 − 1 = 9007199254740991",
        )))
    }
}

/// Runs a benchmark kernel `reps` times (see `crate::bench::kernel_kept`; `bank` is the
/// one `learn-all-warm` keeps between calls); JS does the timing.
/// Only in builds with the `bench` feature (`scripts/build-wasm.sh --bench`): the page's
/// module leaves the kernels out.
#[cfg(feature = "bench")]
#[wasm_bindgen(js_name = benchKernel)]
pub fn bench_kernel(
    kernel: &str,
    grid: &str,
    reps: u32,
    bank: &mut KeptBankHandle,
) -> Result<f64, JsError> {
    crate::bench::kernel_kept(kernel, grid, reps, &mut bank.kept).map_err(js_err)
}

/// The page's link codec in the core (`LinkCodec` in JS; feature `link`, in the page's
/// first module): what the page reads and writes its links with (`www/link.js`).
/// `LinkCodec.fromTable(table)` holds the page's own table (`www/schema.js` `pageSchema`
/// of the first module's schema with the second's patch, so every set and method: the
/// fields a link reads, which `tests/node/link.mjs` checks equal the core's table);
/// `new LinkCodec()` the table of this core (`src/link`), in the builds with every stage.
/// `decode(fragment)` returns the page's state object (`cells` a Uint8Array) or `null`
/// for an empty fragment, and throws an `Error` named `LinkError` with the page's
/// message; `encode(state)` returns the fragment text (no `#`).
#[cfg(feature = "link")]
#[wasm_bindgen(js_name = LinkCodec)]
pub struct LinkCodecHandle {
    table: crate::link::Table,
}

#[cfg(feature = "link")]
#[wasm_bindgen(js_class = LinkCodec)]
impl LinkCodecHandle {
    /// The codec with this core's table: only where the core has every stage (the page's
    /// first module alone would leave the second's sets and methods out of the table).
    #[cfg(feature = "all-stages")]
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<LinkCodecHandle, JsError> {
        Ok(LinkCodecHandle {
            table: crate::link::Table::core().map_err(js_err)?,
        })
    }

    /// The codec with the page's table (the object `pageSchema` returns): its
    /// parameters (key, name, type, label, default, range, choices), limits and moves,
    /// all the codec reads. Fails, naming the field, on a table that lacks one.
    #[wasm_bindgen(js_name = fromTable)]
    pub fn from_table(table: &JsValue) -> Result<LinkCodecHandle, JsError> {
        Ok(LinkCodecHandle {
            table: link_js::table_from_js(table).map_err(|m| JsError::new(&m))?,
        })
    }

    /// Fragment text (with or without `#`) → the page's state object, or null.
    pub fn decode(&self, fragment: &str) -> Result<JsValue, JsValue> {
        match crate::link::decode(&self.table, fragment) {
            Ok(Some(s)) => Ok(link_js::state_to_js(&self.table, &s)),
            Ok(None) => Ok(JsValue::NULL),
            Err(e) => Err(link_js::link_error(&e.0)),
        }
    }

    /// The page's state object → fragment text (no `#`).
    pub fn encode(&self, state: &JsValue) -> Result<String, JsValue> {
        let s = link_js::state_from_js(&self.table, state).map_err(|m| link_js::link_error(&m))?;
        crate::link::encode(&self.table, &s).map_err(|e| link_js::link_error(&e.0))
    }

    /// The table as JSON (what `options-playground link table` prints), for the cross
    /// test (`tests/node/link.mjs`); not in the page's module (7 KB it does not need).
    #[cfg(feature = "all-stages")]
    pub fn table(&self) -> String {
        self.table.to_json().to_string()
    }
}

/// JS values ↔ link states, for [`LinkCodecHandle`].
#[cfg(feature = "link")]
mod link_js {
    use js_sys::{Array, Object, Reflect, Uint8Array};
    use wasm_bindgen::{JsCast, JsValue};

    use crate::link::{HandDemo, Kind, Limits, Param, State, Table, Val};

    pub fn link_error(msg: &str) -> JsValue {
        let e = js_sys::Error::new(msg);
        e.set_name("LinkError");
        e.into()
    }

    fn set(o: &Object, k: &str, v: JsValue) {
        let _ = Reflect::set(o, &JsValue::from_str(k), &v);
    }

    fn get(o: &JsValue, k: &str) -> JsValue {
        Reflect::get(o, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED)
    }

    fn pair(rc: [usize; 2]) -> JsValue {
        Array::of2(&(rc[0] as f64).into(), &(rc[1] as f64).into()).into()
    }

    fn strings(l: &[String]) -> JsValue {
        l.iter()
            .map(|x| JsValue::from_str(x))
            .collect::<Array>()
            .into()
    }

    pub fn state_to_js(table: &Table, s: &State) -> JsValue {
        let o = Object::new();
        set(&o, "width", (s.width as f64).into());
        set(&o, "height", (s.height as f64).into());
        set(&o, "cells", Uint8Array::from(&s.cells[..]).into());
        set(&o, "destination", pair(s.destination));
        set(
            &o,
            "subgoals",
            s.subgoals
                .iter()
                .map(|&rc| pair(rc))
                .collect::<Array>()
                .into(),
        );
        let demos: Array = s
            .hand_demos
            .iter()
            .map(|d| {
                let x = Object::new();
                set(&x, "start", pair(d.start));
                set(
                    &x,
                    "actions",
                    d.actions
                        .iter()
                        .map(|&a| JsValue::from(a as f64))
                        .collect::<Array>()
                        .into(),
                );
                JsValue::from(x)
            })
            .collect();
        set(&o, "handDemos", demos.into());
        for (key, list) in [("testGoals", &s.test_goals), ("waypoints", &s.waypoints)] {
            set(
                &o,
                key,
                list.iter().map(|&rc| pair(rc)).collect::<Array>().into(),
            );
        }
        let params = Object::new();
        for (p, v) in table.params.iter().zip(&s.params) {
            let js = match v {
                Val::Num(x) => JsValue::from_f64(*x),
                Val::Bool(b) => JsValue::from_bool(*b),
                Val::Text(t) => JsValue::from_str(t),
                Val::List(l) => strings(l),
                Val::Undefined => JsValue::UNDEFINED,
            };
            set(&params, &p.name, js);
        }
        set(&o, "params", params.into());
        o.into()
    }

    fn whole(v: &JsValue, what: &str) -> Result<usize, String> {
        v.as_f64()
            .filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x <= 1e9)
            .map(|x| x as usize)
            .ok_or_else(|| format!("{what}: expected a whole number ≥ 0"))
    }

    fn rc(v: &JsValue, what: &str) -> Result<[usize; 2], String> {
        if !Array::is_array(v) {
            return Err(format!("{what}: expected [row, col]"));
        }
        let a: &Array = v.unchecked_ref();
        Ok([whole(&a.get(0), what)?, whole(&a.get(1), what)?])
    }

    fn list(v: &JsValue, what: &str) -> Result<Array, String> {
        if v.is_undefined() || v.is_null() {
            return Ok(Array::new());
        }
        if !Array::is_array(v) && !v.is_instance_of::<Uint8Array>() {
            return Err(format!("{what}: expected a list"));
        }
        Ok(Array::from(v))
    }

    /// A parameter's JS value as a [`Val`] of its kind (undefined: none).
    fn value(x: &JsValue, p: &Param) -> Result<Val, String> {
        if x.is_undefined() {
            return Ok(Val::Undefined);
        }
        match p.kind {
            Kind::Int | Kind::Float => x.as_f64().map(Val::Num),
            Kind::Bool => x.as_bool().map(Val::Bool),
            Kind::Enum => x.as_string().map(Val::Text),
            Kind::Multi => Array::is_array(x)
                .then(|| {
                    Array::from(x)
                        .iter()
                        .map(|s| s.as_string())
                        .collect::<Option<Vec<_>>>()
                })
                .flatten()
                .map(Val::List),
        }
        .ok_or_else(|| {
            format!(
                "{} ({}): not a value of type {}",
                p.label,
                p.key,
                p.kind.name()
            )
        })
    }

    /// The page's table (`pageSchema`'s object) as the codec's: what a link reads. The
    /// request paths, sets and stages (`requests`'s) stay empty: the page builds its
    /// requests itself.
    pub fn table_from_js(t: &JsValue) -> Result<Table, String> {
        let bad = |what: &str| format!("the page's table has no {what}");
        let text = |o: &JsValue, k: &str| get(o, k).as_string().ok_or_else(|| bad(k));
        let num = |o: &JsValue, k: &str| get(o, k).as_f64().ok_or_else(|| bad(k));
        let array = |k: &str| {
            let v = get(t, k);
            Array::is_array(&v)
                .then(|| Array::from(&v))
                .ok_or_else(|| bad(k))
        };
        let (ps, ms) = (array("params")?, array("moves")?);
        let mut params = Vec::new();
        for p in ps.iter() {
            let kind = Kind::named(&text(&p, "type")?).ok_or_else(|| bad("known type"))?;
            let options = list(&get(&p, "options"), "options")?
                .iter()
                .map(|o| o.as_string().ok_or_else(|| bad("text options")))
                .collect::<Result<_, _>>()?;
            let mut q = Param {
                key: text(&p, "key")?,
                name: text(&p, "name")?,
                path: None,
                or: Vec::new(),
                also: Vec::new(),
                send: true,
                paper_own: false,
                when: Vec::new(),
                kind,
                label: text(&p, "label")?,
                def: Val::Undefined,
                min: get(&p, "min").as_f64().unwrap_or(f64::NAN),
                max: get(&p, "max").as_f64().unwrap_or(f64::NAN),
                min_open: get(&p, "minOpen").as_bool().unwrap_or(false),
                max_open: get(&p, "maxOpen").as_bool().unwrap_or(false),
                options,
            };
            q.def = value(&get(&p, "def"), &q)?;
            params.push(q);
        }
        let l = get(t, "limits");
        let size = |k: &str| whole(&get(&l, k), k);
        let moves = ms
            .iter()
            .map(|m| {
                let a = Array::from(&m);
                match (a.get(0).as_f64(), a.get(1).as_f64()) {
                    (Some(r), Some(c)) => Ok([r as i64, c as i64]),
                    _ => Err(bad("moves [Δrow, Δcol]")),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        if moves.len() != 4 {
            return Err(bad("four moves"));
        }
        Ok(Table {
            params,
            limits: Limits {
                max_fragment: size("maxFragment")?,
                max_subgoals: size("maxSubgoals")?,
                max_test_goals: size("maxTestGoals")?,
                max_waypoints: size("maxWaypoints")?,
                max_hand_demos: size("maxHandDemos")?,
                max_hand_steps: size("maxHandSteps")?,
                max_seed: num(&l, "maxSeed")?,
                min_side: size("minSide")?,
                max_side: size("maxSide")?,
            },
            moves,
            sets: Vec::new(),
            method_sets: Vec::new(),
            stages: Default::default(),
        })
    }

    pub fn state_from_js(table: &Table, v: &JsValue) -> Result<State, String> {
        if !v.is_object() {
            return Err("the state is not an object".into());
        }
        let cells = list(&get(v, "cells"), "cells")?
            .iter()
            .map(|c| whole(&c, "cells").map(|c| c.min(255) as u8))
            .collect::<Result<Vec<u8>, String>>()?;
        let subgoals = list(&get(v, "subgoals"), "subgoals")?
            .iter()
            .map(|x| rc(&x, "subgoals"))
            .collect::<Result<_, _>>()?;
        let pairs = |key: &str| -> Result<Vec<[usize; 2]>, String> {
            list(&get(v, key), key)?
                .iter()
                .map(|x| rc(&x, key))
                .collect()
        };
        let (test_goals, waypoints) = (pairs("testGoals")?, pairs("waypoints")?);
        let mut hand_demos = Vec::new();
        for d in list(&get(v, "handDemos"), "handDemos")?.iter() {
            let actions = list(&get(&d, "actions"), "handDemos actions")?
                .iter()
                .map(|a| whole(&a, "handDemos actions").map(|a| a.min(255) as u8))
                .collect::<Result<_, _>>()?;
            hand_demos.push(HandDemo {
                start: rc(&get(&d, "start"), "handDemos start")?,
                actions,
            });
        }
        let ps = get(v, "params");
        let mut params = Vec::new();
        for p in &table.params {
            params.push(value(&get(&ps, &p.name), p)?);
        }
        Ok(State {
            width: whole(&get(v, "width"), "width")?,
            height: whole(&get(v, "height"), "height")?,
            cells,
            destination: rc(&get(v, "destination"), "destination")?,
            subgoals,
            hand_demos,
            test_goals,
            waypoints,
            params,
        })
    }
}
