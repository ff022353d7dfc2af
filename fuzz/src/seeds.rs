//! The objects the `load` target loads into, and the seed corpus saved
//! from them (`cargo test --release -- --ignored write_load_seeds` in
//! `fuzz/` rewrites `corpus/load/seed-*`).

use rlcore::ffi::*;

/// A 3 → 5 ReLU → 2 network.
pub fn mlp_config() -> rlc_mlp_config {
    let mut c = unsafe {
        let mut c = core::mem::MaybeUninit::<rlc_mlp_config>::zeroed();
        // Safety: a live local.
        rlc_mlp_config_default(c.as_mut_ptr());
        c.assume_init()
    };
    c.inputs = 3;
    c.layer_count = 2;
    c.layers[0].units = 5;
    c.layers[1].units = 2;
    c
}

/// A DQN over 2 inputs, 4 ReLU, 3 actions, replay of 8, batch 4.
pub fn dqn_config() -> rlc_dqn_config {
    let mut c = unsafe {
        let mut c = core::mem::MaybeUninit::<rlc_dqn_config>::zeroed();
        // Safety: a live local.
        rlc_dqn_config_default(c.as_mut_ptr());
        c.assume_init()
    };
    c.network.inputs = 2;
    c.network.layer_count = 2;
    c.network.layers[0].units = 4;
    c.network.layers[1].units = 3;
    c.network.layers[1].activation = RLC_ACTIVATION_LINEAR;
    c.network.layers[1].init = RLC_INIT_XAVIER_UNIFORM;
    c.replay_capacity = 8;
    c.batch_size = 4;
    c.learning_starts = 4;
    c
}

/// SARSA over two dimensions: RBF 3², one-step; tiles 2 × 3², λ = 0.5.
pub fn sarsa_configs() -> [rlc_sarsa_config; 2] {
    let mut rbf = unsafe {
        let mut c = core::mem::MaybeUninit::<rlc_sarsa_config>::zeroed();
        // Safety: a live local.
        rlc_sarsa_config_default(c.as_mut_ptr());
        c.assume_init()
    };
    rbf.features.rbf_per_dim = 3;
    rbf.actions = 3;
    let mut tiles = rbf;
    tiles.features.kind = RLC_FEATURES_TILES;
    tiles.features.tilings = 2;
    tiles.features.tiles_per_dim = 3;
    tiles.lambda = 0.5;
    [rbf, tiles]
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::ptr;

    fn save(
        size: impl FnOnce(*mut usize) -> rlc_status,
        save: impl FnOnce(*mut u8, usize, *mut usize) -> rlc_status,
    ) -> Vec<u8> {
        let mut len = 0;
        assert_eq!(size(&mut len), rlc_status::RLC_OK);
        let mut out = vec![0u8; len];
        let mut written = 0;
        assert_eq!(
            save(out.as_mut_ptr(), len, &mut written),
            rlc_status::RLC_OK
        );
        out
    }

    /// Writes `corpus/load/seed-*`: a policy, a DQN checkpoint and policy
    /// after a few steps of training, two SARSA checkpoints mid-episode.
    #[test]
    #[ignore = "rewrites the committed seed corpus"]
    fn write_load_seeds() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/corpus/load");
        std::fs::create_dir_all(dir).unwrap();
        let mut seeds: Vec<(&str, Vec<u8>)> = Vec::new();
        // Safety (all calls): live locals and buffers.
        unsafe {
            let c = mlp_config();
            let (mut size, mut align) = (0, 0);
            rlc_mlp_mem_size(&c, &mut size, &mut align);
            let mut mem = vec![0u64; size.div_ceil(8)];
            let mut mlp = ptr::null_mut();
            assert_eq!(
                rlc_mlp_init(&c, 1, mem.as_mut_ptr().cast(), size, &mut mlp),
                rlc_status::RLC_OK
            );
            seeds.push((
                "policy",
                save(
                    |s| rlc_mlp_saved_size(mlp, s),
                    |o, l, w| rlc_mlp_save(mlp, o, l, w),
                ),
            ));

            let c = dqn_config();
            rlc_dqn_mem_size(&c, &mut size, &mut align);
            let mut mem = vec![0u64; size.div_ceil(8)];
            let mut dqn = ptr::null_mut();
            assert_eq!(
                rlc_dqn_init(&c, 1, mem.as_mut_ptr().cast(), size, &mut dqn),
                rlc_status::RLC_OK
            );
            for step in 0..6u32 {
                let obs = [step as f32 * 0.1, -0.2];
                let next = [step as f32 * 0.1 + 0.1, 0.3];
                let s = rlc_agent_observe_discrete(
                    dqn,
                    obs.as_ptr(),
                    2,
                    step % 3,
                    0.5,
                    next.as_ptr(),
                    2,
                    0,
                    u32::from(step == 4),
                );
                assert_eq!(s, rlc_status::RLC_OK);
                let (mut n, mut loss) = (0, 0.0);
                assert_eq!(
                    rlc_agent_train_when_due(dqn, &mut n, &mut loss),
                    rlc_status::RLC_OK
                );
            }
            seeds.push((
                "dqn",
                save(
                    |s| rlc_agent_saved_size(dqn, s),
                    |o, l, w| rlc_agent_save(dqn, o, l, w),
                ),
            ));
            seeds.push((
                "dqn-policy",
                save(
                    |s| rlc_agent_policy_saved_size(dqn, s),
                    |o, l, w| rlc_agent_save_policy(dqn, o, l, w),
                ),
            ));

            for (name, c) in ["sarsa-rbf", "sarsa-tiles"]
                .into_iter()
                .zip(sarsa_configs())
            {
                rlc_sarsa_mem_size(&c, &mut size, &mut align);
                let mut mem = vec![0u64; size.div_ceil(8)];
                let mut agent = ptr::null_mut();
                assert_eq!(
                    rlc_sarsa_init(&c, 1, mem.as_mut_ptr().cast(), size, &mut agent),
                    rlc_status::RLC_OK
                );
                for step in 0..4u32 {
                    let obs = [-0.5 + step as f32 * 0.1, 0.01];
                    let next = [-0.4 + step as f32 * 0.1, 0.02];
                    let mut a = 0;
                    assert_eq!(
                        rlc_agent_act_discrete(agent, obs.as_ptr(), 2, &mut a),
                        rlc_status::RLC_OK
                    );
                    let s = rlc_agent_observe_discrete(
                        agent,
                        obs.as_ptr(),
                        2,
                        a,
                        -1.0,
                        next.as_ptr(),
                        2,
                        0,
                        0,
                    );
                    assert_eq!(s, rlc_status::RLC_OK);
                }
                seeds.push((
                    name,
                    save(
                        |s| rlc_agent_saved_size(agent, s),
                        |o, l, w| rlc_agent_save(agent, o, l, w),
                    ),
                ));
            }
        }
        for (name, bytes) in seeds {
            let mut input = vec![0u8];
            input.extend_from_slice(&bytes);
            std::fs::write(format!("{dir}/seed-{name}"), input).unwrap();
        }
    }
}
