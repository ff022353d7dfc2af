//! The `replay` target: pushes, samples, gathers, reads and clears on a
//! replay of any small shape, against a model of the ring:
//!
//! - a refused push (lengths, NaN, infinities) changes nothing;
//! - `len`, `head` and every stored row match the model's;
//! - `sample` draws exactly what `sample_indices` + `gather` give with the
//!   same generator state, and only rows that are held;
//! - `gather` refuses indices past `len` and short buffers, writing nothing.

use rlcore::replay::{Batch, Replay, ReplayShape};
use rlcore::Rng;

use crate::call::floats;
use crate::input::Input;

#[derive(Clone, Debug, PartialEq)]
struct Row {
    obs: Vec<u32>,
    action: Vec<u32>,
    reward: u32,
    next_obs: Vec<u32>,
    terminated: bool,
    truncated: bool,
}

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

struct Buffers {
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_obs: Vec<f32>,
    not_done: Vec<f32>,
}

impl Buffers {
    fn new(inp: &mut Input<'_>, rows: usize, shape: &ReplayShape) -> Self {
        let mut len = |n: usize| vec![f32::NAN; inp.len_near(n)];
        Self {
            obs: len(rows * shape.obs_dim),
            actions: len(rows * shape.action_dim),
            rewards: len(rows),
            next_obs: len(rows * shape.obs_dim),
            not_done: len(rows),
        }
    }

    fn fits(&self, rows: usize, shape: &ReplayShape) -> bool {
        self.obs.len() >= rows * shape.obs_dim
            && self.next_obs.len() >= rows * shape.obs_dim
            && self.actions.len() >= rows * shape.action_dim
            && self.rewards.len() >= rows
            && self.not_done.len() >= rows
    }

    fn batch(&mut self) -> Batch<'_> {
        Batch {
            obs: &mut self.obs,
            actions: &mut self.actions,
            rewards: &mut self.rewards,
            next_obs: &mut self.next_obs,
            not_done: &mut self.not_done,
        }
    }

    fn all_bits(&self) -> Vec<u32> {
        [
            &self.obs,
            &self.actions,
            &self.rewards,
            &self.next_obs,
            &self.not_done,
        ]
        .iter()
        .flat_map(|v| bits(v))
        .collect()
    }

    /// Row `r` as stored (the mask says only whether it terminated).
    fn row(&self, r: usize, shape: &ReplayShape) -> (Vec<u32>, Vec<u32>, u32, Vec<u32>, f32) {
        let (od, ad) = (shape.obs_dim, shape.action_dim);
        (
            bits(&self.obs[r * od..(r + 1) * od]),
            bits(&self.actions[r * ad..(r + 1) * ad]),
            self.rewards[r].to_bits(),
            bits(&self.next_obs[r * od..(r + 1) * od]),
            self.not_done[r],
        )
    }
}

fn matches(row: &Row, got: &(Vec<u32>, Vec<u32>, u32, Vec<u32>, f32)) -> bool {
    let not_done = if row.terminated { 0.0 } else { 1.0 };
    row.obs == got.0
        && row.action == got.1
        && row.reward == got.2
        && row.next_obs == got.3
        && not_done == got.4
}

fn check_model(replay: &Replay<'_>, model: &[Option<Row>], len: usize, head: usize) {
    assert_eq!(replay.len(), len);
    assert_eq!(replay.head(), head);
    for (i, want) in model.iter().enumerate() {
        let got = replay.get(i);
        match (want, got) {
            (None, None) => {}
            (Some(w), Some((o, a, r, n, te, tr))) => {
                let got = Row {
                    obs: bits(o),
                    action: bits(a),
                    reward: r.to_bits(),
                    next_obs: bits(n),
                    terminated: te,
                    truncated: tr,
                };
                assert_eq!(&got, w, "slot {i}");
            }
            (w, g) => panic!("slot {i}: model {w:?}, replay {:?}", g.is_some()),
        }
    }
}

/// Runs one input.
pub fn run(data: &[u8]) {
    let mut inp = Input::new(data);
    let shape = ReplayShape {
        capacity: inp.u32_in(1, 12).min(64) as usize,
        obs_dim: inp.u32_in(1, 4).min(8) as usize,
        action_dim: inp.u32_in(1, 3).min(8) as usize,
    };
    let mem_len = inp.len_near(shape.mem_len());
    let mut mem = vec![0.0f32; mem_len];
    let replay = Replay::new(shape, &mut mem);
    let valid = shape.capacity > 0 && shape.obs_dim > 0 && shape.action_dim > 0;
    let mut replay = match replay {
        Ok(r) => {
            assert!(valid && mem_len == shape.mem_len());
            r
        }
        Err(_) => {
            assert!(!valid || mem_len != shape.mem_len());
            return;
        }
    };
    let mut rng = Rng::new(inp.u64());
    let mut model: Vec<Option<Row>> = vec![None; shape.capacity];
    let (mut len, mut head) = (0usize, 0usize);

    for _ in 0..512 {
        if inp.is_empty() {
            break;
        }
        match inp.below(10) {
            0..=3 => {
                let n = inp_len(&mut inp, shape.obs_dim);
                let obs = floats(&mut inp, n);
                let n = inp_len(&mut inp, shape.action_dim);
                let action = floats(&mut inp, n);
                let n = inp_len(&mut inp, shape.obs_dim);
                let next = floats(&mut inp, n);
                let reward = inp.float_in(-1.0, 1.0);
                let (te, tr) = (inp.chance(1, 4), inp.chance(1, 8));
                let ok = obs.len() == shape.obs_dim
                    && next.len() == shape.obs_dim
                    && action.len() == shape.action_dim
                    && obs
                        .iter()
                        .chain(&next)
                        .chain(&action)
                        .all(|v| v.is_finite())
                    && reward.is_finite();
                let result = replay.push(&obs, &action, reward, &next, te, tr);
                assert_eq!(result.is_ok(), ok, "{result:?}");
                if ok {
                    model[head] = Some(Row {
                        obs: bits(&obs),
                        action: bits(&action),
                        reward: reward.to_bits(),
                        next_obs: bits(&next),
                        terminated: te,
                        truncated: tr,
                    });
                    head = (head + 1) % shape.capacity;
                    len = (len + 1).min(shape.capacity);
                }
            }
            4 | 5 => {
                let rows = inp.range(1, 8) as usize;
                let rows = inp.len_near(rows);
                let mut buffers = Buffers::new(&mut inp, rows, &shape);
                let before = buffers.all_bits();
                let mut twin = rng.clone();
                let result = replay.sample(&mut rng, rows, &mut buffers.batch());
                let ok = len > 0 && buffers.fits(rows, &shape);
                assert_eq!(result.is_ok(), ok, "{result:?}");
                if !ok {
                    assert_eq!(buffers.all_bits(), before);
                    continue;
                }
                let mut indices = vec![usize::MAX; rows];
                replay.sample_indices(&mut twin, &mut indices).unwrap();
                assert!(rng == twin, "sample and sample_indices draw differently");
                let mut gathered = Buffers::new(&mut Input::new(&[]), rows, &shape);
                replay.gather(&indices, &mut gathered.batch()).unwrap();
                for (r, &i) in indices.iter().enumerate() {
                    assert!(i < len);
                    let got = buffers.row(r, &shape);
                    assert_eq!(got, gathered.row(r, &shape));
                    assert!(
                        matches(model[i].as_ref().unwrap(), &got),
                        "row {r} slot {i}"
                    );
                }
            }
            6 => {
                let n = inp.below(8) as usize;
                let indices: Vec<usize> = (0..n)
                    .map(|_| inp.u32_in(0, shape.capacity as u32) as usize)
                    .collect();
                let mut buffers = Buffers::new(&mut inp, n, &shape);
                let before = buffers.all_bits();
                let result = replay.gather(&indices, &mut buffers.batch());
                let ok = buffers.fits(n, &shape) && indices.iter().all(|&i| i < len);
                assert_eq!(result.is_ok(), ok, "{result:?}");
                if ok {
                    for (r, &i) in indices.iter().enumerate() {
                        assert!(matches(model[i].as_ref().unwrap(), &buffers.row(r, &shape)));
                    }
                } else {
                    assert_eq!(buffers.all_bits(), before);
                }
            }
            7 => {
                let mut indices = vec![0usize; inp.below(8) as usize];
                let result = replay.sample_indices(&mut rng, &mut indices);
                assert_eq!(result.is_ok(), len > 0);
                assert!(result.is_err() || indices.iter().all(|&i| i < len));
            }
            8 => {
                replay.clear();
                model.iter_mut().for_each(|m| *m = None);
                len = 0;
                head = 0;
            }
            _ => {
                let i = inp.u32_in(0, shape.capacity as u32) as usize;
                assert_eq!(replay.get(i).is_some(), i < len);
            }
        }
        // Slots at and past `len` are not readable; the model keeps rows
        // only below it after a wrap (the ring fills slots 0.. first).
        let visible: Vec<Option<Row>> = model
            .iter()
            .enumerate()
            .map(|(i, r)| if i < len { r.clone() } else { None })
            .collect();
        check_model(&replay, &visible, len, head);
    }
}

fn inp_len(inp: &mut Input<'_>, expected: usize) -> usize {
    if inp.chance(1, 16) {
        inp.len_near(expected)
    } else {
        expected
    }
}
