//! What leaves the process: the versioned policy file that Rust, JS and Python all read
//! (`policy_file`), and (native only) files written atomically and read with a size limit
//! (`fs`).

#[cfg(not(target_arch = "wasm32"))]
mod fs;
mod policy_file;

#[cfg(not(target_arch = "wasm32"))]
pub use self::fs::{create_dir_all, read_text, write_atomically};
pub use self::policy_file::{
    action_names, Architecture, PolicyFile, Training, FORMAT, MAX_POLICY_BYTES, VERSION,
};
