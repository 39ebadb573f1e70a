//! The FMI machinery (state machine, stepping, FMU states, parameters, logging, derivatives)
//! on a stand-in simulation (`common::Lag`), through the Rust API of `Instance` that the C
//! functions call.

mod common;

use beamfmu::fmi2::ffi::Fmi2Status::{self, *};
use beamfmu::fmi2::{state, Instance, Phase};
use common::{lag_builder, lag_instance, model_path, recording_logger};

const N_IN: usize = 6;
/// Value references: inputs 0..6, outputs 6..18 (u then a), parameters after.
const U: u32 = 6;
const A: u32 = 12;

fn vr(i: &Instance, name: &str) -> u32 {
    i.table().by_name(name).unwrap().value_reference
}

fn initialized(start: f64, stop: Option<f64>) -> Instance {
    let (mut i, _) = lag_instance(false);
    assert_eq!(i.setup_experiment(None, start, stop), Ok);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Ok);
    i
}

fn outputs(i: &mut Instance) -> Vec<f64> {
    let refs: Vec<u32> = (U..A + N_IN as u32).collect();
    let mut v = vec![0.0; refs.len()];
    assert_eq!(i.get_real(&refs, &mut v), Ok);
    v
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn start_values_are_in_force_without_set_real() {
    let mut i = initialized(0.0, None);
    let mut f = [0.0; 6];
    assert_eq!(i.get_real(&[0, 1, 2, 3, 4, 5], &mut f), Ok);
    assert_eq!(f, [0.0, 0.0, -20.0, 0.0, 0.0, 0.0]);
    let mut e = [0.0];
    assert_eq!(i.get_real(&[vr(&i, "steel.E")], &mut e), Ok);
    assert_eq!(e[0], 2.1e11);
    assert_eq!(i.do_step(0.0, 0.5), Ok);
    assert!(outputs(&mut i)[2] < 0.0, "the start load acts");
}

#[test]
fn illegal_call_sequences_return_error_and_change_nothing() {
    let (mut i, log) = lag_instance(false);
    assert_eq!(i.do_step(0.0, 0.1), Error);
    assert_eq!(i.get_real(&[U], &mut [0.0]), Error);
    assert_eq!(i.exit_initialization_mode(), Error);
    assert_eq!(i.terminate(), Error);
    assert_eq!(i.cancel_step(), Error);
    assert_eq!(i.phase(), Phase::Instantiated);
    assert!(log.borrow().iter().all(|(s, c, m)| *s == Error
        && c == "logStatusError"
        && m.contains("illegal call sequence")));
    assert_eq!(log.borrow().len(), 5);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Error);
    assert_eq!(i.enter_initialization_mode(), Error);
    assert_eq!(i.do_step(0.0, 0.1), Error);
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Error);
    assert_eq!(i.set_real(&[U], &[1.0]), Error, "outputs cannot be set");
    assert_eq!(i.terminate(), Ok);
    assert_eq!(i.do_step(0.0, 0.1), Error);
    assert_eq!(i.set_real(&[0], &[1.0]), Error);
    assert_eq!(i.phase(), Phase::Terminated);
    assert_eq!(i.reset(), Ok);
    assert_eq!(i.phase(), Phase::Instantiated);
}

#[test]
fn step_size_communication_point_and_stop_time_errors() {
    let mut i = initialized(1.0, Some(2.0));
    assert_eq!(i.do_step(1.0, 0.0), Error);
    assert_eq!(i.do_step(1.0, -0.1), Error);
    assert_eq!(i.do_step(1.0, f64::NAN), Error);
    assert_eq!(
        i.do_step(0.0, 0.1),
        Error,
        "the first step starts at startTime"
    );
    assert_eq!(i.do_step(1.0, 1.5), Error, "past stopTime");
    assert_eq!(i.phase(), Phase::StepComplete);
    assert_eq!(i.do_step(1.0, 0.6), Ok);
    assert_eq!(i.do_step(1.5, 0.1), Error, "wrong communication point");
    assert_eq!(i.do_step(1.6, 0.5), Error, "past stopTime");
    assert_eq!(i.do_step(1.6, 0.4), Ok, "exactly to stopTime");
    assert_eq!(i.time(), 2.0);
    assert_eq!(i.do_step(2.0, 1e-3), Error);
    // a rounded communication point is accepted
    let mut j = initialized(0.0, None);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(j.do_step(t, 0.1), Ok);
        t += 0.1;
    }
    assert_eq!(j.do_step(1.0, 0.1), Ok);
}

#[test]
fn half_steps_equal_one_step() {
    // dt = 0.01: h = 0.2 is 20 sub-steps, h/2 is 10
    let mut a = initialized(0.0, None);
    let mut b = initialized(0.0, None);
    for k in 0..5 {
        let t = 0.2 * k as f64;
        assert_eq!(a.do_step(t, 0.2), Ok);
        assert_eq!(b.do_step(t, 0.1), Ok);
        assert_eq!(b.do_step(t + 0.1, 0.1), Ok);
        assert_eq!(bits(&outputs(&mut a)), bits(&outputs(&mut b)));
    }
}

#[test]
fn rollback_replays_bit_identically() {
    let mut i = initialized(0.0, None);
    assert_eq!(i.do_step(0.0, 0.1), Ok);
    let mut s = 0;
    assert_eq!(i.get_fmu_state(&mut s), Ok);
    let mut first = Vec::new();
    for k in 1..4 {
        assert_eq!(i.set_real(&[2], &[-20.0 * k as f64]), Ok);
        assert_eq!(i.do_step(0.1 * k as f64, 0.1), Ok);
        first.push(bits(&outputs(&mut i)));
    }
    assert_eq!(i.set_fmu_state(s), Ok);
    assert_eq!(i.time(), 0.1);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[2], &mut f), Ok);
    assert_eq!(f[0], -20.0, "inputs are part of the state");
    for (k, expected) in (1..4).zip(&first) {
        assert_eq!(i.set_real(&[2], &[-20.0 * k as f64]), Ok);
        assert_eq!(i.do_step(0.1 * k as f64, 0.1), Ok);
        assert_eq!(&bits(&outputs(&mut i)), expected);
    }
    // overwrite the state in place, then free it
    assert_eq!(i.get_fmu_state(&mut s), Ok);
    assert_eq!(i.free_fmu_state(s), Ok);
    assert_eq!(i.set_fmu_state(s), Error, "freed");
    assert_eq!(i.set_fmu_state(12345), Error, "never issued");
}

#[test]
fn serialized_state_continues_identically_in_a_second_instance() {
    let mut a = initialized(0.0, None);
    assert_eq!(a.do_step(0.0, 0.3), Ok);
    let mut s = 0;
    assert_eq!(a.get_fmu_state(&mut s), Ok);
    let mut n = 0;
    assert_eq!(a.serialized_size(s, &mut n), Ok);
    let mut blob = vec![0u8; n];
    assert_eq!(a.serialize(s, &mut blob), Ok);
    assert_eq!(a.serialize(s, &mut vec![0u8; n - 1]), Error);

    let (mut b, _) = lag_instance(false);
    let mut t = 0;
    assert_eq!(b.deserialize(&blob, &mut t), Ok);
    assert_eq!(b.set_fmu_state(t), Ok);
    assert_eq!(b.phase(), Phase::StepComplete);
    assert_eq!(b.time(), 0.3);
    for k in 0..3 {
        let tc = 0.3 + 0.1 * k as f64;
        assert_eq!(a.do_step(tc, 0.1), Ok);
        assert_eq!(b.do_step(tc, 0.1), Ok);
        assert_eq!(bits(&outputs(&mut a)), bits(&outputs(&mut b)));
    }
}

#[test]
fn garbage_or_truncated_blobs_are_errors() {
    let mut a = initialized(0.0, None);
    assert_eq!(a.do_step(0.0, 0.1), Ok);
    let mut s = 0;
    assert_eq!(a.get_fmu_state(&mut s), Ok);
    let mut n = 0;
    assert_eq!(a.serialized_size(s, &mut n), Ok);
    let mut blob = vec![0u8; n];
    assert_eq!(a.serialize(s, &mut blob), Ok);
    let mut id = 0;
    for cut in 0..n {
        assert_eq!(a.deserialize(&blob[..cut], &mut id), Error, "cut at {cut}");
    }
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..200 {
        let garbage: Vec<u8> = (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect();
        assert_eq!(a.deserialize(&garbage, &mut id), Error);
    }
    let mut flipped = blob.clone();
    flipped[n / 2] ^= 1;
    assert_eq!(a.deserialize(&flipped, &mut id), Error);
    // a well-formed outer blob (valid checksum) whose simulation part is one value short:
    // refused at fmi2DeSerializeFMUstate, not later by fmi2SetFMUstate
    let guid = a.table().guid();
    let mut snap = state::decode(&guid, &blob).expect("valid blob");
    snap.simulation.truncate(snap.simulation.len() - 8);
    assert_eq!(a.deserialize(&state::encode(&guid, &snap), &mut id), Error);
    // the instance is unharmed
    assert_eq!(a.phase(), Phase::StepComplete);
    assert_eq!(a.do_step(0.1, 0.1), Ok);
}

#[test]
fn reset_equals_a_fresh_instance() {
    let run = |i: &mut Instance| {
        assert_eq!(i.setup_experiment(None, 0.0, None), Ok);
        assert_eq!(i.enter_initialization_mode(), Ok);
        assert_eq!(i.exit_initialization_mode(), Ok);
        let mut out = Vec::new();
        for k in 0..4 {
            assert_eq!(i.do_step(0.1 * k as f64, 0.1), Ok);
            out.push(bits(&outputs(i)));
        }
        out
    };
    let (mut fresh, _) = lag_instance(false);
    let expected = run(&mut fresh);
    let (mut i, _) = lag_instance(false);
    let e = vr(&i, "steel.E");
    assert_eq!(i.set_real(&[e, 2], &[4.2e11, 7.0]), Ok);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert_eq!(i.do_step(0.0, 0.7), Ok);
    assert_eq!(i.reset(), Ok);
    let mut v = [0.0; 2];
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.get_real(&[e, 2], &mut v), Ok);
    assert_eq!(v, [2.1e11, -20.0]);
    assert_eq!(i.reset(), Ok);
    assert_eq!(run(&mut i), expected);
}

#[test]
fn non_finite_inputs_are_refused_and_non_convergence_discards_with_state_kept() {
    let mut i = initialized(0.0, None);
    assert_eq!(i.do_step(0.0, 0.1), Ok);
    let before = bits(&outputs(&mut i));
    let mut s = 0;
    assert_eq!(i.get_fmu_state(&mut s), Ok);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(i.set_real(&[0, 1], &[3.0, bad]), Error);
        let mut u = [-1.0; 2];
        assert_eq!(i.get_real(&[0, 1], &mut u), Ok);
        assert_eq!(u, [0.0, 0.0], "nothing of the refused call applied");
        assert_eq!(i.phase(), Phase::StepComplete);
    }
    assert_eq!(bits(&outputs(&mut i)), before);
    for bad in [1e9, -1e12] {
        assert_eq!(i.set_real(&[1], &[bad]), Ok);
        assert_eq!(i.do_step(0.1, 0.1), Discard);
        assert_eq!(i.phase(), Phase::StepFailed);
        let mut t = -1.0;
        assert_eq!(i.last_successful_time(&mut t), Ok);
        assert_eq!(t, 0.1);
        let mut st = Ok;
        assert_eq!(i.do_step_status(&mut st), Ok);
        assert_eq!(st, Discard);
        let mut o = outputs(&mut i);
        o[1 + N_IN] = 0.0; // a[2] follows the bad input
        let mut b = before.clone();
        b[1 + N_IN] = 0.0f64.to_bits();
        assert_eq!(bits(&o), b, "state kept at the step's start");
        assert_eq!(i.do_step(0.1, 0.1), Error, "no stepping in stepFailed");
        assert_eq!(i.set_fmu_state(s), Ok);
        assert_eq!(i.phase(), Phase::StepComplete);
    }
    assert_eq!(i.do_step(0.1, 0.1), Ok);
    let mut st = Discard;
    assert_eq!(i.do_step_status(&mut st), Ok);
    assert_eq!(st, Ok);
    let mut term = true;
    assert_eq!(i.terminated_status(&mut term), Ok);
    assert!(!term);
}

/// A panic under an FMI call reaches the importer's logger (message and location), never
/// the process's stderr: run in a child process (this test binary, filtered to
/// [`panic_child`]) whose stderr is inspected.
#[test]
fn a_panic_goes_to_the_logger_and_not_to_stderr() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "panic_child", "--nocapture", "--test-threads=1"])
        .env("BEAMFMU_PANIC_CHILD", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("1 passed"), "{stdout}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert!(
        !stderr.contains("the test double was asked to panic"),
        "stderr: {stderr}"
    );
}

/// The child of [`a_panic_goes_to_the_logger_and_not_to_stderr`]; does nothing unless
/// `BEAMFMU_PANIC_CHILD` is set.
#[test]
fn panic_child() {
    if std::env::var_os("BEAMFMU_PANIC_CHILD").is_none() {
        return;
    }
    let (mut i, log) = lag_instance(false);
    assert_eq!(i.setup_experiment(None, 0.0, None), Ok);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert_eq!(i.set_real(&[0], &[13.13]), Ok);
    assert_eq!(i.do_step(0.0, 0.1), Fatal);
    let log = log.borrow();
    let (status, category, message) = log.last().unwrap();
    assert_eq!((*status, category.as_str()), (Fatal, "logStatusFatal"));
    assert!(
        message.starts_with(
            "fmi2DoStep: internal error (panic: the test double was asked to panic at tests/"
        ) && message.ends_with("the instance is unusable"),
        "{message}"
    );
    drop(log);
    assert_eq!(i.get_real(&[0], &mut [0.0]), Fatal, "poisoned");
}

#[test]
fn a_panic_is_fatal_and_poisons_only_that_instance() {
    let mut i = initialized(0.0, None);
    let mut other = initialized(0.0, None);
    assert_eq!(i.set_real(&[0], &[13.13]), Ok);
    assert_eq!(i.do_step(0.0, 0.1), Fatal);
    assert_eq!(i.phase(), Phase::Fatal);
    assert_eq!(i.get_real(&[0], &mut [0.0]), Fatal);
    assert_eq!(i.reset(), Fatal);
    assert_eq!(other.do_step(0.0, 0.1), Ok);
}

#[test]
fn parameters_rebuild_the_model_and_are_fixed_after_initialization() {
    let (mut i, _) = lag_instance(false);
    let e = vr(&i, "steel.E");
    let nu = vr(&i, "steel.nu");
    assert_eq!(i.set_real(&[nu], &[0.7]), Error, "outside [-1, 0.5]");
    assert_eq!(i.set_real(&[e], &[f64::NAN]), Error);
    assert_eq!(i.enter_initialization_mode(), Ok);
    let a2 = A + 2;
    let mut before = [0.0];
    assert_eq!(i.get_real(&[a2], &mut before), Ok);
    assert_eq!(i.set_real(&[e], &[4.2e11]), Ok);
    let mut after = [0.0];
    assert_eq!(i.get_real(&[a2], &mut after), Ok, "rebuilt on demand");
    assert!(
        (after[0] / before[0] - 2.0).abs() < 1e-12,
        "{after:?} {before:?}"
    );
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert_eq!(
        i.set_real(&[e], &[3e11]),
        Error,
        "fixed after initialization"
    );
    assert_eq!(i.set_real(&[0], &[1.0]), Ok, "inputs stay settable");
    // a rebuild that fails puts the instance into the error state
    let (mut j, _) = lag_instance(false);
    assert_eq!(
        j.set_real(&[e], &[0.0]),
        Error,
        "E > 0: the bound is exclusive"
    );
    assert_eq!(
        j.set_real(&[e], &[5e-324]),
        Ok,
        "in range, but no material can be built of it"
    );
    assert_eq!(j.enter_initialization_mode(), Ok);
    assert_eq!(j.exit_initialization_mode(), Error);
    assert_eq!(j.phase(), Phase::Error);
    assert_eq!(j.do_step(0.0, 0.1), Error);
    assert_eq!(j.reset(), Ok);
    assert_eq!(j.phase(), Phase::Instantiated);
}

#[test]
fn unknown_value_references_and_other_types() {
    let mut i = initialized(0.0, None);
    let n = i.table().variables.len() as u32;
    assert_eq!(i.get_real(&[n], &mut [0.0]), Error);
    assert_eq!(i.set_real(&[0, n], &[5.0, 1.0]), Error);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[0], &mut f), Ok);
    assert_eq!(f[0], 0.0, "a refused call changes nothing");
    assert_eq!(i.get_other("fmi2GetInteger", "Integer", 0), Ok);
    assert_eq!(i.get_other("fmi2GetInteger", "Integer", 1), Error);
    assert_eq!(i.set_other("fmi2SetString", "String", 1), Error);
}

#[test]
fn logging_categories() {
    let (mut i, log) = lag_instance(false);
    assert_eq!(i.setup_experiment(None, 0.0, None), Ok);
    assert!(log.borrow().is_empty(), "off by default");
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Ok);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert!(log.borrow().is_empty(), "logEvents still off");
    assert_eq!(i.do_step(0.0, 0.1), Ok);
    assert_eq!(log.borrow().len(), 1);
    assert_eq!(log.borrow()[0].1, "logCalls");
    assert!(log.borrow()[0].2.starts_with("fmi2DoStep("));
    assert_eq!(i.set_debug_logging(false, &[]), Ok);
    assert_eq!(i.do_step(0.1, 0.1), Ok);
    assert_eq!(log.borrow().len(), 1);
    assert_eq!(i.set_debug_logging(true, &["no%such%category"]), Error);
    assert!(
        log.borrow()[1].2.contains("no%such%category"),
        "errors always"
    );
    assert_eq!(i.set_debug_logging(true, &["logAll"]), Ok);
    let mut s = 0;
    assert_eq!(i.get_fmu_state(&mut s), Ok);
    assert!(log.borrow().iter().any(|(_, c, _)| c == "logEvents"));
    let (logger, all) = recording_logger(true);
    let source = beamfmu::fmi2::ModelSource::from_file(&model_path()).unwrap();
    let _j = Instance::new("j", None, source, lag_builder, logger, true).unwrap();
    assert!(all
        .borrow()
        .iter()
        .any(|(s, c, _)| *s == Ok && c == "logEvents"));
}

#[test]
fn instantiate_rejections() {
    let source = || beamfmu::fmi2::ModelSource::from_file(&model_path()).unwrap();
    let (logger, log) = recording_logger(false);
    assert!(Instance::new("x", Some("{wrong}"), source(), lag_builder, logger, false).is_err());
    assert!(log.borrow()[0].2.contains("GUID"));
    let (logger, _) = recording_logger(false);
    assert!(Instance::new("", None, source(), lag_builder, logger, false).is_err());
    let (logger, _) = recording_logger(false);
    let guid = lag_instance(false).0.table().guid();
    assert!(Instance::new("x", Some(&guid), source(), lag_builder, logger, false).is_ok());
}

#[test]
fn directional_derivatives_match_finite_differences() {
    let mut i = initialized(0.0, None);
    assert_eq!(i.do_step(0.0, 0.1), Ok);
    let unknowns: Vec<u32> = (U..A + N_IN as u32).collect();
    let knowns = [0u32, 2, 4];
    let seed = [1.0, -2.0, 0.5];
    let mut d = vec![0.0; unknowns.len()];
    assert_eq!(
        i.get_directional_derivative(&unknowns, &knowns, &seed, &mut d),
        Ok
    );
    // finite differences of the outputs at the same communication point
    let base = outputs(&mut i);
    let h = 1e-3;
    let mut u = [0.0; 3];
    assert_eq!(i.get_real(&knowns, &mut u), Ok);
    let moved: Vec<f64> = u.iter().zip(&seed).map(|(x, s)| x + h * s).collect();
    assert_eq!(i.set_real(&knowns, &moved), Ok);
    let fd: Vec<f64> = outputs(&mut i)
        .iter()
        .zip(&base)
        .map(|(a, b)| (a - b) / h)
        .collect();
    for (k, (a, b)) in d.iter().zip(&fd).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
            "output {k}: {a} vs {b}"
        );
    }
    // dependencies agree: u has none, a depends on the inputs
    let t = i.table();
    assert!(t.output_dependencies(0).is_empty());
    assert_eq!(t.output_dependencies(N_IN).len(), N_IN);
    assert_eq!(
        i.get_directional_derivative(&[0], &[1], &[1.0], &mut [0.0]),
        Error,
        "unknowns are outputs"
    );
    let e = vr(&i, "steel.E");
    assert_eq!(
        i.get_directional_derivative(&[U], &[e], &[1.0], &mut [0.0]),
        Error,
        "knowns are inputs"
    );
}

#[test]
fn status_queries() {
    let (mut i, _) = lag_instance(false);
    let mut t = 0.0;
    assert_eq!(
        i.last_successful_time(&mut t),
        Error,
        "not before initialization"
    );
    let mut i = initialized(0.5, None);
    assert_eq!(i.last_successful_time(&mut t), Ok);
    assert_eq!(t, 0.5);
    assert_eq!(i.do_step(0.5, 0.25), Ok);
    assert_eq!(i.last_successful_time(&mut t), Ok);
    assert_eq!(t, 0.75);
    assert_eq!(
        i.status_not_available("fmi2GetStringStatus", "pending"),
        Discard
    );
    let _ = Fmi2Status::Pending;
}

/// FMI 2.0.2 §4.2.2: a communication step must advance the time. At t = 1e16 a step of
/// 1e-4 is lost in rounding (t + h == t): fmi2Error with a log line, nothing changed.
#[test]
fn a_step_lost_in_rounding_is_an_error() {
    let (mut i, log) = lag_instance(false);
    assert_eq!(i.setup_experiment(None, 1e16, None), Ok);
    assert_eq!(i.enter_initialization_mode(), Ok);
    assert_eq!(i.exit_initialization_mode(), Ok);
    assert_eq!(i.do_step(1e16, 1e-4), Error);
    assert!(
        log.borrow().iter().any(|(s, c, m)| *s == Error
            && c == "logStatusError"
            && m.starts_with("fmi2DoStep: communicationStepSize 0.0001 is below the resolution")),
        "{:?}",
        log.borrow()
    );
    assert_eq!(i.phase(), Phase::StepComplete);
    assert_eq!(i.time(), 1e16);
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0] {
        assert_eq!(i.do_step(1e16, h), Error, "h = {h}");
    }
    assert_eq!(i.do_step(1e16, 4.0), Ok, "a step the time can resolve");
    assert_eq!(i.time(), 1e16 + 4.0);
}
