//! Training runs: the one recipe that the CLI, `reproduce`, the browser and Python share
//! ([`recipe`]), and checkpoints that resume a run bit for bit ([`checkpoint`]).

pub mod checkpoint;
pub mod recipe;

pub use self::checkpoint::Checkpoint;
pub use self::recipe::{training_shaping, PpoOverrides, Progress, Recipe, Trained};
