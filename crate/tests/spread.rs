//! An update spread over workers that share no memory (`rl::ppo::spread`): replicas that exchange
//! only bytes give the same training, bit for bit, as one trainer, whatever the number of
//! workers and however the envs and chunks are shared among them.

use pushwork::env::Env;
use pushwork::rl::ppo::{decode_chunks, encode_chunks, BudgetConfig, Trainer};
use pushwork::task::{CostVariant, EnergyKind};
use pushwork::train::{PpoOverrides, Recipe};

fn recipe(cost: CostVariant, budget: bool) -> Recipe {
    let mut r = Recipe::new("friction", cost);
    r.steps = 4 * 6 * 96;
    r.seed = 17;
    r.threads = 1;
    r.ppo = PpoOverrides {
        hidden: Some(vec![16, 16]),
        num_envs: Some(6),
        num_steps: Some(96),
        // Three chunks (128, 128 and 32 samples): summed in another order they give other bits.
        minibatch_size: Some(288),
        update_epochs: Some(2),
        ..Default::default()
    };
    if budget {
        r.budget = Some(BudgetConfig::new(40.0, EnergyKind::Exact));
    }
    r
}

/// `n` contiguous ranges covering `0..len`, as even as can be.
fn split(len: usize, n: usize) -> Vec<std::ops::Range<usize>> {
    (0..n).map(|k| k * len / n..(k + 1) * len / n).filter(|r| !r.is_empty()).collect()
}

/// One update over `replicas` (the first one the coordinator), through bytes only.
fn spread_update(replicas: &mut [Trainer<Env>]) {
    let n = replicas.len();
    let envs = replicas[0].state().config.num_envs;
    replicas[0].begin_rollout();
    let order = replicas[0].rollout_order();
    let mut shards = vec![];
    for (w, range) in replicas.iter_mut().zip(split(envs, n)) {
        w.follow_rollout_order(&order).unwrap();
        w.roll_out(range.clone()).unwrap();
        shards.push(w.rollout_bytes(range).unwrap());
    }
    let (coordinator, workers) = replicas.split_first_mut().unwrap();
    for s in &shards {
        coordinator.import_rollouts(s).unwrap();
    }
    coordinator.end_rollout().unwrap();
    let batch = coordinator.batch_bytes();
    for w in workers.iter_mut() {
        w.set_batch(&batch).unwrap();
    }
    coordinator.begin_learning().unwrap();
    while let Some(job) = coordinator.next_minibatch() {
        let bytes = coordinator.minibatch_bytes(&job);
        let mut parts = vec![];
        for (k, range) in split(job.chunks(), n).into_iter().enumerate() {
            let part = if k == 0 {
                coordinator.chunk_gradients(&job, range).unwrap()
            } else {
                let w = &mut workers[k - 1];
                let own = w.follow_minibatch(&bytes).unwrap();
                assert_eq!(own, job, "the minibatch arrives as it left");
                decode_chunks(&encode_chunks(&w.chunk_gradients(&own, range).unwrap())).unwrap()
            };
            parts.extend(part);
        }
        coordinator.apply_minibatch(parts).unwrap();
    }
    coordinator.end_learning().unwrap();
}

fn state_of(t: &Trainer<Env>) -> String {
    serde_json::to_string(t.state()).unwrap()
}

#[test]
fn a_spread_update_gives_the_same_bytes_whatever_the_number_of_workers() {
    // No cost, a budget (the cost critic and the multiplier), and a cost with a running
    // normaliser that the envs carry (pushing-running).
    for (cost, budget) in
        [(CostVariant::None, false), (CostVariant::None, true), (CostVariant::PushingRunning, false)]
    {
        let r = recipe(cost, budget);
        let mut one = r.trainer().unwrap();
        for _ in 0..4 {
            one.update().unwrap();
        }
        assert!(one.done());
        let normalisers = |t: &Trainer<Env>| {
            t.envs().map(|e| serde_json::to_string(e.normaliser()).unwrap()).collect::<Vec<_>>()
        };
        for n in [1, 2, 3, 4] {
            let mut replicas: Vec<_> = (0..n).map(|_| r.trainer().unwrap()).collect();
            for _ in 0..4 {
                spread_update(&mut replicas);
            }
            let what = format!("{cost:?}, budget {budget}, {n} workers");
            assert!(replicas[0].done(), "{what}");
            assert!(state_of(&replicas[0]) == state_of(&one), "{what}: the training state differs");
            assert_eq!(normalisers(&replicas[0]), normalisers(&one), "{what}: the envs' normalisers differ");
            let finished =
                |t: &Trainer<Env>| t.finished_episodes().map(|e| format!("{e:?}")).collect::<Vec<_>>();
            assert_eq!(finished(&replicas[0]), finished(&one), "{what}: the last rollout's episodes differ");
        }
    }
}

#[test]
fn the_steps_refuse_what_does_not_fit() {
    let r = recipe(CostVariant::None, true);
    let mut coordinator = r.trainer().unwrap();
    let mut worker = r.trainer().unwrap();
    // A rollout cannot end before every env rolled out, nor take a range beyond the envs.
    coordinator.begin_rollout();
    coordinator.roll_out(0..3).unwrap();
    let e = coordinator.end_rollout().unwrap_err().to_string();
    assert!(e.contains("env 3 has not rolled out"), "{e}");
    for bad in [0..0, 4..9] {
        let e = coordinator.roll_out(bad.clone()).unwrap_err().to_string();
        assert!(e.contains("range"), "{bad:?}: {e}");
    }
    // Messages of another step, cut short or with bytes left over are refused by name.
    let order = coordinator.rollout_order();
    let e = worker.set_batch(&order).unwrap_err().to_string();
    assert!(e.contains("batch.tag"), "{e}");
    let e = worker.follow_rollout_order(&order[..order.len() - 3]).unwrap_err().to_string();
    assert!(e.contains("rollout order.cost_critic") && e.contains("more than the message holds"), "{e}");
    let mut long = order.clone();
    long.push(0);
    let e = worker.follow_rollout_order(&long).unwrap_err().to_string();
    assert!(e.contains("left over"), "{e}");
    // A training of other networks is refused, naming the network.
    let mut wide = r.clone();
    wide.ppo.hidden = Some(vec![8, 8]);
    let e = wide.trainer().unwrap().follow_rollout_order(&order).unwrap_err().to_string();
    assert!(e.contains("actor") && e.contains("values"), "{e}");
    // Rollouts of envs that are not there, and gradients of chunks that are not there.
    worker.follow_rollout_order(&order).unwrap();
    worker.roll_out(3..6).unwrap();
    let mut shard = worker.rollout_bytes(3..6).unwrap();
    shard[4] = 5; // first env 5 of 3 envs: beyond the six
    let e = coordinator.import_rollouts(&shard).unwrap_err().to_string();
    assert!(e.contains("rollouts.envs"), "{e}");
    let e = decode_chunks(&[1, 2, 3]).unwrap_err().to_string();
    assert!(e.contains("gradients"), "{e}");
    // Learning needs a batch; gradients that do not fit the networks are refused.
    let e = coordinator.begin_learning().unwrap_err().to_string();
    assert!(e.contains("collect first"), "{e}");
    coordinator.import_rollouts(&worker.rollout_bytes(3..6).unwrap()).unwrap();
    coordinator.end_rollout().unwrap();
    coordinator.begin_learning().unwrap();
    let job = coordinator.next_minibatch().unwrap();
    let e = coordinator.chunk_gradients(&job, 1..9).unwrap_err().to_string();
    assert!(e.contains("chunks"), "{e}");
    let part = coordinator.chunk_gradients(&job, 0..1).unwrap();
    let e = coordinator.apply_minibatch(part).unwrap_err().to_string();
    assert!(e.contains("samples"), "{e}");
    let e = coordinator.end_learning().unwrap_err().to_string();
    assert!(e.contains("not over"), "{e}");
    // Nothing refused above changed the training: finished, it is one update of a trainer that
    // never saw a bad step.
    let mut job = Some(job);
    while let Some(j) = job {
        let all = coordinator.chunk_gradients(&j, 0..j.chunks()).unwrap();
        coordinator.apply_minibatch(all).unwrap();
        job = coordinator.next_minibatch();
    }
    coordinator.end_learning().unwrap();
    let mut reference = r.trainer().unwrap();
    reference.update().unwrap();
    assert!(state_of(&coordinator) == state_of(&reference), "the refusals changed the training");
}
