//! The statistics of one PPO update (CleanRL's diagnostics, the episodes that ended, the energy
//! budget's multiplier) and the per-update CSV that `pushwork train` and Python's `train` write,
//! its header and rows made from one list of the fields.

use serde::{Deserialize, Serialize};

/// Minibatch statistics of one update, CleanRL's diagnostics among them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Update index (from 1).
    pub update: u64,
    /// Environment steps so far.
    pub global_step: u64,
    /// Learning rate used.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub learning_rate: f32,
    /// Policy (surrogate) loss, mean over minibatches.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub pg_loss: f32,
    /// Value loss.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub v_loss: f32,
    /// Mean entropy of the policy.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub entropy: f32,
    /// Approximate KL(old || new), CleanRL's `((ratio - 1) - log ratio).mean()`.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub approx_kl: f32,
    /// Fraction of samples whose ratio left the clip range.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub clipfrac: f32,
    /// Explained variance of the values on the batch's returns.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub explained_variance: f32,
    /// KL penalty coefficient after adaptation.
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub kl_coef: f32,
    /// Epochs run (fewer than configured after a KL early stop).
    pub epochs: usize,
    /// Episodes that ended in this rollout.
    pub episodes: usize,
    /// Their mean return (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_return: f64,
    /// Their success rate (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub success_rate: f64,
    /// Mean pushing energy of the successful ones (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub success_energy: f64,
    /// Mean exact friction work of the successful ones (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub success_exact_work: f64,
    /// Under an energy budget: the multiplier lambda after this update (0 otherwise).
    #[serde(default)]
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub lagrange_multiplier: f64,
    /// Under an energy budget: the mean energy the budget counts over the episodes that ended in
    /// this rollout, failures included (J; NaN if none ended or without a budget).
    #[serde(default)]
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub episode_energy: f64,
    /// Under an energy budget: the cost critic's loss.
    #[serde(default)]
    #[serde(deserialize_with = "crate::math::nan_or_f32")]
    pub cost_v_loss: f32,
}

/// The CSV's header and row from one list of fields, in column order.
macro_rules! csv_columns {
    ($first:ident $(, $field:ident)* $(,)?) => {
        impl UpdateStats {
            /// The header of the per-update CSV that `pushwork train` (and Python's `train`) write.
            pub const CSV_HEADER: &'static str = concat!(stringify!($first) $(, ",", stringify!($field))*);

            /// This update as a row of that CSV (each value as `Display` writes it).
            pub fn csv_row(&self) -> String {
                let mut row = self.$first.to_string();
                $(
                    row.push(',');
                    row.push_str(&self.$field.to_string());
                )*
                row
            }
        }
    };
}

csv_columns!(
    update,
    global_step,
    episodes,
    success_rate,
    success_energy,
    success_exact_work,
    mean_return,
    pg_loss,
    v_loss,
    entropy,
    approx_kl,
    clipfrac,
    explained_variance,
    learning_rate,
    lagrange_multiplier,
    episode_energy,
    cost_v_loss,
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_header_and_row_name_the_same_fields() {
        let s = UpdateStats {
            update: 3,
            global_step: 4096,
            learning_rate: 0.25,
            pg_loss: -0.5,
            v_loss: 1.5,
            entropy: 1.25,
            approx_kl: 0.0625,
            clipfrac: 0.125,
            explained_variance: 0.75,
            kl_coef: 0.2,
            epochs: 10,
            episodes: 7,
            mean_return: -12.5,
            success_rate: 0.5,
            success_energy: 81.75,
            success_exact_work: 80.5,
            lagrange_multiplier: 2.5,
            episode_energy: 99.5,
            cost_v_loss: 0.375,
        };
        let header: Vec<&str> = UpdateStats::CSV_HEADER.split(',').collect();
        let row = s.csv_row();
        let values: Vec<&str> = row.split(',').collect();
        assert_eq!(header.len(), values.len());
        let json = serde_json::to_value(&s).unwrap();
        for (name, value) in header.iter().zip(&values) {
            let want = json.get(*name).unwrap_or_else(|| panic!("column {name} is not a field"));
            assert_eq!(value.parse::<f64>().unwrap(), want.as_f64().unwrap(), "column {name}");
        }
        // Every field but the two that describe the optimiser, not the run, is a column.
        assert_eq!(header.len() + 2, json.as_object().unwrap().len());
    }
}
