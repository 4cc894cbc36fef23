//! An update spread over workers that share no memory (the page's Web Workers, each with its own
//! wasm module): every worker holds a replica of the training (the same recipe, so the same envs
//! and seeds) and rolls out its own range of envs; one of them, the coordinator, owns the true
//! state. The messages between them are byte strings:
//!
//! 1. the coordinator's [`Trainer::rollout_order`] (the policy the rollout samples from) goes to
//!    each worker, which follows it ([`Trainer::follow_rollout_order`]), rolls out its envs and
//!    sends them back ([`Trainer::rollout_bytes`]); the coordinator imports them
//!    ([`Trainer::import_rollouts`]) and ends the rollout;
//! 2. the batch ([`Trainer::batch_bytes`]) goes to each worker ([`Trainer::set_batch`]);
//! 3. for each minibatch, the coordinator's [`Trainer::minibatch_bytes`] (the samples and the
//!    networks as they are) goes to each worker, which computes the gradients of its chunks
//!    ([`Trainer::follow_minibatch`], [`Trainer::chunk_gradients`], [`encode_chunks`]); the
//!    coordinator sums every chunk's gradient in chunk order ([`decode_chunks`],
//!    [`Trainer::apply_minibatch`]).
//!
//! Each env's rollout and each chunk's gradient is computed by the same code wherever it runs, and
//! the sums are taken in the same order, so a seed gives the same bytes whatever the number of
//! workers, and the same as [`Trainer::update`]. The format is little-endian numbers behind a tag
//! per message (written here: about a megabyte per rollout and per minibatch, which JSON text
//! would multiply by three and parse slowly).

use crate::env::{Environment, EpisodeSummary};
use crate::error::Error;
use crate::rl::ppo::lagrangian::Multiplier;
use crate::rl::ppo::rollout::Signal;
use crate::rl::ppo::trainer::{ChunkResult, Minibatch, Trainer, CHUNK};

const ORDER: u32 = 0x7077_0001;
const ROLLOUTS: u32 = 0x7077_0002;
const BATCH: u32 = 0x7077_0003;
const MINIBATCH: u32 = 0x7077_0004;
const CHUNKS: u32 = 0x7077_0005;

/// Writes numbers little-endian, slices behind their length.
#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn new(tag: u32) -> Self {
        let mut w = Writer(Vec::new());
        w.u32(tag);
        w
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f32s(&mut self, xs: &[f32]) {
        self.u64(xs.len() as u64);
        self.0.reserve(4 * xs.len());
        for x in xs {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn u32s(&mut self, xs: impl ExactSizeIterator<Item = u32>) {
        self.u64(xs.len() as u64);
        for x in xs {
            self.u32(x);
        }
    }
    fn bools(&mut self, xs: &[bool]) {
        self.u64(xs.len() as u64);
        self.0.extend(xs.iter().map(|&b| b as u8));
    }
    fn text(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

/// Reads what [`Writer`] wrote; every shortfall or mismatch is an error naming the message and
/// the field.
struct Reader<'a> {
    buf: &'a [u8],
    what: &'static str,
}

impl<'a> Reader<'a> {
    fn new(buf: &'a [u8], what: &'static str, tag: u32) -> Result<Self, Error> {
        let mut r = Reader { buf, what };
        if r.u32("tag")? != tag {
            return Err(
                r.bad("tag", "is not this kind of message (a message of another step, or not one at all)")
            );
        }
        Ok(r)
    }
    fn bad(&self, field: &str, reason: impl Into<String>) -> Error {
        Error::invalid(format!("{}.{field}", self.what), reason)
    }
    fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8], Error> {
        if self.buf.len() < n {
            return Err(self.bad(field, format!("needs {n} more bytes, the message has {}", self.buf.len())));
        }
        let (head, rest) = self.buf.split_at(n);
        self.buf = rest;
        Ok(head)
    }
    fn u32(&mut self, field: &str) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.take(4, field)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self, field: &str) -> Result<u64, Error> {
        Ok(u64::from_le_bytes(self.take(8, field)?.try_into().expect("8 bytes")))
    }
    fn f64(&mut self, field: &str) -> Result<f64, Error> {
        Ok(f64::from_le_bytes(self.take(8, field)?.try_into().expect("8 bytes")))
    }
    /// A slice's length, checked against `expected` and against the bytes left.
    fn len(&mut self, field: &str, expected: Option<usize>, width: usize) -> Result<usize, Error> {
        let n = self.u64(field)?;
        if let Some(e) = expected {
            if n != e as u64 {
                return Err(self.bad(field, format!("has {n} values where this training has {e}")));
            }
        }
        if n.saturating_mul(width as u64) > self.buf.len() as u64 {
            return Err(self.bad(field, format!("claims {n} values, more than the message holds")));
        }
        Ok(n as usize)
    }
    fn f32s_into(&mut self, field: &str, out: &mut [f32]) -> Result<(), Error> {
        self.len(field, Some(out.len()), 4)?;
        self.f32s_raw(field, out)
    }
    fn f32s(&mut self, field: &str, expected: Option<usize>) -> Result<Vec<f32>, Error> {
        let n = self.len(field, expected, 4)?;
        let mut v = vec![0.0; n];
        self.f32s_raw(field, &mut v)?;
        Ok(v)
    }
    /// Fills `out` from the next `4 * out.len()` bytes (the length already read).
    fn f32s_raw(&mut self, field: &str, out: &mut [f32]) -> Result<(), Error> {
        let bytes = self.take(4 * out.len(), field)?;
        for (x, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
            *x = f32::from_le_bytes(b.try_into().expect("4 bytes"));
        }
        Ok(())
    }
    fn u32s(&mut self, field: &str, expected: Option<usize>) -> Result<Vec<u32>, Error> {
        let n = self.len(field, expected, 4)?;
        (0..n).map(|_| self.u32(field)).collect()
    }
    fn bools_into(&mut self, field: &str, out: &mut [bool]) -> Result<(), Error> {
        let n = self.len(field, Some(out.len()), 1)?;
        for (x, b) in out.iter_mut().zip(self.take(n, field)?) {
            *x = match b {
                0 => false,
                1 => true,
                _ => return Err(self.bad(field, "holds a value that is neither 0 nor 1")),
            };
        }
        Ok(())
    }
    fn text(&mut self, field: &str) -> Result<&'a str, Error> {
        let n = self.len(field, None, 1)?;
        std::str::from_utf8(self.take(n, field)?).map_err(|_| self.bad(field, "is not UTF-8 text"))
    }
    fn end(&self) -> Result<(), Error> {
        if !self.buf.is_empty() {
            return Err(self.bad("end", format!("{} bytes are left over", self.buf.len())));
        }
        Ok(())
    }
}

fn signal_out(w: &mut Writer, s: &Signal) {
    w.f32s(&s.per_step);
    w.f32s(&s.values);
    w.f32s(&s.bootstrap);
    w.f32s(&[s.last_value]);
}

fn signal_in(r: &mut Reader<'_>, s: &mut Signal, field: &str) -> Result<(), Error> {
    r.f32s_into(&format!("{field}.per_step"), &mut s.per_step)?;
    r.f32s_into(&format!("{field}.values"), &mut s.values)?;
    r.f32s_into(&format!("{field}.bootstrap"), &mut s.bootstrap)?;
    let mut last = [0.0];
    r.f32s_into(&format!("{field}.last_value"), &mut last)?;
    s.last_value = last[0];
    Ok(())
}

/// An episode's summary (binary: its NaNs, which JSON has not, survive).
fn summary_out(w: &mut Writer, e: &EpisodeSummary) {
    let EpisodeSummary {
        configuration,
        steps,
        episode_return,
        success,
        collided_out,
        collisions,
        pushing_energy,
        exact_work,
        robot_energy,
        alpha,
        rough_path,
        least_energy,
        budget,
        over_budget,
        pushed_out,
        heavy_chosen,
        episode_cost,
    } = *e;
    w.u64(configuration as u64);
    w.u32(steps);
    w.u32(collisions);
    for x in [episode_return, pushing_energy, exact_work, robot_energy, alpha, rough_path, least_energy] {
        w.f64(x);
    }
    let flags = [
        success,
        collided_out,
        over_budget,
        budget.is_some(),
        pushed_out.is_some(),
        heavy_chosen.is_some(),
        heavy_chosen == Some(true),
        episode_cost.is_some(),
    ];
    w.bools(&flags);
    w.f64(budget.unwrap_or(0.0));
    w.u64(pushed_out.unwrap_or(0) as u64);
    w.f64(episode_cost.unwrap_or(0.0));
}

fn summary_in(r: &mut Reader<'_>) -> Result<EpisodeSummary, Error> {
    let configuration = r.u64("finished.configuration")? as usize;
    let steps = r.u32("finished.steps")?;
    let collisions = r.u32("finished.collisions")?;
    let mut x = [0.0; 7];
    for v in &mut x {
        *v = r.f64("finished.energy")?;
    }
    let mut f = [false; 8];
    r.bools_into("finished.flags", &mut f)?;
    let budget = r.f64("finished.budget")?;
    let pushed_out = r.u64("finished.pushed_out")? as usize;
    let episode_cost = r.f64("finished.episode_cost")?;
    Ok(EpisodeSummary {
        configuration,
        steps,
        episode_return: x[0],
        success: f[0],
        collided_out: f[1],
        collisions,
        pushing_energy: x[1],
        exact_work: x[2],
        robot_energy: x[3],
        alpha: x[4],
        rough_path: x[5],
        least_energy: x[6],
        budget: f[3].then_some(budget),
        over_budget: f[2],
        pushed_out: f[4].then_some(pushed_out),
        heavy_chosen: f[5].then_some(f[6]),
        episode_cost: f[7].then_some(episode_cost),
    })
}

/// The chunks' gradients of a worker, in chunk order, as bytes.
pub fn encode_chunks(chunks: &[ChunkResult]) -> Vec<u8> {
    let mut w = Writer::new(CHUNKS);
    w.u64(chunks.len() as u64);
    for c in chunks {
        w.f32s(&c.grad_actor);
        w.f32s(&c.grad_critic);
        w.f32s(&c.grad_cost);
        for x in [c.cost_v_loss, c.pg_loss, c.v_loss, c.entropy, c.approx_kl, c.clipfrac, c.kl] {
            w.f64(x);
        }
        w.u64(c.samples as u64);
    }
    w.0
}

/// Chunks' gradients written by [`encode_chunks`] (their sizes are checked when applied).
pub fn decode_chunks(bytes: &[u8]) -> Result<Vec<ChunkResult>, Error> {
    let mut r = Reader::new(bytes, "gradients", CHUNKS)?;
    let n = r.u64("chunks")?;
    if n > (bytes.len() / 16) as u64 {
        return Err(r.bad("chunks", format!("claims {n} chunks, more than the message holds")));
    }
    let mut out = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let mut c = ChunkResult {
            grad_actor: r.f32s("grad_actor", None)?,
            grad_critic: r.f32s("grad_critic", None)?,
            grad_cost: r.f32s("grad_cost", None)?,
            ..ChunkResult::default()
        };
        for x in [
            &mut c.cost_v_loss,
            &mut c.pg_loss,
            &mut c.v_loss,
            &mut c.entropy,
            &mut c.approx_kl,
            &mut c.clipfrac,
            &mut c.kl,
        ] {
            *x = r.f64("loss")?;
        }
        c.samples = r.u64("samples")? as usize;
        out.push(c);
    }
    r.end()?;
    Ok(out)
}

impl<E: Environment> Trainer<E> {
    /// The networks a worker must hold: the policy (with its observation normalisation) and,
    /// under a budget, the cost critic.
    fn write_networks(&self, w: &mut Writer) {
        let s = self.state();
        w.f32s(&s.policy.actor.params);
        w.f32s(&s.policy.critic.params);
        w.f32s(&s.policy.obs_mean);
        w.f32s(&s.policy.obs_std);
        w.f32s(s.constraint.as_ref().map_or(&[][..], |c| &c.cost_critic.params));
    }

    fn read_networks(&mut self, r: &mut Reader<'_>) -> Result<(), Error> {
        let s = self.state_mut();
        r.f32s_into("actor", &mut s.policy.actor.params)?;
        r.f32s_into("critic", &mut s.policy.critic.params)?;
        r.f32s_into("obs_mean", &mut s.policy.obs_mean)?;
        r.f32s_into("obs_std", &mut s.policy.obs_std)?;
        match &mut s.constraint {
            Some(c) => r.f32s_into("cost_critic", &mut c.cost_critic.params)?,
            None => {
                r.f32s_into("cost_critic", &mut [])?;
            }
        }
        Ok(())
    }

    /// After [`Trainer::begin_rollout`]: what a worker needs to roll out its envs as this
    /// trainer would (the networks, the reward scale, and where the training is).
    pub fn rollout_order(&self) -> Vec<u8> {
        let mut w = Writer::new(ORDER);
        w.u64(self.state().updates);
        w.u64(self.state().global_step);
        w.f64(self.ret_std());
        self.write_networks(&mut w);
        w.0
    }

    /// A worker's replica takes the coordinator's order: its networks, reward scale and counters
    /// become the coordinator's; its own envs keep their state. Then [`Trainer::roll_out`] its
    /// range and send [`Trainer::rollout_bytes`].
    pub fn follow_rollout_order(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let mut r = Reader::new(bytes, "rollout order", ORDER)?;
        let updates = r.u64("updates")?;
        let global_step = r.u64("global_step")?;
        let ret_std = r.f64("ret_std")?;
        if !(ret_std.is_finite() && ret_std > 0.0) {
            return Err(r.bad("ret_std", format!("must be a positive number, not {ret_std}")));
        }
        self.read_networks(&mut r)?;
        r.end()?;
        let s = self.state_mut();
        s.updates = updates;
        s.global_step = global_step;
        self.begin_rollout_at(ret_std);
        Ok(())
    }

    /// The rollouts of the envs of `range` (after [`Trainer::roll_out`] of it), as bytes.
    pub fn rollout_bytes(&self, range: std::ops::Range<usize>) -> Result<Vec<u8>, Error> {
        self.check_range(&range)?;
        let mut w = Writer::new(ROLLOUTS);
        w.u64(range.start as u64);
        w.u64(range.len() as u64);
        for r in &self.rollouts()[range] {
            w.f32s(&r.obs);
            w.f32s(&r.raw_obs);
            w.u32s(r.actions.iter().copied());
            w.f32s(&r.logp);
            w.f32s(&r.probs);
            w.bools(&r.terminated);
            w.bools(&r.truncated);
            w.f32s(&r.returns_seen);
            signal_out(&mut w, &r.reward);
            signal_out(&mut w, &r.cost);
            w.u64(r.finished.len() as u64);
            for e in &r.finished {
                summary_out(&mut w, e);
            }
            w.text(&r.env.carried());
        }
        Ok(w.0)
    }

    /// The coordinator takes a worker's rollouts into its envs' slots (for the batch and the
    /// statistics; the envs themselves live in the worker). Returns the range imported.
    pub fn import_rollouts(&mut self, bytes: &[u8]) -> Result<std::ops::Range<usize>, Error> {
        let mut r = Reader::new(bytes, "rollouts", ROLLOUTS)?;
        let start = r.u64("first")?;
        let n = r.u64("envs")?;
        let range = start as usize..start.saturating_add(n) as usize;
        if start.checked_add(n).is_none_or(|e| e > self.rollouts().len() as u64) || n == 0 {
            return Err(r.bad(
                "envs",
                format!(
                    "{start}..{} is not a non-empty range of the {} envs",
                    start.saturating_add(n),
                    self.rollouts().len()
                ),
            ));
        }
        let actions = self.policy().action_count() as u32;
        for slot in &mut self.rollouts_mut()[range.clone()] {
            r.f32s_into("obs", &mut slot.obs)?;
            r.f32s_into("raw_obs", &mut slot.raw_obs)?;
            let a = r.u32s("actions", Some(slot.actions.len()))?;
            if let Some(bad) = a.iter().find(|&&x| x >= actions) {
                return Err(r.bad("actions", format!("holds action {bad}, beyond the policy's {actions}")));
            }
            slot.actions = a;
            r.f32s_into("logp", &mut slot.logp)?;
            r.f32s_into("probs", &mut slot.probs)?;
            r.bools_into("terminated", &mut slot.terminated)?;
            r.bools_into("truncated", &mut slot.truncated)?;
            r.f32s_into("returns_seen", &mut slot.returns_seen)?;
            signal_in(&mut r, &mut slot.reward, "reward")?;
            signal_in(&mut r, &mut slot.cost, "cost")?;
            let n = r.u64("finished")?;
            if n > slot.actions.len() as u64 {
                return Err(r.bad(
                    "finished",
                    format!("claims {n} episodes in a rollout of {} steps", slot.actions.len()),
                ));
            }
            slot.finished = (0..n).map(|_| summary_in(&mut r)).collect::<Result<_, _>>()?;
            slot.env.set_carried(r.text("carried")?)?;
        }
        r.end()?;
        self.mark_fresh(range.clone());
        Ok(range)
    }

    /// After [`Trainer::end_rollout`]: the batch the chunks' gradients read, as bytes.
    pub fn batch_bytes(&self) -> Vec<u8> {
        let b = self.batch();
        let mut w = Writer::new(BATCH);
        w.f32s(&b.obs);
        w.u32s(b.actions.iter().copied());
        w.f32s(&b.logp);
        w.f32s(&b.probs);
        w.f32s(&b.values);
        w.f32s(&b.adv);
        w.f32s(&b.returns);
        w.f32s(&b.cost_values);
        w.f32s(&b.cost_adv);
        w.f32s(&b.cost_returns);
        w.0
    }

    /// A worker takes the coordinator's batch (sizes checked against this training's).
    pub fn set_batch(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let cfg = &self.state().config;
        let n = cfg.batch_size();
        let budget = cfg.budget.is_some();
        let (o, a) = (self.policy().observation_size(), self.policy().action_count());
        let mut r = Reader::new(bytes, "batch", BATCH)?;
        let obs = r.f32s("obs", Some(n * o))?;
        let actions = r.u32s("actions", Some(n))?;
        if actions.iter().any(|&x| x as usize >= a) {
            return Err(r.bad("actions", format!("holds an action beyond the policy's {a}")));
        }
        let logp = r.f32s("logp", Some(n))?;
        let probs = r.f32s("probs", Some(n * a))?;
        let values = r.f32s("values", Some(n))?;
        let adv = r.f32s("adv", Some(n))?;
        let returns = r.f32s("returns", Some(n))?;
        let c = if budget { n } else { 0 };
        let cost_values = r.f32s("cost_values", Some(c))?;
        let cost_adv = r.f32s("cost_adv", Some(c))?;
        let cost_returns = r.f32s("cost_returns", Some(c))?;
        r.end()?;
        let b = self.batch_mut();
        b.obs = obs;
        b.actions = actions;
        b.logp = logp;
        b.probs = probs;
        b.values = values;
        b.adv = adv;
        b.returns = returns;
        b.cost_values = cost_values;
        b.cost_adv = cost_adv;
        b.cost_returns = cost_returns;
        Ok(())
    }

    /// A minibatch of [`Trainer::next_minibatch`] with the networks as they are now, as bytes.
    pub fn minibatch_bytes(&self, job: &Minibatch) -> Vec<u8> {
        let mut w = Writer::new(MINIBATCH);
        w.u32s(job.idx.iter().map(|&i| i as u32));
        w.f64(job.adv.0);
        w.f64(job.adv.1);
        let (cm, cs) = job.cost.unwrap_or((f64::NAN, f64::NAN));
        w.f64(cm);
        w.f64(cs);
        w.f64(job.kl_coef as f64);
        self.write_networks(&mut w);
        let lambda = self.state().constraint.as_ref().map(|c| &c.multiplier);
        w.text(&lambda.map_or(String::new(), |m| serde_json::to_string(m).expect("a multiplier serialises")));
        w.0
    }

    /// A worker takes a minibatch and the coordinator's networks; then [`Trainer::chunk_gradients`].
    pub fn follow_minibatch(&mut self, bytes: &[u8]) -> Result<Minibatch, Error> {
        let n = self.batch().adv.len();
        let mb = self.state().config.minibatch_size;
        let mut r = Reader::new(bytes, "minibatch", MINIBATCH)?;
        let idx: Vec<usize> = r.u32s("samples", Some(mb))?.into_iter().map(|i| i as usize).collect();
        if let Some(i) = idx.iter().find(|&&i| i >= n) {
            return Err(
                r.bad("samples", format!("holds sample {i}, beyond the batch's {n} (was the batch set?)"))
            );
        }
        let adv = (r.f64("adv_mean")?, r.f64("adv_std")?);
        let cost = (r.f64("cost_mean")?, r.f64("cost_std")?);
        let kl_coef = r.f64("kl_coef")? as f32;
        self.read_networks(&mut r)?;
        let text = r.text("multiplier")?;
        let has_budget = self.state().constraint.is_some();
        if has_budget {
            let m: Multiplier = serde_json::from_str(text)
                .map_err(|e| r.bad("multiplier", format!("is not a multiplier: {e}")))?;
            m.validate()?;
            self.state_mut().constraint.as_mut().expect("checked").multiplier = m;
        } else if !text.is_empty() {
            return Err(r.bad("multiplier", "is given to a training without a budget"));
        }
        r.end()?;
        Ok(Minibatch { idx, adv, cost: has_budget.then_some(cost), kl_coef })
    }

    /// The gradients of chunks `chunks` of `job` (chunk k covers samples `k*CHUNK..` of it).
    pub fn chunk_gradients(
        &self,
        job: &Minibatch,
        chunks: std::ops::Range<usize>,
    ) -> Result<Vec<ChunkResult>, Error> {
        if chunks.start >= chunks.end || chunks.end > job.chunks() {
            return Err(Error::invalid(
                "chunks",
                format!(
                    "{}..{} is not a non-empty range of the minibatch's {} chunks",
                    chunks.start,
                    chunks.end,
                    job.chunks()
                ),
            ));
        }
        let ctx = self.chunk_context(job);
        Ok(chunks.map(|k| ctx.gradients(&job.idx[k * CHUNK..((k + 1) * CHUNK).min(job.idx.len())])).collect())
    }
}
