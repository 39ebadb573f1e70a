//! A communication step allocates nothing once the simulation is warm, unless it evaluates a
//! new Jacobian: a counting global allocator around `Simulation::advance` of the shipped
//! dynamic models, the slewing beam (motion-driven hub, energy outputs) and a 300-element
//! cantilever (element loops on two threads), whose internal steps, Newton iterations,
//! solves, state snapshot and outputs reuse their buffers. (A new
//! Jacobian allocates its element tangents and the copy the FMU state shares; it costs as
//! much as 50–100 residuals anyway. A rejected adaptive step allocates its log message.)

// A global allocator implements an unsafe trait: this one forwards every call to the system
// allocator unchanged, counting them.
#![allow(unsafe_code)]

use beamfmu::fmi2::ffi::Fmi2Status;
use beamfmu::fmi2::{Instance, Logger, ModelSource};
use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

/// The system allocator, counting the allocations of the thread that switched it on (the
/// tests run in parallel threads).
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get)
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
        // the element loops on two threads (the helper's own work allocates nothing either,
        // but this counts the calling thread only)
        ("tests/models/long_cantilever.toml", 3e-5),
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

#[test]
fn a_warm_fmi2_do_step_with_its_outputs_allocates_nothing() {
    // the same through the FMI 2.0 instance (fmi2DoStep, then fmi2GetReal of every output),
    // logging off: the Rotor, 1 ms communication steps of 10 internal steps
    let source = ModelSource::from_file(Path::new("fmu/Rotor/model.toml")).expect("model");
    let kind = beamfmu::models::kind_of(&source);
    let logger = Logger::new(None, false);
    let mut fmu = Instance::of_kind("rotor", None, source, kind, logger, false).expect("instance");
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Fmi2Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Fmi2Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Fmi2Status::Ok);
    let table = fmu.table();
    let outputs: Vec<u32> = (table.inputs..table.inputs + table.outputs)
        .map(|r| r as u32)
        .collect();
    assert!(outputs.len() > 20, "{} outputs", outputs.len());
    let mut values = vec![0.0; outputs.len()];
    let mut t = 0.0;
    let mut step = |fmu: &mut Instance, values: &mut [f64]| {
        assert_eq!(fmu.do_step(t, 1e-3), Fmi2Status::Ok);
        t += 1e-3;
        assert_eq!(fmu.get_real(&outputs, values), Fmi2Status::Ok);
    };
    for _ in 0..5 {
        step(&mut fmu, &mut values);
    }
    let n = allocations(|| {
        for _ in 0..10 {
            step(&mut fmu, &mut values);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 10 fmi2DoStep + fmi2GetReal");
    assert!(values.iter().all(|v| v.is_finite()));
}
