//! Runs `N` calls of one operation after its set-up, so that an emulator
//! that counts instructions (`scripts/count-instructions`, QEMU in user
//! mode) gives the instructions per call as the difference between `N` and
//! 0 calls, divided by `N`.
//!
//! ```sh
//! cargo run --release --example count_steps -- forward 100   # 4-64-64-2, batch 1
//! cargo run --release --example count_steps -- train 100     # 4-64-64-2, batch 32, Adam
//! cargo run --release --example count_steps -- dqn 100       # a DQN update (4-64-64-2, batch 32)
//! ```
//!
//! `RLCORE_KERNELS` forces a kernel path, as for the benchmarks.

use std::hint::black_box;

use rlcore::agents::dqn::{Dqn, DqnConfig};
use rlcore::agents::Transition;
use rlcore::linalg::{force_kernel_path, KernelPath};
use rlcore::nn::{loss, Activation::*, MlpRef, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer};
use rlcore::Rng;

const SHAPE: MlpShape = MlpShape::new(4)
    .dense(64, Relu)
    .dense(64, Relu)
    .dense(2, Linear);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (what, calls) = match (args.get(1), args.get(2).and_then(|n| n.parse::<u64>().ok())) {
        (Some(what), Some(calls)) => (what.as_str(), calls),
        _ => {
            eprintln!("usage: count_steps forward|train|dqn CALLS");
            std::process::exit(2);
        }
    };
    if let Ok(name) = std::env::var("RLCORE_KERNELS") {
        let path = KernelPath::from_name(&name).expect("RLCORE_KERNELS names a kernel path");
        force_kernel_path(Some(path)).expect("the kernel path is available");
    }
    let mut rng = Rng::new(1);
    match what {
        "forward" => {
            let mut params = vec![0.0; SHAPE.param_count()];
            SHAPE.init_params(&mut params, &mut rng).unwrap();
            let net = MlpRef::new(&SHAPE, &params).unwrap();
            let x = [0.1f32, -0.2, 0.3, 0.05];
            let (mut out, mut scratch) = ([0.0f32; 2], vec![0.0; SHAPE.scratch_len(1)]);
            for _ in 0..calls {
                net.predict(black_box(&x), 1, &mut out, &mut scratch)
                    .unwrap();
                black_box(&out);
            }
        }
        "train" => {
            let batch = 32;
            let mut params = vec![0.0; SHAPE.param_count()];
            SHAPE.init_params(&mut params, &mut rng).unwrap();
            let x: Vec<f32> = (0..batch * 4).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let y: Vec<f32> = (0..batch * 2).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let mut tape = vec![0.0; SHAPE.tape_len(batch)];
            let mut grads = vec![0.0; SHAPE.param_count()];
            let mut grad_out = vec![0.0; batch * 2];
            let opt = Optimizer::Adam(AdamConfig::default());
            let mut state = vec![0.0; opt.state_len(SHAPE.param_count())];
            let mut steps = 0;
            for _ in 0..calls {
                let net = MlpRef::new(&SHAPE, &params).unwrap();
                let out = net.forward_train(&x, batch, &mut tape, None).unwrap();
                loss::mse(out, &y, &mut grad_out).unwrap();
                grads.fill(0.0);
                net.backward(&x, batch, &mut tape, &grad_out, Some(&mut grads), None)
                    .unwrap();
                opt.step(&mut params, &grads, &mut state, &mut steps)
                    .unwrap();
            }
        }
        "dqn" => {
            let cfg = DqnConfig {
                network: SHAPE,
                replay_capacity: 1_000,
                learning_starts: 501,
                batch_size: 32,
                ..DqnConfig::default()
            };
            let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
            let mut agent = Dqn::new(cfg, &mut mem, 1).unwrap();
            let (mut obs, mut next) = ([0.0f32; 4], [0.0f32; 4]);
            let mut observe = |agent: &mut Dqn, rng: &mut Rng| {
                obs.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
                next.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
                let t = Transition {
                    obs: &obs,
                    action: rng.below(2),
                    reward: 1.0,
                    next_obs: &next,
                    terminated: false,
                    truncated: false,
                };
                agent.observe(&t).unwrap();
            };
            for _ in 0..500 {
                observe(&mut agent, &mut rng);
            }
            for _ in 0..calls {
                observe(&mut agent, &mut rng);
                black_box(agent.train_when_due().unwrap());
            }
        }
        _ => {
            eprintln!("count_steps: unknown operation {what}");
            std::process::exit(2);
        }
    }
}
