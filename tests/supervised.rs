//! Supervised sanity check, as the seed project ran one before using its
//! network in DQN and DDPG (report §III.B): a small MLP learns a real
//! tabular data set to a stated held-out accuracy.
//!
//! Data: Breast Cancer Wisconsin (Diagnostic), as bundled by scikit-learn
//! (see `tests/data/README.md`). A fixed seeded split: 400 training rows,
//! 169 held out. Features are standardised with training-set statistics.

use rlcore::nn::{loss, Activation::*, MlpRef, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer, SgdConfig};
use rlcore::Rng;

struct Data {
    x: Vec<f32>,
    y: Vec<f32>,
    rows: usize,
}

const FEATURES: usize = 30;

fn load() -> (Data, Data) {
    let text = include_str!("data/breast_cancer.csv");
    let mut rows: Vec<(Vec<f32>, f32)> = text
        .lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f32> = line.split(',').map(|f| f.parse().unwrap()).collect();
            assert_eq!(v.len(), FEATURES + 1);
            (v[..FEATURES].to_vec(), v[FEATURES])
        })
        .collect();
    assert_eq!(rows.len(), 569);
    // Fisher–Yates with the core's generator: a fixed split.
    let mut rng = Rng::new(2024);
    for i in (1..rows.len()).rev() {
        let j = rng.index(i + 1);
        rows.swap(i, j);
    }
    let (train, test) = rows.split_at(400);
    let mut mean = [0.0f64; FEATURES];
    let mut sq = [0.0f64; FEATURES];
    for (x, _) in train {
        for f in 0..FEATURES {
            mean[f] += f64::from(x[f]) / train.len() as f64;
        }
    }
    for (x, _) in train {
        for f in 0..FEATURES {
            sq[f] += (f64::from(x[f]) - mean[f]).powi(2) / train.len() as f64;
        }
    }
    let pack = |part: &[(Vec<f32>, f32)]| Data {
        x: part
            .iter()
            .flat_map(|(x, _)| {
                (0..FEATURES).map(move |f| ((f64::from(x[f]) - mean[f]) / sq[f].sqrt()) as f32)
            })
            .collect(),
        y: part.iter().map(|&(_, y)| y).collect(),
        rows: part.len(),
    };
    (pack(train), pack(test))
}

/// Trains with minibatches of 32 for `epochs`, shuffling each epoch.
fn train(
    shape: &MlpShape,
    opt: Optimizer,
    epochs: usize,
    data: &Data,
    seed: u64,
    softmax_ce: bool,
) -> Vec<f32> {
    let batch = 32;
    let mut rng = Rng::new(seed);
    let mut params = vec![0.0; shape.param_count()];
    shape.init_params(&mut params, &mut rng).unwrap();
    let mut state = vec![0.0; opt.state_len(params.len())];
    let mut steps = 0;
    let mut tape = vec![0.0; shape.tape_len(batch)];
    let mut grads = vec![0.0; params.len()];
    let outputs = shape.outputs();
    let mut order: Vec<usize> = (0..data.rows).collect();
    let (mut xb, mut yb) = (vec![0.0; batch * FEATURES], vec![0.0; batch * outputs]);
    let mut grad_out = vec![0.0; batch * outputs];
    for _ in 0..epochs {
        for i in (1..order.len()).rev() {
            order.swap(i, rng.index(i + 1));
        }
        for chunk in order.chunks_exact(batch) {
            for (slot, &row) in chunk.iter().enumerate() {
                xb[slot * FEATURES..(slot + 1) * FEATURES]
                    .copy_from_slice(&data.x[row * FEATURES..(row + 1) * FEATURES]);
                if softmax_ce {
                    yb[slot * 2] = 1.0 - data.y[row];
                    yb[slot * 2 + 1] = data.y[row];
                } else {
                    yb[slot] = data.y[row];
                }
            }
            let net = MlpRef::new(shape, &params).unwrap();
            let out = net
                .forward_train(&xb, batch, &mut tape, Some(&mut rng))
                .unwrap();
            if softmax_ce {
                loss::softmax_cross_entropy(out, &yb, 2, &mut grad_out).unwrap();
            } else {
                loss::mse(out, &yb, &mut grad_out).unwrap();
            }
            grads.fill(0.0);
            net.backward(&xb, batch, &mut tape, &grad_out, Some(&mut grads), None)
                .unwrap();
            opt.step(&mut params, &grads, &mut state, &mut steps)
                .unwrap();
        }
    }
    params
}

fn accuracy(shape: &MlpShape, params: &[f32], data: &Data) -> f64 {
    let net = MlpRef::new(shape, params).unwrap();
    let mut out = vec![0.0; data.rows * shape.outputs()];
    let mut scratch = vec![0.0; shape.scratch_len(data.rows)];
    net.predict(&data.x, data.rows, &mut out, &mut scratch)
        .unwrap();
    let correct = (0..data.rows)
        .filter(|&r| {
            let predicted = if shape.outputs() == 1 {
                out[r] > 0.5
            } else {
                out[r * 2 + 1] > out[r * 2]
            };
            predicted == (data.y[r] > 0.5)
        })
        .count();
    correct as f64 / data.rows as f64
}

/// The seed's Pima network (2 × 5 tanh, sigmoid output, MSE), with Adam.
/// Threshold: 93% held-out accuracy (always predicting the majority class
/// gives 63%).
#[test]
fn seed_network_learns_breast_cancer() {
    let (train_set, test_set) = load();
    const SHAPE: MlpShape = MlpShape::new(FEATURES)
        .dense(5, Tanh)
        .dense(5, Tanh)
        .dense(1, Sigmoid);
    let opt = Optimizer::Adam(AdamConfig {
        learning_rate: 1e-2,
        ..AdamConfig::default()
    });
    let params = train(&SHAPE, opt, 60, &train_set, 1, false);
    let acc = accuracy(&SHAPE, &params, &test_set);
    let base = test_set.y.iter().filter(|&&y| y > 0.5).count() as f64 / test_set.rows as f64;
    println!("held-out accuracy {acc:.3} (majority class {base:.3})");
    assert!(acc >= 0.93, "held-out accuracy {acc}");
}

/// Softmax cross-entropy, ReLU with dropout, SGD with Nesterov momentum.
#[test]
fn dropout_network_with_cross_entropy_learns_breast_cancer() {
    let (train_set, test_set) = load();
    const SHAPE: MlpShape = MlpShape::new(FEATURES)
        .dense(32, Relu)
        .dropout(0.2)
        .dense(2, Linear);
    let opt = Optimizer::Sgd(SgdConfig {
        learning_rate: 0.02,
        momentum: 0.9,
        nesterov: true,
        weight_decay: 1e-4,
    });
    let params = train(&SHAPE, opt, 40, &train_set, 2, true);
    let acc = accuracy(&SHAPE, &params, &test_set);
    println!("held-out accuracy {acc:.3}");
    assert!(acc >= 0.93, "held-out accuracy {acc}");
}

/// Training twice from one seed gives the same bits.
#[test]
fn training_is_deterministic() {
    let (train_set, _) = load();
    const SHAPE: MlpShape = MlpShape::new(FEATURES)
        .dense(16, Relu)
        .dropout(0.1)
        .dense(1, Sigmoid);
    let opt = Optimizer::Adam(AdamConfig::default());
    let a = train(&SHAPE, opt, 3, &train_set, 9, false);
    let b = train(&SHAPE, opt, 3, &train_set, 9, false);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let c = train(&SHAPE, opt, 3, &train_set, 10, false);
    assert!(a.iter().zip(&c).any(|(x, y)| x.to_bits() != y.to_bits()));
}
