//! `pushwork reproduce`: the paper's grid (Figures 2 to 5) regenerated natively, with CSVs, SVG
//! figures and a markdown report that sets each claim beside what was measured.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::prelude::*;
use pushwork::eval::{median, EvalOptions, EvalReport};
use pushwork::policy_file::write_atomically;
use pushwork::ppo::UpdateStats;
use pushwork::tasks::training_shaping;
use pushwork::{CostVariant, Error};

use crate::cli::{eval_file, train, TrainArgs};

/// The grid's budget.
#[derive(Clone, Debug)]
pub struct Budget {
    /// Steps of a friction-task run.
    pub friction_steps: u64,
    /// Steps of a mass-task run.
    pub mass_steps: u64,
    /// Seeds of the friction task.
    pub seeds: usize,
    /// Configurations of the mass task.
    pub configurations: usize,
    /// Evaluation episodes per run.
    pub episodes: usize,
    /// Cost variants.
    pub variants: Vec<CostVariant>,
}

impl Budget {
    /// The full grid: friction over 3 seeds, mass over 10 configurations, all five variants.
    pub fn full() -> Self {
        Budget {
            friction_steps: 1_000_000,
            mass_steps: 300_000,
            seeds: 3,
            configurations: 10,
            episodes: 30,
            variants: CostVariant::ALL.to_vec(),
        }
    }

    /// A CI-sized grid that exercises every path.
    pub fn quick() -> Self {
        Budget {
            friction_steps: 8_192,
            mass_steps: 8_192,
            seeds: 2,
            configurations: 2,
            episodes: 4,
            ..Self::full()
        }
    }
}

/// Start noise of training and evaluation (m and rad), shared by every run of the grid (the shipped
/// policies use the same, with the task's `training_shaping`), so that greedy policies meet the
/// starts they are tested on.
pub const START_NOISE: f64 = 0.05;

/// One run of the grid.
struct Run {
    task: &'static str,
    variant: CostVariant,
    /// Seed (friction) or configuration (mass).
    index: usize,
    history: Vec<UpdateStats>,
    report: EvalReport,
}

fn run_one(
    task: &'static str,
    variant: CostVariant,
    index: usize,
    budget: &Budget,
    out: &Path,
) -> Result<Run, Error> {
    let (steps, seed) = match task {
        "friction" => (budget.friction_steps, 1 + index as u64),
        _ => (budget.mass_steps, 1),
    };
    let args = TrainArgs {
        task: task.into(),
        cost: variant.name().into(),
        seed,
        steps,
        preset: "default".into(),
        lr: None,
        num_envs: None,
        num_steps: None,
        minibatch: None,
        epochs: None,
        ent_coef: None,
        gamma: None,
        gae_lambda: None,
        clip: None,
        hidden: None,
        threads: 1,
        start_noise: START_NOISE,
        shaping: training_shaping(task),
        configuration: (task == "mass").then_some(index),
    };
    let name = format!("{task}-{}-{index}", variant.name());
    let command = format!(
        "pushwork train --task {task} --cost {} --seed {seed} --steps {steps} --shaping {} --start-noise {START_NOISE}{} --out {}",
        variant.name(),
        training_shaping(task),
        if task == "mass" { format!(" --configuration {index}") } else { String::new() },
        out.join(format!("{name}.json")).display()
    );
    let (file, history) = train(&args, command, true)?;
    let opts =
        EvalOptions { episodes: budget.episodes, seed: 1000, start_noise: START_NOISE, trajectories: false };
    let report = eval_file(&file, &opts)?;
    let io = |e: std::io::Error| Error::Parse { what: "results", message: e.to_string() };
    file.write(&out.join(format!("{name}.json"))).map_err(io)?;
    Ok(Run { task, variant, index, history, report })
}

/// Runs the grid into `out`: policies and metrics per run, `summary.csv`, `curves.csv`, four SVG
/// figures and `report.md`.
pub fn reproduce(budget: &Budget, out: &Path, quiet: bool) -> Result<PathBuf, Error> {
    let io = |e: std::io::Error| Error::Parse { what: "results", message: e.to_string() };
    let runs_dir = out.join("runs");
    std::fs::create_dir_all(&runs_dir).map_err(io)?;
    let started = Instant::now();
    let mut jobs: Vec<(&'static str, CostVariant, usize)> = vec![];
    for &v in &budget.variants {
        for s in 0..budget.seeds {
            jobs.push(("friction", v, s));
        }
        for c in 0..budget.configurations {
            jobs.push(("mass", v, c));
        }
    }
    let total = jobs.len();
    let bar =
        if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(total as u64) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("reproduce [{bar:30}] {pos}/{len} runs {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // Runs are independent and deterministic: spread them over the cores.
    #[cfg(feature = "parallel")]
    use rayon::prelude::*;
    #[cfg(feature = "parallel")]
    let iter = jobs.par_iter();
    #[cfg(not(feature = "parallel"))]
    let iter = jobs.iter();
    let results: Vec<Result<Run, Error>> = iter
        .map(|&(task, v, i)| {
            let r = run_one(task, v, i, budget, &runs_dir);
            if let Ok(run) = &r {
                bar.set_message(format!("{task} {} {i}: success {:.2}", v.name(), run.report.success_rate));
            }
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let secs = started.elapsed().as_secs_f64();
    write_tables(&runs, out).map_err(io)?;
    figure_curves(&runs, "friction", &out.join("fig2_friction.svg")).map_err(plot_err)?;
    figure_curves(&runs, "mass", &out.join("fig3_mass.svg")).map_err(plot_err)?;
    figure_alpha(&runs, &out.join("fig4_alpha.svg")).map_err(plot_err)?;
    figure_heavy(&runs, budget, &out.join("fig5_heavy.svg")).map_err(plot_err)?;
    let report = write_report(&runs, budget, secs);
    let path = out.join("report.md");
    write_atomically(&path, report.as_bytes()).map_err(io)?;
    Ok(path)
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Parse { what: "figure", message: e.to_string() }
}

fn write_tables(runs: &[Run], out: &Path) -> std::io::Result<()> {
    let mut summary = String::from(
        "task,variant,index,success_rate,mean_energy,mean_exact_work,mean_robot_energy,median_alpha,heavy_rate\n",
    );
    let mut curves =
        String::from("task,variant,index,update,global_step,success_rate,success_energy,mean_return\n");
    for r in runs {
        let _ = writeln!(
            summary,
            "{},{},{},{},{},{},{},{},{}",
            r.task,
            r.variant.name(),
            r.index,
            r.report.success_rate,
            r.report.mean_energy,
            r.report.mean_exact_work,
            r.report.mean_robot_energy,
            r.report.median_alpha,
            r.report.heavy_rate
        );
        for s in &r.history {
            let _ = writeln!(
                curves,
                "{},{},{},{},{},{},{},{}",
                r.task,
                r.variant.name(),
                r.index,
                s.update,
                s.global_step,
                s.success_rate,
                s.success_energy,
                s.mean_return
            );
        }
    }
    write_atomically(&out.join("summary.csv"), summary.as_bytes())?;
    write_atomically(&out.join("curves.csv"), curves.as_bytes())
}

fn colour(v: CostVariant) -> RGBColor {
    match v {
        CostVariant::None => RGBColor(214, 39, 40),
        CostVariant::PushingRunning => RGBColor(31, 119, 180),
        CostVariant::PushingFixed => RGBColor(200, 0, 200),
        CostVariant::RobotRunning => RGBColor(44, 160, 44),
        CostVariant::ExactRunning => RGBColor(255, 127, 14),
    }
}

/// Mean over runs of a per-update series, smoothed over a window of updates (NaN entries skipped).
fn mean_curve(runs: &[&Run], f: impl Fn(&UpdateStats) -> f64) -> Vec<(f64, f64)> {
    let n = runs.iter().map(|r| r.history.len()).min().unwrap_or(0);
    let window = (n / 20).max(1);
    (0..n)
        .filter_map(|u| {
            let lo = u.saturating_sub(window - 1);
            let vals: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.history[lo..=u].iter().map(&f))
                .filter(|x| x.is_finite())
                .collect();
            if vals.is_empty() {
                None
            } else {
                Some((runs[0].history[u].global_step as f64, vals.iter().sum::<f64>() / vals.len() as f64))
            }
        })
        .collect()
}

fn figure_curves(runs: &[Run], task: &str, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1100, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(550);
    let mine: Vec<&Run> = runs.iter().filter(|r| r.task == task).collect();
    let max_x = mine.iter().filter_map(|r| r.history.last()).map(|s| s.global_step).max().unwrap_or(1) as f64;
    let variants: Vec<CostVariant> =
        CostVariant::ALL.iter().copied().filter(|v| mine.iter().any(|r| r.variant == *v)).collect();
    let energy_curves: Vec<(CostVariant, Vec<(f64, f64)>)> = variants
        .iter()
        .map(|&v| {
            let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.variant == v).collect();
            (v, mean_curve(&rs, |s| s.success_energy))
        })
        .collect();
    let max_e = energy_curves.iter().flat_map(|(_, c)| c.iter().map(|p| p.1)).fold(1.0, f64::max);
    let what =
        if task == "friction" { "variable friction (3 seeds)" } else { "variable mass (10 configurations)" };
    let mut chart = ChartBuilder::on(&left)
        .caption(format!("Energy of successful episodes, {what}"), ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..max_x, 0.0..max_e * 1.1)?;
    let steps_label = |x: &f64| format!("{:.0}k", x / 1000.0);
    chart
        .configure_mesh()
        .x_labels(6)
        .x_label_formatter(&steps_label)
        .x_desc("environment steps")
        .y_desc("pushing energy E (J)")
        .draw()?;
    for (v, c) in &energy_curves {
        let col = colour(*v);
        chart
            .draw_series(LineSeries::new(c.clone(), col.stroke_width(2)))?
            .label(v.name())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw()?;
    let mut chart = ChartBuilder::on(&right)
        .caption(format!("Success rate, {what}"), ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..max_x, 0.0..1.05)?;
    chart
        .configure_mesh()
        .x_labels(6)
        .x_label_formatter(&steps_label)
        .x_desc("environment steps")
        .y_desc("success rate")
        .draw()?;
    for &v in &variants {
        let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.variant == v).collect();
        let col = colour(v);
        chart.draw_series(LineSeries::new(mean_curve(&rs, |s| s.success_rate), col.stroke_width(2)))?;
    }
    root.present()?;
    Ok(())
}

fn histogram(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    x_desc: &str,
    bins: &[(String, Vec<(CostVariant, f64)>)],
    y_max: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let n = bins.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..n as f64, 0.0..y_max.max(1.0) * 1.1)?;
    let labels: Vec<String> = bins.iter().map(|b| b.0.clone()).collect();
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| labels.get(x.floor() as usize).cloned().unwrap_or_default())
        .x_desc(x_desc)
        .y_desc("count")
        .draw()?;
    let per = bins.first().map(|b| b.1.len()).unwrap_or(1).max(1);
    let width = 0.8 / per as f64;
    for (i, (_, vals)) in bins.iter().enumerate() {
        for (j, (v, count)) in vals.iter().enumerate() {
            let x0 = i as f64 + 0.1 + j as f64 * width;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, 0.0), (x0 + width * 0.95, *count)],
                colour(*v).filled(),
            )))?;
        }
    }
    let mut legend_drawn = vec![];
    if let Some((_, vals)) = bins.first() {
        for (v, _) in vals {
            if !legend_drawn.contains(v) {
                legend_drawn.push(*v);
                let col = colour(*v);
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
                    .label(v.name())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
            }
        }
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw()?;
    Ok(())
}

fn figure_alpha(runs: &[Run], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (650, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let variants = [CostVariant::None, CostVariant::PushingRunning];
    let edges = 10;
    let mut bins: Vec<(String, Vec<(CostVariant, f64)>)> =
        (0..edges).map(|b| (format!("{:.1}", b as f64 / edges as f64), vec![])).collect();
    let mut y_max: f64 = 1.0;
    for v in variants {
        let alphas: Vec<f64> = runs
            .iter()
            .filter(|r| r.task == "friction" && r.variant == v)
            .flat_map(|r| r.report.alpha.iter().copied())
            .collect();
        for (b, bin) in bins.iter_mut().enumerate() {
            let lo = b as f64 / edges as f64;
            let hi = (b + 1) as f64 / edges as f64;
            let c = alphas.iter().filter(|a| **a >= lo && (**a < hi || (b + 1 == edges && **a <= hi))).count()
                as f64;
            y_max = y_max.max(c);
            bin.1.push((v, c));
        }
    }
    histogram(&root, "alpha(tau): box path on the slippery band (all seeds)", "alpha", &bins, y_max)?;
    root.present()?;
    Ok(())
}

fn figure_heavy(runs: &[Run], budget: &Budget, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (750, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let variants = [CostVariant::None, CostVariant::PushingRunning];
    let mut bins: Vec<(String, Vec<(CostVariant, f64)>)> = vec![];
    for c in 0..budget.configurations {
        let mut vals = vec![];
        for v in variants {
            let heavy = runs
                .iter()
                .filter(|r| r.task == "mass" && r.variant == v && r.index == c)
                .map(|r| r.report.runs.iter().filter(|e| e.summary.heavy_chosen == Some(true)).count())
                .sum::<usize>();
            vals.push((v, heavy as f64));
        }
        bins.push((format!("{c}"), vals));
    }
    histogram(
        &root,
        &format!("Heavy box pushed out, of {} episodes per configuration", budget.episodes),
        "configuration",
        &bins,
        budget.episodes as f64,
    )?;
    root.present()?;
    Ok(())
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
    let by = |task: &str, v: CostVariant| -> Vec<&Run> {
        runs.iter().filter(|r| r.task == task && r.variant == v).collect()
    };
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
    let _ = writeln!(s, "\nFigures: `fig2_friction.svg` and `fig3_mass.svg` (energy of successful episodes and success rate over training, per variant; the paper's Figures 2 and 3), `fig4_alpha.svg` (Figure 4), `fig5_heavy.svg` (Figure 5). Tables: `summary.csv` (per run), `curves.csv` (per update). Policies: `runs/`.");
    s
}
