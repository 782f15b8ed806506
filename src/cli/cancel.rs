//! Ctrl-C: the first press sets the process's cancellation flag (long work finishes what is
//! running, records it and exits resumable); a second press exits at once, after cancelling
//! the Slurm jobs this process submitted (they would otherwise run on unwatched).

use std::sync::OnceLock;

use gadrl_core::CancelFlag;

/// The process's flag, with the Ctrl-C handler installed on first use.
pub(super) fn cancel_flag() -> CancelFlag {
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
