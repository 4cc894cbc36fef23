use pushwork::cartpole::CartPole;
use pushwork::ppo::{PpoConfig, Trainer};
fn main() {
    let seed: u64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let g = |k: &str, d: f64| std::env::var(k).ok().map(|v| v.parse().unwrap()).unwrap_or(d);
    let cfg = PpoConfig {
        num_envs: g("NE", 4.0) as usize,
        num_steps: g("NS", 128.0) as usize,
        total_steps: 200_000,
        learning_rate: g("LR", 2.5e-4) as f32,
        minibatch_size: g("MB", 128.0) as usize,
        update_epochs: g("EP", 4.0) as usize,
        ent_coef: g("ENT", 0.01) as f32,
        normalize_obs: g("NO", 0.0) > 0.0,
        normalize_rewards: g("NR", 0.0) > 0.0,
        threads: 1,
        ..PpoConfig::default()
    };
    let n = cfg.num_envs;
    let envs = (0..n).map(|_| CartPole::new()).collect();
    let mut t = Trainer::new(envs, cfg, seed).unwrap();
    let mut recent: Vec<f64> = vec![];
    let mut first = None;
    while !t.done() {
        let s = t.update().unwrap();
        recent.extend(t.finished_episodes().map(|e| e.episode_return));
        let k = recent.len();
        if k >= 20 {
            let last: f64 = recent[k - 20..].iter().sum::<f64>() / 20.0;
            if last >= 475.0 && first.is_none() {
                first = Some(s.global_step);
            }
        }
    }
    let k = recent.len();
    println!(
        "seed {seed}: solved at {first:?}, final last20 {:.1}",
        recent[k - 20..].iter().sum::<f64>() / 20.0
    );
}
