//! The paper's grid (Figures 2 to 5) regenerated natively (`pushwork reproduce`), with CSVs, SVG
//! figures ([`figures`]) and a markdown report that sets each claim beside what was measured.
//! Native only.

pub mod cell;
pub mod figures;

pub use self::cell::{finished, run_cell, Budget, Cell, Run};

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::Error;
use crate::eval::{median, EvalReport};
use crate::io::fs::{create_dir_all, write_atomically};
use crate::task::cost::CostVariant;
use crate::train::training_shaping;

/// Runs the grid into `out`: policies and results per cell in `out/runs`, `summary.csv`,
/// `curves.csv`, five SVG figures and `report.md`. A cell whose result file is already there
/// (from an earlier run with the same budget) is not run again, so a grid that stopped half way
/// resumes where it stopped.
pub fn reproduce(budget: &Budget, out: &Path, quiet: bool) -> Result<PathBuf, Error> {
    let runs_dir = out.join("runs");
    create_dir_all(&runs_dir)?;
    let started = Instant::now();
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
    let results: Vec<Result<Run, Error>> = iter
        .map(|cell| {
            let r = match finished(cell, budget, &runs_dir) {
                Some(run) => Ok(run),
                None => run_cell(cell, budget, &runs_dir),
            };
            if let Ok(run) = &r {
                bar.set_message(format!("{}: success {:.2}", cell.name(), run.report.success_rate));
            }
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    finish(&runs, budget, out, started.elapsed().as_secs_f64())
}

/// Writes the grid's tables, figures and report from its finished cells (as [`reproduce`] does
/// at its end; a runner that spreads the cells elsewhere, e.g. over a Ray cluster, calls this
/// with what came back). `secs` is the wall time the report states.
pub fn finish(runs: &[Run], budget: &Budget, out: &Path, secs: f64) -> Result<PathBuf, Error> {
    create_dir_all(out)?;
    write_tables(runs, out)?;
    figures::figure_curves(runs, "friction", &out.join("fig2_friction.svg")).map_err(plot_err)?;
    figures::figure_curves(runs, "mass", &out.join("fig3_mass.svg")).map_err(plot_err)?;
    figures::figure_alpha(runs, &out.join("fig4_alpha.svg")).map_err(plot_err)?;
    figures::figure_heavy(runs, budget, &out.join("fig5_heavy.svg")).map_err(plot_err)?;
    figures::figure_frontier(runs, &out.join("fig6_frontier.svg")).map_err(plot_err)?;
    let report = write_report(runs, budget, secs);
    let path = out.join("report.md");
    write_atomically(&path, report.as_bytes())?;
    Ok(path)
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Parse { what: "figure", message: e.to_string() }
}

fn write_tables(runs: &[Run], out: &Path) -> Result<(), Error> {
    let mut summary = String::from(
        "task,variant,energy_budget,index,success_rate,mean_energy,mean_exact_work,mean_robot_energy,median_alpha,heavy_rate,mean_steps,within_budget\n",
    );
    let mut curves =
        String::from("task,variant,energy_budget,index,update,global_step,success_rate,success_energy,mean_return,multiplier\n");
    for r in runs {
        let _ = writeln!(
            summary,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.cell.task,
            r.cell.variant.name(),
            budget_field(&r.cell),
            r.cell.index,
            r.report.success_rate,
            r.report.mean_energy,
            r.report.mean_exact_work,
            r.report.mean_robot_energy,
            r.report.median_alpha,
            r.report.heavy_rate,
            r.report.mean_steps,
            r.report.within_budget
        );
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
    write_atomically(&out.join("summary.csv"), summary.as_bytes())?;
    write_atomically(&out.join("curves.csv"), curves.as_bytes())
}

fn budget_field(cell: &Cell) -> String {
    cell.energy_budget.map(|b| b.to_string()).unwrap_or_default()
}

fn agg(runs: &[&Run], f: impl Fn(&EvalReport) -> f64) -> f64 {
    let v: Vec<f64> = runs.iter().map(|r| f(&r.report)).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn write_report(runs: &[Run], budget: &Budget, secs: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# pushwork reproduce\n");
    let _ = writeln!(
        s,
        "Grid: friction task over {} seeds ({} steps per run), mass task over {} configurations ({} steps per run), variants {}; {} greedy evaluation episodes per run (start noise 0.05). Training used potential-based shaping k = {} (friction) and {} (mass). Wall time {:.0} s.\n",
        budget.seeds,
        budget.friction_steps,
        budget.configurations,
        budget.mass_steps,
        budget.variants.iter().map(|v| v.name()).collect::<Vec<_>>().join(", "),
        budget.episodes,
        training_shaping("friction"),
        training_shaping("mass"),
        secs
    );
    let _ = writeln!(s, "## Per variant (mean over runs)\n");
    let _ = writeln!(s, "| task | variant | success | energy E of successes (J) | exact work (J) | robot energy (J) | median alpha | heavy box chosen |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    let by =
        |task: &str, v: CostVariant| -> Vec<&Run> { runs.iter().filter(|r| r.is_paper(task, v)).collect() };
    for task in ["friction", "mass"] {
        for &v in &budget.variants {
            let rs = by(task, v);
            if rs.is_empty() {
                continue;
            }
            let alphas: Vec<f64> = rs.iter().flat_map(|r| r.report.alpha.iter().copied()).collect();
            let _ = writeln!(
                s,
                "| {task} | {} | {:.2} | {:.1} | {:.1} | {:.1} | {} | {} |",
                v.name(),
                agg(&rs, |r| r.success_rate),
                agg(&rs, |r| r.mean_energy),
                agg(&rs, |r| r.mean_exact_work),
                agg(&rs, |r| r.mean_robot_energy),
                if task == "friction" { format!("{:.2}", median(&alphas)) } else { "-".into() },
                if task == "mass" { format!("{:.2}", agg(&rs, |r| r.heavy_rate)) } else { "-".into() },
            );
        }
    }
    // The claims.
    let f_none = by("friction", CostVariant::None);
    let f_cost = by("friction", CostVariant::PushingRunning);
    let m_none = by("mass", CostVariant::None);
    let m_cost = by("mass", CostVariant::PushingRunning);
    let (sn, sc) = (agg(&f_none, |r| r.success_rate), agg(&f_cost, |r| r.success_rate));
    let (en, ec) = (agg(&f_none, |r| r.mean_energy), agg(&f_cost, |r| r.mean_energy));
    let alpha_c = median(&f_cost.iter().flat_map(|r| r.report.alpha.iter().copied()).collect::<Vec<_>>());
    let alpha_n = median(&f_none.iter().flat_map(|r| r.report.alpha.iter().copied()).collect::<Vec<_>>());
    let saving = 1.0 - ec / en;
    let (msn, msc) = (agg(&m_none, |r| r.success_rate), agg(&m_cost, |r| r.success_rate));
    let (hn, hc) = (agg(&m_none, |r| r.heavy_rate), agg(&m_cost, |r| r.heavy_rate));
    let heavy_configs = |rs: &[&Run]| rs.iter().filter(|r| r.report.heavy_rate > 0.5).count();
    let mark = |ok: bool| if ok { "met" } else { "NOT met" };
    let _ = writeln!(s, "\n## The paper's claims beside the measurements\n");
    let _ = writeln!(s, "| claim | target | measured | |");
    let _ = writeln!(s, "|---|---|---|---|");
    let _ = writeln!(s, "| friction: cost-aware policy succeeds | >= 0.90 | {sc:.2} | {} |", mark(sc >= 0.9));
    let _ = writeln!(s, "| friction: it keeps the box on the slippery band | median alpha >= 0.7 | {alpha_c:.2} (no cost: {alpha_n:.2}) | {} |", mark(alpha_c >= 0.7));
    let _ = writeln!(s, "| friction: it spends less energy than the no-cost policy | >= 25% less | {:.0}% less ({ec:.1} J vs {en:.1} J) | {} |", saving * 100.0, mark(saving >= 0.25));
    let _ = writeln!(s, "| friction: the no-cost policy succeeds about as often | within 5 points | {sn:.2} vs {sc:.2} | {} |", mark((sn - sc).abs() <= 0.05));
    let _ = writeln!(
        s,
        "| mass: both succeed | >= 0.90 | no cost {msn:.2}, cost-aware {msc:.2} | {} |",
        mark(msn >= 0.9 && msc >= 0.9)
    );
    let _ = writeln!(s, "| mass: the cost-aware policy avoids the heavy box | <= 10% of episodes and configurations | {:.0}% of episodes, {} of {} configurations | {} |", hc * 100.0, heavy_configs(&m_cost), m_cost.len(), mark(hc <= 0.1 && (heavy_configs(&m_cost) as f64) <= 0.1 * m_cost.len() as f64));
    let _ = writeln!(s, "| mass: the no-cost policy chooses about evenly | reported | {:.0}% heavy, {} of {} configurations mostly heavy | |", hn * 100.0, heavy_configs(&m_none), m_none.len());
    write_frontier(&mut s, runs);
    let _ = writeln!(s, "\nFigures: `fig2_friction.svg` and `fig3_mass.svg` (energy of successful episodes and success rate over training, per variant; the paper's Figures 2 and 3), `fig4_alpha.svg` (Figure 4), `fig5_heavy.svg` (Figure 5), `fig6_frontier.svg` (the time-energy frontier of the energy budgets). Tables: `summary.csv` (per run), `curves.csv` (per update). Policies: `runs/`.");
    s
}

/// The energy budgets beside the no-cost policy and the paper's variant, per task, and the
/// friction target: with a budget of at most 100 J, in every seed, success >= 0.9, mean energy
/// of successes <= 100 J, at least 90% of episodes within 100 J and median alpha >= 0.85.
fn write_frontier(s: &mut String, runs: &[Run]) {
    let tasks: Vec<&str> = ["friction", "mass-near"]
        .into_iter()
        .filter(|t| runs.iter().any(|r| r.cell.task == *t && r.cell.energy_budget.is_some()))
        .collect();
    if tasks.is_empty() {
        return;
    }
    let _ = writeln!(s, "\n## Energy budgets (Figure 6)\n");
    let _ = writeln!(s, "Each budget trains the no-cost reward subject to a mean episode pushing energy of at most B (PPO-Lagrangian, PID multiplier). Means over runs; within budget: share of episodes at or under B (failed episodes count).\n");
    let _ = writeln!(s, "| task | series | runs | success | energy E of successes (J) | within budget | mean steps | median alpha | heavy box chosen |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for task in tasks {
        let mut series: Vec<(String, Vec<&Run>)> = vec![];
        for r in runs.iter().filter(|r| r.cell.task == task) {
            if r.cell.energy_budget.is_none()
                && !matches!(r.cell.variant, CostVariant::None | CostVariant::PushingRunning)
            {
                continue;
            }
            match series.iter_mut().find(|(name, _)| *name == r.cell.series()) {
                Some((_, v)) => v.push(r),
                None => series.push((r.cell.series(), vec![r])),
            }
        }
        for (name, rs) in &series {
            let alphas: Vec<f64> = rs.iter().flat_map(|r| r.report.alpha.iter().copied()).collect();
            let within = if rs[0].cell.energy_budget.is_some() {
                format!("{:.2}", agg(rs, |r| r.within_budget))
            } else {
                "-".into()
            };
            let _ = writeln!(
                s,
                "| {task} | {name} | {} | {:.2} | {:.1} | {within} | {:.1} | {} | {} |",
                rs.len(),
                agg(rs, |r| r.success_rate),
                agg(rs, |r| r.mean_energy),
                agg(rs, |r| r.mean_steps),
                if task == "friction" { format!("{:.2}", median(&alphas)) } else { "-".into() },
                if task != "friction" { format!("{:.2}", agg(rs, |r| r.heavy_rate)) } else { "-".into() },
            );
        }
    }
    let tight: Vec<&Run> = runs
        .iter()
        .filter(|r| r.cell.task == "friction" && r.cell.energy_budget.is_some_and(|b| b <= 100.0))
        .collect();
    if !tight.is_empty() {
        let met = |r: &&&Run| {
            r.report.success_rate >= 0.9
                && r.report.mean_energy <= 100.0
                && r.report.within_budget >= 0.9
                && r.report.median_alpha >= 0.85
        };
        let n = tight.iter().filter(met).count();
        let _ = writeln!(
            s,
            "\nFriction target (budget <= 100 J: success >= 0.9, E <= 100 J, >= 90% of episodes within budget, median alpha >= 0.85, in each seed): met by {n} of {} runs ({}).",
            tight.len(),
            if n == tight.len() { "met" } else { "NOT met" }
        );
    }
}
