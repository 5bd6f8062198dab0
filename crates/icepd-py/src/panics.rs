//! Engine panics become Python exceptions with one line of text: a bug in the engine ends a run as
//! failed (case-format.md exit 3, the run folder kept) or refuses a case (exit 2), never aborts the
//! process or prints a Rust backtrace.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// The newest panic's message and place, recorded by the hook (on whichever thread panicked) and
/// taken by `guarded`.
static LAST: Mutex<Option<String>> = Mutex::new(None);

/// Record panics instead of printing them (installed once, when the module loads).
pub fn install_hook() {
    std::panic::set_hook(Box::new(|info| {
        let p = info.payload();
        let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let line = format!("{}{at}", msg.unwrap_or_else(|| "panic".into())).replace('\n', " ");
        *LAST.lock().unwrap_or_else(|e| e.into_inner()) = Some(line);
    }));
}

/// `f()`, or the panic it raised as one line ("internal engine error: ...").
pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|_| {
        let m = LAST.lock().unwrap_or_else(|e| e.into_inner()).take().unwrap_or_else(|| "panic".into());
        format!("internal engine error ({m}); this is a bug in icepd, please report it with the case")
    })
}
