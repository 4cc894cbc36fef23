//! What leaves the process: the versioned policy file that Rust, JS and Python all read
//! ([`policy_file`]), and (native only) files written atomically and read with a size limit
//! ([`fs`]).

#[cfg(not(target_arch = "wasm32"))]
pub mod fs;
pub mod policy_file;

pub use self::policy_file::{PolicyFile, MAX_POLICY_BYTES};
