//! The grid's figures (SVG, plotters): the learning curves of Figures 2 and 3, the alpha(tau)
//! histogram of Figure 4, the heavy-box counts of Figure 5, the energy budgets' frontier (Figure
//! 6) and the budget-conditioned policies' frontier over drawn scenes (Figure 7).

use std::path::Path;

use plotters::prelude::*;

use crate::grid::cell::{Budget, Run};
use crate::grid::drawn::DrawnPoint;
use crate::rl::ppo::UpdateStats;
use crate::task::CostVariant;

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

/// Figures 2 and 3: energy of successful episodes and success rate over training, per variant.
pub fn figure_curves(runs: &[Run], task: &str, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1100, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(550);
    let mine: Vec<&Run> =
        runs.iter().filter(|r| r.cell.task == task && r.cell.energy_budget.is_none()).collect();
    let max_x = mine.iter().filter_map(|r| r.history.last()).map(|s| s.global_step).max().unwrap_or(1) as f64;
    let variants: Vec<CostVariant> =
        CostVariant::ALL.iter().copied().filter(|v| mine.iter().any(|r| r.cell.variant == *v)).collect();
    let energy_curves: Vec<(CostVariant, Vec<(f64, f64)>)> = variants
        .iter()
        .map(|&v| {
            let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.cell.variant == v).collect();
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
        let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.cell.variant == v).collect();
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

/// Figure 4: the histogram of alpha(tau) with and without physical cost.
pub fn figure_alpha(runs: &[Run], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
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
            .filter(|r| r.is_paper("friction", v))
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

/// Figure 5: how often the heavy box is pushed out, per configuration.
pub fn figure_heavy(runs: &[Run], budget: &Budget, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (750, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let variants = [CostVariant::None, CostVariant::PushingRunning];
    let mut bins: Vec<(String, Vec<(CostVariant, f64)>)> = vec![];
    for c in 0..budget.configurations {
        let mut vals = vec![];
        for v in variants {
            let heavy = runs
                .iter()
                .filter(|r| r.is_paper("mass", v) && r.cell.index == c)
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

/// A point of the frontier: the mean over a series' runs of the steps and of the energy of
/// successful episodes, with the success rate, and each run's own point.
struct FrontierPoint {
    label: String,
    steps: f64,
    energy: f64,
    success: f64,
    runs: Vec<(f64, f64)>,
}

fn frontier_point(label: String, rs: &[&Run]) -> Option<FrontierPoint> {
    let ok: Vec<&&Run> = rs.iter().filter(|r| r.report.mean_energy.is_finite()).collect();
    if ok.is_empty() {
        return None;
    }
    let mean = |f: &dyn Fn(&Run) -> f64| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len() as f64;
    Some(FrontierPoint {
        label,
        steps: mean(&|r| r.report.mean_steps),
        energy: mean(&|r| r.report.mean_energy),
        success: rs.iter().map(|r| r.report.success_rate).sum::<f64>() / rs.len() as f64,
        runs: ok.iter().map(|r| (r.report.mean_steps, r.report.mean_energy)).collect(),
    })
}

/// The frontier of one task: the no-cost policy and its energy budgets, tightest last, and the
/// paper's other variants as points beside it.
fn frontier_points(runs: &[Run], task: &str) -> (Vec<FrontierPoint>, Vec<(CostVariant, FrontierPoint)>) {
    let mine: Vec<&Run> = runs.iter().filter(|r| r.cell.task == task).collect();
    let mut budgets: Vec<f64> = mine.iter().filter_map(|r| r.cell.energy_budget).collect();
    budgets.sort_by(|a, b| b.total_cmp(a));
    budgets.dedup();
    let mut curve = vec![];
    let none: Vec<&Run> = mine.iter().copied().filter(|r| r.is_paper(task, CostVariant::None)).collect();
    curve.extend(frontier_point("no budget".into(), &none));
    for b in budgets {
        let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.cell.energy_budget == Some(b)).collect();
        curve.extend(frontier_point(format!("{b} J"), &rs));
    }
    let variants = CostVariant::ALL
        .iter()
        .filter(|v| **v != CostVariant::None)
        .filter_map(|&v| {
            let rs: Vec<&Run> = mine.iter().copied().filter(|r| r.is_paper(task, v)).collect();
            frontier_point(v.name().into(), &rs).map(|p| (v, p))
        })
        .collect();
    (curve, variants)
}

/// Figure 6: the time-energy frontier. Mean energy of successful episodes against mean episode
/// steps for the no-cost policy and each energy budget (the curve, each point labelled with its
/// budget and success rate; small dots are the single runs), the paper's variants as squares.
/// Left the friction task, right the mass-near scenario.
pub fn figure_frontier(runs: &[Run], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1100, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(550);
    for (area, task, title) in
        [(&left, "friction", "friction task"), (&right, "mass-near", "mass-near scenario (heavy box nearer)")]
    {
        let (curve, variants) = frontier_points(runs, task);
        let all = curve.iter().chain(variants.iter().map(|(_, p)| p));
        let pts: Vec<(f64, f64)> =
            all.flat_map(|p| p.runs.iter().copied().chain([(p.steps, p.energy)])).collect();
        if pts.is_empty() {
            area.titled(&format!("{title}: no run had a successful episode"), ("sans-serif", 15))?;
            continue;
        }
        let (x0, x1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let (dx, dy) = ((x1 - x0).max(2.0) * 0.15, (y1 - y0).max(5.0) * 0.15);
        let mut chart = ChartBuilder::on(area)
            .caption(format!("Time against energy, {title}"), ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d((x0 - dx).max(0.0)..x1 + dx, (y0 - dy).max(0.0)..y1 + dy)?;
        chart
            .configure_mesh()
            .x_desc("mean episode steps (0.1 s each)")
            .y_desc("energy E of successful episodes (J)")
            .draw()?;
        let blue = RGBColor(40, 40, 40);
        chart
            .draw_series(LineSeries::new(curve.iter().map(|p| (p.steps, p.energy)), blue.stroke_width(2)))?
            .label("no cost, then tighter energy budgets")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
        for p in &curve {
            chart.draw_series(p.runs.iter().map(|&(x, y)| Circle::new((x, y), 2, blue.mix(0.4).filled())))?;
            chart.draw_series(std::iter::once(Circle::new((p.steps, p.energy), 5, blue.filled())))?;
            chart.draw_series(std::iter::once(
                EmptyElement::at((p.steps, p.energy))
                    + Text::new(
                        format!("{} (success {:.2})", p.label, p.success),
                        (7, -16),
                        ("sans-serif", 12).into_font().color(&BLACK),
                    ),
            ))?;
        }
        for (v, p) in &variants {
            let col = colour(*v);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [
                        (p.steps - dx * 0.05, p.energy - dy * 0.05),
                        (p.steps + dx * 0.05, p.energy + dy * 0.05),
                    ],
                    col.filled(),
                )))?
                .label(format!("paper: {} (success {:.2})", v.name(), p.success))
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], col.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Figure 7: the time-energy frontier of one budget-conditioned policy per task over drawn
/// scenes. The energy of successes over their scene's least energy against their steps, a point
/// per budget (labelled with it, the success rate and the share within the budget), a curve per
/// task from no budget to the tightest.
pub fn figure_drawn(points: &[DrawnPoint], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let ok: Vec<&DrawnPoint> =
        points.iter().filter(|p| p.energy_ratio.is_finite() && p.success_steps.is_finite()).collect();
    if ok.is_empty() {
        root.titled("Drawn scenes: no budget had a successful episode", ("sans-serif", 15))?;
        root.present()?;
        return Ok(());
    }
    let (x0, x1) =
        ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.success_steps), b.max(p.success_steps)));
    let (y0, y1) =
        ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.energy_ratio), b.max(p.energy_ratio)));
    let (dx, dy) = ((x1 - x0).max(10.0) * 0.2, (y1 - y0).max(0.2) * 0.15);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("One budget-conditioned policy per task, {} drawn scenes", ok[0].scenes),
            ("sans-serif", 16),
        )
        .margin(14)
        .x_label_area_size(38)
        .y_label_area_size(56)
        .build_cartesian_2d((x0 - dx).max(0.0)..x1 + 2.5 * dx, (y0 - dy).max(0.9)..y1 + dy)?;
    chart
        .configure_mesh()
        .x_desc("mean steps of successful episodes (0.1 s each)")
        .y_desc("energy of successes / the scene's least energy")
        .draw()?;
    for (task, col) in [("friction", RGBColor(31, 119, 180)), ("mass", RGBColor(214, 39, 40))] {
        let mine: Vec<&&DrawnPoint> = ok.iter().filter(|p| p.task == task).collect();
        if mine.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                mine.iter().map(|p| (p.success_steps, p.energy_ratio)),
                col.stroke_width(2),
            ))?
            .label(format!("{task}-aware"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        for p in &mine {
            chart.draw_series(std::iter::once(Circle::new(
                (p.success_steps, p.energy_ratio),
                4,
                col.filled(),
            )))?;
            let within = if p.within_budget.is_finite() {
                format!(", {:.2} within", p.within_budget)
            } else {
                String::new()
            };
            chart.draw_series(std::iter::once(
                EmptyElement::at((p.success_steps, p.energy_ratio))
                    + Text::new(
                        format!("{}: success {:.2}{within}", p.label(), p.success_rate),
                        (7, -6),
                        ("sans-serif", 11).into_font().color(&BLACK),
                    ),
            ))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
