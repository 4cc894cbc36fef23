//! Property tests: random valid configs and action sequences never break the env, and no input
//! crashes the config parser.
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use pushwork::env::Env;
use pushwork::task::CostVariant;
use pushwork::task::TaskConfig;

fn variant() -> impl Strategy<Value = CostVariant> {
    prop::sample::select(CostVariant::ALL.to_vec())
}

prop_compose! {
    fn config()(
        mass_task in any::<bool>(),
        mu in (0.0f64..3.0, 0.0f64..3.0),
        split in -1.0f64..1.0,
        masses in (0.1f64..200.0, 0.1f64..200.0),
        size in (0.1f64..0.6, 0.1f64..0.6),
        substeps in 2u32..30,
        noise in 0.0f64..0.15,
        robot_mass in 20.0f64..300.0,
        torque in 1.0f64..40.0,
        box_contacts in any::<bool>(),
    ) -> TaskConfig {
        let mut c = if mass_task { TaskConfig::mass() } else { TaskConfig::friction() };
        c.floor.mu_below = mu.0;
        c.floor.mu_above = mu.1;
        c.floor.split_y = split;
        c.boxes[0].mass = masses.0;
        c.boxes[0].size_x = size.0;
        c.boxes[0].size_y = size.1;
        if c.boxes.len() > 1 {
            c.boxes[1].mass = masses.1;
        }
        c.substeps = substeps;
        c.start_noise = noise;
        c.robot.mass = robot_mass;
        c.robot.max_torque = torque;
        c.box_contacts_collide = box_contacts;
        c.max_steps = 60;
        c
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_configs_and_actions_keep_the_env_sane(
        cfg in config(),
        v in variant(),
        seed in any::<u64>(),
        actions in prop::collection::vec(0i64..4, 1..150),
    ) {
        prop_assume!(cfg.validate().is_ok());
        let room = cfg.room;
        let mut env = Env::new(cfg, v).unwrap();
        env.reset(seed).unwrap();
        for a in actions {
            if env.is_over() {
                env.reset(seed.wrapping_add(1)).unwrap();
            }
            let s = env.step(a).unwrap();
            prop_assert!(s.obs.iter().all(|x| x.is_finite()));
            prop_assert!(s.reward.is_finite() && (0.0..=1.0).contains(&s.cost));
            let i = s.info;
            prop_assert!(i.pushing_energy >= 0.0 && i.exact_work >= 0.0 && i.robot_energy >= 0.0);
            prop_assert!(i.pushing_energy.is_finite() && i.exact_work.is_finite() && i.robot_energy.is_finite());
            for k in 0..s.obs.len() / 4 {
                let (x, y) = (s.obs[4 * k] as f64, s.obs[4 * k + 1] as f64);
                prop_assert!(x > room.x_min && x < room.x_max && y > room.y_min && y < room.y_max);
            }
        }
    }

    #[test]
    fn parser_never_panics_on_arbitrary_text(text in ".{0,400}") {
        let _ = TaskConfig::from_json(&text);
    }

    #[test]
    fn parser_never_panics_on_mutated_configs(
        mass_task in any::<bool>(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let cfg = if mass_task { TaskConfig::mass() } else { TaskConfig::friction() };
        let mut bytes = serde_json::to_vec(&cfg).unwrap();
        for (at, byte) in edits {
            let i = at.index(bytes.len());
            const ALPHABET: &[u8] = b" 0123456789.-e+{}[],:\"nutrlfsa";
            bytes[i] = ALPHABET[byte as usize % ALPHABET.len()];
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        if let Ok(text) = String::from_utf8(bytes) {
            if let Ok(cfg) = TaskConfig::from_json(&text) {
                // Whatever parses and validates must make a working env.
                let mut env = Env::new(cfg, CostVariant::PushingRunning).unwrap();
                env.reset(0).unwrap();
                for a in 0..4 {
                    prop_assert!(env.step(a).is_ok() || env.is_over());
                }
            }
        }
    }

    #[test]
    fn numeric_fields_outside_their_range_are_rejected_by_name(
        field in 0usize..6,
        value in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(1e9)],
    ) {
        let mut cfg = TaskConfig::friction();
        let name = match field {
            0 => { cfg.boxes[0].mass = value; "boxes[0].mass" }
            1 => { cfg.floor.mu_below = value; "floor.mu_below" }
            2 => { cfg.floor.mu_above = value; "floor.mu_above" }
            3 => { cfg.boxes[0].size_x = value; "boxes[0].size_x" }
            4 => { cfg.robot.mass = value; "robot.mass" }
            _ => { cfg.action_dt = value; "action_dt" }
        };
        match cfg.validate() {
            Err(pushwork::Error::InvalidConfig { field, .. }) => prop_assert_eq!(field, name),
            other => prop_assert!(false, "{} = {}: {:?}", name, value, other),
        }
    }
}
