//! The time-energy frontier over drawn scenes: each task's budget-conditioned policy
//! (`friction-aware`, `mass-aware`), one network, evaluated greedily over the same drawn scenes
//! at no budget and at budgets from loose to tight, each a factor of its scene's least energy.
//! Where Figure 6 trains one policy per budget in the paper's scene, this is one policy per task
//! across scenes (`drawn_frontier.csv`, `fig7_drawn_frontier.svg` and a section of the report).

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Error;
use crate::eval::{evaluate_file, EvalOptions, EvalReport, EvalScenes};
use crate::io::{read_text, PolicyFile};
use crate::math::check_range;
use crate::task::{BudgetRule, MAX_FACTOR};

use super::cell::Budget;

/// The seed of the first drawn scene (scene i is drawn with this seed + i): the scenes of the
/// drawn-scene tables of docs/training.md.
pub const DRAWN_SCENE_SEED: u64 = 1000;

/// The tasks of the frontier and the file of each one's budget-conditioned policy.
pub const AWARE_POLICIES: [(&str, &str); 2] =
    [("friction", "friction-aware.json"), ("mass", "mass-aware.json")];

/// One point of the frontier: a policy's greedy evaluation over the drawn scenes at one budget.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnPoint {
    /// Task name.
    pub task: String,
    /// The budget as a factor of each scene's least energy (none: no budget).
    pub factor: Option<f64>,
    /// Scenes (one episode each).
    pub scenes: usize,
    /// Fraction of episodes that succeeded within their budget.
    pub success_rate: f64,
    /// Fraction of episodes, failures included, within their budget (NaN without one).
    pub within_budget: f64,
    /// Mean over successes of the energy over the scene's least energy.
    pub energy_ratio: f64,
    /// Mean pushing energy of successes (J).
    pub mean_energy: f64,
    /// Mean steps of successes.
    pub success_steps: f64,
    /// Median alpha(tau) of successes (friction; NaN otherwise).
    pub median_alpha: f64,
    /// Fraction of successes that pushed the lightest box out (mass; NaN otherwise).
    pub lighter_rate: f64,
    /// Over successes whose scene has a quicker box (timed by a scripted push, no-budget points
    /// only), the fraction that pushed it (NaN otherwise).
    pub quicker_rate: f64,
}

/// The header of `drawn_frontier.csv`.
pub const DRAWN_HEADER: &str =
    "task,factor,scenes,success_rate,within_budget,energy_ratio,mean_energy,success_steps,median_alpha,lighter_rate,quicker_rate";

impl DrawnPoint {
    /// The point of one evaluation.
    pub fn of(task: &str, factor: Option<f64>, r: &EvalReport) -> DrawnPoint {
        let ok: Vec<f64> =
            r.runs.iter().filter(|e| e.summary.success).map(|e| e.summary.steps as f64).collect();
        DrawnPoint {
            task: task.into(),
            factor,
            scenes: r.episodes,
            success_rate: r.success_rate,
            within_budget: r.within_budget,
            energy_ratio: r.mean_energy_ratio,
            mean_energy: r.mean_energy,
            success_steps: if ok.is_empty() { f64::NAN } else { ok.iter().sum::<f64>() / ok.len() as f64 },
            median_alpha: r.median_alpha,
            lighter_rate: r.lighter_rate,
            quicker_rate: r.quicker_rate,
        }
    }

    /// "no budget" or "1.5x".
    pub fn label(&self) -> String {
        self.factor.map_or_else(|| "no budget".into(), |f| format!("{f}x"))
    }

    fn metrics(&self) -> [f64; 8] {
        [
            self.success_rate,
            self.within_budget,
            self.energy_ratio,
            self.mean_energy,
            self.success_steps,
            self.median_alpha,
            self.lighter_rate,
            self.quicker_rate,
        ]
    }
}

/// Reads each task's budget-conditioned policy from `policies`, a folder holding
/// [`AWARE_POLICIES`] (`web/policies` in the repository), with errors that name the file.
pub fn load_aware(policies: &Path) -> Result<Vec<(&'static str, PolicyFile)>, Error> {
    AWARE_POLICIES
        .iter()
        .map(|&(task, file)| {
            let path = policies.join(file);
            let policy = PolicyFile::read(&path).map_err(|e| match e {
                Error::Io { .. } => e,
                e => Error::invalid(path.display().to_string(), e.to_string()),
            })?;
            let name = policy.task_config.as_ref().map(|t| t.name.as_str());
            if name != Some(task) {
                return Err(Error::invalid(
                    path.display().to_string(),
                    format!("is a policy of the {} task, not of {task}", name.unwrap_or("no")),
                ));
            }
            Ok((task, policy))
        })
        .collect()
}

/// Evaluates each task's budget-conditioned policy ([`load_aware`]) over `budget.drawn_scenes`
/// drawn scenes at no budget and at each of `budget.drawn_factors`, greedy from the drawn starts.
/// The points of a task come in the order of the factors, no budget first.
pub fn drawn_frontier(
    aware: &[(&'static str, PolicyFile)],
    budget: &Budget,
) -> Result<Vec<DrawnPoint>, Error> {
    if budget.drawn_scenes == 0 {
        return Ok(vec![]);
    }
    for (i, &f) in budget.drawn_factors.iter().enumerate() {
        // The range of a factor budget (`BudgetRule::validate`), named as the budget's field.
        check_range(&format!("drawn_factors[{i}]"), f, 1.0, MAX_FACTOR)?;
    }
    let mut jobs = vec![];
    for (task, policy) in aware {
        let factors = std::iter::once(None).chain(budget.drawn_factors.iter().map(|f| Some(*f)));
        jobs.extend(factors.map(|f| (*task, f, policy)));
    }
    let run = |&(task, factor, policy): &(&str, Option<f64>, &PolicyFile)| -> Result<DrawnPoint, Error> {
        let opts = EvalOptions {
            episodes: budget.drawn_scenes,
            scenes: EvalScenes::Random { seed: DRAWN_SCENE_SEED },
            start_noise: 0.0,
            budget_rule: factor.map_or(BudgetRule::None, |factor| BudgetRule::Factor { factor }),
            scripted: task == "mass" && factor.is_none(),
            ..EvalOptions::default()
        };
        Ok(DrawnPoint::of(task, factor, &evaluate_file(policy, &opts)?))
    };
    #[cfg(feature = "parallel")]
    let points: Vec<Result<DrawnPoint, Error>> = {
        use rayon::prelude::*;
        jobs.par_iter().map(run).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let points: Vec<Result<DrawnPoint, Error>> = jobs.iter().map(run).collect();
    points.into_iter().collect()
}

/// `drawn_frontier.csv`: the header and a line per point, numbers in Rust's shortest form that
/// reads back to the same `f64` (an empty factor: no budget).
pub fn drawn_csv(points: &[DrawnPoint]) -> String {
    let mut s = format!("{DRAWN_HEADER}\n");
    for p in points {
        let factor = p.factor.map(|f| f.to_string()).unwrap_or_default();
        let _ = write!(s, "{},{factor},{}", p.task, p.scenes);
        for x in p.metrics() {
            let _ = write!(s, ",{x}");
        }
        s.push('\n');
    }
    s
}

/// Reads `drawn_frontier.csv` as [`drawn_csv`] writes it.
pub fn parse_drawn(text: &str) -> Result<Vec<DrawnPoint>, Error> {
    let err = |line: usize, message: String| Error::Parse {
        what: "drawn_frontier.csv",
        message: format!("line {line}: {message}"),
    };
    let mut lines = text.lines();
    if lines.next() != Some(DRAWN_HEADER) {
        return Err(err(1, format!("the header is not `{DRAWN_HEADER}`")));
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            let n = i + 2;
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != 11 {
                return Err(err(n, format!("{} fields, expected 11", f.len())));
            }
            let num =
                |k: usize| f[k].parse::<f64>().map_err(|_| err(n, format!("`{}` is not a number", f[k])));
            Ok(DrawnPoint {
                task: f[0].into(),
                factor: if f[1].is_empty() { None } else { Some(num(1)?) },
                scenes: f[2].parse().map_err(|_| err(n, format!("scenes `{}` is not a count", f[2])))?,
                success_rate: num(3)?,
                within_budget: num(4)?,
                energy_ratio: num(5)?,
                mean_energy: num(6)?,
                success_steps: num(7)?,
                median_alpha: num(8)?,
                lighter_rate: num(9)?,
                quicker_rate: num(10)?,
            })
        })
        .collect()
}

/// Reads `out/drawn_frontier.csv`, if a grid wrote one.
pub fn read_drawn(out: &Path) -> Result<Vec<DrawnPoint>, Error> {
    let path = out.join("drawn_frontier.csv");
    if !path.exists() {
        return Ok(vec![]);
    }
    parse_drawn(&read_text(&path, 1 << 20, "drawn_frontier.csv")?)
}

/// The report's section: per task, a row per budget.
pub fn write_drawn(s: &mut String, points: &[DrawnPoint]) {
    let Some(first) = points.first() else { return };
    let _ = writeln!(s, "\n## One budget-conditioned policy per task, over drawn scenes (Figure 7)\n");
    let _ = writeln!(
        s,
        "`friction-aware` and `mass-aware` (the lab's policies, `--aware-policies`), greedy, over the same {} scenes drawn from each task's distribution (scene seeds {DRAWN_SCENE_SEED} on, starts as drawn), the budget observed and a factor of each scene's least energy. Energy and steps are means over successes; within budget counts failures too.\n",
        first.scenes
    );
    let _ = writeln!(s, "| task | budget | success | within budget | energy / least energy | energy (J) | steps | median alpha | lightest box | quicker box |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    let fmt = |x: f64, digits: usize| if x.is_finite() { format!("{x:.digits$}") } else { "-".into() };
    for p in points {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            p.task,
            p.label(),
            p.success_rate,
            fmt(p.within_budget, 2),
            fmt(p.energy_ratio, 2),
            fmt(p.mean_energy, 1),
            fmt(p.success_steps, 1),
            fmt(p.median_alpha, 2),
            fmt(p.lighter_rate, 2),
            fmt(p.quicker_rate, 2),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../web/policies")
    }

    /// Each point is the evaluation `pushwork eval --scenes random` makes of the same policy, scenes
    /// and budget; the table reads back exactly; the report states each point.
    #[test]
    fn the_drawn_frontier_is_each_policys_evaluation_at_each_budget() {
        let budget = Budget { drawn_scenes: 5, drawn_factors: vec![2.0, 1.2], ..Budget::quick() };
        let aware = load_aware(&shipped()).unwrap();
        let points = drawn_frontier(&aware, &budget).unwrap();
        assert_eq!(points.len(), 6);
        for p in &points {
            let (_, file) = aware.iter().find(|(t, _)| *t == p.task).unwrap();
            let opts = EvalOptions {
                episodes: 5,
                scenes: EvalScenes::Random { seed: DRAWN_SCENE_SEED },
                start_noise: 0.0,
                budget_rule: p.factor.map_or(BudgetRule::None, |factor| BudgetRule::Factor { factor }),
                scripted: p.task == "mass" && p.factor.is_none(),
                ..EvalOptions::default()
            };
            let r = evaluate_file(file, &opts).unwrap();
            assert_eq!(p.success_rate.to_bits(), r.success_rate.to_bits(), "{} {}", p.task, p.label());
            assert_eq!(p.energy_ratio.to_bits(), r.mean_energy_ratio.to_bits());
            assert_eq!(p.within_budget.is_nan(), p.factor.is_none(), "within budget only with a budget");
            assert_eq!(p.median_alpha.is_nan(), p.task == "mass" || p.success_rate == 0.0);
        }
        let labels: Vec<String> = points.iter().map(|p| format!("{} {}", p.task, p.label())).collect();
        assert_eq!(
            labels,
            ["friction no budget", "friction 2x", "friction 1.2x", "mass no budget", "mass 2x", "mass 1.2x"]
        );
        let csv = drawn_csv(&points);
        let back = parse_drawn(&csv).unwrap();
        assert_eq!(drawn_csv(&back), csv);
        for (a, b) in points.iter().zip(&back) {
            assert_eq!(a.metrics().map(f64::to_bits), b.metrics().map(f64::to_bits));
            assert_eq!((a.factor, a.scenes, &a.task), (b.factor, b.scenes, &b.task));
        }
        let mut s = String::new();
        write_drawn(&mut s, &points);
        assert_eq!(
            s.lines().filter(|l| l.starts_with("| friction |") || l.starts_with("| mass |")).count(),
            6
        );
        assert!(s.contains(&format!("| mass | 1.2x | {:.2} |", points[5].success_rate)), "{s}");
    }

    #[test]
    fn bad_folders_factors_and_tables_are_refused_by_name() {
        let e = load_aware(Path::new("/nonexistent/policies")).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/policies/friction-aware.json"), "{e}");
        // A folder whose friction-aware.json is another task's policy.
        let dir = std::env::temp_dir().join(format!("pushwork-aware-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(shipped().join("mass-aware.json"), dir.join("friction-aware.json")).unwrap();
        std::fs::write(dir.join("mass-aware.json"), "{\"format\": 1").unwrap();
        let e = load_aware(&dir).unwrap_err().to_string();
        assert!(e.contains("friction-aware.json") && e.contains("not of friction"), "{e}");
        std::fs::copy(shipped().join("friction-aware.json"), dir.join("friction-aware.json")).unwrap();
        let e = load_aware(&dir).unwrap_err().to_string();
        assert!(e.contains("mass-aware.json"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
        let aware = load_aware(&shipped()).unwrap();
        for (f, i) in [(0.5, 1), (f64::NAN, 1), (1e9, 1)] {
            let budget = Budget { drawn_scenes: 2, drawn_factors: vec![2.0, f], ..Budget::quick() };
            let e = drawn_frontier(&aware, &budget).unwrap_err().to_string();
            assert!(e.contains(&format!("drawn_factors[{i}]")), "{e}");
        }
        let none = Budget { drawn_scenes: 0, ..Budget::quick() };
        assert!(drawn_frontier(&aware, &none).unwrap().is_empty());
        for (text, want) in [
            ("task,factor\n", "header"),
            (&format!("{DRAWN_HEADER}\nfriction,2,5,0.5\n"), "line 2: 4 fields"),
            (&format!("{DRAWN_HEADER}\nfriction,x,5,1,1,1,1,1,1,1,1\n"), "`x` is not a number"),
        ] {
            let e = parse_drawn(text).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
    }
}
