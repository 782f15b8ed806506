//! MuJoCo's error and warning handlers: its fatal errors become [`NativeError::Mujoco`], its
//! warnings go to standard error, instead of MuJoCo's defaults (`exit(1)` from whatever thread
//! raised the error; warnings appended to `MUJOCO_LOG.TXT` in the working directory).
//!
//! # Design, and why it is sound
//!
//! MuJoCo requires that an error handler not return to it ("MuJoCo is written with the
//! assumption that error handlers will not return; if they do, the behavior of the software is
//! undefined"); it may `longjmp` out, which is what MuJoCo's own Python bindings do. Rust has no
//! sound `setjmp`, so gadrl leaves MuJoCo the way a `longjmp` would, by unwinding:
//!
//! * [`on_error`], installed as `mju_user_error`, is `extern "C-unwind"`; inside a [`guarded`]
//!   call it records MuJoCo's message in a panic payload of its own ([`Fatal`]) and starts a
//!   Rust unwind with [`std::panic::resume_unwind`] (no panic hook, no message printed).
//! * Every MuJoCo entry point gadrl calls is declared `extern "C-unwind"` (library.rs), so the
//!   unwind may cross the boundary in both directions (RFC 2945; with a plain `"C"` ABI it
//!   would be undefined behaviour).
//! * The frames it crosses are MuJoCo's C engine (`mju_error` → `mju_message` → the default
//!   log handler → ours): C frames hold no destructors ("plain old frames"), so unwinding only
//!   deallocates them, exactly as the documented `longjmp` would; and every function of the
//!   pinned wheel's `libmujoco.so.3.11.0` has unwind tables (`.eh_frame`; checked with
//!   `readelf --debug-dump=frames`; x86-64's ABI emits them for C by default). MuJoCo's C++
//!   model compiler installs its own thread-local handler around loading (which takes
//!   precedence over the global one), so a load error never reaches ours through C++ frames.
//! * [`guarded`] catches the unwind with [`std::panic::catch_unwind`] right around the FFI
//!   call and turns our payload into an error; any other payload is resumed.
//!
//! What the unwind skips is MuJoCo's work after the failing point: a partly allocated
//! `mjData` is leaked, and a failed `mj_step`/`mj_forward` leaves the state's arena marks
//! inconsistent, so [`super::Data`] refuses to simulate again until it is reset
//! (`mj_resetData` clears them). No memory is used wrongly either way: the buffers stay
//! allocated and hold plain doubles.
//!
//! An error outside a guarded call (none of gadrl's calls; another user of the library in the
//! process that installed no handler of its own) cannot be returned to anyone: it is printed
//! and the process aborts, as MuJoCo would have ended it. Built with `panic = "abort"`, the
//! unwind aborts too (after the message is recorded): never undefined behaviour.
//!
//! The two handlers are MuJoCo's global (process-wide) legacy `mju_user_error` and
//! `mju_user_warning` pointers. MuJoCo's Python bindings install a thread-local handler of
//! their own around each call, so their errors stay theirs; their warnings, forwarded to the
//! global handler, come here too (standard error, no log file).

use std::cell::Cell;
use std::ffi::{c_char, CStr};
use std::io::Write;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};

use super::library::NativeError;

thread_local! {
    /// How many [`guarded`] calls this thread is inside.
    static GUARDED: Cell<usize> = const { Cell::new(0) };
}

/// The panic payload that carries a MuJoCo error from [`on_error`] to [`guarded`].
struct Fatal(String);

/// MuJoCo's message, or a placeholder for none.
///
/// # Safety
/// `msg` is null or a NUL-terminated string that lives for the call.
unsafe fn text(msg: *const c_char) -> String {
    if msg.is_null() {
        return "(no message)".into();
    }
    // SAFETY: non-null, NUL-terminated (the caller's contract).
    unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned()
}

/// `mju_user_error`: does not return to MuJoCo. Inside a [`guarded`] call it unwinds to it;
/// elsewhere it prints the message and aborts.
pub(crate) extern "C-unwind" fn on_error(msg: *const c_char) {
    // SAFETY: MuJoCo passes its formatted message, NUL-terminated, alive for the call.
    let message = unsafe { text(msg) };
    if GUARDED.with(Cell::get) > 0 {
        resume_unwind(Box::new(Fatal(message)));
    }
    let _ = writeln!(
        std::io::stderr().lock(),
        "MuJoCo error outside a call gadrl guards, ending the process: {message}"
    );
    std::process::abort();
}

/// `mju_user_warning`: MuJoCo's warning to standard error. Plain `"C"`: it returns normally
/// and never unwinds (a write error is ignored, and a panic would abort), since MuJoCo marks
/// itself inside a handler while it runs.
pub(crate) extern "C" fn on_warning(msg: *const c_char) {
    // SAFETY: as in `on_error`.
    let message = unsafe { text(msg) };
    let _ = writeln!(std::io::stderr().lock(), "MuJoCo warning: {message}");
}

/// Runs `call` (one call into MuJoCo) so that a MuJoCo error raised in it becomes
/// [`NativeError::Mujoco`] naming `what`, instead of ending the process.
pub(crate) fn guarded<T>(what: &'static str, call: impl FnOnce() -> T) -> Result<T, NativeError> {
    /// Leaves the guarded region however `call` ends.
    struct Leave;
    impl Drop for Leave {
        fn drop(&mut self) {
            GUARDED.with(|g| g.set(g.get() - 1));
        }
    }
    GUARDED.with(|g| g.set(g.get() + 1));
    let leave = Leave;
    // AssertUnwindSafe: an unwind from MuJoCo leaves only MuJoCo's own state behind, which the
    // callers treat as described in the module documentation.
    let result = catch_unwind(AssertUnwindSafe(call));
    drop(leave);
    match result {
        Ok(value) => Ok(value),
        Err(payload) => match payload.downcast::<Fatal>() {
            Ok(fatal) => Err(NativeError::Mujoco {
                call: what,
                message: fatal.0,
            }),
            Err(other) => resume_unwind(other),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_inside_a_guarded_call_becomes_the_error_and_other_panics_pass() {
        let err = guarded("mj_test", || on_error(c"boom".as_ptr()))
            .err()
            .map(|e| e.to_string());
        assert_eq!(err.as_deref(), Some("MuJoCo's mj_test failed: boom"));
        assert_eq!(GUARDED.with(Cell::get), 0);
        let other = catch_unwind(|| guarded("mj_test", || panic!("not MuJoCo's")));
        assert!(other.is_err());
        assert_eq!(GUARDED.with(Cell::get), 0);
        assert_eq!(guarded("mj_test", || 7).ok(), Some(7));
    }
}
