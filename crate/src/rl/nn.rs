//! A small dense network written out by hand: tanh MLPs with a flat parameter vector, batched
//! forward and backward passes, orthogonal init, and Adam.
//!
//! Written here rather than taken from a framework: at this size (8-64-64-4) every framework is
//! overhead-bound. Measured on this kind of machine for a 16-64-64-5 MLP, batch 256, forward +
//! backward + Adam: plain Rust 0.4 to 0.6 ms per update and 0.3 to 0.5 us per single forward; candle
//! 0.11 0.95 ms and 3.9 us; burn 0.22 1.1 to 1.4 ms and 13 to 16 us plus 2.3 MB of wasm. The price
//! is proof: gradients against finite differences and Adam against a hand-computed sequence are
//! tested below.

use serde::{Deserialize, Serialize};

use crate::math::{uniform, SeededRng};

/// tanh as a rational function (Eigen's float kernel): accurate to a few ulp on [-7.9, 7.9],
/// within an ulp of +-1 beyond, and made of plain arithmetic, so identical on every platform. glibc's tanhf
/// was 45% of an update's time.
#[inline]
pub fn tanh(x: f32) -> f32 {
    const A1: f32 = 4.893_524_6e-3;
    const A3: f32 = 6.372_619e-4;
    const A5: f32 = 1.485_722_4e-5;
    const A7: f32 = 5.122_297e-8;
    const A9: f32 = -8.604_672e-11;
    const A11: f32 = 2.000_188e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_7e-3;
    const B4: f32 = 1.185_347e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-7.905_311, 7.905_311);
    if x.abs() < 4e-4 {
        return x;
    }
    let x2 = x * x;
    let p = x * (A1 + x2 * (A3 + x2 * (A5 + x2 * (A7 + x2 * (A9 + x2 * (A11 + x2 * A13))))));
    let q = B0 + x2 * (B2 + x2 * (B4 + x2 * B6));
    p / q
}

/// Dot product with eight independent accumulators, summed in a fixed order: vectorisable
/// (a plain `sum` of products is a sequential reduction the compiler may not reorder) and the same
/// result on every platform.
#[inline]
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (ca, ra) = a[..n].as_chunks::<8>();
    let (cb, rb) = b[..n].as_chunks::<8>();
    let mut acc = [0.0f32; 8];
    for (x, y) in ca.iter().zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0f32;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail
}

/// `y += a x`, elementwise.
#[inline]
pub fn axpy(y: &mut [f32], a: f32, x: &[f32]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

/// The widths of the column tiles a dense layer is summed in, widest first: a layer of 64 outputs
/// is four tiles of 16, one of 4 outputs a tile of 4, one of 1 (a value) a tile of 1.
const TILES: [usize; 3] = [16, 4, 1];

/// The column tiles `(start, width)` of a layer of `no` outputs.
fn tiles(no: usize) -> impl Iterator<Item = (usize, usize)> {
    let mut c = 0;
    core::iter::from_fn(move || {
        let t = *TILES.iter().find(|&&t| c + t <= no)?;
        c += t;
        Some((c - t, t))
    })
}

/// A dense layer without its activation: `out[i] = bias + sum_j x[i][j] w[j]` for each row `i`
/// of `x` (rows of `ni` inputs; `w` row `j` holds input `j`'s weights to every output). Each
/// output is summed over `j` in order, as `axpy` row by row would (the same bits); a tile of
/// outputs stays in registers across the inputs, one load per product where the row-by-row form
/// took two loads and a store.
fn layer_forward(x: &[f32], ni: usize, w: &[f32], bias: &[f32], out: &mut [f32]) {
    let no = bias.len();
    // Two rows at a time share each load of a weight tile and double the independent sums (a
    // tile of one row is a chain of dependent additions per register).
    let pairs = (x.len() / ni).min(out.len() / no) / 2;
    let (x2, x1) = x.split_at(pairs * 2 * ni);
    let (o2, o1) = out.split_at_mut(pairs * 2 * no);
    for (xi, yi) in x2.chunks_exact(2 * ni).zip(o2.chunks_exact_mut(2 * no)) {
        let (xa, xb) = xi.split_at(ni);
        let (ya, yb) = yi.split_at_mut(no);
        for (c, t) in tiles(no) {
            match t {
                16 => forward_tile2::<16>([xa, xb], w, no, c, bias, [&mut *ya, &mut *yb]),
                4 => forward_tile2::<4>([xa, xb], w, no, c, bias, [&mut *ya, &mut *yb]),
                _ => forward_tile2::<1>([xa, xb], w, no, c, bias, [&mut *ya, &mut *yb]),
            }
        }
    }
    for (xi, yi) in x1.chunks_exact(ni).zip(o1.chunks_exact_mut(no)) {
        for (c, t) in tiles(no) {
            match t {
                16 => forward_tile::<16>(xi, w, no, c, bias, yi),
                4 => forward_tile::<4>(xi, w, no, c, bias, yi),
                _ => forward_tile::<1>(xi, w, no, c, bias, yi),
            }
        }
    }
}

/// [`forward_tile`] of two rows at once, each summed as it would be alone.
#[inline(always)]
fn forward_tile2<const T: usize>(
    x: [&[f32]; 2],
    w: &[f32],
    no: usize,
    c: usize,
    bias: &[f32],
    y: [&mut [f32]; 2],
) {
    let mut acc = [0.0f32; T];
    acc.copy_from_slice(&bias[c..c + T]);
    let mut acc2 = acc;
    for (j, (&xj, &xk)) in x[0].iter().zip(x[1]).enumerate() {
        let row = &w[j * no + c..j * no + c + T];
        for k in 0..T {
            acc[k] += xj * row[k];
            acc2[k] += xk * row[k];
        }
    }
    let [ya, yb] = y;
    ya[c..c + T].copy_from_slice(&acc);
    yb[c..c + T].copy_from_slice(&acc2);
}

#[inline(always)]
fn forward_tile<const T: usize>(xi: &[f32], w: &[f32], no: usize, c: usize, bias: &[f32], yi: &mut [f32]) {
    let mut acc = [0.0f32; T];
    acc.copy_from_slice(&bias[c..c + T]);
    for (j, &xj) in xi.iter().enumerate() {
        let row = &w[j * no + c..j * no + c + T];
        for k in 0..T {
            acc[k] += xj * row[k];
        }
    }
    yi[c..c + T].copy_from_slice(&acc);
}

/// A dense layer's parameter gradients over a batch: `gw[j] += sum_i x[i][j] dy[i]` and
/// `gb += sum_i dy[i]`, each element summed over the rows `i` in order, as `axpy` row by row would
/// (the same bits), with a tile of columns in registers across the rows.
fn layer_grads(x: &[f32], dy: &[f32], gw: &mut [f32], gb: &mut [f32]) {
    let no = gb.len();
    for (c, t) in tiles(no) {
        match t {
            16 => grads_tile::<16>(x, dy, no, c, gw, gb),
            4 => grads_tile::<4>(x, dy, no, c, gw, gb),
            _ => grads_tile::<1>(x, dy, no, c, gw, gb),
        }
    }
}

#[inline(always)]
fn grads_tile<const T: usize>(x: &[f32], dy: &[f32], no: usize, c: usize, gw: &mut [f32], gb: &mut [f32]) {
    let ni = gw.len() / no;
    let mut acc = [0.0f32; T];
    acc.copy_from_slice(&gb[c..c + T]);
    for d in dy.chunks_exact(no) {
        let d = &d[c..c + T];
        for k in 0..T {
            acc[k] += d[k];
        }
    }
    gb[c..c + T].copy_from_slice(&acc);
    // Two inputs at a time, so that each row's tile of `dy` is loaded once for both; each element
    // is still summed over the rows in order.
    let mut j = 0;
    while j + 2 <= ni {
        let mut acc2 = [0.0f32; T];
        acc.copy_from_slice(&gw[j * no + c..j * no + c + T]);
        acc2.copy_from_slice(&gw[(j + 1) * no + c..(j + 1) * no + c + T]);
        for (xi, d) in x.chunks_exact(ni).zip(dy.chunks_exact(no)) {
            let (x0, x1, d) = (xi[j], xi[j + 1], &d[c..c + T]);
            for k in 0..T {
                acc[k] += x0 * d[k];
                acc2[k] += x1 * d[k];
            }
        }
        gw[j * no + c..j * no + c + T].copy_from_slice(&acc);
        gw[(j + 1) * no + c..(j + 1) * no + c + T].copy_from_slice(&acc2);
        j += 2;
    }
    if j < ni {
        let g = &mut gw[j * no + c..j * no + c + T];
        acc.copy_from_slice(g);
        for (xi, d) in x.chunks_exact(ni).zip(dy.chunks_exact(no)) {
            let (xj, d) = (xi[j], &d[c..c + T]);
            for k in 0..T {
                acc[k] += xj * d[k];
            }
        }
        g.copy_from_slice(&acc);
    }
}

/// A multilayer perceptron: linear layers with tanh between them and a linear output.
/// Parameters live in one flat vector: per layer the weights (inputs x outputs, row-major: row j
/// holds input j's weights to every output, so a layer is a sum of scaled rows, free of the
/// dependency chain of a dot product), then the biases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Layer widths, input first: `[8, 64, 64, 4]`.
    pub sizes: Vec<usize>,
    /// All parameters.
    pub params: Vec<f32>,
}

/// Activations of a batch, kept for the backward pass.
#[derive(Clone, Debug, Default)]
pub struct Tape {
    acts: Vec<Vec<f32>>,
    grad_a: Vec<f32>,
    grad_b: Vec<f32>,
    n: usize,
}

impl Mlp {
    /// Number of parameters of a network with these widths.
    pub fn param_count(sizes: &[usize]) -> usize {
        sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// A network with orthogonal weights: gain sqrt(2) on hidden layers, `out_gain` on the output
    /// layer (0.01 for policy logits, 1 for a value), zero biases (CleanRL's init).
    pub fn orthogonal(sizes: &[usize], out_gain: f32, rng: &mut SeededRng) -> Mlp {
        let mut params = Vec::with_capacity(Self::param_count(sizes));
        let layers = sizes.len() - 1;
        for (l, w) in sizes.windows(2).enumerate() {
            let gain = if l + 1 == layers { out_gain } else { core::f32::consts::SQRT_2 };
            // An outputs x inputs orthogonal matrix, stored transposed.
            let m = orthogonal_matrix(w[1], w[0], rng);
            for j in 0..w[0] {
                params.extend((0..w[1]).map(|o| m[o * w[0] + j] * gain));
            }
            params.extend(core::iter::repeat_n(0.0, w[1]));
        }
        Mlp { sizes: sizes.to_vec(), params }
    }

    /// Input width.
    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    /// Output width.
    pub fn outputs(&self) -> usize {
        *self.sizes.last().unwrap_or(&0)
    }

    /// Forward pass of one input into `out`, using `scratch` (two buffers of the widest layer).
    pub fn forward_one(&self, x: &[f32], out: &mut [f32], scratch: &mut [Vec<f32>; 2]) {
        let layers = self.sizes.len() - 1;
        let mut off = 0;
        let [a, b] = scratch;
        a.clear();
        a.extend_from_slice(x);
        for l in 0..layers {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            let w = &self.params[off..off + ni * no];
            let bias = &self.params[off + ni * no..off + ni * no + no];
            off += ni * no + no;
            b.clear();
            b.resize(no, 0.0);
            layer_forward(a, ni, w, bias, b);
            if l + 1 < layers {
                b.iter_mut().for_each(|y| *y = tanh(*y));
            }
            core::mem::swap(a, b);
        }
        out.copy_from_slice(&a[..out.len()]);
    }

    /// Forward pass of a batch (`n` rows of inputs); returns the outputs (`n` rows), keeping
    /// activations in `tape` for [`Mlp::backward`].
    pub fn forward<'t>(&self, x: &[f32], n: usize, tape: &'t mut Tape) -> &'t [f32] {
        let layers = self.sizes.len() - 1;
        tape.acts.resize_with(layers + 1, Vec::new);
        tape.n = n;
        tape.acts[0].clear();
        tape.acts[0].extend_from_slice(&x[..n * self.sizes[0]]);
        let mut off = 0;
        for l in 0..layers {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            let w = &self.params[off..off + ni * no];
            let bias = &self.params[off + ni * no..off + ni * no + no];
            off += ni * no + no;
            let (prev, next) = tape.acts.split_at_mut(l + 1);
            let (input, output) = (&prev[l], &mut next[0]);
            // Every element is written below: no need to clear it first (a memset of the batch).
            output.resize(n * no, 0.0);
            layer_forward(input, ni, w, bias, output);
            if l + 1 < layers {
                output.iter_mut().for_each(|y| *y = tanh(*y));
            }
        }
        &tape.acts[layers]
    }

    /// Backward pass: adds to `grad` (same layout as `params`) the gradient of a loss whose
    /// gradient with respect to the outputs of the last [`Mlp::forward`] is `d_out`.
    pub fn backward(&self, tape: &mut Tape, d_out: &[f32], grad: &mut [f32]) {
        let layers = self.sizes.len() - 1;
        let n = tape.n;
        let Tape { acts, grad_a, grad_b, .. } = tape;
        grad_a.clear();
        grad_a.extend_from_slice(&d_out[..n * self.outputs()]);
        let mut off = self.params.len();
        for l in (0..layers).rev() {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            off -= ni * no + no;
            let w = &self.params[off..off + ni * no];
            let (gw, gb) = grad[off..off + ni * no + no].split_at_mut(ni * no);
            let input = &acts[l];
            // grad_a holds d loss / d (pre-activation) of layer l's output.
            layer_grads(&input[..n * ni], &grad_a[..n * no], gw, gb);
            if l == 0 {
                break;
            }
            // Into the previous layer, through its tanh (every element written).
            grad_b.resize(n * ni, 0.0);
            for i in 0..n {
                let dy = &grad_a[i * no..(i + 1) * no];
                let dx = &mut grad_b[i * ni..(i + 1) * ni];
                let a = &input[i * ni..(i + 1) * ni];
                for j in 0..ni {
                    dx[j] = dot(&w[j * no..(j + 1) * no], dy) * (1.0 - a[j] * a[j]);
                }
            }
            core::mem::swap(grad_a, grad_b);
        }
    }

    /// Checks shapes and values (for networks read from files).
    pub fn validate(&self, name: &str) -> Result<(), crate::Error> {
        if self.sizes.len() < 2 || self.sizes.len() > 10 || self.sizes.iter().any(|&s| s == 0 || s > 4096) {
            return Err(crate::Error::invalid(
                format!("{name}.sizes"),
                "must list 2 to 10 widths of 1 to 4096",
            ));
        }
        let expected = Self::param_count(&self.sizes);
        if self.params.len() != expected {
            return Err(crate::Error::Length {
                what: "network parameters",
                got: self.params.len(),
                expected,
            });
        }
        if let Some(i) = self.params.iter().position(|p| !p.is_finite()) {
            return Err(crate::Error::invalid(format!("{name}.params[{i}]"), "must be finite"));
        }
        Ok(())
    }
}

/// A `rows x cols` matrix (row-major) with orthonormal rows or columns: Gram-Schmidt on Gaussian
/// samples (Box-Muller on the seeded generator).
fn orthogonal_matrix(rows: usize, cols: usize, rng: &mut SeededRng) -> Vec<f32> {
    let (long, short) = (rows.max(cols), rows.min(cols));
    // `short` orthonormal vectors of length `long`.
    let mut vs: Vec<Vec<f64>> = Vec::with_capacity(short);
    while vs.len() < short {
        let mut v: Vec<f64> = (0..long)
            .map(|_| {
                let u1 = uniform(rng).max(1e-300);
                let u2 = uniform(rng);
                libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
            })
            .collect();
        for u in &vs {
            let d: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            for (a, b) in v.iter_mut().zip(u) {
                *a -= d * b;
            }
        }
        let norm = libm::sqrt(v.iter().map(|a| a * a).sum::<f64>());
        if norm > 1e-6 {
            v.iter_mut().for_each(|a| *a /= norm);
            vs.push(v);
        }
    }
    let mut m = vec![0.0f32; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            m[r * cols + c] = if rows >= cols { vs[c][r] } else { vs[r][c] } as f32;
        }
    }
    m
}

/// Adam (Kingma and Ba) with bias correction, over a flat parameter vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// First moments.
    pub m: Vec<f32>,
    /// Second moments.
    pub v: Vec<f32>,
    /// Steps taken.
    pub t: u64,
    /// beta1 (default 0.9).
    pub beta1: f32,
    /// beta2 (default 0.999).
    pub beta2: f32,
    /// epsilon (default 1e-5, as CleanRL's PPO).
    pub eps: f32,
}

impl Adam {
    /// A fresh optimiser for `n` parameters.
    pub fn new(n: usize) -> Self {
        Adam { m: vec![0.0; n], v: vec![0.0; n], t: 0, beta1: 0.9, beta2: 0.999, eps: 1e-5 }
    }

    /// Checks a restored optimiser against its network's parameter count.
    pub fn validate(&self, name: &str, params: usize) -> Result<(), crate::Error> {
        if self.m.len() != params || self.v.len() != params {
            return Err(crate::Error::invalid(
                name,
                format!("holds moments for {} parameters, not {params}", self.m.len()),
            ));
        }
        let ok = self.m.iter().chain(&self.v).all(|x| x.is_finite())
            && [self.beta1, self.beta2, self.eps].iter().all(|x| x.is_finite() && *x >= 0.0);
        if !ok {
            return Err(crate::Error::invalid(name, "must be finite"));
        }
        Ok(())
    }

    /// One step of size `lr` along `grad`.
    pub fn step(&mut self, params: &mut [f32], grad: &[f32], lr: f32) {
        self.t += 1;
        let c1 = 1.0 - libm::powf(self.beta1, self.t as f32);
        let c2 = 1.0 - libm::powf(self.beta2, self.t as f32);
        let step = lr * libm::sqrtf(c2) / c1;
        for (((p, g), m), v) in params.iter_mut().zip(grad).zip(&mut self.m).zip(&mut self.v) {
            *m = self.beta1 * *m + (1.0 - self.beta1) * g;
            *v = self.beta2 * *v + (1.0 - self.beta2) * g * g;
            *p -= step * *m / (libm::sqrtf(*v) + self.eps * libm::sqrtf(c2));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_xoshiro::rand_core::SeedableRng;

    #[test]
    fn fast_tanh_matches_tanh() {
        let mut worst: f64 = 0.0;
        for i in -2000..=2000 {
            let x = i as f32 * 0.005;
            worst = worst.max((tanh(x) as f64 - libm::tanh(x as f64)).abs());
        }
        assert!(worst < 5e-7, "{worst}"); // 4 ulp near 1
        assert!((tanh(50.0) - 1.0).abs() <= f32::EPSILON && (tanh(-50.0) + 1.0).abs() <= f32::EPSILON);
    }

    #[test]
    fn orthogonal_init_is_orthogonal() {
        let mut rng = SeededRng::seed_from_u64(3);
        for (r, c) in [(64, 8), (8, 64), (64, 64)] {
            let m = orthogonal_matrix(r, c, &mut rng);
            let (long, short) = (r.max(c), r.min(c));
            for a in 0..short {
                for b in 0..short {
                    let dot: f32 =
                        (0..long)
                            .map(|k| {
                                if r >= c {
                                    m[k * c + a] * m[k * c + b]
                                } else {
                                    m[a * c + k] * m[b * c + k]
                                }
                            })
                            .sum();
                    assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-5);
                }
            }
        }
    }

    /// A scalar loss of the outputs: sum of c_k y_k^2 / 2 (so d loss / d y = c y).
    fn loss(net: &Mlp, x: &[f32], n: usize, c: &[f32]) -> f64 {
        let mut tape = Tape::default();
        let y = net.forward(x, n, &mut tape);
        y.iter().zip(c.iter().cycle()).map(|(y, c)| 0.5 * (*c as f64) * (*y as f64) * (*y as f64)).sum()
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut rng = SeededRng::seed_from_u64(9);
        let mut net = Mlp::orthogonal(&[5, 7, 6, 3], 1.0, &mut rng);
        for (i, p) in net.params.iter_mut().enumerate() {
            *p += 0.05 * ((i * 37 % 11) as f32 - 5.0) / 5.0;
        }
        let n = 4;
        let x: Vec<f32> = (0..n * 5).map(|i| ((i * 13 % 17) as f32 - 8.0) / 6.0).collect();
        let c = [1.0f32, -0.5, 2.0];
        let mut tape = Tape::default();
        let y = net.forward(&x, n, &mut tape).to_vec();
        let d: Vec<f32> = y.iter().zip(c.iter().cycle()).map(|(y, c)| c * y).collect();
        let mut grad = vec![0.0f32; net.params.len()];
        net.backward(&mut tape, &d, &mut grad);
        let mut checked = 0;
        for k in (0..net.params.len()).step_by(2) {
            let h = 1e-2f32;
            let mut plus = net.clone();
            plus.params[k] += h;
            let mut minus = net.clone();
            minus.params[k] -= h;
            let fd = (loss(&plus, &x, n, &c) - loss(&minus, &x, n, &c)) / (2.0 * h as f64);
            let g = grad[k] as f64;
            assert!((fd - g).abs() <= 2e-3 * fd.abs().max(g.abs()) + 2e-4, "param {k}: fd {fd} vs {g}");
            checked += 1;
        }
        assert!(checked > 40);
    }

    #[test]
    fn adam_follows_the_hand_computed_sequence() {
        // One parameter, gradient 2 then -1 then 0.5, lr 0.1 (betas 0.9, 0.999, eps 1e-5).
        let mut adam = Adam::new(1);
        let mut p = [1.0f32];
        let mut expect = 1.0f64;
        let (mut m, mut v) = (0.0f64, 0.0f64);
        for (t, g) in [2.0f64, -1.0, 0.5].into_iter().enumerate() {
            adam.step(&mut p, &[g as f32], 0.1);
            m = 0.9 * m + 0.1 * g;
            v = 0.999 * v + 0.001 * g * g;
            let mhat = m / (1.0 - 0.9f64.powi(t as i32 + 1));
            let vhat = v / (1.0 - 0.999f64.powi(t as i32 + 1));
            expect -= 0.1 * mhat / (vhat.sqrt() + 1e-5);
            assert!((p[0] as f64 - expect).abs() < 1e-6, "step {t}: {} vs {expect}", p[0]);
        }
        // The first step of Adam moves by lr whatever the gradient's size.
        let mut adam = Adam::new(1);
        let mut q = [0.0f32];
        adam.step(&mut q, &[123.0], 0.01);
        assert!((q[0] + 0.01).abs() < 1e-6);
    }

    #[test]
    fn single_and_batch_forward_agree() {
        let mut rng = SeededRng::seed_from_u64(1);
        let net = Mlp::orthogonal(&[8, 64, 64, 4], 0.01, &mut rng);
        let x: Vec<f32> = (0..16).map(|i| i as f32 * 0.1 - 0.8).collect();
        let mut tape = Tape::default();
        let batch = net.forward(&x, 2, &mut tape).to_vec();
        let mut scratch = [Vec::new(), Vec::new()];
        let mut out = [0.0f32; 4];
        net.forward_one(&x[8..], &mut out, &mut scratch);
        assert_eq!(&batch[4..], &out);
        assert!(net.validate("actor").is_ok());
        let mut bad = net.clone();
        bad.params[3] = f32::NAN;
        assert!(bad.validate("actor").is_err());
        bad.params.pop();
        assert!(bad.validate("actor").is_err());
    }

    /// The tiled layer kernels against the row-by-row sums they replace, bit for bit: widths
    /// below, at and above a tile, and not multiples of it; values of mixed sign and scale.
    #[test]
    fn tiled_layers_give_the_row_by_row_sums_bit_for_bit() {
        let mut rng = SeededRng::seed_from_u64(77);
        let mut r = |scale: f32| scale * (2.0 * uniform(&mut rng) as f32 - 1.0);
        for (n, ni, no) in [(1, 8, 64), (7, 5, 3), (128, 64, 64), (9, 37, 16), (33, 16, 45), (4, 3, 1)] {
            let x: Vec<f32> = (0..n * ni).map(|k| r(if k % 5 == 0 { 30.0 } else { 1.0 })).collect();
            let w: Vec<f32> = (0..ni * no).map(|_| r(0.7)).collect();
            let bias: Vec<f32> = (0..no).map(|_| r(0.1)).collect();
            let dy: Vec<f32> = (0..n * no).map(|k| r(if k % 7 == 0 { 1e3 } else { 1e-2 })).collect();
            let mut want = vec![0.0f32; n * no];
            for i in 0..n {
                let yi = &mut want[i * no..(i + 1) * no];
                yi.copy_from_slice(&bias);
                for j in 0..ni {
                    axpy(yi, x[i * ni + j], &w[j * no..(j + 1) * no]);
                }
            }
            let mut got = vec![f32::NAN; n * no];
            layer_forward(&x, ni, &w, &bias, &mut got);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "forward {n}x{ni}->{no}");
            let start: Vec<f32> = (0..ni * no + no).map(|_| r(0.5)).collect();
            let mut want = start.clone();
            {
                let (gw, gb) = want.split_at_mut(ni * no);
                for i in 0..n {
                    let d = &dy[i * no..(i + 1) * no];
                    axpy(gb, 1.0, d);
                    for j in 0..ni {
                        axpy(&mut gw[j * no..(j + 1) * no], x[i * ni + j], d);
                    }
                }
            }
            let mut got = start.clone();
            let (gw, gb) = got.split_at_mut(ni * no);
            layer_grads(&x, &dy, gw, gb);
            assert_eq!(bits(&got), bits(&want), "gradients {n}x{ni}->{no}");
        }
    }
}
