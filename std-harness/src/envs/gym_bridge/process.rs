//! The Python subprocess: its pipes, a watchdog that kills it when a reply
//! is late, and the end of its standard error for error messages.
//!
//! Reads block on the pipe, so the step path costs no more than the two
//! system calls of a pipe round trip; a hang is caught by the watchdog
//! thread instead, which wakes a few times a second, sees that a request
//! has been waiting longer than its timeout, and kills the process. The
//! blocked read then sees the end of the pipe, and the caller learns from
//! the watchdog's flag that it was a timeout rather than a crash.

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use super::protocol::HEADER_LEN;

/// How often the watchdog looks at the clock: the resolution of timeouts.
const WATCHDOG_TICK: Duration = Duration::from_millis(100);

/// Bytes of standard error kept for error messages (the last ones).
const STDERR_TAIL: usize = 8 * 1024;

/// Why a request got no reply.
#[derive(Debug)]
pub(super) enum Failure {
    /// The pipe closed: the process exited or was killed by someone else.
    Exited,
    /// The watchdog killed the process after this long without a reply.
    TimedOut(Duration),
}

/// How the process ended, once it has.
pub(super) struct Finished {
    /// Its exit status, if it could be collected.
    pub status: Option<ExitStatus>,
    /// The end of its standard error.
    pub stderr: String,
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic while holding one of these locks leaves plain data behind,
    // still fit for killing a process or reading an error message.
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// What the watchdog thread shares with the bridge.
struct WatchState {
    epoch: Instant,
    /// Nanoseconds since `epoch` at which the pending request was sent,
    /// plus one; 0 when nothing is pending.
    armed_at: AtomicU64,
    timeout_ns: AtomicU64,
    fired: AtomicBool,
    stop: AtomicBool,
}

/// A running `gym_bridge.py`.
pub(super) struct Subprocess {
    child: Arc<Mutex<Child>>,
    pid: u32,
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    watch: Arc<WatchState>,
    watchdog: Option<JoinHandle<()>>,
    stderr_tail: Arc<Mutex<VecDeque<u8>>>,
    stderr_done: Arc<AtomicBool>,
    /// Set by [`Subprocess::finish`], so that `Drop` does not end it twice.
    finished: bool,
}

impl Subprocess {
    /// Starts `python -c script` with piped standard streams.
    pub fn spawn(python: &Path, script: &str) -> io::Result<Subprocess> {
        let mut child = Command::new(python)
            .arg("-c")
            .arg(script)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()?;
        let pid = child.id();
        let (Some(stdin), Some(stdout), Some(mut stderr)) =
            (child.stdin.take(), child.stdout.take(), child.stderr.take())
        else {
            // Unreachable with Stdio::piped(), but a process without its
            // pipes is no use: do not leave it behind.
            let _ = child.kill();
            let _ = child.wait();
            return Err(io::Error::other("the subprocess has no pipes"));
        };

        let child = Arc::new(Mutex::new(child));
        let stderr_tail = Arc::new(Mutex::new(VecDeque::with_capacity(STDERR_TAIL)));
        let stderr_done = Arc::new(AtomicBool::new(false));
        let watch = Arc::new(WatchState {
            epoch: Instant::now(),
            armed_at: AtomicU64::new(0),
            timeout_ns: AtomicU64::new(u64::MAX),
            fired: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        });
        // From here on the process is ours to end: dropping `process` on an
        // early return kills and reaps it.
        let mut process = Subprocess {
            child: Arc::clone(&child),
            pid,
            stdin: Some(stdin),
            stdout,
            watch: Arc::clone(&watch),
            watchdog: None,
            stderr_tail: Arc::clone(&stderr_tail),
            stderr_done: Arc::clone(&stderr_done),
            finished: false,
        };
        // Standard error is drained all the time, so that a chatty library
        // cannot fill the pipe and stall the process; only the end is kept.
        thread::Builder::new()
            .name(format!("gym-bridge-stderr-{pid}"))
            .spawn(move || {
                let mut chunk = [0u8; 4096];
                while let Ok(n @ 1..) = stderr.read(&mut chunk) {
                    let mut tail = lock(&stderr_tail);
                    tail.extend(&chunk[..n]);
                    let excess = tail.len().saturating_sub(STDERR_TAIL);
                    tail.drain(..excess);
                }
                stderr_done.store(true, Ordering::Release);
            })?;
        process.watchdog = Some(
            thread::Builder::new()
                .name(format!("gym-bridge-watchdog-{pid}"))
                .spawn(move || watchdog(&watch, &child))?,
        );
        Ok(process)
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.pid
    }

    fn arm(&self, timeout: Duration) {
        let timeout_ns = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        self.watch.timeout_ns.store(timeout_ns, Ordering::Release);
        let now = u64::try_from(self.watch.epoch.elapsed().as_nanos()).unwrap_or(u64::MAX - 1);
        self.watch.armed_at.store(now + 1, Ordering::Release);
    }

    fn disarm(&self) {
        self.watch.armed_at.store(0, Ordering::Release);
    }

    fn failure(&self) -> Failure {
        if self.watch.fired.load(Ordering::Acquire) {
            Failure::TimedOut(Duration::from_nanos(
                self.watch.timeout_ns.load(Ordering::Acquire),
            ))
        } else {
            Failure::Exited
        }
    }

    /// Sends `frame` and waits at most `timeout` for the reply, whose
    /// payload replaces `payload`'s contents; returns the reply's tag.
    pub fn round_trip(
        &mut self,
        frame: &[u8],
        timeout: Duration,
        payload: &mut Vec<u8>,
    ) -> Result<u8, Failure> {
        self.arm(timeout);
        let result = self.exchange(frame, payload);
        self.disarm();
        result.map_err(|_| self.failure())
    }

    fn exchange(&mut self, frame: &[u8], payload: &mut Vec<u8>) -> io::Result<u8> {
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| io::Error::from(io::ErrorKind::BrokenPipe))?;
        stdin.write_all(frame)?;
        let mut header = [0u8; HEADER_LEN];
        self.stdout.read_exact(&mut header)?;
        let length = u32::from_le_bytes([header[1], header[2], header[3], header[4]]) as usize;
        payload.clear();
        payload.resize(length, 0);
        self.stdout.read_exact(payload)?;
        Ok(header[0])
    }

    /// Ends the process: sends `goodbye` if given, closes its input (which
    /// `gym_bridge.py` takes as the end), waits up to `grace` for it to
    /// exit, kills it if it has not, and reaps it.
    pub fn finish(mut self, goodbye: Option<&[u8]>, grace: Duration) -> Finished {
        self.end(goodbye, grace)
    }

    fn end(&mut self, goodbye: Option<&[u8]>, grace: Duration) -> Finished {
        self.finished = true;
        if let (Some(frame), Some(stdin)) = (goodbye, self.stdin.as_mut()) {
            // A process that has already gone cannot be told; killing it
            // below covers that case.
            let _ = stdin.write_all(frame);
        }
        drop(self.stdin.take());
        self.watch.stop.store(true, Ordering::Release);
        if let Some(handle) = self.watchdog.take() {
            handle.thread().unpark();
            let _ = handle.join();
        }
        let status = {
            let mut child = lock(&self.child);
            let deadline = Instant::now() + grace;
            let mut status = child.try_wait().ok().flatten();
            while status.is_none() && Instant::now() < deadline {
                thread::sleep(Duration::from_millis(2));
                status = child.try_wait().ok().flatten();
            }
            match status {
                Some(status) => Some(status),
                None => {
                    let _ = child.kill();
                    child.wait().ok()
                }
            }
        };
        // The stderr thread ends at the end of the pipe, right after the
        // process; a grandchild could hold the pipe open, so wait briefly
        // rather than join.
        let deadline = Instant::now() + Duration::from_millis(500);
        while !self.stderr_done.load(Ordering::Acquire) && Instant::now() < deadline {
            thread::sleep(Duration::from_millis(2));
        }
        let tail = lock(&self.stderr_tail);
        let (a, b) = tail.as_slices();
        let stderr = String::from_utf8_lossy(&[a, b].concat()).into_owned();
        Finished { status, stderr }
    }
}

impl Drop for Subprocess {
    /// Kills and reaps a process that [`Subprocess::finish`] did not end,
    /// whatever the path that dropped it.
    fn drop(&mut self) {
        if !self.finished {
            self.end(None, Duration::ZERO);
        }
    }
}

/// The watchdog thread's loop: kill the process once the pending request
/// is older than its timeout.
fn watchdog(watch: &WatchState, child: &Mutex<Child>) {
    while !watch.stop.load(Ordering::Acquire) {
        thread::park_timeout(WATCHDOG_TICK);
        let armed_at = watch.armed_at.load(Ordering::Acquire);
        if armed_at == 0 {
            continue;
        }
        let now = u64::try_from(watch.epoch.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let waited = now.saturating_sub(armed_at - 1);
        if waited > watch.timeout_ns.load(Ordering::Acquire) {
            watch.fired.store(true, Ordering::Release);
            let _ = lock(child).kill();
            return;
        }
    }
}
