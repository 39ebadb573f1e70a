//! Radau IIA timings on a beam-like system: a torsional chain of `N` rotors, angles stored as
//! conformal increments `q` on a reference re-based after every step (as the beam's `Δc`),
//! `H(q) q̇ = ω`, `I ω̇ = k (φᵢ₊₁ − 2φᵢ + φᵢ₋₁) − d sin φᵢ`, unknowns interleaved
//! `[q₁, ω₁, q₂, ω₂, …]` (banded, `n = 2N`). Reports the wall time per step and the counters.
//! Run: `cargo bench --bench radau`.

#![allow(unsafe_code)]

use beamfmu::radau::{ImplicitSystem, Integrator, Options, Stages, StepMode, SystemError};
use faer::sparse::{SparseColMat, Triplet};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Counts heap allocations, to check that the step loop does not allocate.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

struct Chain {
    n: usize,
    k: f64,
    d: f64,
    inertia: f64,
    phi_ref: Vec<f64>,
}

impl Chain {
    fn new(n: usize) -> Self {
        Self {
            n,
            k: 1e4,
            d: 50.0,
            inertia: 1.0,
            phi_ref: vec![0.0; n],
        }
    }

    /// `(φ, H = dφ/dq, dH/dq)` of node `i`.
    fn angle(&self, i: usize, q: f64) -> (f64, f64, f64) {
        let s = 1.0 + q * q / 16.0;
        (
            self.phi_ref[i] + 4.0 * (q / 4.0).atan(),
            1.0 / s,
            -(q / 8.0) / (s * s),
        )
    }
}

impl ImplicitSystem for Chain {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn residual(
        &mut self,
        _t: f64,
        y: &[f64],
        yd: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        let n = self.n;
        let phi = |i: usize| self.angle(i, y[2 * i]).0;
        for i in 0..n {
            let (p, h, _) = self.angle(i, y[2 * i]);
            let left = if i > 0 { phi(i - 1) } else { 0.0 };
            let right = if i + 1 < n { phi(i + 1) } else { p };
            out[2 * i] = h * yd[2 * i] - y[2 * i + 1];
            out[2 * i + 1] =
                self.inertia * yd[2 * i + 1] - self.k * (right - 2.0 * p + left) + self.d * p.sin();
        }
        Ok(())
    }

    fn jacobians(
        &mut self,
        _t: f64,
        y: &[f64],
        yd: &[f64],
        dg_dy: &mut SparseColMat<usize, f64>,
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        let n = self.n;
        let mut jt = Vec::with_capacity(6 * n);
        let mut mt = Vec::with_capacity(2 * n);
        for i in 0..n {
            let (p, h, dh) = self.angle(i, y[2 * i]);
            jt.push(Triplet::new(2 * i, 2 * i, dh * yd[2 * i]));
            jt.push(Triplet::new(2 * i, 2 * i + 1, -1.0));
            let diag = if i + 1 < n { 2.0 } else { 1.0 };
            jt.push(Triplet::new(
                2 * i + 1,
                2 * i,
                (self.k * diag + self.d * p.cos()) * h,
            ));
            if i > 0 {
                let hl = self.angle(i - 1, y[2 * i - 2]).1;
                jt.push(Triplet::new(2 * i + 1, 2 * i - 2, -self.k * hl));
            }
            if i + 1 < n {
                let hr = self.angle(i + 1, y[2 * i + 2]).1;
                jt.push(Triplet::new(2 * i + 1, 2 * i + 2, -self.k * hr));
            }
            mt.push(Triplet::new(2 * i, 2 * i, h));
            mt.push(Triplet::new(2 * i + 1, 2 * i + 1, self.inertia));
        }
        let err = |e| SystemError::new(format!("{e:?}"));
        *dg_dy = SparseColMat::try_new_from_triplets(2 * n, 2 * n, &jt).map_err(err)?;
        *dg_dydot = SparseColMat::try_new_from_triplets(2 * n, 2 * n, &mt).map_err(err)?;
        Ok(())
    }

    fn accept(&mut self, _t: f64, y: &mut [f64], yd: &mut [f64]) {
        for i in 0..self.n {
            let (p, h, _) = self.angle(i, y[2 * i]);
            self.phi_ref[i] = p;
            yd[2 * i] *= h;
            y[2 * i] = 0.0;
        }
    }
}

/// Initial state: spinning at Ω = 24 rad/s with a twist wave.
fn initial(n: usize) -> Vec<f64> {
    let mut y = vec![0.0; 2 * n];
    for i in 0..n {
        y[2 * i] = 0.01 * (i as f64 * 0.3).sin();
        y[2 * i + 1] = 24.0;
    }
    y
}

fn run(label: &str, n: usize, o: Options, t_end: f64, comm: f64) {
    let start = Instant::now();
    let Ok(mut int) = Integrator::new(Chain::new(n), 0.0, &initial(n), o) else {
        println!("{label}: initialisation failed");
        return;
    };
    let steps = (t_end / comm).round() as usize;
    let allocs0 = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 1..=steps {
        if let Err(e) = int.advance_to(k as f64 * comm) {
            println!("{label}: {e}");
            return;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let allocs = ALLOCATIONS.load(Ordering::Relaxed) - allocs0;
    let c = int.counters();
    println!(
        "{label:<40} n = {:>4}: {:>7.1} ms, {:>6.1} µs/step, {:>4.2} allocs/step, {c:?}",
        2 * n,
        wall * 1e3,
        wall * 1e6 / c.steps as f64,
        allocs as f64 / c.steps as f64
    );
}

fn main() {
    for n in [150, 1500] {
        for stages in [Stages::Two, Stages::Three] {
            let fixed = Options {
                stages,
                mode: StepMode::Fixed { h: 1e-4 },
                rtol: 1e-6,
                atol: 1e-6,
                ..Options::default()
            };
            run(
                &format!("{stages:?} fixed dt = 1e-4, 1 s, comm 1 ms"),
                n,
                fixed.clone(),
                1.0,
                1e-3,
            );
            let fmu = Options {
                refactor_on_advance: true,
                ..fixed
            };
            run(
                &format!("{stages:?} fixed, refactor_on_advance"),
                n,
                fmu,
                1.0,
                1e-3,
            );
            let adaptive = Options {
                stages,
                rtol: 1e-6,
                atol: 1e-6,
                ..Options::default()
            };
            run(
                &format!("{stages:?} adaptive rtol 1e-6, comm 1 ms"),
                n,
                adaptive.clone(),
                1.0,
                1e-3,
            );
            run(
                &format!("{stages:?} adaptive rtol 1e-6, comm 0.1 s"),
                n,
                adaptive,
                1.0,
                0.1,
            );
        }
    }
}
