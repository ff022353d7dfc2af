//! Every entry point of the C API once from Rust, with valid and refused
//! arguments, so that Miri checks the pointer handling of the whole C API
//! (object memory, arrays, outputs) with small objects (`scripts/miri`
//! runs it). The C programs in `ffi-tests/` check the behaviour in depth.

/// In a module of this name so that `scripts/miri`'s `ffi::` filter takes
/// it with the library's own `ffi::` tests.
mod ffi {
    use core::ffi::c_void;
    use core::mem::MaybeUninit;
    use core::ptr;
    use rlcore::ffi::*;
    use std::vec;
    use std::vec::Vec;

    const OK: rlc_status = rlc_status::RLC_OK;

    /// 8-aligned memory of `bytes` bytes.
    fn memory(bytes: usize) -> Vec<u64> {
        vec![0xA5A5_A5A5_A5A5_A5A5; bytes.div_ceil(8)]
    }

    fn ptr_of(mem: &mut [u64]) -> *mut c_void {
        mem.as_mut_ptr().cast()
    }

    #[test]
    fn every_entry_point_from_rust() {
        // Safety (every call): pointers to live locals and buffers of the
        // stated lengths; handles from a successful init over memory that
        // outlives them, or deliberately bad ones the library refuses
        // before reading more than their first 8 bytes.
        unsafe {
            assert_eq!(rlc_version(), RLC_VERSION);
            assert_eq!(rlc_abi_version(), RLC_ABI_VERSION);
            assert!(!rlc_version_string().is_null());
            for code in 0..RLC_STATUS_COUNT + 2 {
                assert!(!rlc_status_str(code).is_null());
            }

            // rlc_mlp: 3 inputs, 4 tanh, 2 linear.
            let mut mc = MaybeUninit::<rlc_mlp_config>::uninit();
            assert_eq!(rlc_mlp_config_default(mc.as_mut_ptr()), OK);
            let mut mc = mc.assume_init();
            mc.inputs = 3;
            mc.layer_count = 2;
            mc.layers[0].units = 4;
            mc.layers[0].activation = RLC_ACTIVATION_TANH;
            mc.layers[1].units = 2;
            let (mut size, mut align) = (0, 0);
            assert_eq!(rlc_mlp_mem_size(&mc, &mut size, &mut align), OK);
            let mut mem = memory(size);
            let mut mlp = ptr::null_mut();
            assert_eq!(
                rlc_mlp_init(
                    &mc,
                    1,
                    ptr_of(&mut mem).cast::<u8>().add(4).cast(),
                    size,
                    &mut mlp
                ),
                rlc_status::RLC_ERR_MISALIGNED
            );
            assert_eq!(rlc_mlp_init(&mc, 1, ptr_of(&mut mem), size, &mut mlp), OK);
            let obs = [0.1f32, -0.2, 0.3];
            let mut out = [0.0f32; 2];
            assert_eq!(
                rlc_mlp_predict(mlp, obs.as_ptr(), 3, out.as_mut_ptr(), 2),
                OK
            );
            assert_eq!(
                rlc_mlp_predict(mlp, obs.as_ptr(), usize::MAX, out.as_mut_ptr(), 2),
                rlc_status::RLC_ERR_LENGTH
            );
            let raw = [0u32; 4];
            assert_eq!(
                rlc_mlp_predict(
                    mlp,
                    raw.as_ptr().cast::<u8>().add(1).cast(),
                    3,
                    out.as_mut_ptr(),
                    2
                ),
                rlc_status::RLC_ERR_MISALIGNED
            );
            let mut action = 0;
            assert_eq!(rlc_mlp_act(mlp, obs.as_ptr(), 3, &mut action), OK);
            let mut count = 0;
            assert_eq!(rlc_mlp_param_count(mlp, &mut count), OK);
            let mut params = vec![0.0f32; count];
            assert_eq!(rlc_mlp_params(mlp, params.as_mut_ptr(), count), OK);
            params[0] = f32::NAN;
            assert_eq!(
                rlc_mlp_set_params(mlp, params.as_ptr(), count),
                rlc_status::RLC_ERR_NON_FINITE
            );
            params[0] = 0.5;
            assert_eq!(rlc_mlp_set_params(mlp, params.as_ptr(), count), OK);
            let mut config_out = MaybeUninit::<rlc_mlp_config>::uninit();
            assert_eq!(rlc_mlp_config_of(mlp, config_out.as_mut_ptr()), OK);
            let mut saved_len = 0;
            assert_eq!(rlc_mlp_saved_size(mlp, &mut saved_len), OK);
            let mut saved = vec![0u8; saved_len];
            let mut written = 0;
            assert_eq!(
                rlc_mlp_save(mlp, saved.as_mut_ptr(), saved_len, &mut written),
                OK
            );
            assert_eq!(rlc_mlp_load(mlp, saved.as_ptr(), written), OK);
            let mut info = MaybeUninit::<rlc_saved_info>::uninit();
            assert_eq!(
                rlc_saved_inspect(saved.as_ptr(), written, info.as_mut_ptr()),
                OK
            );
            assert_eq!(info.assume_init().kind, RLC_SAVED_POLICY);
            saved[30] ^= 1;
            assert_eq!(
                rlc_mlp_load(mlp, saved.as_ptr(), written),
                rlc_status::RLC_ERR_CORRUPT
            );
            let prefix = b"pol";
            let mut text_len = 0;
            assert_eq!(
                rlc_mlp_export_c_size(mlp, prefix.as_ptr().cast(), 3, &mut text_len),
                OK
            );
            let mut text = vec![0u8; text_len];
            assert_eq!(
                rlc_mlp_export_c(
                    mlp,
                    prefix.as_ptr().cast(),
                    3,
                    text.as_mut_ptr().cast(),
                    text_len,
                    &mut written
                ),
                OK
            );
            assert_eq!(written + 1, text_len);

            // rlc_dqn_*: 2 inputs, 4 ReLU, 2 actions, replay of 8, batch 2.
            let mut dc = MaybeUninit::<rlc_dqn_config>::uninit();
            assert_eq!(rlc_dqn_config_default(dc.as_mut_ptr()), OK);
            let mut dc = dc.assume_init();
            dc.network.inputs = 2;
            dc.network.layer_count = 2;
            dc.network.layers[0].units = 4;
            dc.network.layers[1] = dc.network.layers[2];
            dc.replay_capacity = 8;
            dc.batch_size = 2;
            dc.learning_starts = 2;
            assert_eq!(rlc_dqn_mem_size(&dc, &mut size, &mut align), OK);
            let mut mem = memory(size);
            let mut dqn = ptr::null_mut();
            assert_eq!(
                rlc_dqn_init(&dc, 2, ptr_of(&mut mem), size - 1, &mut dqn),
                rlc_status::RLC_ERR_BUFFER_TOO_SMALL
            );
            assert_eq!(rlc_dqn_init(&dc, 2, ptr_of(&mut mem), size, &mut dqn), OK);
            let obs = [0.5f32, -0.5];
            let next = [0.25f32, 0.0];
            let (mut updates, mut loss) = (0u32, 0.0f32);
            for step in 0..4u32 {
                assert_eq!(
                    rlc_agent_act_discrete(dqn, obs.as_ptr(), 2, &mut action),
                    OK
                );
                assert_eq!(
                    rlc_agent_observe_discrete(
                        dqn,
                        obs.as_ptr(),
                        2,
                        action,
                        1.0,
                        next.as_ptr(),
                        2,
                        u32::from(step == 3),
                        0
                    ),
                    OK
                );
                assert_eq!(rlc_agent_train_when_due(dqn, &mut updates, &mut loss), OK);
            }
            assert_eq!(
                rlc_agent_observe_discrete(
                    dqn,
                    obs.as_ptr(),
                    2,
                    0,
                    f32::NAN,
                    next.as_ptr(),
                    2,
                    0,
                    0
                ),
                rlc_status::RLC_ERR_NON_FINITE
            );
            assert_eq!(
                rlc_agent_act_greedy_discrete(dqn, obs.as_ptr(), 2, &mut action),
                OK
            );
            let mut q = [0.0f32; 2];
            assert_eq!(
                rlc_agent_q_values(dqn, obs.as_ptr(), 2, q.as_mut_ptr(), 2),
                OK
            );
            assert_eq!(rlc_agent_end_episode(dqn), OK);
            let mut counters = rlc_counters::default();
            assert_eq!(rlc_agent_counters(dqn, &mut counters), OK);
            assert_eq!((counters.steps, counters.episodes), (4, 2));
            let mut epsilon = 0.0;
            assert_eq!(rlc_agent_epsilon(dqn, &mut epsilon), OK);
            let mut dqn_config = MaybeUninit::<rlc_dqn_config>::uninit();
            assert_eq!(rlc_dqn_config_of(dqn, dqn_config.as_mut_ptr()), OK);
            assert_eq!(rlc_agent_saved_size(dqn, &mut saved_len), OK);
            let mut saved = vec![0u8; saved_len];
            assert_eq!(
                rlc_agent_save(dqn, saved.as_mut_ptr(), saved_len, &mut written),
                OK
            );
            assert_eq!(rlc_agent_load(dqn, saved.as_ptr(), written), OK);
            assert_eq!(
                rlc_saved_inspect(saved.as_ptr(), written, info.as_mut_ptr()),
                OK
            );
            assert_eq!(rlc_agent_policy_saved_size(dqn, &mut saved_len), OK);
            let mut policy = vec![0u8; saved_len];
            assert_eq!(
                rlc_agent_save_policy(dqn, policy.as_mut_ptr(), saved_len, &mut written),
                OK
            );
            assert_eq!(
                rlc_agent_load(dqn, policy.as_ptr(), written),
                rlc_status::RLC_ERR_WRONG_KIND
            );
            // A copy of the agent's memory is refused as moved; the agent's
            // memory is not an MLP.
            let mut copy = mem.clone();
            assert_eq!(
                rlc_agent_act_discrete(ptr_of(&mut copy).cast(), obs.as_ptr(), 2, &mut action),
                rlc_status::RLC_ERR_MOVED
            );
            assert_eq!(
                rlc_mlp_act(dqn.cast(), obs.as_ptr(), 2, &mut action),
                rlc_status::RLC_ERR_NOT_INITIALIZED
            );

            // rlc_sarsa_*: the MountainCar tile preset with 2 tilings of 2².
            let mut sc = MaybeUninit::<rlc_sarsa_config>::uninit();
            assert_eq!(rlc_sarsa_config_default(sc.as_mut_ptr()), OK);
            assert_eq!(
                rlc_sarsa_config_preset(RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES, sc.as_mut_ptr()),
                OK
            );
            let mut sc = sc.assume_init();
            sc.features.tilings = 2;
            sc.features.tiles_per_dim = 2;
            sc.lambda = 0.5;
            assert_eq!(rlc_sarsa_mem_size(&sc, &mut size, &mut align), OK);
            let mut mem = memory(size);
            let mut sarsa = ptr::null_mut();
            assert_eq!(
                rlc_sarsa_init(&sc, 3, ptr_of(&mut mem), size, &mut sarsa),
                OK
            );
            let obs = [-0.5f32, 0.0];
            let next = [-0.45f32, 0.01];
            for _ in 0..3 {
                assert_eq!(
                    rlc_agent_act_discrete(sarsa, obs.as_ptr(), 2, &mut action),
                    OK
                );
                assert_eq!(
                    rlc_agent_observe_discrete(
                        sarsa,
                        obs.as_ptr(),
                        2,
                        action,
                        -1.0,
                        next.as_ptr(),
                        2,
                        0,
                        0
                    ),
                    OK
                );
            }
            assert_eq!(
                rlc_agent_act_greedy_discrete(sarsa, obs.as_ptr(), 2, &mut action),
                OK
            );
            let mut q = [0.0f32; 3];
            assert_eq!(
                rlc_agent_q_values(sarsa, obs.as_ptr(), 2, q.as_mut_ptr(), 3),
                OK
            );
            assert_eq!(rlc_agent_train_when_due(sarsa, &mut updates, &mut loss), OK);
            assert_eq!(rlc_agent_end_episode(sarsa), OK);
            assert_eq!(rlc_agent_counters(sarsa, &mut counters), OK);
            let mut value = 0.0;
            assert_eq!(rlc_agent_epsilon(sarsa, &mut value), OK);
            assert_eq!(rlc_sarsa_alpha(sarsa, &mut value), OK);
            let mut sarsa_config = MaybeUninit::<rlc_sarsa_config>::uninit();
            assert_eq!(rlc_sarsa_config_of(sarsa, sarsa_config.as_mut_ptr()), OK);
            assert_eq!(rlc_sarsa_weight_count(sarsa, &mut count), OK);
            let mut weights = vec![0.0f32; count];
            assert_eq!(rlc_sarsa_weights(sarsa, weights.as_mut_ptr(), count), OK);
            assert_eq!(rlc_agent_saved_size(sarsa, &mut saved_len), OK);
            let mut saved = vec![0u8; saved_len];
            assert_eq!(
                rlc_agent_save(sarsa, saved.as_mut_ptr(), saved_len, &mut written),
                OK
            );
            assert_eq!(rlc_agent_load(sarsa, saved.as_ptr(), written), OK);
            assert_eq!(
                rlc_agent_load(sarsa, saved.as_ptr(), written - 1),
                rlc_status::RLC_ERR_CORRUPT
            );

            // The random agents.
            let mut rc = MaybeUninit::<rlc_random_discrete_config>::uninit();
            assert_eq!(rlc_random_discrete_config_default(rc.as_mut_ptr()), OK);
            let rc = rc.assume_init();
            assert_eq!(rlc_random_discrete_mem_size(&rc, &mut size, &mut align), OK);
            let mut mem = memory(size);
            let mut rd = ptr::null_mut();
            assert_eq!(
                rlc_random_discrete_init(&rc, 4, ptr_of(&mut mem), size, &mut rd),
                OK
            );
            assert_eq!(rlc_agent_act_discrete(rd, obs.as_ptr(), 2, &mut action), OK);
            assert_eq!(
                rlc_agent_act_greedy_discrete(rd, obs.as_ptr(), 2, &mut action),
                OK
            );
            assert_eq!(
                rlc_agent_observe_discrete(
                    rd,
                    obs.as_ptr(),
                    2,
                    action,
                    0.0,
                    next.as_ptr(),
                    2,
                    1,
                    0
                ),
                OK
            );
            assert_eq!(rlc_agent_train_when_due(rd, &mut updates, &mut loss), OK);
            assert_eq!(rlc_agent_end_episode(rd), OK);
            assert_eq!(rlc_agent_counters(rd, &mut counters), OK);
            let mut cc = MaybeUninit::<rlc_random_continuous_config>::uninit();
            assert_eq!(rlc_random_continuous_config_default(cc.as_mut_ptr()), OK);
            let cc = cc.assume_init();
            assert_eq!(
                rlc_random_continuous_mem_size(&cc, &mut size, &mut align),
                OK
            );
            let mut mem = memory(size);
            let mut rcont = ptr::null_mut();
            assert_eq!(
                rlc_random_continuous_init(&cc, 5, ptr_of(&mut mem), size, &mut rcont),
                OK
            );
            let mut a = [0.0f32; 1];
            assert_eq!(
                rlc_agent_act_continuous(rcont, obs.as_ptr(), 2, a.as_mut_ptr(), 1),
                OK
            );
            assert_eq!(
                rlc_agent_act_greedy_continuous(rcont, obs.as_ptr(), 2, a.as_mut_ptr(), 1),
                OK
            );
            assert_eq!(
                rlc_agent_observe_continuous(
                    rcont,
                    obs.as_ptr(),
                    2,
                    a.as_ptr(),
                    1,
                    0.0,
                    next.as_ptr(),
                    2,
                    0,
                    1
                ),
                OK
            );
            assert_eq!(rlc_agent_train_when_due(rcont, &mut updates, &mut loss), OK);
            assert_eq!(rlc_agent_end_episode(rcont), OK);
            assert_eq!(rlc_agent_counters(rcont, &mut counters), OK);
            assert_eq!(
                rlc_agent_counters(ptr::null_mut(), &mut counters),
                rlc_status::RLC_ERR_NULL
            );

            // rlc_ppo: 2 inputs, 4 tanh, 3 actions; 2 environments × 2
            // steps, so that the fourth transition runs an update.
            let mut pc = MaybeUninit::<rlc_ppo_config>::uninit();
            assert_eq!(rlc_ppo_config_default(pc.as_mut_ptr()), OK);
            let mut pc = pc.assume_init();
            for net in [&mut pc.actor, &mut pc.critic] {
                net.inputs = 2;
                net.layer_count = 2;
                net.layers[0].units = 4;
                net.layers[1] = net.layers[2];
                net.layers[2] = net.layers[3]; // unused slots read back as zeros
            }
            pc.actor.layers[1].units = 3;
            pc.n_envs = 2;
            pc.n_steps = 2;
            pc.batch_size = 2;
            pc.n_epochs = 1;
            pc.obs_norm = 1;
            assert_eq!(rlc_ppo_mem_size(&pc, &mut size, &mut align), OK);
            let mut mem = memory(size);
            let mut ppo = ptr::null_mut();
            assert_eq!(rlc_ppo_init(&pc, 9, ptr_of(&mut mem), size, &mut ppo), OK);
            let (mut kind, mut space, mut obs_len, mut n) = (0, 9, 0, 0);
            assert_eq!(rlc_agent_kind(ppo, &mut kind), OK);
            assert_eq!(kind, RLC_AGENT_PPO);
            assert_eq!(rlc_agent_spaces(ppo, &mut obs_len, &mut space, &mut n), OK);
            assert_eq!((obs_len, space, n), (2, RLC_ACTIONS_DISCRETE, 3));
            let mut ran = 0;
            for step in 0..4 {
                let mut action = 0;
                assert_eq!(
                    rlc_agent_act_discrete(ppo, obs.as_ptr(), 2, &mut action),
                    OK
                );
                assert_eq!(
                    rlc_agent_observe_discrete(
                        ppo,
                        obs.as_ptr(),
                        2,
                        action,
                        1.0,
                        next.as_ptr(),
                        2,
                        0,
                        u32::from(step == 3)
                    ),
                    OK
                );
                assert_eq!(rlc_agent_train_when_due(ppo, &mut updates, &mut loss), OK);
                ran += updates;
            }
            assert!(ran > 0);
            assert_eq!(
                rlc_agent_act_continuous(ppo, obs.as_ptr(), 2, a.as_mut_ptr(), 1),
                rlc_status::RLC_ERR_UNSUPPORTED
            );
            let mut eps = 0.0;
            assert_eq!(
                rlc_agent_epsilon(ppo, &mut eps),
                rlc_status::RLC_ERR_UNSUPPORTED
            );
            let mut saved_len = 0;
            assert_eq!(rlc_agent_saved_size(ppo, &mut saved_len), OK);
            let mut saved = vec![0u8; saved_len];
            let mut written = 0;
            assert_eq!(
                rlc_agent_save(ppo, saved.as_mut_ptr(), saved_len, &mut written),
                OK
            );
            assert_eq!(rlc_agent_load(ppo, saved.as_ptr(), written), OK);
            let mut policy_len = 0;
            assert_eq!(rlc_agent_policy_saved_size(ppo, &mut policy_len), OK);
            let mut policy = vec![0u8; policy_len];
            assert_eq!(
                rlc_agent_save_policy(ppo, policy.as_mut_ptr(), policy_len, &mut written),
                OK
            );
            let mut pc_out = MaybeUninit::<rlc_ppo_config>::uninit();
            assert_eq!(rlc_ppo_config_of(ppo, pc_out.as_mut_ptr()), OK);
            assert_eq!(pc_out.assume_init(), pc);
            // Another kind's own entry point refuses it.
            let mut dc = MaybeUninit::<rlc_dqn_config>::uninit();
            assert_eq!(
                rlc_dqn_config_of(ppo, dc.as_mut_ptr()),
                rlc_status::RLC_ERR_NOT_INITIALIZED
            );
        }
    }
}
