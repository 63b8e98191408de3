//! The files the long stages write on the command line (`experiment` and `paper` with
//! `out_dir`, the sweeps): a checked file stem, the output folder, and each
//! experiment's CSV and SVG. In wasm there is no folder: [`output_dir`] refuses.

use crate::error::{Error, Result};
use crate::experiment::Results;

/// A file stem from a request: 1 to 64 letters, digits, `-`, `_` or `.`, not starting
/// with `.` (so it cannot leave the folder or hide).
pub(super) fn file_stem(n: String) -> Result<String> {
    let ok = (1..=64).contains(&n.len())
        && !n.starts_with('.')
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if ok {
        Ok(n)
    } else {
        Err(Error::InvalidRequest(format!(
            "name {n:?} is not a file name: use 1 to 64 letters, digits, '-', '_' or '.', not starting with '.'"
        )))
    }
}

/// The folder a request names for its files, created (before any long run starts, so a
/// bad path fails at once).
#[cfg(not(target_arch = "wasm32"))]
pub(super) fn output_dir(dir: &str) -> Result<std::path::PathBuf> {
    let path = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&path)
        .map_err(|e| Error::InvalidRequest(format!("cannot create {}: {e}", path.display())))?;
    Ok(path)
}

#[cfg(target_arch = "wasm32")]
pub(super) fn output_dir(_dir: &str) -> Result<std::path::PathBuf> {
    Err(Error::InvalidRequest(
        "\"out_dir\" writes files: run this from the command line (in the browser, leave out_dir out)".into(),
    ))
}

/// Writes `<stem>.csv` and `<stem>.svg` (titled `title`) under `dir`; returns their paths.
#[cfg(not(target_arch = "wasm32"))]
pub(super) fn write_plots(
    dir: &std::path::Path,
    stem: &str,
    results: &Results,
    title: &str,
) -> Result<Vec<String>> {
    use crate::experiment::plot;
    let io = |path: &std::path::Path, e: std::io::Error| {
        Error::InvalidRequest(format!("cannot write {}: {e}", path.display()))
    };
    let csv_path = dir.join(format!("{stem}.csv"));
    std::fs::write(&csv_path, plot::csv(results)).map_err(|e| io(&csv_path, e))?;
    let svg_path = dir.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, plot::svg(results, title)).map_err(|e| io(&svg_path, e))?;
    Ok(vec![
        csv_path.display().to_string(),
        svg_path.display().to_string(),
    ])
}

/// In wasm there is no folder to write to ([`output_dir`] refuses first), and the plot
/// code stays out of the module.
#[cfg(target_arch = "wasm32")]
pub(super) fn write_plots(
    _dir: &std::path::Path,
    _stem: &str,
    _results: &Results,
    _title: &str,
) -> Result<Vec<String>> {
    output_dir("").map(|_| Vec::new())
}
