//! Training runs: the one recipe that the CLI, `reproduce`, the browser and Python share
//! (`recipe`), and checkpoints that resume a run bit for bit (`checkpoint`).

mod checkpoint;
mod recipe;

pub use self::checkpoint::{Checkpoint, MAX_CHECKPOINT_BYTES};
pub use self::recipe::{
    paper_scene_names, training_shaping, PpoOverrides, Progress, Recipe, Trained, MASS_ENT_COEF,
};
