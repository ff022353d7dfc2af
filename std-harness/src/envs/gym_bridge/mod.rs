//! Any Gymnasium environment, driven in a Python subprocess: `gym:ID[,key=value...]`.
//!
//! [`GymBridge`] starts `python3 -c <std-harness/python/gym_bridge.py>` (the
//! script is compiled into the binary, so nothing needs to be found at run
//! time), asks it for `gymnasium.make(ID, **kwargs)`, and then sends each
//! `reset` and `step` over the binary protocol of [`protocol`] on the
//! subprocess's standard input and output. What comes back is Gymnasium's,
//! unchanged: the observation flattened and widened to `f64` (exact for
//! every float32, float64 and integer observation), the reward, and
//! `terminated` and `truncated` as Gymnasium's wrappers set them, the time
//! limit included.
//!
//! # Observations are not scaled
//!
//! Breakout's RAM comes through as the integers 0–255 of its
//! `Box(0, 255, (128,), uint8)` space. Scaling is a choice of the agent's,
//! not the environment's, and a bridge that changed the numbers could not
//! be checked bit for bit against Gymnasium; the seed project also fed the
//! raw bytes to its network.
//!
//! # Seeding
//!
//! [`Env::reset`] draws one integer in `[0, 2⁶³ − 1)` from the
//! [`RandomSource`] it is given (`rng.integers(0, 2**63 - 1)`) and calls
//! `env.reset(seed=that)` in Python. Every episode is therefore a function
//! of the caller's generator, as with the ports: one experiment seed fixes
//! the whole run, and an evaluation that starts a fresh generator from the
//! same seed replays the same episodes. This differs from Gymnasium's own
//! convention (seed the first reset, then let `np_random` run on), which
//! the bridge cannot follow through a `RandomSource` it cannot hand to
//! Python; [`GymBridge::try_reset`] offers exactly that convention
//! (`Some(seed)` then `None`) for callers that want it, such as the test
//! that compares the ports with Gymnasium. `step` draws nothing from its
//! `RandomSource`: whatever Gymnasium draws in `step` (ALE's sticky actions
//! and frame skips) comes from the environment's own generator, seeded by
//! the reset.
//!
//! # Failures
//!
//! Everything that can be found out before the first step is found out by
//! [`GymBridge::new`], which returns a [`BridgeError`]: a malformed spec, no
//! Python (`RLCORE_PYTHON` picks the interpreter), no Gymnasium or ale-py
//! (with the pip command that installs them), an unknown id, a `make` that
//! raises, a space the bridge cannot carry.
//!
//! A failure after that (the subprocess crashed or was killed, a `step`
//! raised, no reply within the timeout) has no channel in [`Env`]'s
//! `reset` and `step`, which return plain values. Inventing a terminal
//! transition would feed a fake `terminated` to the agent and let the run
//! carry on as if nothing had happened, so instead the bridge ends the
//! subprocess and then panics with the error's message (what happened,
//! Python's traceback or the end of its standard error). The subprocess is
//! killed and reaped before the panic, because the harness is built with
//! `panic = "abort"` and no destructor runs after it. Callers that hold a
//! `GymBridge` and want the error as a value use [`GymBridge::try_reset`]
//! and [`GymBridge::try_step`].
//!
//! Every request has a timeout (`RLCORE_GYM_TIMEOUT_S`, default 60 s; 120 s
//! to import and make), after which the subprocess is killed; so a hung
//! Python is reported, never waited on forever. Dropping the bridge asks
//! the subprocess to close the environment, waits a moment, kills it if
//! need be and reaps it; if this process dies without dropping it, the
//! subprocess sees its input close and exits.

mod error;
mod process;
pub mod protocol;
mod spec;

use std::path::PathBuf;
use std::time::Duration;

pub use error::{BridgeError, BridgeErrorKind, INSTALL_COMMAND};
pub use spec::{GymSpec, KwValue, GYM_PREFIX};

use super::{Action, Env, RandomSource, Space, StepResult};
use process::{Failure, Subprocess};
use protocol::{reply, Ready};

/// The Python end, compiled in.
pub const SCRIPT: &str = include_str!("../../../python/gym_bridge.py");

/// Environment variable naming the Python interpreter (default `python3`).
pub const PYTHON_VAR: &str = "RLCORE_PYTHON";

/// Environment variable with the per-request timeout in seconds.
pub const TIMEOUT_VAR: &str = "RLCORE_GYM_TIMEOUT_S";

/// How the bridge starts and waits for its subprocess.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeOptions {
    /// The Python interpreter to run.
    pub python: PathBuf,
    /// Time allowed to start Python, import Gymnasium and make the
    /// environment.
    pub startup_timeout: Duration,
    /// Time allowed for one `reset` or `step`.
    pub step_timeout: Duration,
}

impl Default for BridgeOptions {
    /// `python3`, 120 s to start, 60 s per request.
    fn default() -> Self {
        BridgeOptions {
            python: PathBuf::from("python3"),
            startup_timeout: Duration::from_secs(120),
            step_timeout: Duration::from_secs(60),
        }
    }
}

impl BridgeOptions {
    /// The defaults, with the interpreter from `RLCORE_PYTHON` and the
    /// per-request timeout from `RLCORE_GYM_TIMEOUT_S` when they are set.
    pub fn from_env() -> Result<BridgeOptions, String> {
        let mut options = BridgeOptions::default();
        if let Some(python) = std::env::var_os(PYTHON_VAR).filter(|p| !p.is_empty()) {
            options.python = PathBuf::from(python);
        }
        if let Ok(text) = std::env::var(TIMEOUT_VAR) {
            let seconds: f64 = text
                .trim()
                .parse()
                .ok()
                .filter(|s: &f64| s.is_finite() && *s > 0.0)
                .ok_or_else(|| {
                    format!("{TIMEOUT_VAR}={text:?} is not a positive number of seconds")
                })?;
            options.step_timeout = Duration::from_secs_f64(seconds);
        }
        Ok(options)
    }
}

/// How long the subprocess gets to close its environment on drop.
const CLOSE_GRACE: Duration = Duration::from_secs(2);

/// A Gymnasium environment in a Python subprocess, behind [`Env`].
///
/// See the [module documentation](self) for seeding and failures.
///
/// ```no_run
/// use rlcore_harness::envs::gym_bridge::GymBridge;
/// use rlcore_harness::envs::{Action, Env, Space};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = GymBridge::new("gym:Breakout-v0,obs_type=ram")?;
/// assert_eq!(env.action_space(), Space::Discrete { n: 4 });
/// let mut obs = vec![0.0; env.observation_space().dim()];
/// let mut rng = NumpyGenerator::new(0);
/// env.reset(&mut rng, &mut obs);
/// let step = env.step(Action::Discrete(1), &mut rng, &mut obs);
/// assert!(!step.terminated);
/// # Ok::<(), rlcore_harness::envs::gym_bridge::BridgeError>(())
/// ```
pub struct GymBridge {
    spec: String,
    ready: Ready,
    options: BridgeOptions,
    process: Option<Subprocess>,
    /// The failure that ended the subprocess, repeated by later calls.
    failure: Option<BridgeError>,
    frame: Vec<u8>,
    payload: Vec<u8>,
}

impl std::fmt::Debug for GymBridge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GymBridge")
            .field("spec", &self.spec)
            .field("pid", &self.pid())
            .finish_non_exhaustive()
    }
}

impl GymBridge {
    /// Starts the environment `spec` (`gym:ID[,key=value...]`) with the
    /// options of [`BridgeOptions::from_env`].
    pub fn new(spec: &str) -> Result<GymBridge, BridgeError> {
        let options = BridgeOptions::from_env()
            .map_err(|e| BridgeError::new(spec, BridgeErrorKind::InvalidSpec, e))?;
        GymBridge::with_options(spec, options)
    }

    /// Starts the environment `spec` with `options`.
    pub fn with_options(spec: &str, options: BridgeOptions) -> Result<GymBridge, BridgeError> {
        let parsed = GymSpec::parse(spec)
            .map_err(|e| BridgeError::new(spec, BridgeErrorKind::InvalidSpec, e))?;
        let mut frame = Vec::new();
        let mut payload = Vec::new();
        protocol::make_request(&mut frame, &parsed)
            .map_err(|e| BridgeError::new(spec, BridgeErrorKind::InvalidSpec, e))?;
        let python = options.python.display().to_string();
        let mut process = Subprocess::spawn(&options.python, SCRIPT).map_err(|e| {
            BridgeError::new(
                spec,
                BridgeErrorKind::PythonNotFound,
                format!(
                    "cannot run the Python interpreter `{python}` ({e}); install Python 3 or \
                     point {PYTHON_VAR} at one, then: {INSTALL_COMMAND}"
                ),
            )
        })?;
        let tag = process.round_trip(&frame, options.startup_timeout, &mut payload);
        let ready = match tag {
            Ok(reply::READY) => protocol::parse_ready(&payload)
                .map_err(|e| BridgeError::new(spec, BridgeErrorKind::Protocol, e)),
            Ok(reply::ERROR) => {
                let (kind, message) = protocol::parse_error(&payload);
                Err(BridgeError::from_python(spec, kind, message))
            }
            Ok(other) => Err(BridgeError::new(
                spec,
                BridgeErrorKind::Protocol,
                format!("`{python}` answered make with frame {other:#04x}"),
            )),
            Err(failure) => {
                let finished = process.finish(None, Duration::ZERO);
                return Err(describe_failure(
                    spec,
                    &failure,
                    finished,
                    &format!("starting {parsed} in `{python}`"),
                ));
            }
        };
        match ready {
            Ok(ready) => Ok(GymBridge {
                spec: spec.to_string(),
                ready,
                options,
                process: Some(process),
                failure: None,
                frame,
                payload,
            }),
            Err(e) => {
                process.finish(None, CLOSE_GRACE);
                Err(e)
            }
        }
    }

    /// The id Gymnasium gave the environment it made (`env.spec.id`).
    pub fn gymnasium_id(&self) -> &str {
        &self.ready.gym_id
    }

    /// The observation's shape in Gymnasium (observations arrive flattened,
    /// in C order).
    pub fn observation_shape(&self) -> &[usize] {
        &self.ready.observation.shape
    }

    /// numpy's name of the observation's dtype (`uint8` for Atari RAM).
    pub fn observation_dtype(&self) -> &str {
        &self.ready.observation.dtype
    }

    /// The subprocess's id while it runs (for diagnostics and tests).
    pub fn pid(&self) -> Option<u32> {
        self.process.as_ref().map(Subprocess::pid)
    }

    /// The failure that ended the subprocess, if one has.
    pub fn failure(&self) -> Option<&BridgeError> {
        self.failure.as_ref()
    }

    /// Ends the subprocess after a failure and remembers why.
    fn fail(&mut self, error: BridgeError) -> BridgeError {
        if let Some(process) = self.process.take() {
            process.finish(None, Duration::ZERO);
        }
        self.failure = Some(error.clone());
        error
    }

    /// Sends the request in `self.frame`; on the expected reply, leaves its
    /// payload in `self.payload`.
    fn call(&mut self, expected: u8, timeout: Duration, what: &str) -> Result<(), BridgeError> {
        if let Some(failure) = &self.failure {
            return Err(BridgeError::new(
                &self.spec,
                BridgeErrorKind::Closed,
                format!(
                    "the subprocess ended after an earlier failure: {}",
                    failure.detail
                ),
            ));
        }
        let Some(child) = self.process.as_mut() else {
            return Err(BridgeError::new(
                &self.spec,
                BridgeErrorKind::Closed,
                "the subprocess has been closed",
            ));
        };
        match child.round_trip(&self.frame, timeout, &mut self.payload) {
            Ok(tag) if tag == expected => Ok(()),
            Ok(reply::ERROR) => {
                let (kind, message) = protocol::parse_error(&self.payload);
                let error = BridgeError::from_python(&self.spec, kind, message);
                Err(self.fail(error))
            }
            Ok(other) => {
                let error = BridgeError::new(
                    &self.spec,
                    BridgeErrorKind::Protocol,
                    format!("{what}: expected frame {expected:#04x}, got {other:#04x}"),
                );
                Err(self.fail(error))
            }
            Err(failure) => {
                let finished = match self.process.take() {
                    Some(child) => child.finish(None, Duration::ZERO),
                    None => process::Finished {
                        status: None,
                        stderr: String::new(),
                    },
                };
                let error = describe_failure(&self.spec, &failure, finished, what);
                self.failure = Some(error.clone());
                Err(error)
            }
        }
    }

    /// `env.reset(seed=seed)` (`env.reset()` for `None`), writing the
    /// observation into `obs`.
    pub fn try_reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), BridgeError> {
        self.check_obs(obs)?;
        protocol::reset_request(&mut self.frame, seed).map_err(|e| self.protocol(e))?;
        self.call(reply::OBS, self.options.step_timeout, "reset")?;
        let result = protocol::Cursor::new(&self.payload).f64s_to_end(obs);
        result.map_err(|e| {
            let error = self.protocol(format!("reset: {e}"));
            self.fail(error)
        })
    }

    /// `env.step(action)`, writing the observation into `obs`.
    pub fn try_step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
    ) -> Result<StepResult, BridgeError> {
        self.check_obs(obs)?;
        if !self.ready.action.space.accepts(&action) {
            return Err(BridgeError::new(
                &self.spec,
                BridgeErrorKind::InvalidCall,
                format!(
                    "action {action:?} is not in the action space {:?}",
                    self.ready.action.space
                ),
            ));
        }
        match action {
            Action::Discrete(a) => protocol::discrete_step_request(&mut self.frame, a),
            Action::Continuous(a) => protocol::continuous_step_request(&mut self.frame, a),
        }
        .map_err(|e| self.protocol(e))?;
        self.call(reply::STEPPED, self.options.step_timeout, "step")?;
        let mut cursor = protocol::Cursor::new(&self.payload);
        let result = (|| {
            let reward = cursor.f64()?;
            let terminated = cursor.u8()? != 0;
            let truncated = cursor.u8()? != 0;
            cursor.f64s_to_end(obs)?;
            Ok::<_, String>(StepResult {
                reward,
                terminated,
                truncated,
            })
        })();
        result.map_err(|e| {
            let error = self.protocol(format!("step: {e}"));
            self.fail(error)
        })
    }

    /// Times `steps` steps of Gymnasium's own loop in the subprocess
    /// (random actions from `action_space.sample()`, seeded 0; reset on
    /// `terminated` or `truncated`); returns the seconds it took. The
    /// environment is left mid-episode: reset it before stepping again.
    pub fn time_native_loop(&mut self, steps: u64, timeout: Duration) -> Result<f64, BridgeError> {
        protocol::bench_request(&mut self.frame, steps).map_err(|e| self.protocol(e))?;
        self.call(reply::BENCHED, timeout, "bench")?;
        let seconds = protocol::Cursor::new(&self.payload).f64();
        seconds.map_err(|e| {
            let error = self.protocol(format!("bench: {e}"));
            self.fail(error)
        })
    }

    fn protocol(&self, detail: String) -> BridgeError {
        BridgeError::new(&self.spec, BridgeErrorKind::Protocol, detail)
    }

    fn check_obs(&self, obs: &[f64]) -> Result<(), BridgeError> {
        let dim = self.ready.observation.space.dim();
        if obs.len() == dim {
            Ok(())
        } else {
            Err(BridgeError::new(
                &self.spec,
                BridgeErrorKind::InvalidCall,
                format!(
                    "observation buffer of {} values; the space has {dim}",
                    obs.len()
                ),
            ))
        }
    }
}

/// The message of a subprocess that stopped answering.
fn describe_failure(
    spec: &str,
    failure: &Failure,
    finished: process::Finished,
    what: &str,
) -> BridgeError {
    let status = finished
        .status
        .map_or_else(|| "unknown status".to_string(), |s| s.to_string());
    let (kind, headline) = match failure {
        Failure::Exited => (
            BridgeErrorKind::Exited,
            format!("the Python subprocess ended ({status}) during {what}"),
        ),
        Failure::TimedOut(after) => (
            BridgeErrorKind::TimedOut,
            format!(
                "no reply within {:.1} s during {what}; the Python subprocess was killed \
                 (raise {TIMEOUT_VAR} if the environment is that slow)",
                after.as_secs_f64()
            ),
        ),
    };
    let stderr = finished.stderr.trim_end();
    let detail = if stderr.is_empty() {
        headline
    } else {
        format!("{headline}; the end of its standard error:\n{stderr}")
    };
    BridgeError::new(spec, kind, detail)
}

impl Env for GymBridge {
    /// The spec it was made from (`gym:...`), so that
    /// [`make`](crate::envs::make)`(env.id())` makes the same environment.
    fn id(&self) -> &str {
        &self.spec
    }

    fn observation_space(&self) -> Space {
        self.ready.observation.space.clone()
    }

    fn action_space(&self) -> Space {
        self.ready.action.space.clone()
    }

    /// `env.reset(seed=s)` with `s = rng.integers(0, 2**63 - 1)`; panics if
    /// the subprocess fails (see the module documentation).
    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        let seed = rng.integers(0, i64::MAX) as u64;
        if let Err(e) = self.try_reset(Some(seed), obs) {
            panic!("{e}");
        }
    }

    /// `env.step(action)`; draws nothing from `rng`; panics if the
    /// subprocess fails (see the module documentation).
    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        match self.try_step(action, obs) {
            Ok(result) => result,
            Err(e) => panic!("{e}"),
        }
    }
}

impl Drop for GymBridge {
    fn drop(&mut self) {
        if let Some(process) = self.process.take() {
            let mut goodbye = Vec::new();
            let goodbye = protocol::close_request(&mut goodbye).ok().map(|()| goodbye);
            process.finish(goodbye.as_deref(), CLOSE_GRACE);
        }
    }
}
