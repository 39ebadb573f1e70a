//! A long-lived helper thread for fork–join of borrowed work.
//!
//! [`Helper::join`]`(a, b)` runs `a` on the calling thread and `b` on the helper and returns
//! when both have finished, like `std::thread::scope` with one spawned thread, but without
//! creating a thread per call: starting a thread costs tens of microseconds here (measured
//! on the residual of a 100-element beam: ~80 µs per call, more than half the residual
//! itself), waking a sleeping one 25–70 µs (so both sides spin a while before they sleep:
//! `SPIN`). The helper lives as long as its owner (a model of many elements keeps one for
//! its residuals and Jacobians, and lends it to the factorisations and solves of its Newton
//! matrices) and is joined when it is dropped, so no thread outlives the
//! library that started it (an FMU's shared library may be unloaded after its instance is
//! freed). In a process forked from the owner's, `join` runs both halves on the caller.
//!
//! A panic of `b` is caught on the helper and resumed on the caller after both have
//! finished; a panic of `a` waits for `b` before it unwinds. Where no thread can be started,
//! [`Helper::new`] returns `None` and the caller does the work itself.

use std::any::Any;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a thread spins for the other's signal before it sleeps on the lock: waking a
/// sleeping thread took 25–70 µs on these machines (measured on the residual of a
/// 1000-element beam), about a tenth of the work handed over. A long beam hands work over
/// several times per Newton iteration with up to a few hundred µs of serial work between:
/// 400 µs rather than 100 (perf, P2 with 1000 elements: the helper's context switches 0.56 %
/// → 0.10 % of the samples, the caller's wake-up calls 1.8 % → 0.8 %; µs per step −7 % at
/// 300 and 1000 elements, best of 10 alternating runs).
const SPIN: Duration = Duration::from_micros(400);

/// Spins until `flag` is set or [`SPIN`] has passed.
fn spin_for(flag: &AtomicBool) {
    let start = Instant::now();
    while !flag.load(Ordering::Acquire) {
        for _ in 0..32 {
            std::hint::spin_loop();
        }
        if start.elapsed() > SPIN {
            return;
        }
    }
}

/// A borrowed job, its lifetime erased: [`Helper::join`] does not return (or unwind) before
/// the helper has reported it done, so the closure it points to outlives every use.
struct Job(*mut (dyn FnMut() + Send + 'static));

// SAFETY: the pointee is `Send` (the bound of `join`'s `b`), and the pointer is dereferenced
// by the helper only, while `join` waits for it.
#[allow(unsafe_code)]
unsafe impl Send for Job {}

/// What the helper's slot holds.
enum Slot {
    /// Waiting for work.
    Idle,
    /// A job to run.
    Job(Job),
    /// The job has returned (`None`) or panicked (its payload).
    Done(Option<Box<dyn Any + Send>>),
    /// The owner is gone: the helper returns.
    Quit,
}

struct Shared {
    slot: Mutex<Slot>,
    /// Signalled when a job, its end or the owner's quitting is posted.
    changed: Condvar,
    /// Set when a job is posted, cleared by the helper when it takes it (a hint only: the
    /// slot decides).
    job: AtomicBool,
    /// Set when a job is done, cleared by the caller when it takes the result (a hint).
    done: AtomicBool,
}

impl Shared {
    /// The slot, whatever a panic elsewhere left the lock in (the slot is only ever set
    /// whole, so a poisoned lock still holds a valid value).
    fn lock(&self) -> MutexGuard<'_, Slot> {
        self.slot.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// A helper thread (see the module documentation).
pub struct Helper {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    /// The process that started the helper: a child forked from it (Python's
    /// multiprocessing forks by default on Linux) has no helper thread, only a copy of its
    /// slot, so there `join` runs both halves itself and `drop` joins nothing.
    process: u32,
}

impl Helper {
    /// Starts a helper thread named `name`, or `None` if the system refuses a thread.
    pub fn new(name: &str) -> Option<Self> {
        let shared = Arc::new(Shared {
            slot: Mutex::new(Slot::Idle),
            changed: Condvar::new(),
            job: AtomicBool::new(false),
            done: AtomicBool::new(false),
        });
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || serve(&theirs))
            .ok()?;
        Some(Self {
            shared,
            thread: Some(thread),
            process: std::process::id(),
        })
    }

    /// Runs `a` here and `b` on the helper; returns `a`'s result when both are done. A panic
    /// of either is resumed here after both have finished.
    pub fn join<R>(&mut self, a: impl FnOnce() -> R, b: impl FnOnce() + Send) -> R {
        if std::process::id() != self.process {
            let r = a();
            b();
            return r;
        }
        let mut b = Some(b);
        let mut call = move || {
            if let Some(b) = b.take() {
                b()
            }
        };
        let job: &mut (dyn FnMut() + Send + '_) = &mut call;
        // SAFETY: only the lifetime is changed (the same fat pointer); `Wait` below does not
        // let this function return or unwind before the helper has finished the job, and
        // `&mut self` keeps a second `join` from overwriting the slot meanwhile.
        #[allow(unsafe_code)]
        let job: *mut (dyn FnMut() + Send + 'static) = unsafe { std::mem::transmute(job) };
        // the hint is set under the lock, so the helper's clearing of it cannot come first
        {
            let mut slot = self.shared.lock();
            *slot = Slot::Job(Job(job));
            self.shared.job.store(true, Ordering::Release);
        }
        self.shared.changed.notify_all();
        let wait = Wait(&self.shared);
        let r = a();
        if let Some(panic) = wait.finish() {
            std::panic::resume_unwind(panic)
        }
        r
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        if std::process::id() != self.process {
            // a forked child: the thread is its parent's (the handle is forgotten; the
            // lock may have been copied held, so it is not touched)
            std::mem::forget(self.thread.take());
            return;
        }
        *self.shared.lock() = Slot::Quit;
        self.shared.job.store(true, Ordering::Release);
        self.shared.changed.notify_all();
        if let Some(thread) = self.thread.take() {
            // the helper catches its jobs' panics: it returns normally
            let _ = thread.join();
        }
    }
}

/// Waits for the posted job to finish, also while the caller unwinds from a panic of `a`.
struct Wait<'a>(&'a Shared);

impl Wait<'_> {
    /// The job's panic payload, if it panicked.
    fn finish(self) -> Option<Box<dyn Any + Send>> {
        let panic = self.wait();
        std::mem::forget(self);
        panic
    }

    fn wait(&self) -> Option<Box<dyn Any + Send>> {
        spin_for(&self.0.done);
        let mut slot = self.0.lock();
        loop {
            match std::mem::replace(&mut *slot, Slot::Idle) {
                Slot::Done(panic) => {
                    self.0.done.store(false, Ordering::Relaxed);
                    return panic;
                }
                other => *slot = other,
            }
            slot = self.0.changed.wait(slot).unwrap_or_else(|p| p.into_inner());
        }
    }
}

impl Drop for Wait<'_> {
    fn drop(&mut self) {
        // only reached while unwinding from `a`: the first panic is the one reported; the
        // job's own payload is forgotten, not dropped (a payload whose drop panicked here
        // would abort the process)
        if let Some(panic) = self.wait() {
            std::mem::forget(panic)
        }
    }
}

/// The helper's loop: run each posted job, report it done, until told to quit.
fn serve(shared: &Shared) {
    let mut slot = shared.lock();
    loop {
        match std::mem::replace(&mut *slot, Slot::Idle) {
            Slot::Job(Job(job)) => {
                shared.job.store(false, Ordering::Relaxed);
                drop(slot);
                // SAFETY: `join` posted this pointer to a live closure and waits for `Done`
                // before the closure is dropped (`Job`).
                #[allow(unsafe_code)]
                let run =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job)() }));
                {
                    let mut slot = shared.lock();
                    *slot = Slot::Done(run.err());
                    shared.done.store(true, Ordering::Release);
                }
                shared.changed.notify_all();
                // the next job of a Newton iteration usually follows soon
                spin_for(&shared.job);
                slot = shared.lock();
            }
            Slot::Quit => return,
            other => {
                *slot = other;
                slot = shared.changed.wait(slot).unwrap_or_else(|p| p.into_inner());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_halves_run_on_borrowed_data_and_the_helper_on_its_own_thread() {
        let mut helper = Helper::new("beamfmu test helper").expect("a thread");
        let data: Vec<u64> = (1..=1000).collect();
        let (lo, hi) = data.split_at(500);
        for _ in 0..100 {
            let mut second = 0;
            let mut name = None;
            let first = helper.join(
                || lo.iter().sum::<u64>(),
                || {
                    second = hi.iter().sum();
                    name = std::thread::current().name().map(String::from);
                },
            );
            assert_eq!(first + second, 500 * 1001);
            assert_eq!(name.as_deref(), Some("beamfmu test helper"));
        }
    }

    #[test]
    fn a_forked_child_runs_both_halves_itself() {
        let mut helper = Helper::new("beamfmu test helper").expect("a thread");
        // SAFETY: the child only computes on the stack, calls getpid and `_exit`s: no lock
        // or allocation another thread could have held at the fork.
        #[allow(unsafe_code)]
        let pid = unsafe { libc::fork() };
        assert!(pid >= 0, "fork");
        if pid == 0 {
            let (mut x, mut name_ok) = (0u64, false);
            let y = helper.join(
                || 5u64,
                || {
                    x = 7;
                    name_ok = std::thread::current().name() != Some("beamfmu test helper");
                },
            );
            std::mem::forget(helper);
            // SAFETY: ends the child at once (no destructors, no atexit handlers).
            #[allow(unsafe_code)]
            unsafe {
                libc::_exit(if x + y == 12 && name_ok { 0 } else { 1 })
            };
        }
        // a child that waits for a helper it does not have hangs: give it 10 s
        let mut status = 0;
        let start = std::time::Instant::now();
        let waited = loop {
            // SAFETY: polls the child forked above; `status` is a valid out-pointer.
            #[allow(unsafe_code)]
            let waited = unsafe { libc::waitpid(pid, &mut status, libc::WNOHANG) };
            if waited != 0 || start.elapsed() > std::time::Duration::from_secs(10) {
                break waited;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        if waited == 0 {
            // SAFETY: kills and reaps the hung child forked above.
            #[allow(unsafe_code)]
            unsafe {
                libc::kill(pid, libc::SIGKILL);
                libc::waitpid(pid, &mut status, 0);
            }
            panic!("the forked child's join hung");
        }
        assert_eq!(waited, pid);
        assert!(
            libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
            "the child's join failed (status {status})"
        );
        // the parent's helper still serves
        let mut x = 0;
        helper.join(|| (), || x = 3);
        assert_eq!(x, 3);
    }

    #[test]
    fn a_panic_on_either_side_reaches_the_caller_after_both_have_finished() {
        let mut helper = Helper::new("beamfmu test helper").expect("a thread");
        let finished = std::sync::atomic::AtomicBool::new(false);
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            helper.join(
                || (),
                || {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    panic!("helper side")
                },
            )
        }));
        let payload = caught.expect_err("the helper's panic is resumed");
        assert_eq!(payload.downcast_ref::<&str>(), Some(&"helper side"));
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            helper.join(
                || panic!("caller side"),
                || {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    finished.store(true, std::sync::atomic::Ordering::SeqCst);
                },
            )
        }));
        assert!(caught.is_err());
        assert!(
            finished.load(std::sync::atomic::Ordering::SeqCst),
            "the caller unwound before the helper's job had finished"
        );
        // the helper still serves after both panics
        let mut x = 0;
        helper.join(|| (), || x = 7);
        assert_eq!(x, 7);
    }
}
