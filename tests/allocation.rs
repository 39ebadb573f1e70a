//! A communication step allocates nothing once the simulation is warm, unless it evaluates a
//! new Jacobian: a counting global allocator around `Simulation::advance` of the shipped
//! dynamic models and the slewing beam (motion-driven hub, energy outputs), whose internal
//! steps, Newton iterations, solves, state snapshot and outputs reuse their buffers. (A new
//! Jacobian allocates its element tangents and the copy the FMU state shares; it costs as
//! much as 50–100 residuals anyway. A rejected adaptive step allocates its log message.)

// A global allocator implements an unsafe trait: this one forwards every call to the system
// allocator unchanged, counting them.
#![allow(unsafe_code)]

use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The system allocator, counting the allocations of the thread that switched it on.
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f`.
fn allocations(f: impl FnOnce()) -> usize {
    ALLOCATIONS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    f();
    COUNTING.store(false, Ordering::SeqCst);
    ALLOCATIONS.load(Ordering::SeqCst)
}

fn simulation(file: &str) -> Simulation {
    let m = model::load(Path::new(file)).expect("model");
    Simulation::from_model(&m).expect("simulation")
}

#[test]
fn a_warm_communication_step_allocates_nothing() {
    // after five warm-up steps (buffers grown, the first Jacobian and its factorisations
    // made), thirty more communication steps of a few internal steps each; the steps that
    // evaluate no Jacobian and reject no step must not allocate
    let cases = [
        ("fmu/Rotor/model.toml", 3e-4),
        ("fmu/LayeredCantilever/model.toml", 3e-5),
        ("fmu/IBeamCantilever/model.toml", 3e-4),
        ("fmu/ArchSnapThrough/model.toml", 2e-3),
        ("tests/models/slewing_beam.toml", 3e-3),
    ];
    for (file, h) in cases {
        let mut sim = simulation(file);
        for _ in 0..5 {
            sim.advance(h).expect("step");
        }
        let (mut quiet, mut allocated) = (0, 0);
        for _ in 0..30 {
            let before = sim.counters().expect("dynamic");
            let n = allocations(|| sim.advance(h).expect("step"));
            let after = sim.counters().expect("dynamic");
            if after.jacobians == before.jacobians && after.rejected == before.rejected {
                quiet += 1;
                allocated += n;
            }
        }
        assert!(
            quiet >= 10,
            "{file}: only {quiet} steps without a new Jacobian"
        );
        assert_eq!(
            allocated, 0,
            "{file}: {allocated} allocations in {quiet} steps"
        );
    }
}
