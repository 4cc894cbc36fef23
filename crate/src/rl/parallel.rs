//! Work spread over threads where the `parallel` feature is on (native only), in an order that
//! does not change results: each item is computed alone and results come back in item order.

use crate::error::Error;

/// Runs `f` on every worker, in parallel where the `parallel` feature is on (native only).
pub(crate) fn run_each<W: Send>(
    workers: &mut [W],
    threads: usize,
    f: impl Fn(&mut W) -> Result<(), Error> + Sync + Send,
) -> Result<(), Error> {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        if threads != 1 {
            return with_pool(threads, || workers.par_iter_mut().map(&f).collect::<Result<(), Error>>());
        }
    }
    let _ = threads;
    workers.iter_mut().try_for_each(f)
}

/// Maps chunks in parallel (native) or in order; results come back in chunk order.
pub(crate) fn map_chunks<R: Send>(
    chunks: &[&[usize]],
    threads: usize,
    f: impl Fn(&[usize]) -> R + Sync + Send,
) -> Vec<R> {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        if threads != 1 {
            return with_pool(threads, || chunks.par_iter().map(|c| f(c)).collect());
        }
    }
    let _ = threads;
    chunks.iter().map(|c| f(c)).collect()
}

#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
fn with_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    use std::sync::OnceLock;
    type Pools = std::sync::Mutex<Vec<(usize, std::sync::Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    if threads == 0 {
        return f();
    }
    let pools = POOLS.get_or_init(|| std::sync::Mutex::new(Vec::new()));
    let pool = {
        let mut list = pools.lock().unwrap_or_else(|e| e.into_inner());
        match list.iter().find(|(n, _)| *n == threads) {
            Some((_, p)) => p.clone(),
            None => match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
                Ok(p) => {
                    let p = std::sync::Arc::new(p);
                    list.push((threads, p.clone()));
                    p
                }
                Err(_) => return f(),
            },
        }
    };
    pool.install(f)
}
