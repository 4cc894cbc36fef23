//! The PPO loss of one sample, written out term by term with its gradient (CleanRL's `ppo.py`):
//! the clipped surrogate, the (optionally clipped) value loss, the entropy bonus and the KL
//! penalty; and the explained variance of a value estimate.

use crate::rl::policy::softmax;
use crate::rl::ppo::config::PpoConfig;

/// What the loss of one sample reads: the new network's outputs and the rollout's record.
#[derive(Clone, Copy, Debug)]
pub struct SampleInput<'a> {
    /// The new policy's logits.
    pub logits: &'a [f32],
    /// The new critic's value.
    pub value: f32,
    /// The action taken.
    pub action: usize,
    /// Its log-probability under the rollout's policy.
    pub old_logp: f32,
    /// The rollout policy's probabilities.
    pub old_probs: &'a [f32],
    /// The rollout critic's value.
    pub old_value: f32,
    /// The (normalised) advantage.
    pub advantage: f32,
    /// The return target of the value.
    pub ret: f32,
}

/// Per-action scratch of the loss, so that the update allocates nothing per sample.
#[derive(Clone, Debug, Default)]
pub struct LossBuffers {
    /// Probabilities of the new policy.
    pub p: Vec<f32>,
    /// Their logarithms.
    pub logp: Vec<f32>,
}

impl LossBuffers {
    /// Buffers for `actions` actions.
    pub fn new(actions: usize) -> Self {
        LossBuffers { p: vec![0.0; actions], logp: vec![0.0; actions] }
    }
}

/// The loss terms of one sample and the gradients of the total loss with respect to its logits
/// and value (the total loss of a minibatch of `mb` samples is the mean of these).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleLoss {
    /// Clipped surrogate term `max(-A r, -A clip(r, 1 - c, 1 + c))`.
    pub pg: f32,
    /// Value term `1/2 max((v - R)^2, (v_old + clip(v - v_old, -c, c) - R)^2)` (or unclipped).
    pub v: f32,
    /// Entropy of the new policy.
    pub entropy: f32,
    /// KL(old || new).
    pub kl: f32,
    /// CleanRL's approx_kl term `(r - 1) - log r`.
    pub approx_kl: f32,
    /// Did the ratio leave the clip range?
    pub clipped: bool,
    /// d loss / d logits (for this sample, before dividing by the minibatch size).
    pub d_logits: Vec<f32>,
    /// d loss / d value.
    pub d_value: f32,
}

/// The PPO loss of one sample: `pg - ent_coef H + vf_coef v + kl_coef KL`.
pub fn sample_loss(input: &SampleInput<'_>, cfg: &PpoConfig, kl_coef: f32) -> SampleLoss {
    let a = input.logits.len();
    let mut buffers = LossBuffers::new(a);
    let mut d_logits = vec![0.0f32; a];
    let mut s = sample_loss_into(input, cfg, kl_coef, &mut buffers, &mut d_logits);
    s.d_logits = d_logits;
    s
}

/// [`sample_loss`] with the caller's buffers and gradient output (one slot per action), so that the
/// update loop allocates nothing per sample; `d_logits` of the result is empty.
pub fn sample_loss_into(
    input: &SampleInput<'_>,
    cfg: &PpoConfig,
    kl_coef: f32,
    buffers: &mut LossBuffers,
    d_logits: &mut [f32],
) -> SampleLoss {
    let SampleInput { logits, value, action, old_logp, old_probs, old_value, advantage, ret } = *input;
    let (p, logp) = (&mut buffers.p[..], &mut buffers.logp[..]);
    softmax(logits, p);
    for (l, x) in logp.iter_mut().zip(p.iter()) {
        *l = libm::logf(x.max(1e-30));
    }
    let logratio = logp[action] - old_logp;
    let ratio = libm::expf(logratio);
    let c = cfg.clip_coef;
    let clipped_ratio = ratio.clamp(1.0 - c, 1.0 + c);
    let (u, k) = (-advantage * ratio, -advantage * clipped_ratio);
    let pg = u.max(k);
    // d pg / d logp_a: the unclipped branch, unless the clipped one is the max and binds.
    let binds = k > u && (ratio < 1.0 - c || ratio > 1.0 + c);
    let d_logp = if binds { 0.0 } else { -advantage * ratio };
    let entropy: f32 = -p.iter().zip(logp.iter()).map(|(p, l)| p * l).sum::<f32>();
    let kl: f32 = old_probs
        .iter()
        .zip(logp.iter())
        .map(|(q, l)| if *q > 0.0 { q * (libm::logf(*q) - l) } else { 0.0 })
        .sum();
    for (j, d) in d_logits.iter_mut().enumerate() {
        let onehot = if j == action { 1.0 } else { 0.0 };
        *d = d_logp * (onehot - p[j])
            + cfg.ent_coef * p[j] * (logp[j] + entropy)
            + kl_coef * (p[j] - old_probs[j]);
    }
    // Value loss.
    let unclipped = (value - ret) * (value - ret);
    let (v, d_v) = if cfg.clip_vloss {
        let vc = old_value + (value - old_value).clamp(-c, c);
        let clipped = (vc - ret) * (vc - ret);
        if clipped > unclipped {
            let inside = (value - old_value).abs() < c;
            (0.5 * clipped, if inside { vc - ret } else { 0.0 })
        } else {
            (0.5 * unclipped, value - ret)
        }
    } else {
        (0.5 * unclipped, value - ret)
    };
    SampleLoss {
        pg,
        v,
        entropy,
        kl,
        approx_kl: (ratio - 1.0) - logratio,
        clipped: (ratio - 1.0).abs() > c,
        d_logits: Vec::new(),
        d_value: cfg.vf_coef * d_v,
    }
}

/// `1 - var(returns - values) / var(returns)`.
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let n = values.len().max(1) as f64;
    let mean = |xs: &mut dyn Iterator<Item = f64>| xs.sum::<f64>() / n;
    let mr = mean(&mut returns.iter().map(|x| *x as f64));
    let vr = mean(&mut returns.iter().map(|x| (*x as f64 - mr).powi(2)));
    let md = mean(&mut returns.iter().zip(values).map(|(r, v)| (*r - *v) as f64));
    let vd = mean(&mut returns.iter().zip(values).map(|(r, v)| ((*r - *v) as f64 - md).powi(2)));
    if vr == 0.0 {
        f32::NAN
    } else {
        (1.0 - vd / vr) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn losses_match_hand_computed_examples() {
        let cfg = PpoConfig { clip_coef: 0.2, ent_coef: 0.0, vf_coef: 0.5, ..PpoConfig::default() };
        // Two actions, equal logits: p = 0.5 each. Old log-prob of action 0 was ln 0.4, so the
        // ratio is 1.25, above 1.2.
        let logits = [0.0f32, 0.0];
        let old = [0.4f32, 0.6];
        let s = sample_loss(
            &SampleInput {
                logits: &logits,
                value: 1.0,
                action: 0,
                old_logp: libm::logf(0.4),
                old_probs: &old,
                old_value: 1.0,
                advantage: 2.0,
                ret: 1.5,
            },
            &cfg,
            0.0,
        );
        // A = 2 > 0: max(-2 * 1.25, -2 * 1.2) = -2.4, the clipped branch binds: no gradient.
        assert!((s.pg - -2.4).abs() < 1e-6, "{s:?}");
        assert_eq!(s.d_logits, vec![0.0, 0.0]);
        assert!(s.clipped);
        // With A = -2 the unclipped branch is the max: pg = 2.5, d pg / d logp = 2 * 1.25.
        let s = sample_loss(
            &SampleInput {
                logits: &logits,
                value: 1.0,
                action: 0,
                old_logp: libm::logf(0.4),
                old_probs: &old,
                old_value: 1.0,
                advantage: -2.0,
                ret: 1.5,
            },
            &cfg,
            0.0,
        );
        assert!((s.pg - 2.5).abs() < 1e-6);
        assert!((s.d_logits[0] - 2.5 * 0.5).abs() < 1e-6 && (s.d_logits[1] + 2.5 * 0.5).abs() < 1e-6);
        // Value: v = 1, R = 1.5, old value 1: unclipped 0.5 * 0.25; gradient vf_coef (v - R).
        assert!((s.v - 0.125).abs() < 1e-6 && (s.d_value - 0.5 * -0.5).abs() < 1e-6);
        // Value clipping: v moved 0.5 from the old 0.0, clipped to 0.2; R = 1: the clipped error
        // 0.8^2 exceeds 0.5^2, so it counts and has no gradient.
        let s = sample_loss(
            &SampleInput {
                logits: &logits,
                value: 0.5,
                action: 0,
                old_logp: libm::logf(0.5),
                old_probs: &[0.5, 0.5],
                old_value: 0.0,
                advantage: 0.0,
                ret: 1.0,
            },
            &cfg,
            0.0,
        );
        assert!((s.v - 0.5 * 0.64).abs() < 1e-6 && s.d_value == 0.0, "{s:?}");
        // Entropy of a uniform pair is ln 2; its gradient vanishes there.
        assert!((s.entropy - core::f32::consts::LN_2).abs() < 1e-6);
        // KL(old || new) of identical distributions is 0; otherwise sum q ln(q/p).
        assert!(s.kl.abs() < 1e-7);
        let s = sample_loss(
            &SampleInput {
                logits: &logits,
                value: 0.0,
                action: 1,
                old_logp: libm::logf(0.6),
                old_probs: &old,
                old_value: 0.0,
                advantage: 0.0,
                ret: 0.0,
            },
            &cfg,
            1.0,
        );
        let kl = 0.4 * (0.4f32 / 0.5).ln() + 0.6 * (0.6f32 / 0.5).ln();
        assert!((s.kl - kl).abs() < 1e-6);
        // Its gradient is p - q.
        assert!((s.d_logits[0] - (0.5 - 0.4)).abs() < 1e-6);
    }

    #[test]
    fn loss_gradients_match_finite_differences() {
        let cfg = PpoConfig { clip_coef: 0.3, ent_coef: 0.05, vf_coef: 0.7, ..PpoConfig::default() };
        let old = [0.1f32, 0.2, 0.3, 0.4];
        let total = |l: &[f32], v: f32| {
            let s = sample_loss(
                &SampleInput {
                    logits: l,
                    value: v,
                    action: 2,
                    old_logp: libm::logf(0.3),
                    old_probs: &old,
                    old_value: 0.1,
                    advantage: -1.3,
                    ret: 0.8,
                },
                &cfg,
                0.4,
            );
            s.pg - cfg.ent_coef * s.entropy + cfg.vf_coef * s.v + 0.4 * s.kl
        };
        let logits = [0.3f32, -0.2, 0.25, 0.1];
        let s = sample_loss(
            &SampleInput {
                logits: &logits,
                value: 0.2,
                action: 2,
                old_logp: libm::logf(0.3),
                old_probs: &old,
                old_value: 0.1,
                advantage: -1.3,
                ret: 0.8,
            },
            &cfg,
            0.4,
        );
        for j in 0..4 {
            let h = 1e-3;
            let mut p = logits;
            p[j] += h;
            let mut m = logits;
            m[j] -= h;
            let fd = (total(&p, 0.2) - total(&m, 0.2)) / (2.0 * h);
            assert!((fd - s.d_logits[j]).abs() < 2e-3, "logit {j}: fd {fd} vs {}", s.d_logits[j]);
        }
        let fd = (total(&logits, 0.2 + 1e-3) - total(&logits, 0.2 - 1e-3)) / 2e-3;
        assert!((fd - s.d_value).abs() < 2e-3, "value: fd {fd} vs {}", s.d_value);
    }
}
