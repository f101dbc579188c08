//! Progress and cancel: a Rust closure behind the library's
//! `sc_progress_fn`. The closure gets the fraction done in [0, 1] and
//! returns `false` to cancel; the call then fails with status
//! [`CANCELLED`] and changes nothing. A panic in the closure cancels the
//! call too (it never unwinds through C) and is resumed once the call has
//! returned.

use splinecast_sys as ffi;
use std::any::Any;
use std::os::raw::{c_double, c_int, c_void};
use std::panic::{self, AssertUnwindSafe};

/// The status of a call its progress callback cancelled.
pub const CANCELLED: i32 = ffi::SC_CANCELLED;

/// A progress callback for one call: fraction done -> go on.
pub type Progress<'a> = &'a mut dyn FnMut(f64) -> bool;

/// The closure and the panic it raised, if any; C holds a pointer to it
/// for the length of the call (or, in a session, until it is replaced).
pub(crate) struct Watch<F> {
    panic: Option<Box<dyn Any + Send>>,
    f: F,
}

/// One report: the closure's answer, or 0 (cancel) once it has panicked.
fn report(panic: &mut Option<Box<dyn Any + Send>>, f: &mut dyn FnMut(f64) -> bool,
          fraction: f64) -> c_int {
    if panic.is_some() {
        return 0;
    }
    match panic::catch_unwind(AssertUnwindSafe(|| f(fraction))) {
        Ok(go) => go as c_int,
        Err(p) => {
            *panic = Some(p);
            0
        }
    }
}

type Once<'a> = Watch<&'a mut dyn FnMut(f64) -> bool>;
type Kept = Watch<Box<dyn FnMut(f64) -> bool + Send>>;

unsafe extern "C" fn once_call(user: *mut c_void, fraction: c_double) -> c_int {
    let w = &mut *(user as *mut Once);
    report(&mut w.panic, &mut *w.f, fraction)
}

unsafe extern "C" fn kept_call(user: *mut c_void, fraction: c_double) -> c_int {
    let w = &mut *(user as *mut Kept);
    report(&mut w.panic, &mut *w.f, fraction)
}

/// Run `call` with the C callback and user pointer for `progress` (none:
/// NULL), then resume a panic the closure raised.
pub(crate) fn watched<R>(progress: Option<Progress>,
                         call: impl FnOnce(ffi::sc_progress_fn, *mut c_void) -> R) -> R {
    match progress {
        None => call(None, std::ptr::null_mut()),
        Some(f) => {
            let mut w: Once = Watch { panic: None, f };
            let r = call(Some(once_call), &mut w as *mut Once as *mut c_void);
            if let Some(p) = w.panic {
                panic::resume_unwind(p);
            }
            r
        }
    }
}

/// A session's callback: boxed, so that its address stays put while the
/// session holds it across calls.
pub(crate) struct Held {
    w: Box<Kept>,
}

impl Held {
    pub(crate) fn new(f: Box<dyn FnMut(f64) -> bool + Send>) -> Held {
        Held { w: Box::new(Watch { panic: None, f }) }
    }
    pub(crate) fn raw(&mut self) -> (ffi::sc_progress_fn, *mut c_void) {
        (Some(kept_call), &mut *self.w as *mut Kept as *mut c_void)
    }
    /// After a call: resume the panic the closure raised in it.
    pub(crate) fn resume(&mut self) {
        if let Some(p) = self.w.panic.take() {
            panic::resume_unwind(p);
        }
    }
}
