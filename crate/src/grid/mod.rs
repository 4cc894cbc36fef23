//! The paper's grid (Figures 2 to 5) regenerated natively (`pushwork reproduce`), with CSVs, SVG
//! figures (`figures`) and a markdown report ([`report`]) that sets each claim beside what was
//! measured. Native only.

mod cell;
mod drawn;
mod figures;
mod report;

pub use self::cell::{finished, run_cell, Budget, Cell, Run};
pub use self::drawn::{
    drawn_csv, drawn_frontier, load_aware, parse_drawn, read_drawn, DrawnPoint, AWARE_POLICIES, DRAWN_HEADER,
    DRAWN_SCENE_SEED,
};
pub use self::figures::{figure_alpha, figure_curves, figure_drawn, figure_frontier, figure_heavy};
pub use self::report::{
    load_average, parse_sessions, parse_summary, read_sessions, report, report_from_tables, sessions_csv,
    summary_csv, Row, Session, SESSIONS_HEADER, SUMMARY_HEADER,
};

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::Error;
use crate::io::{create_dir_all, write_atomically};

/// Runs the grid into `out`: policies and results per cell in `out/runs`, `summary.csv`,
/// `curves.csv`, five SVG figures and `report.md`. A cell whose result file is already there
/// (from an earlier run with the same budget) is not run again, so a grid that stopped half way
/// resumes where it stopped. A run that trained any cell adds itself to `sessions.csv` (its wall
/// time, the cells it trained, the machine's cores and load, then `note`), which the report states.
/// `aware` is the folder of the budget-conditioned policies of the frontier over drawn scenes
/// ([`drawn_frontier`]), read before any cell trains.
pub fn reproduce(
    budget: &Budget,
    out: &Path,
    quiet: bool,
    note: Option<&str>,
    aware: &Path,
) -> Result<PathBuf, Error> {
    let aware = load_aware(aware)?;
    let runs_dir = out.join("runs");
    create_dir_all(&runs_dir)?;
    let started = Instant::now();
    let load_at_start = report::load_average();
    let cells = budget.cells();
    let total = cells.len();
    let bar =
        if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(total as u64) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("reproduce [{bar:30}] {pos}/{len} runs {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // Cells are independent and deterministic: spread them over the cores.
    #[cfg(feature = "parallel")]
    use rayon::prelude::*;
    #[cfg(feature = "parallel")]
    let iter = cells.par_iter();
    #[cfg(not(feature = "parallel"))]
    let iter = cells.iter();
    // Each result, and whether this run trained it (false: finished earlier).
    let results: Vec<Result<(Run, bool), Error>> = iter
        .map(|cell| {
            let r = match finished(cell, budget, &runs_dir) {
                Some(run) => Ok((run, false)),
                None => run_cell(cell, budget, &runs_dir).map(|run| (run, true)),
            };
            if let Ok((run, _)) = &r {
                bar.set_message(format!("{}: success {:.2}", cell.name(), run.report.success_rate));
            }
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let trained = results.iter().filter(|(_, trained)| *trained).count();
    let runs: Vec<Run> = results.into_iter().map(|(run, _)| run).collect();
    let session = Session::on_this_machine(started.elapsed().as_secs_f64(), trained, load_at_start, note);
    finish(&runs, budget, out, &session, &aware)
}

/// Writes the grid's tables, figures and report from its finished cells (as [`reproduce`] does
/// at its end; a runner that spreads the cells elsewhere, e.g. over a Ray cluster, calls this
/// with what came back). `session` is added to `sessions.csv` if it trained any cell. The
/// frontier over drawn scenes is evaluated from `aware` ([`load_aware`]).
pub fn finish(
    runs: &[Run],
    budget: &Budget,
    out: &Path,
    session: &Session,
    aware: &[(&'static str, crate::io::PolicyFile)],
) -> Result<PathBuf, Error> {
    create_dir_all(out)?;
    let drawn = write_drawn_frontier(budget, out, aware)?;
    let rows: Vec<Row> = runs.iter().map(Row::of).collect();
    let mut sessions = report::read_sessions(out)?;
    if session.runs > 0 {
        sessions.push(session.clone());
        write_atomically(&out.join("sessions.csv"), report::sessions_csv(&sessions).as_bytes())?;
    }
    write_atomically(&out.join("summary.csv"), report::summary_csv(&rows).as_bytes())?;
    write_curves(runs, out)?;
    figures::figure_curves(runs, "friction", &out.join("fig2_friction.svg")).map_err(plot_err)?;
    figures::figure_curves(runs, "mass", &out.join("fig3_mass.svg")).map_err(plot_err)?;
    figures::figure_alpha(runs, &out.join("fig4_alpha.svg")).map_err(plot_err)?;
    figures::figure_heavy(runs, budget, &out.join("fig5_heavy.svg")).map_err(plot_err)?;
    figures::figure_frontier(runs, &out.join("fig6_frontier.svg")).map_err(plot_err)?;
    let path = out.join("report.md");
    write_atomically(&path, report::report(&rows, budget, &sessions, &drawn).as_bytes())?;
    Ok(path)
}

/// Evaluates the frontier over drawn scenes and writes `drawn_frontier.csv` and
/// `fig7_drawn_frontier.svg` into `out` (nothing when the budget draws no scenes).
fn write_drawn_frontier(
    budget: &Budget,
    out: &Path,
    aware: &[(&'static str, crate::io::PolicyFile)],
) -> Result<Vec<DrawnPoint>, Error> {
    let drawn = drawn_frontier(aware, budget)?;
    if !drawn.is_empty() {
        write_atomically(&out.join("drawn_frontier.csv"), drawn_csv(&drawn).as_bytes())?;
        figures::figure_drawn(&drawn, &out.join("fig7_drawn_frontier.svg")).map_err(plot_err)?;
    }
    Ok(drawn)
}

/// Evaluates only the frontier over drawn scenes into `out`, training nothing, then rewrites
/// the report from the tables there (`pushwork reproduce --drawn-only`: a finished grid's
/// folder, e.g. docs/results, gains or refreshes Figure 7 and its section).
pub fn redraw_frontier(budget: &Budget, out: &Path, aware: &Path) -> Result<PathBuf, Error> {
    let aware = load_aware(aware)?;
    create_dir_all(out)?;
    write_drawn_frontier(budget, out, &aware)?;
    rewrite_report(budget, out)
}

/// Rewrites `out/report.md` from `out/summary.csv` and `out/sessions.csv` alone, training nothing
/// (`pushwork reproduce --report-only`): the report a finished grid wrote, byte for byte.
pub fn rewrite_report(budget: &Budget, out: &Path) -> Result<PathBuf, Error> {
    let path = out.join("report.md");
    write_atomically(&path, report_from_tables(out, budget)?.as_bytes())?;
    Ok(path)
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Parse { what: "figure", message: e.to_string() }
}

fn write_curves(runs: &[Run], out: &Path) -> Result<(), Error> {
    let mut curves =
        String::from("task,variant,energy_budget,index,update,global_step,success_rate,success_energy,mean_return,multiplier\n");
    for r in runs {
        for s in &r.history {
            let _ = writeln!(
                curves,
                "{},{},{},{},{},{},{},{},{},{}",
                r.cell.task,
                r.cell.variant.name(),
                budget_field(&r.cell),
                r.cell.index,
                s.update,
                s.global_step,
                s.success_rate,
                s.success_energy,
                s.mean_return,
                s.lagrange_multiplier
            );
        }
    }
    write_atomically(&out.join("curves.csv"), curves.as_bytes())
}

fn budget_field(cell: &Cell) -> String {
    cell.energy_budget.map(|b| b.to_string()).unwrap_or_default()
}
