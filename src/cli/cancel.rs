//! Ctrl-C: the first press sets the process's cancellation flag (long work finishes what is
//! running, records it and exits resumable); a second press exits at once, after cancelling
//! the Slurm jobs this process submitted (they would otherwise run on unwatched).

use std::sync::{Arc, Mutex, OnceLock};

use gadrl_core::CancelFlag;

/// The flag of an embedded run ([`super::run_embedded`]), which installs no handler.
static EMBEDDED: Mutex<Option<CancelFlag>> = Mutex::new(None);

/// What an embedded run's host is told of its progress: each line the run prints (a unit
/// finished, an evaluation recorded), on the run's thread, before the run goes on.
pub type ProgressHook = Arc<dyn Fn(&str) + Send + Sync>;

static PROGRESS: Mutex<Option<ProgressHook>> = Mutex::new(None);

/// Makes `hook` the one progress lines go to (`None`: none).
pub(super) fn set_progress_hook(hook: Option<ProgressHook>) {
    match PROGRESS.lock() {
        Ok(mut slot) => *slot = hook,
        Err(poisoned) => *poisoned.into_inner() = hook,
    }
}

/// Hands `line` to the embedded host's progress hook, if it set one.
pub(super) fn report_progress(line: &str) {
    let hook = PROGRESS.lock().ok().and_then(|slot| slot.clone());
    if let Some(hook) = hook {
        hook(line);
    }
}

/// Makes `flag` the one long work watches (`None`: back to the process's own), for a host
/// (Python) that owns Ctrl-C itself.
pub(super) fn set_embedded(flag: Option<CancelFlag>) {
    match EMBEDDED.lock() {
        Ok(mut slot) => *slot = flag,
        Err(poisoned) => *poisoned.into_inner() = flag,
    }
}

/// The flag long work watches: an embedded run's, else the process's, with the Ctrl-C handler
/// installed on first use.
pub(super) fn cancel_flag() -> CancelFlag {
    if let Some(flag) = EMBEDDED.lock().ok().and_then(|slot| slot.clone()) {
        return flag;
    }
    static FLAG: OnceLock<CancelFlag> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = CancelFlag::new();
        let handler_flag = flag.clone();
        // Without a handler (another one is installed) Ctrl-C keeps its default: exit.
        let _ = ctrlc::set_handler(move || {
            if handler_flag.is_cancelled() {
                eprintln!(
                    "\ninterrupted again: exiting now (unfinished work is redone on --resume)"
                );
                gadrl_slurm::cancel_all_submitted();
                std::process::exit(130);
            }
            handler_flag.cancel();
            eprintln!(
                "\ninterrupted: finishing the running work, then exiting (Ctrl-C again to exit now)"
            );
        });
        flag
    })
    .clone()
}
