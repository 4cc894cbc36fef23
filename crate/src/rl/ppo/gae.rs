//! Generalised advantage estimation: CleanRL's reverse loop, with the bootstrap on truncation
//! (never on termination). The same loop serves the reward and, under an energy budget, the cost.

/// One env's rollout as GAE reads it (all slices of the rollout's length).
#[derive(Clone, Copy, Debug)]
pub struct Trajectory<'a> {
    /// Rewards (or costs) of each step.
    pub rewards: &'a [f32],
    /// Value estimates of each step's observation.
    pub values: &'a [f32],
    /// Did the episode terminate on this step?
    pub terminated: &'a [bool],
    /// Was it truncated on this step?
    pub truncated: &'a [bool],
    /// The value of the final observation where a step truncated (read only there).
    pub bootstrap: &'a [f32],
    /// The value of the observation after the rollout's last step.
    pub last_value: f32,
}

/// GAE over one env's trajectory: `delta_t = r_t + gamma * next_value - v_t`, where the next value
/// is 0 after a termination, `bootstrap_t` (the value of the final observation) after a truncation,
/// `values[t + 1]` inside an episode and `last_value` after the rollout's last step; the advantage
/// carries over only within an episode. Writes the advantages into `adv`.
pub fn gae(tr: &Trajectory<'_>, gamma: f32, lambda: f32, adv: &mut [f32]) {
    let t_len = tr.rewards.len();
    let mut carry = 0.0f32;
    for t in (0..t_len).rev() {
        let next_value = if tr.terminated[t] {
            0.0
        } else if tr.truncated[t] {
            tr.bootstrap[t]
        } else if t + 1 < t_len {
            tr.values[t + 1]
        } else {
            tr.last_value
        };
        let done = tr.terminated[t] || tr.truncated[t];
        let delta = tr.rewards[t] + gamma * next_value - tr.values[t];
        carry = delta + if done { 0.0 } else { gamma * lambda * carry };
        adv[t] = carry;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plain GAE: advantages as sums of discounted TD errors up to the episode's end.
    fn reference_gae(tr: &Trajectory<'_>, g: f32, l: f32) -> Vec<f32> {
        let (r, v, term, trunc, boot, last) =
            (tr.rewards, tr.values, tr.terminated, tr.truncated, tr.bootstrap, tr.last_value);
        let n = r.len();
        let next_v = |t: usize| {
            if term[t] {
                0.0
            } else if trunc[t] {
                boot[t]
            } else if t + 1 < n {
                v[t + 1]
            } else {
                last
            }
        };
        (0..n)
            .map(|t| {
                let mut s = 0.0f64;
                let mut w = 1.0f64;
                let mut k = t;
                loop {
                    let delta = r[k] as f64 + g as f64 * next_v(k) as f64 - v[k] as f64;
                    s += w * delta;
                    if term[k] || trunc[k] || k + 1 == n {
                        break;
                    }
                    w *= (g * l) as f64;
                    k += 1;
                }
                s as f32
            })
            .collect()
    }

    #[test]
    fn gae_matches_a_plain_reference_with_termination_and_truncation() {
        let r = [1.0, 0.5, -1.0, 2.0, 0.0, 1.0, 3.0, -0.5];
        let v = [0.2, 0.4, -0.1, 0.9, 0.3, 0.0, 1.5, 0.7];
        let term = [false, false, true, false, false, false, false, false];
        let trunc = [false, false, false, false, true, false, false, false];
        let boot = [0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0];
        let mut adv = [0.0; 8];
        let tr = Trajectory {
            rewards: &r,
            values: &v,
            terminated: &term,
            truncated: &trunc,
            bootstrap: &boot,
            last_value: 2.0,
        };
        gae(&tr, 0.9, 0.8, &mut adv);
        let expect = reference_gae(&tr, 0.9, 0.8);
        for (a, e) in adv.iter().zip(&expect) {
            assert!((a - e).abs() < 1e-5, "{adv:?} vs {expect:?}");
        }
        // By hand: step 2 terminates, so its advantage is r - v; step 4 truncates and bootstraps
        // from the final observation's value 5.
        assert!((adv[2] - (-1.0 - -0.1)).abs() < 1e-6);
        assert!((adv[4] - (0.0 + 0.9 * 5.0 - 0.3)).abs() < 1e-6);
        // The last step bootstraps from the value after the rollout.
        assert!((adv[7] - (-0.5 + 0.9 * 2.0 - 0.7)).abs() < 1e-6);
    }
}
