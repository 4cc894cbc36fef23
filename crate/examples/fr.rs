use pushwork::ppo::{PpoConfig, Trainer};
use pushwork::{CostVariant, Env};
fn main() {
    let task = std::env::args().nth(1).unwrap_or("friction".into());
    let variant = CostVariant::parse(&std::env::args().nth(2).unwrap_or("pushing-running".into())).unwrap();
    let seed: u64 = std::env::args().nth(3).map(|s| s.parse().unwrap()).unwrap_or(1);
    let g = |k: &str, d: f64| std::env::var(k).ok().map(|v| v.parse().unwrap()).unwrap_or(d);
    let cfg = PpoConfig {
        total_steps: g("TOTAL", 1e6) as u64,
        num_envs: g("NE", 16.0) as usize,
        num_steps: g("NS", 256.0) as usize,
        learning_rate: g("LR", 3e-4) as f32,
        ent_coef: g("ENT", 0.01) as f32,
        gamma: g("GAMMA", 0.99) as f32,
        update_epochs: g("EP", 10.0) as usize,
        threads: g("TH", 0.0) as usize,
        ..PpoConfig::default()
    };
    let mut tc = pushwork::TaskConfig::named(&task).unwrap();
    tc.start_noise = g("NOISE", 0.0);
    tc.shaping = g("SHAPE", 0.0);
    let envs = (0..cfg.num_envs).map(|_| Env::new(tc.clone(), variant).unwrap()).collect();
    let mut t = Trainer::new(envs, cfg, seed).unwrap();
    let start = std::time::Instant::now();
    while !t.done() {
        let s = t.update().unwrap();
        if s.update % 10 == 0 {
            let eps: Vec<_> = t.finished_episodes().copied().collect();
            let heavy = eps.iter().filter(|e| e.heavy_chosen == Some(true)).count();
            let alpha: f64 = eps.iter().filter(|e| e.success).map(|e| e.alpha).sum::<f64>()
                / eps.iter().filter(|e| e.success).count().max(1) as f64;
            println!("{:4} {:8} {:5.1}s eps {:3} ret {:7.1} succ {:.2} E {:6.1} alpha {:.2} heavy {} ent {:.3} kl {:.4} ev {:.2}", s.update, s.global_step, start.elapsed().as_secs_f64(), s.episodes, s.mean_return, s.success_rate, s.success_energy, alpha, heavy, s.entropy, s.approx_kl, s.explained_variance);
        }
    }
}
