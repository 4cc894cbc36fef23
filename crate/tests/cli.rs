//! The `pushwork` command line end to end: train, eval, and `reproduce --quick`, which exercises
//! every path of the grid (training, evaluation, tables, the five figures, the report).
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn pushwork(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pushwork")).args(args).output().unwrap();
    assert!(out.status.success(), "pushwork {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn train_then_eval_and_bad_input_is_refused() {
    let dir = std::env::temp_dir().join(format!("pushwork-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy = dir.join("p.json");
    let p = policy.to_str().unwrap();
    pushwork(&[
        "train",
        "--task",
        "friction",
        "--cost",
        "exact-running",
        "--steps",
        "4096",
        "--quiet",
        "--out",
        p,
    ]);
    let file = pushwork::io::PolicyFile::from_json(&std::fs::read_to_string(&policy).unwrap()).unwrap();
    assert!(file.command.contains("--cost exact-running"));
    let csv = std::fs::read_to_string(dir.join("p.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "header and one update");
    let report: serde_json::Value =
        serde_json::from_str(&pushwork(&["eval", "--policy", p, "--episodes", "2", "--json"])).unwrap();
    assert_eq!(report["episodes"], 2);
    // Bad input: an error naming it, a failing exit code, no file written.
    let bad = dir.join("q.json");
    let out = Command::new(env!("CARGO_BIN_EXE_pushwork"))
        .args(["train", "--task", "stairs", "--out", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("unknown task `stairs`"));
    assert!(!bad.exists());
    std::fs::write(&bad, "{not json").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pushwork"))
        .args(["eval", "--policy", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("cannot parse policy"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The command a policy file records gives that file again, byte for byte, whatever flags made it.
#[test]
fn the_recorded_command_reproduces_the_policy_file() {
    let dir = std::env::temp_dir().join(format!("pushwork-command-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy = dir.join("p.json");
    let p = policy.to_str().unwrap();
    #[rustfmt::skip]
    pushwork(&[
        "train", "--task", "mass-near", "--seed", "3", "--steps", "6144", "--num-envs", "4",
        "--num-steps", "256", "--minibatch", "256", "--hidden", "16,8", "--lr", "0.001",
        "--budget", "5", "--budget-max", "0.02", "--budget-gains", "0.2,0.05,0.1",
        "--budget-from", "40", "--budget-anneal", "0.5", "--budget-shape", "--observation", "robot",
        "--drive", "servo", "--shaping", "3", "--start-noise", "0.02", "--no-anneal-lr", "--quiet",
        "--out", p,
    ]);
    replay_recorded_command(&policy);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs again the command the policy file at `policy` records (after removing the file) and
/// asserts it gives the same bytes; returns the file.
fn replay_recorded_command(policy: &std::path::Path) -> pushwork::io::PolicyFile {
    let first = std::fs::read(policy).unwrap();
    let file = pushwork::io::PolicyFile::from_json(std::str::from_utf8(&first).unwrap()).unwrap();
    std::fs::remove_file(policy).unwrap();
    let args: Vec<&str> = file.command.split_whitespace().collect();
    assert_eq!(args[0], "pushwork");
    pushwork(&[&args[1..], &["--quiet"]].concat());
    assert!(std::fs::read(policy).unwrap() == first, "{} gave another file", file.command);
    file
}

#[test]
fn reproduce_quick_writes_every_output() {
    let dir = std::env::temp_dir().join(format!("pushwork-reproduce-{}", std::process::id()));
    pushwork(&["reproduce", "--quick", "--quiet", "--out", dir.to_str().unwrap()]);
    for f in [
        "summary.csv",
        "curves.csv",
        "fig2_friction.svg",
        "fig3_mass.svg",
        "fig4_alpha.svg",
        "fig5_heavy.svg",
        "fig6_frontier.svg",
        "fig7_drawn_frontier.svg",
        "drawn_frontier.csv",
    ] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(text.len() > 100, "{f} is nearly empty");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("The paper's claims beside the measurements"));
    assert!(report.contains("Energy budgets (Figure 6)"));
    assert!(report.contains("| friction | budget 100 J | 2 |"), "{report}");
    assert!(report.contains("| mass-near | budget 60 J | 1 |"), "{report}");
    // Figure 7: each task's budget-conditioned policy at no budget and the quick budget's 2x and
    // 1.3x, over the same 6 drawn scenes.
    assert!(report.contains("over drawn scenes (Figure 7)") && report.contains("same 6 scenes"), "{report}");
    for row in [
        "| friction | no budget |",
        "| friction | 2x |",
        "| friction | 1.3x |",
        "| mass | no budget |",
        "| mass | 1.3x |",
    ] {
        assert!(report.contains(row), "{row} in {report}");
    }
    let drawn = std::fs::read_to_string(dir.join("drawn_frontier.csv")).unwrap();
    assert_eq!(drawn.lines().count(), 7, "{drawn}");
    // 5 variants x (2 seeds + 2 configurations), a friction budget x 2 seeds, mass-near's two
    // variants and one budget: 25 cells, a policy and a result file each.
    let runs = dir.join("runs");
    assert_eq!(std::fs::read_dir(&runs).unwrap().count(), 50);
    // A grid that stopped half way resumes: a lost cell is run again (the same bytes, training is
    // deterministic), finished cells are not touched, and the tables come out the same.
    let summary = std::fs::read(dir.join("summary.csv")).unwrap();
    let lost = runs.join("friction-budget-100-1.json");
    let policy = std::fs::read(&lost).unwrap();
    std::fs::remove_file(&lost).unwrap();
    std::fs::remove_file(runs.join("friction-budget-100-1.result.json")).unwrap();
    let kept = runs.join("mass-none-0.result.json");
    let kept_time = std::fs::metadata(&kept).unwrap().modified().unwrap();
    pushwork(&["reproduce", "--quick", "--quiet", "--out", dir.to_str().unwrap()]);
    assert_eq!(std::fs::read(&lost).unwrap(), policy, "the rerun cell gives the same policy file");
    assert_eq!(
        std::fs::metadata(&kept).unwrap().modified().unwrap(),
        kept_time,
        "a finished cell was run again"
    );
    assert_eq!(std::fs::read(dir.join("summary.csv")).unwrap(), summary);
    // Each run that trained cells is a session of the report: 25 cells, then the lost one.
    let sessions = std::fs::read_to_string(dir.join("sessions.csv")).unwrap();
    let trained: Vec<&str> = sessions.lines().skip(1).filter_map(|l| l.split(',').nth(1)).collect();
    assert_eq!(trained, ["25", "1"], "{sessions}");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains(" s for 25 runs (on ") && report.contains(" s for 1 run (on "), "{report}");
    // A rerun that trains nothing adds no session and writes the same report; so does
    // --report-only, from the two tables alone.
    pushwork(&["reproduce", "--quick", "--quiet", "--out", dir.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(dir.join("sessions.csv")).unwrap(), sessions);
    assert_eq!(std::fs::read_to_string(dir.join("report.md")).unwrap(), report);
    std::fs::remove_file(dir.join("report.md")).unwrap();
    std::fs::remove_dir_all(&runs).unwrap();
    pushwork(&["reproduce", "--quick", "--report-only", "--out", dir.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(dir.join("report.md")).unwrap(), report);
    // --drawn-only evaluates Figure 7 again (the same bytes: evaluation is deterministic) and
    // rewrites the report, training nothing.
    std::fs::remove_file(dir.join("drawn_frontier.csv")).unwrap();
    std::fs::remove_file(dir.join("report.md")).unwrap();
    pushwork(&["reproduce", "--quick", "--drawn-only", "--out", dir.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(dir.join("drawn_frontier.csv")).unwrap(), drawn);
    assert_eq!(std::fs::read_to_string(dir.join("report.md")).unwrap(), report);
    assert!(!runs.exists(), "--drawn-only trained a cell");
    // A folder without the budget-conditioned policies is refused before any cell trains.
    let other = dir.join("elsewhere");
    let out = Command::new(env!("CARGO_BIN_EXE_pushwork"))
        .args(["reproduce", "--quick", "--quiet", "--aware-policies", "/nonexistent", "--out"])
        .arg(&other)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("/nonexistent/friction-aware.json"), "{err}");
    assert!(!other.join("runs").exists() || std::fs::read_dir(other.join("runs")).unwrap().count() == 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A reader that goes away early (`pushwork eval ... | head -1`) ends the command quietly, with
/// exit code 141 as after SIGPIPE, never a panic.
#[test]
fn a_closed_stdout_ends_the_command_without_a_panic() {
    use std::io::Read;
    let policy = format!("{}/../web/policies/mass-aware.json", env!("CARGO_MANIFEST_DIR"));
    // About a megabyte of JSON, far more than a pipe holds, so the write meets the closed pipe.
    let mut child = Command::new(env!("CARGO_BIN_EXE_pushwork"))
        .args(["eval", "--policy", &policy, "--episodes", "40", "--json", "--trajectories"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 1];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141), "{err}");
}

/// A negative number after a flag is the flag's value: a policy trained with a negative
/// over-budget reward records `--over-budget-reward -50`, and that command replays (clap read
/// `-50` as an unknown flag before, so the recorded command failed); a negative mu reaches the
/// engine's check, which names the field (clap's "unexpected argument '-1'" before).
#[test]
fn a_negative_value_is_the_flags_value() {
    let dir = std::env::temp_dir().join(format!("pushwork-negative-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy = dir.join("p.json");
    let p = policy.to_str().unwrap();
    #[rustfmt::skip]
    pushwork(&[
        "train", "--task", "friction", "--cost", "none", "--steps", "1024", "--num-envs", "2",
        "--num-steps", "512", "--minibatch", "256", "--hidden", "8,8", "--observation", "scene",
        "--budget-rule", "1.3x", "--over-budget-reward", "-50", "--start-noise", "0.02",
        "--quiet", "--out", p,
    ]);
    let file = replay_recorded_command(&policy);
    assert!(file.command.contains("--over-budget-reward -50"), "{}", file.command);
    let out = Command::new(env!("CARGO_BIN_EXE_pushwork"))
        .args(["eval", "--policy", p, "--episodes", "1", "--mu-below", "-1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("mu_below") && err.contains("-1"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
