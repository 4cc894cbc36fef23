//! Running statistics: mean and variance by Welford/Chan, for observation and return
//! normalisation.

use serde::{Deserialize, Serialize};

/// Running mean and variance (Welford/Chan, in f64), for observation and return normalisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    /// Mean per component.
    pub mean: Vec<f64>,
    /// Variance per component.
    pub var: Vec<f64>,
    /// Samples seen (starts at 1e-4, as in Gymnasium).
    pub count: f64,
}

impl RunningMeanStd {
    /// Unit statistics for `n` components.
    pub fn new(n: usize) -> Self {
        RunningMeanStd { mean: vec![0.0; n], var: vec![1.0; n], count: 1e-4 }
    }

    /// Adds a batch of `rows` rows.
    pub fn update(&mut self, xs: &[f32], rows: usize) {
        let n = self.mean.len();
        if rows == 0 {
            return;
        }
        let mut bm = vec![0.0f64; n];
        let mut bv = vec![0.0f64; n];
        for r in 0..rows {
            for k in 0..n {
                bm[k] += xs[r * n + k] as f64;
            }
        }
        bm.iter_mut().for_each(|m| *m /= rows as f64);
        for r in 0..rows {
            for k in 0..n {
                let d = xs[r * n + k] as f64 - bm[k];
                bv[k] += d * d;
            }
        }
        bv.iter_mut().for_each(|v| *v /= rows as f64);
        let (ca, cb) = (self.count, rows as f64);
        let tot = ca + cb;
        for k in 0..n {
            let delta = bm[k] - self.mean[k];
            self.mean[k] += delta * cb / tot;
            let m2 = self.var[k] * ca + bv[k] * cb + delta * delta * ca * cb / tot;
            self.var[k] = m2 / tot;
        }
        self.count = tot;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_mean_std_matches_the_batch_statistics() {
        let mut r = RunningMeanStd::new(2);
        let xs: Vec<f32> = (0..200).map(|i| ((i * 7919) % 101) as f32 / 10.0).collect();
        r.update(&xs[..100], 50);
        r.update(&xs[100..], 50);
        let col = |k: usize| xs.iter().skip(k).step_by(2).map(|x| *x as f64).collect::<Vec<_>>();
        for k in 0..2 {
            let c = col(k);
            let m = c.iter().sum::<f64>() / 100.0;
            let v = c.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 100.0;
            assert!((r.mean[k] - m).abs() < 1e-3 && (r.var[k] - v).abs() / v < 1e-3);
        }
    }
}
