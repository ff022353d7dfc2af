//! The generic part of every C API target: a config from the fuzzer, the
//! size query, an `init` into memory of any size and alignment (or NULL),
//! then a sequence of calls, each with the real handle or a NULL, a
//! misaligned, a foreign or a moved one, and after each call the checks
//! that hold for every object type:
//!
//! - the status is a known code, and `rlc_status_str` describes it;
//! - a bad handle gets exactly its status (`NULL`, `MISALIGNED`,
//!   `NOT_INITIALIZED`, `MOVED`);
//! - a failed call writes no output, and a failed call that could change the
//!   object (`S::mutates`) leaves its state bit-identical (`S::state`: the
//!   saved checkpoint, which holds every parameter, moment, counter, the
//!   generator and the replay);
//! - the size query and `init` agree: `mem_size` OK and at least that many
//!   aligned bytes make `init` succeed; `init` fails with its status otherwise.
//!
//! An object type plugs in by implementing [`Subject`] (see `subjects/`):
//! its config, `mem_size`, `init`, a numbered list of operations and its
//! observable state.

use core::ffi::c_void;
use core::ptr;

use rlcore::ffi::*;

use crate::call::Call;
use crate::input::Input;

/// Largest object memory a target allocates (configs asking more are
/// checked by the size query only): 1 MiB, a quarter-million parameters,
/// so that even an input that re-initialises such an object several times
/// runs in well under a second.
pub const MAX_MEM: usize = 1 << 20;

/// Re-initialisations (pseudo-operations) per input, at most.
const MAX_REINITS: u32 = 4;

/// Calls per input, at most.
pub const MAX_CALLS: usize = 256;

/// One object type of the C API.
pub trait Subject: Sized {
    /// Its `#[repr(C)]` config.
    type Config: Copy + core::fmt::Debug;
    /// Its opaque handle type.
    type Handle;
    /// `true` for `rlc_mlp` (the driver then builds a random agent, not an
    /// MLP, as "another type's object" over the memory).
    const IS_MLP: bool = false;

    /// A config drawn from the fuzzer (mostly small and valid, so that
    /// `init` succeeds and the calls get deep).
    fn config(inp: &mut Input<'_>) -> Self::Config;
    /// `rlc_<type>_mem_size`.
    ///
    /// # Safety
    /// As the C function.
    unsafe fn mem_size(
        config: *const Self::Config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status;
    /// `rlc_<type>_init`.
    ///
    /// # Safety
    /// As the C function.
    unsafe fn init(
        config: *const Self::Config,
        seed: u64,
        mem: *mut c_void,
        mem_len: usize,
        out: *mut *mut Self::Handle,
    ) -> rlc_status;

    /// The model of an object of `config` (sizes the calls use, counters
    /// to compare against), for an `init` that succeeded.
    fn new(config: &Self::Config) -> Self;
    /// Number of operations.
    const OPS: u32;
    /// `true` if operation `op` may change the object when it succeeds
    /// (so a failed one must leave [`Subject::state`] as it was).
    fn mutates(op: u32) -> bool;
    /// `true` if operation `op`, failing with `status`, may have changed
    /// the object all the same (then the subject checks it itself; the
    /// driver does not compare the state).
    fn partial(_op: u32, _status: rlc_status) -> bool {
        false
    }
    /// Runs operation `op` on `handle`, arguments drawn from `inp` and
    /// kept in `call`. `real` says whether `handle` is the live object's
    /// (only then may the model be updated or its outputs checked).
    ///
    /// # Safety
    /// `handle` is NULL, misaligned, or points to at least 16 readable bytes.
    unsafe fn op(
        &mut self,
        op: u32,
        handle: *mut Self::Handle,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status;
    /// The object's observable state as bytes.
    ///
    /// # Safety
    /// `handle` is the live object's.
    unsafe fn state(&mut self, handle: *mut Self::Handle) -> Vec<u8>;
    /// Checks that hold after every successful call that changed the
    /// object (for agents: its checkpoint saves, passes a full inspection,
    /// hence holds only finite values, and loads back unchanged).
    ///
    /// # Safety
    /// `handle` is the live object's.
    unsafe fn check(&mut self, handle: *mut Self::Handle);
}

/// Which handle a call gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HandleKind {
    Real,
    Null,
    Misaligned,
    Foreign,
    Moved,
}

/// Object memory: `len` bytes `offset` bytes past an 8-aligned address, in
/// an allocation with 16 bytes of slack (a handle must have 8 readable
/// bytes even when the memory given to `init` is shorter).
struct Arena {
    words: Vec<u64>,
    offset: usize,
    len: usize,
}

impl Arena {
    fn new(len: usize, offset: usize) -> Self {
        // Garbage that is not a tag of any type ("RLC_" + name).
        let words = vec![0xA5A5_A5A5_A5A5_A5A5u64; (len + offset).div_ceil(8) + 2];
        Self { words, offset, len }
    }

    fn base(&mut self) -> *mut u8 {
        // Safety: `offset < 8` bytes into a non-empty allocation.
        unsafe { self.words.as_mut_ptr().cast::<u8>().add(self.offset) }
    }

    /// A byte-for-byte copy at another address with the same alignment.
    fn copy(&self) -> Self {
        Self {
            words: self.words.clone(),
            offset: self.offset,
            len: self.len,
        }
    }
}

/// Runs one input against `S`.
pub fn run<S: Subject>(data: &[u8]) {
    let mut inp = Input::new(data);
    inp.begin_config();
    let config = S::config(&mut inp);
    inp.end_config();
    if trace() {
        eprintln!("trace: config {config:#?}");
    }

    // Size query, with NULL arguments sometimes.
    let (mut size, mut align) = (0usize, 0usize);
    let null = inp.below(16);
    let size_status = {
        // Safety: each pointer is NULL or to a live local.
        unsafe {
            S::mem_size(
                if null == 1 { ptr::null() } else { &config },
                if null == 2 {
                    ptr::null_mut()
                } else {
                    &mut size
                },
                if null == 3 {
                    ptr::null_mut()
                } else {
                    &mut align
                },
            )
        }
    };
    check_status(size_status);
    if (1..=3).contains(&null) {
        assert_eq!(size_status, rlc_status::RLC_ERR_NULL);
        // Safety: as above, nothing NULL this time.
        let again = unsafe { S::mem_size(&config, &mut size, &mut align) };
        check_status(again);
        return run_sized::<S>(again, size, align, config, &mut inp);
    }
    run_sized::<S>(size_status, size, align, config, &mut inp);
}

/// The rest of [`run`], once the size query answered `size_status`.
fn run_sized<S: Subject>(
    size_status: rlc_status,
    size: usize,
    align: usize,
    mut config: S::Config,
    inp: &mut Input<'_>,
) {
    if size_status == rlc_status::RLC_OK {
        assert_eq!(align, RLC_MEM_ALIGN, "mem_size alignment");
        assert!(size > 0);
    }

    let mut arena = choose_arena(inp, size_status, size);
    let null_mem = inp.chance(1, 64);
    let mut handle: *mut S::Handle = ptr::null_mut();
    let mut model = None;
    let (status, nulled) = init::<S>(inp, &config, &mut arena, null_mem, &mut handle);
    let size_known = size_status == rlc_status::RLC_OK;
    if null_mem {
        assert_eq!(status, rlc_status::RLC_ERR_NULL, "init into NULL memory");
    } else if arena.offset != 0 {
        assert_eq!(
            status,
            rlc_status::RLC_ERR_MISALIGNED,
            "init into misaligned memory"
        );
    } else if nulled {
        assert_eq!(
            status,
            rlc_status::RLC_ERR_NULL,
            "init with a NULL argument"
        );
    } else if size_known && arena.offset == 0 && arena.len >= size {
        assert_eq!(status, rlc_status::RLC_OK, "mem_size said {size}");
    }
    if status == rlc_status::RLC_OK {
        assert!(size_known && arena.len >= size && arena.offset == 0 && !null_mem);
        model = Some(S::new(&config));
    } else if !nulled && !null_mem && arena.offset == 0 && size_status != rlc_status::RLC_OK {
        // A config the size query refuses is refused by init the same way.
        assert_eq!(status, size_status, "init and mem_size disagree");
    }
    let mut live = status == rlc_status::RLC_OK;
    let mut object: *mut S::Handle = if null_mem {
        ptr::null_mut()
    } else {
        arena.base().cast()
    };
    if live {
        assert_eq!(handle, object, "the handle is the memory");
    }

    let mut foreign = [0u8; 64];
    for (slot, b) in foreign.iter_mut().zip(inp.bytes(64)) {
        *slot = b;
    }
    if &foreign[..4] == b"RLC_" {
        foreign[0] = 0; // a forged tag would break the handle's contract
    }

    let mut reinits = 0;
    for _ in 0..MAX_CALLS {
        if inp.is_empty() {
            break;
        }
        // Pseudo-operations on the memory: re-init (with another config),
        // or build another type's object over it.
        match inp.below(64) {
            62 | 63 if reinits == MAX_REINITS => {}
            62 => {
                reinits += 1;
                inp.begin_config();
                config = S::config(inp);
                inp.end_config();
                if trace() {
                    eprintln!("trace: config {config:#?}");
                }
                let (status, _) = init::<S>(inp, &config, &mut arena, null_mem, &mut handle);
                live = status == rlc_status::RLC_OK;
                model = live.then(|| S::new(&config));
                if !null_mem {
                    object = arena.base().cast();
                }
                continue;
            }
            63 if !null_mem && arena.offset == 0 => {
                reinits += 1;
                overwrite_with_other_type(&mut arena, S::IS_MLP);
                live = false;
                model = None;
                continue;
            }
            _ => {}
        }

        let kind = match inp.below(24) {
            20 => HandleKind::Null,
            21 => HandleKind::Misaligned,
            22 => HandleKind::Foreign,
            23 => HandleKind::Moved,
            _ => HandleKind::Real,
        };
        let mut moved = None;
        let target: *mut S::Handle = match kind {
            HandleKind::Real => object,
            HandleKind::Null => ptr::null_mut(),
            HandleKind::Misaligned => foreign_ptr::<u8>(&mut foreign).wrapping_add(4).cast(),
            HandleKind::Foreign => foreign_ptr(&mut foreign),
            HandleKind::Moved => {
                let mut copy = arena.copy();
                let p = copy.base().cast();
                moved = Some(copy);
                p
            }
        };
        let expected = expected_status(kind, target, live);

        let op = inp.below(S::OPS);
        let before = match (&mut model, live && S::mutates(op)) {
            // Safety: `object` is the live object.
            (Some(m), true) => Some(unsafe { m.state(object) }),
            _ => None,
        };
        let mut call = Call::new();
        let real = kind == HandleKind::Real && live;
        let status = match &mut model {
            // Safety: `target` is NULL, misaligned, or at least 16 readable
            // bytes (foreign buffer, arena with slack, its copy).
            Some(m) => unsafe { m.op(op, target, real, inp, &mut call) },
            None => {
                // No live object: any type's model works for the calls,
                // which must all be refused before reading arguments.
                let mut dummy = S::new(&config);
                unsafe { dummy.op(op, target, false, inp, &mut call) }
            }
        };
        check_status(status);
        if trace() {
            eprintln!("trace: op {op} {kind:?} {status:?}");
        }
        if let Some(expected) = expected {
            assert_eq!(status, expected, "op {op} with a {kind:?} handle");
        }
        if status != rlc_status::RLC_OK {
            assert!(
                call.outputs_unchanged(),
                "op {op} failed ({status:?}) but wrote an output"
            );
        }
        drop(call);
        drop(moved);
        if let (Some(m), Some(before)) = (&mut model, before) {
            if status != rlc_status::RLC_OK && !S::partial(op, status) {
                // Safety: `object` is the live object.
                let after = unsafe { m.state(object) };
                assert!(
                    after == before,
                    "op {op} failed ({status:?}) but changed the object"
                );
            } else if real {
                // Safety: as above.
                unsafe { m.check(object) };
            }
        }
    }
}

/// Memory for `init`: mostly the size asked for, sometimes shorter, longer,
/// tiny or misaligned.
fn choose_arena(inp: &mut Input<'_>, size_status: rlc_status, size: usize) -> Arena {
    let offset = if inp.chance(1, 32) {
        inp.range(1, 7) as usize
    } else {
        0
    };
    let len = if size_status == rlc_status::RLC_OK && size <= MAX_MEM {
        match inp.below(32) {
            29 => size - 1,
            30 => inp.below(16) as usize,
            31 => size + inp.below(64) as usize,
            _ => size,
        }
    } else {
        inp.below(4096) as usize
    };
    Arena::new(len, offset)
}

/// `init` into the arena with arguments sometimes NULL (then the second
/// value is `true`); checks that a failed init leaves `*out` untouched.
fn init<S: Subject>(
    inp: &mut Input<'_>,
    config: &S::Config,
    arena: &mut Arena,
    null_mem: bool,
    handle: &mut *mut S::Handle,
) -> (rlc_status, bool) {
    let seed = inp.u64();
    let which_null = inp.below(32);
    let mem: *mut c_void = if null_mem {
        ptr::null_mut()
    } else {
        arena.base().cast()
    };
    let sentinel = 0x5A5A_5A5A_5A5A_5A5Ausize as *mut S::Handle;
    let mut out = sentinel;
    // Safety: the config is a live local, `mem` is NULL or `arena.len`
    // writable bytes, `out` a live local.
    let status = unsafe {
        S::init(
            if which_null == 1 { ptr::null() } else { config },
            seed,
            mem,
            arena.len,
            if which_null == 2 {
                ptr::null_mut()
            } else {
                &mut out
            },
        )
    };
    check_status(status);
    if status == rlc_status::RLC_OK {
        *handle = out;
    } else {
        assert_eq!(out, sentinel, "a failed init wrote its output");
    }
    (status, which_null == 1 || which_null == 2)
}

/// Builds an MLP (or, over an MLP's memory, a random agent) over the
/// memory, if it fits.
fn overwrite_with_other_type(arena: &mut Arena, is_mlp: bool) {
    let mem = arena.base().cast::<c_void>();
    // Safety: `mem` has `arena.len` writable bytes; the outputs are locals.
    unsafe {
        if is_mlp {
            let mut out = ptr::null_mut();
            let config = rlc_random_discrete_config { actions: 3 };
            let _ = rlc_random_discrete_init(&config, 1, mem, arena.len, &mut out);
        } else {
            let mut out = ptr::null_mut();
            let mut config = core::mem::MaybeUninit::<rlc_mlp_config>::zeroed();
            rlc_mlp_config_default(config.as_mut_ptr());
            let mut config = config.assume_init();
            (config.inputs, config.layer_count, config.layers[0].units) = (1, 1, 1);
            let _ = rlc_mlp_init(&config, 1, mem, arena.len, &mut out);
        }
    }
}

fn foreign_ptr<H>(foreign: &mut [u8; 64]) -> *mut H {
    // 8-aligned inside the buffer.
    let p = foreign.as_mut_ptr();
    let skip = (p as usize).next_multiple_of(8) - p as usize;
    p.wrapping_add(skip).cast()
}

/// The status every call must return for a handle of `kind`, if it is
/// determined by the handle alone.
fn expected_status<H>(kind: HandleKind, target: *mut H, live: bool) -> Option<rlc_status> {
    let not_object = if target.is_null() {
        rlc_status::RLC_ERR_NULL
    } else if !(target as usize).is_multiple_of(RLC_MEM_ALIGN) {
        rlc_status::RLC_ERR_MISALIGNED
    } else {
        rlc_status::RLC_ERR_NOT_INITIALIZED
    };
    match kind {
        HandleKind::Real if live => None,
        HandleKind::Real => Some(not_object),
        HandleKind::Null => Some(rlc_status::RLC_ERR_NULL),
        HandleKind::Misaligned => Some(rlc_status::RLC_ERR_MISALIGNED),
        HandleKind::Foreign => Some(rlc_status::RLC_ERR_NOT_INITIALIZED),
        HandleKind::Moved if live => Some(rlc_status::RLC_ERR_MOVED),
        HandleKind::Moved => {
            // The copy of memory that holds no object of this type (a
            // failed init, another type, or memory `init` never saw).
            Some(not_object)
        }
    }
}

/// `true` if `RLCORE_FUZZ_TRACE` is set: every call's operation, handle
/// and status go to stderr (run a corpus with `-runs=0` and count them to
/// see which paths it reaches).
fn trace() -> bool {
    static TRACE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("RLCORE_FUZZ_TRACE").is_some())
}

/// A status is one of the codes, and has a description.
pub fn check_status(status: rlc_status) {
    let code = status as u32;
    assert!(code < RLC_STATUS_COUNT, "unknown status {code}");
    let text = rlc_status_str(code);
    assert!(!text.is_null());
}
