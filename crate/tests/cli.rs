//! The `pushwork` command line end to end: train, eval, and `reproduce --quick`, which exercises
//! every path of the grid (training, evaluation, tables, the four figures, the report).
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
    ] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(text.len() > 100, "{f} is nearly empty");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("The paper's claims beside the measurements"));
    // 5 variants x (2 seeds + 2 configurations) runs.
    assert_eq!(std::fs::read_dir(dir.join("runs")).unwrap().count(), 20);
    std::fs::remove_dir_all(&dir).unwrap();
}
