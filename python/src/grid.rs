//! The grid's cell-level API (`pushwork::grid`) for the Ray runner (`pushwork/grid.py`): the
//! cells of a budget, one cell run (the Rust trainer and evaluation, the GIL released) writing
//! its policy and result files, whether a cell is finished, and the tables, figures and report of
//! the finished cells.

use std::path::Path;

use pyo3::prelude::*;

use pushwork::grid::{Budget, Cell};
use pushwork::Error;

use crate::{from_json, json_err, to_py};

fn budget_from(text: &str) -> PyResult<Budget> {
    from_json("grid budget", text)
}

fn cell_from(text: &str) -> PyResult<Cell> {
    from_json("grid cell", text)
}

/// A named budget (`quick`, `full`, `frontier`, `frontier-quick`) as JSON text.
#[pyfunction]
fn grid_budget_json(name: &str) -> PyResult<String> {
    let b = match name {
        "quick" => Budget::quick(),
        "full" => Budget::full(),
        "frontier" => Budget::full().frontier_only(),
        "frontier-quick" => Budget::quick().frontier_only(),
        _ => return Err(to_py(Error::UnknownName { what: "grid budget", name: name.to_string() })),
    };
    serde_json::to_string(&b).map_err(|e| json_err("grid budget", e))
}

/// The cells of a budget, in the grid's order, as `(name, cell JSON)` pairs.
#[pyfunction]
fn grid_cells(budget_json: &str) -> PyResult<Vec<(String, String)>> {
    let b = budget_from(budget_json)?;
    b.cells()
        .iter()
        .map(|c| Ok((c.name(), serde_json::to_string(c).map_err(|e| json_err("grid cell", e))?)))
        .collect()
}

/// Whether a cell finished earlier with this budget (its policy and result files are in `runs`).
#[pyfunction]
fn grid_finished(cell_json: &str, budget_json: &str, runs: &str) -> PyResult<bool> {
    let (c, b) = (cell_from(cell_json)?, budget_from(budget_json)?);
    Ok(pushwork::grid::finished(&c, &b, Path::new(runs)).is_some())
}

/// Trains and evaluates one cell with the GIL released, writing its policy file and then its
/// result file into `runs`. Returns the greedy success rate of its evaluation.
#[pyfunction]
fn grid_run_cell(py: Python<'_>, cell_json: &str, budget_json: &str, runs: &str) -> PyResult<f64> {
    let (c, b) = (cell_from(cell_json)?, budget_from(budget_json)?);
    pushwork::io::create_dir_all(Path::new(runs)).map_err(to_py)?;
    let runs = runs.to_string();
    let run = py.detach(|| pushwork::grid::run_cell(&c, &b, Path::new(&runs))).map_err(to_py)?;
    Ok(run.report.success_rate)
}

/// Writes `summary.csv`, `curves.csv`, the figures and `report.md` into `out` from the finished
/// cells in `out/runs` (every cell of the budget must be finished), after adding this session
/// (`secs` of wall time, `trained` cells, on `machine`) to `sessions.csv` if it trained any;
/// the frontier over drawn scenes from the budget-conditioned policies in the folder `aware`.
/// Returns the report's path.
#[pyfunction]
fn grid_finish(
    py: Python<'_>,
    budget_json: &str,
    out: &str,
    secs: f64,
    trained: usize,
    machine: &str,
    aware: &str,
) -> PyResult<String> {
    let b = budget_from(budget_json)?;
    let aware = pushwork::grid::load_aware(Path::new(aware)).map_err(to_py)?;
    let out = Path::new(out).to_path_buf();
    let runs_dir = out.join("runs");
    let mut runs = Vec::new();
    let mut missing = Vec::new();
    for c in b.cells() {
        match pushwork::grid::finished(&c, &b, &runs_dir) {
            Some(r) => runs.push(r),
            None => missing.push(c.name()),
        }
    }
    if !missing.is_empty() {
        return Err(to_py(Error::invalid(
            "runs",
            format!(
                "{} cells are not finished ({}): rerun the grid to run them",
                missing.len(),
                missing.join(", ")
            ),
        )));
    }
    let session =
        pushwork::grid::Session { seconds: secs, runs: trained, machine: machine.replace(['\n', '\r'], " ") };
    let path = py.detach(|| pushwork::grid::finish(&runs, &b, &out, &session, &aware)).map_err(to_py)?;
    Ok(path.display().to_string())
}

/// Checks that the folder `aware` holds the budget-conditioned policies of the frontier over
/// drawn scenes (friction-aware.json, mass-aware.json), so that a grid fails before it trains.
#[pyfunction]
fn grid_check_aware(aware: &str) -> PyResult<()> {
    pushwork::grid::load_aware(Path::new(aware)).map(|_| ()).map_err(to_py)
}

/// Adds the grid functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(grid_budget_json, m)?)?;
    m.add_function(wrap_pyfunction!(grid_cells, m)?)?;
    m.add_function(wrap_pyfunction!(grid_finished, m)?)?;
    m.add_function(wrap_pyfunction!(grid_run_cell, m)?)?;
    m.add_function(wrap_pyfunction!(grid_finish, m)?)?;
    m.add_function(wrap_pyfunction!(grid_check_aware, m)?)?;
    Ok(())
}
