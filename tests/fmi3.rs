//! The FMI 3.0 Co-Simulation functions (src/fmi3) on the real beam simulation, called
//! through the exported C functions: the state machine call by call, arrays mapped onto the
//! variable table, results equal to the FMI 2.0 instance's, rollback and serialization bit
//! for bit, directional and adjoint derivatives (against the cantilever's L³/3EI), the
//! functions this FMU does not support, and the kept FMI 3.0 modelDescription.xml files.

#![allow(unsafe_code)]

use beamfmu::fmi2::ffi::Fmi2Status;
use beamfmu::fmi2::{Instance, Logger, ModelSource};
use beamfmu::fmi3::ffi::*;
use beamfmu::fmi3::functions::*;
use std::ffi::{c_char, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Messages received by [`log_message`]: (environment, status, category, message).
static LOG: Mutex<Vec<(usize, Fmi3Status, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    category: Fmi3String,
    message: Fmi3String,
) {
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG.lock()
        .unwrap()
        .push((env as usize, status, s(category), s(message)));
}

fn log_for(env: usize) -> Vec<(Fmi3Status, String)> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|m| m.0 == env)
        .map(|m| (m.1, m.3.clone()))
        .collect()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The FMU tests' static cantilever, or the same bar integrated in time (`dt` = 1 ms).
fn model_text(dynamic: bool) -> String {
    let text = std::fs::read_to_string(root().join("tests/models/fmu_static.toml")).unwrap();
    if dynamic {
        text.replace("analysis = \"static\"", "analysis = \"dynamic\"")
            .replace("dt = 0.01", "dt = 0.001")
    } else {
        text
    }
}

/// An unpacked-FMU-like `<tmp>/<dir>/resources/` with the model file.
fn resources(dir: &str, dynamic: bool) -> PathBuf {
    let res = std::env::temp_dir()
        .join(format!("beamfmu fmi3 {dir} {}", std::process::id()))
        .join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("model.toml"), model_text(dynamic)).unwrap();
    res
}

fn token(res: &Path) -> String {
    let source = ModelSource::from_resources(res).unwrap();
    beamfmu::models::kind_of(&source)
        .open(&source)
        .unwrap()
        .1
        .guid()
}

struct Fmu(Fmi3Instance);

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.0) };
    }
}

fn instantiate_with(res: &Path, token: &str, env: usize, event_mode: bool) -> Option<Fmu> {
    let name = CString::new("fmi3 test").unwrap();
    let token = CString::new(token).unwrap();
    let path = CString::new(format!("{}/", res.display())).unwrap();
    let i = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            false,
            false,
            event_mode,
            false,
            std::ptr::null(),
            0,
            env as Fmi3InstanceEnvironment,
            Some(log_message),
            None,
        )
    };
    (!i.is_null()).then_some(Fmu(i))
}

fn instantiate(dir: &str, dynamic: bool, env: usize) -> Fmu {
    let res = resources(dir, dynamic);
    instantiate_with(&res, &token(&res), env, false).expect("instantiates")
}

fn enter_init(f: &Fmu) -> Fmi3Status {
    unsafe { fmi3EnterInitializationMode(f.0, false, 0.0, 0.0, false, 0.0) }
}

fn init(f: &Fmu) {
    assert_eq!(enter_init(f), Fmi3Status::Ok);
    assert_eq!(unsafe { fmi3ExitInitializationMode(f.0) }, Fmi3Status::Ok);
}

fn get_n(f: &Fmu, vrs: &[u32], n: usize) -> (Fmi3Status, Vec<f64>) {
    let mut v = vec![f64::NAN; n];
    let s = unsafe { fmi3GetFloat64(f.0, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n) };
    (s, v)
}

fn set(f: &Fmu, vrs: &[u32], v: &[f64]) -> Fmi3Status {
    unsafe { fmi3SetFloat64(f.0, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
}

fn step(f: &Fmu, t: f64, h: f64) -> (Fmi3Status, f64) {
    let (s, early, last) = step_early(f, t, h);
    assert!(!early, "no early return");
    (s, last)
}

/// The FMI 3.0 value references of `tip.F` (the first inputs) and `tip.u` (the first
/// outputs): the table's `tip.F[1]` and `tip.u[1]` + 1.
const TIP_F: u32 = 1;
const TIP_U: u32 = 7;

/// The FMI 3.0 variables of the model in `res`, with its table.
fn layout(res: &Path) -> (beamfmu::fmi3::Layout, beamfmu::variables::VariableTable) {
    let source = ModelSource::from_resources(res).unwrap();
    let table = beamfmu::models::kind_of(&source).open(&source).unwrap().1;
    (beamfmu::fmi3::Layout::new(&table), table)
}

/// The value reference of the FMI 3.0 variable `name`.
fn vr_of(res: &Path, name: &str) -> u32 {
    let (layout, _) = layout(res);
    let v = layout.variables.iter().find(|v| v.name == name);
    v.unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// Every output's value reference (arrays and scalars, in order) and the number of elements.
fn outputs(res: &Path) -> (Vec<u32>, usize) {
    let (layout, table) = layout(res);
    let vars: Vec<_> = layout
        .with_causality(&table, beamfmu::variables::Causality::Output)
        .collect();
    let n = vars.iter().map(|v| v.members.len()).sum();
    assert_eq!(n, table.outputs);
    (vars.iter().map(|v| v.value_reference).collect(), n)
}

fn messages_contain(env: usize, status: Fmi3Status, text: &str) -> bool {
    log_for(env)
        .iter()
        .any(|(s, m)| *s == status && m.contains(text))
}

#[test]
fn the_state_machine_refuses_illegal_calls_with_a_log_line() {
    let env = 301;
    let f = instantiate("states", true, env);
    let illegal = |what: &str| {
        assert!(
            messages_contain(env, Fmi3Status::Error, "illegal call sequence"),
            "{what}: {:?}",
            log_for(env)
        );
        LOG.lock().unwrap().retain(|m| m.0 != env);
    };
    // Instantiated: no get, no step, no exit, no terminate
    assert_eq!(get_n(&f, &[TIP_U], 3).0, Fmi3Status::Error);
    illegal("get in Instantiated");
    assert_eq!(step(&f, 0.0, 1e-3).0, Fmi3Status::Error);
    illegal("step in Instantiated");
    assert_eq!(
        unsafe { fmi3ExitInitializationMode(f.0) },
        Fmi3Status::Error
    );
    illegal("exit in Instantiated");
    assert_eq!(unsafe { fmi3Terminate(f.0) }, Fmi3Status::Error);
    illegal("terminate in Instantiated");
    // inputs may be set before initialization
    assert_eq!(set(&f, &[TIP_F], &[0.0, 0.0, -10.0]), Fmi3Status::Ok);
    // Initialization Mode
    assert_eq!(enter_init(&f), Fmi3Status::Ok);
    assert_eq!(enter_init(&f), Fmi3Status::Error);
    illegal("enter twice");
    assert_eq!(step(&f, 0.0, 1e-3).0, Fmi3Status::Error);
    illegal("step in Initialization Mode");
    assert_eq!(get_n(&f, &[TIP_U], 3).0, Fmi3Status::Ok);
    assert_eq!(unsafe { fmi3ExitInitializationMode(f.0) }, Fmi3Status::Ok);
    // Step Mode
    let (s, last) = step(&f, 0.0, 1e-3);
    assert_eq!((s, last), (Fmi3Status::Ok, 1e-3));
    assert_eq!(get_n(&f, &[0], 1), (Fmi3Status::Ok, vec![1e-3]), "time");
    assert_eq!(unsafe { fmi3Terminate(f.0) }, Fmi3Status::Ok);
    // Terminated: outputs readable, nothing else moves
    assert_eq!(get_n(&f, &[TIP_U], 3).0, Fmi3Status::Ok);
    assert_eq!(step(&f, 1e-3, 1e-3).0, Fmi3Status::Error);
    illegal("step in Terminated");
    assert_eq!(set(&f, &[TIP_F], &[0.0, 0.0, 1.0]), Fmi3Status::Error);
    illegal("set in Terminated");
    // reset: Instantiated again, with the model file's start values
    assert_eq!(unsafe { fmi3Reset(f.0) }, Fmi3Status::Ok);
    assert_eq!(get_n(&f, &[TIP_F], 3).0, Fmi3Status::Error);
    illegal("get after reset");
    init(&f);
    assert_eq!(
        get_n(&f, &[TIP_F], 3),
        (Fmi3Status::Ok, vec![0.0, 0.0, -20.0])
    );
    assert_eq!(get_n(&f, &[0], 1), (Fmi3Status::Ok, vec![0.0]));
    // NULL and freed instances: fmi3Error, no crash
    assert_eq!(
        unsafe { fmi3Terminate(std::ptr::null_mut()) },
        Fmi3Status::Error
    );
    let g = instantiate("freed", false, 302);
    let dangling = g.0;
    drop(g);
    assert_eq!(unsafe { fmi3Terminate(dangling) }, Fmi3Status::Error);
    unsafe { fmi3FreeInstance(dangling) }; // ignored
}

#[test]
fn arrays_map_onto_the_table_entries_and_bad_references_are_refused() {
    let env = 311;
    let f = instantiate("arrays", false, env);
    init(&f);
    let res = resources("arrays", false);
    let (layout, table) = layout(&res);
    assert_eq!(layout.get(TIP_F).unwrap().name, "tip.F");
    assert_eq!(layout.get(TIP_U).unwrap().name, "tip.u");
    let tip_q = vr_of(&res, "tip.q");
    assert_eq!(tip_q, TIP_U + 6, "after tip.u and tip.theta");
    assert_eq!(
        layout.get(tip_q).unwrap().members.len(),
        4,
        "the quaternion"
    );
    let eps = vr_of(&res, "p1.eps11");
    assert_eq!(
        table.variables[eps as usize - 1].name,
        "p1.eps11",
        "a scalar: + 1"
    );
    // all outputs in one call, in order, the array elements one after the other, and
    // tip.u again at the end
    let (mut refs, n) = outputs(&res);
    refs.push(TIP_U);
    let (s, all) = get_n(&f, &refs, n + 3);
    assert_eq!(s, Fmi3Status::Ok);
    assert_eq!(all[..3], all[n..], "tip.u read twice");
    let (_, q) = get_n(&f, &[tip_q], 4);
    let norm: f64 = q.iter().map(|x| x * x).sum();
    assert!(
        (norm - 1.0).abs() < 1e-12,
        "a unit quaternion: |q|² = {norm}"
    );
    // wrong nValues, unknown references, time and outputs not settable: fmi3Error
    assert_eq!(get_n(&f, &[TIP_U], 2).0, Fmi3Status::Error);
    assert!(messages_contain(env, Fmi3Status::Error, "nValues is 2"));
    assert_eq!(get_n(&f, &[8], 1).0, Fmi3Status::Error, "inside an array");
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "value reference 8"
    ));
    assert_eq!(set(&f, &[0], &[1.0]), Fmi3Status::Error);
    assert!(messages_contain(env, Fmi3Status::Error, "`time`"));
    assert_eq!(set(&f, &[TIP_U], &[0.0; 3]), Fmi3Status::Error);
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "`tip.u[1]` is an output"
    ));
    assert_eq!(set(&f, &[TIP_F], &[0.0, f64::NAN, 0.0]), Fmi3Status::Error);
    assert_eq!(
        get_n(&f, &[TIP_F], 3),
        (Fmi3Status::Ok, vec![0.0, 0.0, -20.0]),
        "a refused call sets nothing"
    );
    // other types: none of them
    let mut i32s = [0i32; 1];
    let vr = [TIP_U];
    assert_eq!(
        unsafe { fmi3GetInt32(f.0, vr.as_ptr(), 1, i32s.as_mut_ptr(), 1) },
        Fmi3Status::Error
    );
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "no Int32 variables"
    ));
    assert_eq!(
        unsafe { fmi3GetInt32(f.0, vr.as_ptr(), 0, i32s.as_mut_ptr(), 0) },
        Fmi3Status::Ok
    );
    let b = [true];
    assert_eq!(
        unsafe { fmi3SetBoolean(f.0, vr.as_ptr(), 1, b.as_ptr(), 1) },
        Fmi3Status::Error
    );
}

/// An FMI 2.0 instance of the model in `res`, initialized at t = 0.
fn fmi2_instance(res: &Path) -> Instance {
    let source = ModelSource::from_resources(res).unwrap();
    let kind = beamfmu::models::kind_of(&source);
    let mut i =
        Instance::of_kind("fmi2", None, source, kind, Logger::new(None, false), false).unwrap();
    assert_eq!(i.setup_experiment(None, 0.0, None), Fmi2Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Fmi2Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Fmi2Status::Ok);
    i
}

/// The FMI 2.0 outputs, in table order.
fn fmi2_outputs(i: &mut Instance) -> Vec<f64> {
    let t = i.table();
    let refs: Vec<u32> = (t.inputs..t.inputs + t.outputs).map(|r| r as u32).collect();
    let mut v = vec![0.0; refs.len()];
    assert_eq!(i.get_real(&refs, &mut v), Fmi2Status::Ok);
    v
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn results_equal_the_fmi2_instance_for_static_and_dynamic_models() {
    for dynamic in [false, true] {
        let dir = if dynamic {
            "equal dynamic"
        } else {
            "equal static"
        };
        let res = resources(dir, dynamic);
        let f = instantiate_with(&res, &token(&res), 321, false).unwrap();
        init(&f);
        let mut two = fmi2_instance(&res);
        let (refs, n) = outputs(&res);
        let mut t = 0.0;
        for k in 0..10 {
            // a changing tip force: F3 = -20 - 5k N
            let force = [1.0, 0.0, -20.0 - 5.0 * k as f64];
            assert_eq!(set(&f, &[TIP_F], &force), Fmi3Status::Ok);
            assert_eq!(two.set_real(&[0, 1, 2], &force), Fmi2Status::Ok);
            let h = 2e-3;
            assert_eq!(step(&f, t, h), (Fmi3Status::Ok, t + h));
            assert_eq!(two.do_step(t, h), Fmi2Status::Ok);
            t += h;
            let (s, three) = get_n(&f, &refs, n);
            assert_eq!(s, Fmi3Status::Ok);
            let expected = fmi2_outputs(&mut two);
            let scale = expected.iter().fold(1e-30_f64, |m, x| m.max(x.abs()));
            let d = max_difference(&three, &expected);
            assert!(d <= 1e-12 * scale, "{dir} step {k}: differs by {d:e}");
        }
        // the tip moved: the comparison is of a deflected beam (static: F3 = -65 N)
        let (_, u) = get_n(&f, &[TIP_U], 3);
        assert!(u[2] < -1e-3, "{dir}: tip deflection {}", u[2]);
    }
}

fn get_state(f: &Fmu) -> Fmi3FmuState {
    let mut s: Fmi3FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(f.0, &mut s) }, Fmi3Status::Ok);
    s
}

fn serialize(f: &Fmu, s: Fmi3FmuState) -> Vec<u8> {
    let mut n = 0;
    assert_eq!(
        unsafe { fmi3SerializedFMUStateSize(f.0, s, &mut n) },
        Fmi3Status::Ok
    );
    let mut bytes = vec![0u8; n];
    assert_eq!(
        unsafe { fmi3SerializeFMUState(f.0, s, bytes.as_mut_ptr(), n) },
        Fmi3Status::Ok
    );
    bytes
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Five steps of 1 ms from `t`, then the outputs `refs` (`n` elements).
fn run(f: &Fmu, t: f64, (refs, n): &(Vec<u32>, usize)) -> Vec<f64> {
    for k in 0..5 {
        assert_eq!(step(f, t + k as f64 * 1e-3, 1e-3).0, Fmi3Status::Ok);
    }
    get_n(f, refs, *n).1
}

#[test]
fn rollback_and_serialization_are_bit_identical() {
    let env = 331;
    let res = resources("states", true);
    let tok = token(&res);
    let f = instantiate_with(&res, &tok, env, false).unwrap();
    init(&f);
    let out = outputs(&res);
    run(&f, 0.0, &out);
    let saved = get_state(&f);
    let bytes = serialize(&f, saved);
    let reference = run(&f, 5e-3, &out);
    // rollback
    assert_eq!(unsafe { fmi3SetFMUState(f.0, saved) }, Fmi3Status::Ok);
    assert_eq!(get_n(&f, &[0], 1).1, vec![5e-3], "time restored");
    assert_eq!(bits(&run(&f, 5e-3, &out)), bits(&reference), "rollback");
    // serialized into another instance
    let g = instantiate_with(&res, &tok, env, false).unwrap();
    let mut restored: Fmi3FmuState = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(g.0, bytes.as_ptr(), bytes.len(), &mut restored) },
        Fmi3Status::Ok
    );
    assert_eq!(unsafe { fmi3SetFMUState(g.0, restored) }, Fmi3Status::Ok);
    assert_eq!(bits(&run(&g, 5e-3, &out)), bits(&reference), "deserialized");
    // the same state serializes to the same bytes
    assert_eq!(serialize(&g, restored), bytes);
    // corrupted bytes, a foreign handle and a freed one are refused
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 1;
    let mut other: Fmi3FmuState = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(g.0, bad.as_ptr(), bad.len(), &mut other) },
        Fmi3Status::Error
    );
    assert!(
        messages_contain(env, Fmi3Status::Error, "checksum"),
        "{:?}",
        log_for(env)
    );
    assert_eq!(unsafe { fmi3SetFMUState(g.0, saved) }, Fmi3Status::Error);
    let mut s = saved;
    assert_eq!(unsafe { fmi3FreeFMUState(f.0, &mut s) }, Fmi3Status::Ok);
    assert!(s.is_null());
    assert_eq!(unsafe { fmi3SetFMUState(f.0, saved) }, Fmi3Status::Error);
    // an FMI 2.0 state of the same model is not an FMI 3.0 one
    let mut two = fmi2_instance(&res);
    let mut id = 0;
    assert_eq!(two.get_fmu_state(&mut id), Fmi2Status::Ok);
    let mut n = 0;
    assert_eq!(two.serialized_size(id, &mut n), Fmi2Status::Ok);
    let mut bytes2 = vec![0u8; n];
    assert_eq!(two.serialize(id, &mut bytes2), Fmi2Status::Ok);
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(g.0, bytes2.as_ptr(), bytes2.len(), &mut other) },
        Fmi3Status::Error
    );
}

#[test]
fn directional_and_adjoint_derivatives_give_the_cantilever_compliance() {
    let f = instantiate("derivatives", false, 341);
    // at the unloaded, straight cantilever
    assert_eq!(set(&f, &[TIP_F], &[0.0; 3]), Fmi3Status::Ok);
    init(&f);
    let (unknowns, knowns) = ([TIP_U], [TIP_F]);
    let mut column = [0.0; 3];
    let seed = [0.0, 0.0, 1.0];
    assert_eq!(
        unsafe {
            fmi3GetDirectionalDerivative(
                f.0,
                unknowns.as_ptr(),
                1,
                knowns.as_ptr(),
                1,
                seed.as_ptr(),
                3,
                column.as_mut_ptr(),
                3,
            )
        },
        Fmi3Status::Ok
    );
    // ∂u3/∂F3 of a 1 m steel cantilever, 20 mm wide (x2) and 10 mm high (x3), section of
    // 4 × 2 Q4 as in the model file: Timoshenko L³/(3 EI₂) + L/(GA₃) with the section's
    // stiffness (EI₂ = C₅₅, GA₃ = C₃₃; E b h³/12 = 350 N·m² for the exact section, the
    // coarse Q4 mesh is a few per cent stiffer)
    use beamfmu::section::{analyze, generate, ElementKind, Material};
    let steel = Material::isotropic("steel", 2.1e11, 0.3, 7850.0).unwrap();
    let mesh = generate::rectangle(0.02, 0.01, 4, 2, ElementKind::Q4, 0);
    let c = analyze(&mesh, &[steel]).unwrap().properties().stiffness;
    assert!(
        (c[(4, 4)] / 350.0 - 1.0).abs() < 0.06,
        "EI₂ = {}",
        c[(4, 4)]
    );
    let compliance = 1.0 / (3.0 * c[(4, 4)]) + 1.0 / c[(2, 2)];
    assert!(
        (column[2] / compliance - 1.0).abs() < 1e-3,
        "∂u3/∂F3 = {} m/N, L³/3EI + L/GA = {compliance}",
        column[2]
    );
    // adjoint: seedᵀ J, one value per known element; wᵀ (J v) = (wᵀ J) v
    let w = [0.3, -0.2, 1.0];
    let mut row = [0.0; 3];
    assert_eq!(
        unsafe {
            fmi3GetAdjointDerivative(
                f.0,
                unknowns.as_ptr(),
                1,
                knowns.as_ptr(),
                1,
                w.as_ptr(),
                3,
                row.as_mut_ptr(),
                3,
            )
        },
        Fmi3Status::Ok
    );
    let lhs: f64 = w.iter().zip(&column).map(|(a, b)| a * b).sum();
    let rhs: f64 = row.iter().zip(&seed).map(|(a, b)| a * b).sum();
    assert!((lhs - rhs).abs() <= 1e-12 * lhs.abs(), "{lhs} vs {rhs}");
    // the same as the FMI 2.0 instance's
    let mut two = fmi2_instance(&resources("derivatives", false));
    assert_eq!(two.set_real(&[0, 1, 2], &[0.0; 3]), Fmi2Status::Ok);
    let mut two_column = [0.0; 3];
    assert_eq!(
        two.get_directional_derivative(&[6, 7, 8], &[0, 1, 2], &seed, &mut two_column),
        Fmi2Status::Ok
    );
    assert!(max_difference(&column, &two_column) <= 1e-12 * compliance);
    // a wrong seed length is refused
    assert_eq!(
        unsafe {
            fmi3GetAdjointDerivative(
                f.0,
                unknowns.as_ptr(),
                1,
                knowns.as_ptr(),
                1,
                w.as_ptr(),
                2,
                row.as_mut_ptr(),
                3,
            )
        },
        Fmi3Status::Error
    );
}

#[test]
fn instantiation_refusals_are_null_with_a_logged_reason() {
    let env = 351;
    let res = resources("refusals", false);
    assert!(instantiate_with(&res, "{not-the-token}", env, false).is_none());
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "instantiationToken {not-the-token}"
    ));
    assert!(instantiate_with(&res, &token(&res), env, true).is_none());
    assert!(messages_contain(env, Fmi3Status::Error, "eventModeUsed"));
    assert!(instantiate_with(Path::new("/nonexistent/beamfmu"), "x", env, false).is_none());
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "cannot read the model file"
    ));
    let name = CString::new("me").unwrap();
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            name.as_ptr(),
            name.as_ptr(),
            false,
            false,
            env as Fmi3InstanceEnvironment,
            Some(log_message),
        )
    };
    assert!(me.is_null());
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "Co-Simulation only"
    ));
    assert_eq!(
        unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str(),
        Ok("3.0")
    );
}

#[test]
fn unsupported_functions_return_an_error_with_a_log_line() {
    let env = 361;
    let f = instantiate("unsupported", false, env);
    init(&f);
    let c = f.0;
    let null = std::ptr::null_mut();
    let mut flag = false;
    let mut x = 0.0;
    let mut n = 0usize;
    let calls: Vec<(&str, Fmi3Status)> = unsafe {
        vec![
            ("fmi3EnterEventMode", fmi3EnterEventMode(c)),
            ("fmi3EnterStepMode", fmi3EnterStepMode(c)),
            ("fmi3EnterConfigurationMode", fmi3EnterConfigurationMode(c)),
            ("fmi3ExitConfigurationMode", fmi3ExitConfigurationMode(c)),
            (
                "fmi3GetNumberOfVariableDependencies",
                fmi3GetNumberOfVariableDependencies(c, TIP_U, &mut n),
            ),
            (
                "fmi3GetOutputDerivatives",
                fmi3GetOutputDerivatives(c, [TIP_U].as_ptr(), 1, [1].as_ptr(), &mut x, 1),
            ),
            ("fmi3SetTime", fmi3SetTime(c, 1.0)),
            (
                "fmi3GetNumberOfContinuousStates",
                fmi3GetNumberOfContinuousStates(c, &mut n),
            ),
            (
                "fmi3UpdateDiscreteStates",
                fmi3UpdateDiscreteStates(c, &mut flag, null, null, null, null, &mut x),
            ),
            ("fmi3EvaluateDiscreteStates", fmi3EvaluateDiscreteStates(c)),
            (
                "fmi3ActivateModelPartition",
                fmi3ActivateModelPartition(c, 1, 0.0),
            ),
            (
                "fmi3GetShiftDecimal",
                fmi3GetShiftDecimal(c, [1].as_ptr(), 1, &mut x),
            ),
        ]
    };
    for (name, status) in calls {
        assert_eq!(status, Fmi3Status::Error, "{name}");
        assert!(
            messages_contain(env, Fmi3Status::Error, &format!("{name}: not supported")),
            "{name}: {:?}",
            log_for(env)
        );
    }
    // the instance is still usable
    assert_eq!(step(&f, 0.0, 1e-2).0, Fmi3Status::Ok);
}

#[test]
fn kept_fmi3_model_descriptions_match_regeneration() {
    let bless = std::env::var_os("BEAMFMU_BLESS").is_some();
    let mut names: Vec<String> = std::fs::read_dir(root().join("fmu"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("model.toml").is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for name in &names {
        let model = root().join("fmu").join(name).join("model.toml");
        let table = beamfmu::export::package::table_of(&model).unwrap();
        let xml = beamfmu::export::model_description3(&table);
        let kept = root()
            .join("modelDescription/fmi3")
            .join(format!("{name}.xml"));
        if bless {
            std::fs::write(&kept, &xml).unwrap();
        }
        let stored = std::fs::read_to_string(&kept)
            .unwrap_or_else(|e| panic!("{}: {e}; regenerate with BEAMFMU_BLESS=1", kept.display()));
        assert!(
            stored == xml,
            "{} drifted from the regenerated description; regenerate with BEAMFMU_BLESS=1 \
             cargo test --test fmi3 and review the diff",
            kept.display()
        );
        assert!(xml.contains("fmiVersion=\"3.0\""));
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", table.guid())));
    }
    assert!(names.len() >= 2, "the shipped FMUs");
    for e in std::fs::read_dir(root().join("modelDescription/fmi3")).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            names.contains(&stem),
            "{} has no model in fmu/",
            p.display()
        );
    }
}

/// A simulation whose step panics (a stand-in for a solver bug), otherwise the real one.
struct PanicOnStep(Box<dyn beamfmu::cosim::CoSimModel>);

impl beamfmu::cosim::CoSimModel for PanicOnStep {
    fn input_names(&self) -> Vec<String> {
        self.0.input_names()
    }
    fn output_names(&self) -> Vec<String> {
        self.0.output_names()
    }
    fn feedthrough(&self) -> Vec<bool> {
        self.0.feedthrough()
    }
    fn is_static(&self) -> bool {
        self.0.is_static()
    }
    fn inputs(&self) -> &[f64] {
        self.0.inputs()
    }
    fn set_input(&mut self, i: usize, v: f64) {
        self.0.set_input(i, v)
    }
    fn outputs(&self) -> &[f64] {
        self.0.outputs()
    }
    fn dt(&self) -> f64 {
        self.0.dt()
    }
    fn advance(&mut self, _h: f64) -> Result<(), String> {
        panic!("solver bug under test")
    }
    fn state_to_bytes(&self) -> Vec<u8> {
        self.0.state_to_bytes()
    }
    fn state_from_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.0.state_from_bytes(bytes)
    }
    fn output_input_jacobian(&mut self) -> Result<nalgebra::DMatrix<f64>, String> {
        self.0.output_input_jacobian()
    }
}

/// The model file's own kind, with [`PanicOnStep`] around its simulation.
struct Panicking(Box<dyn beamfmu::cosim::ModelKind>);

impl beamfmu::cosim::ModelKind for Panicking {
    fn open(
        &self,
        source: &ModelSource,
    ) -> Result<
        (
            Box<dyn beamfmu::cosim::CoSimModel>,
            beamfmu::variables::VariableTable,
        ),
        String,
    > {
        let (sim, table) = self.0.open(source)?;
        Ok((Box::new(PanicOnStep(sim)), table))
    }
    fn rebuild(
        &self,
        source: &ModelSource,
        parameters: &[beamfmu::variables::Parameter],
        values: &[f64],
    ) -> Result<Box<dyn beamfmu::cosim::CoSimModel>, String> {
        Ok(Box::new(PanicOnStep(
            self.0.rebuild(source, parameters, values)?,
        )))
    }
}

/// Messages an [`beamfmu::fmi3::Instance3`] logged: (status, text).
type Messages3 = std::rc::Rc<std::cell::RefCell<Vec<(Fmi3Status, String)>>>;

/// An initialized [`beamfmu::fmi3::Instance3`] of `kind` on `source`, logging into
/// `messages`.
fn initialized_instance(
    name: &str,
    kind: Box<dyn beamfmu::cosim::ModelKind>,
    source: ModelSource,
    messages: &Messages3,
) -> beamfmu::fmi3::Instance3 {
    let m = messages.clone();
    let sink =
        Box::new(move |s: Fmi3Status, _: &str, text: &str| m.borrow_mut().push((s, text.into())));
    let mut i = beamfmu::fmi3::Instance3::new(
        name,
        None,
        source,
        kind,
        beamfmu::fmi3::Logger3::new(Some(sink), false),
        false,
    )
    .unwrap();
    assert_eq!(i.enter_initialization_mode(None, 0.0, None), Fmi3Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Fmi3Status::Ok);
    i
}

#[test]
fn a_panic_in_a_step_is_fatal_for_the_instance_and_logged() {
    let messages = Messages3::default();
    let source = ModelSource::from_resources(&resources("panic", true)).unwrap();
    let kind = Box::new(Panicking(beamfmu::models::kind_of(&source)));
    let mut i = initialized_instance("p", kind, source, &messages);
    let mut last = f64::NAN;
    assert_eq!(i.do_step(0.0, 1e-3, &mut last), Fmi3Status::Fatal);
    assert!(messages
        .borrow()
        .iter()
        .any(|(s, m)| *s == Fmi3Status::Fatal
            && m.contains("fmi3DoStep: internal error (panic: solver bug under test")));
    // poisoned: every later call is fmi3Fatal
    assert_eq!(i.reset(), Fmi3Status::Fatal);
    assert_eq!(i.get_float64(&[TIP_U], &mut [0.0; 3]), Fmi3Status::Fatal);
    // and an unknown log category is refused by a live instance
    let f = instantiate("categories", false, 371);
    let cats = [CString::new("logNoSuchThing").unwrap()];
    let ptrs: Vec<Fmi3String> = cats.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(
        unsafe { fmi3SetDebugLogging(f.0, true, 1, ptrs.as_ptr()) },
        Fmi3Status::Error
    );
    assert!(messages_contain(
        371,
        Fmi3Status::Error,
        "unknown log category `logNoSuchThing`"
    ));
}

#[test]
fn distributed_loads_are_arrays_with_their_start_values() {
    let res = resources("dload", false);
    let text =
        model_text(false) + "\n[[distributed_load]]\nname = \"w\"\nforce = [0.0, 0.5, -1.0]\n";
    std::fs::write(res.join("model.toml"), text).unwrap();
    let (layout, table) = layout(&res);
    for (name, start) in [("w.f", [0.0, 0.5, -1.0]), ("w.m", [0.0; 3])] {
        let v = layout.variables.iter().find(|v| v.name == name).unwrap();
        assert!(v.is_array, "{name}");
        let starts: Vec<f64> = v
            .members
            .iter()
            .map(|&k| table.variables[k].start.unwrap())
            .collect();
        assert_eq!(starts, start, "{name}");
    }
    let xml = beamfmu::export::model_description3(&table);
    assert!(
        xml.contains("description=\"w: distributed force per unit length along i1 to i3"),
        "{xml}"
    );
    assert!(xml.contains("start=\"0 0.5 -1\""));
}

/// What the tests' `intermediateUpdate` callback ([`on_update`]) sees and does, per
/// `instanceEnvironment`.
#[derive(Default)]
struct Updates {
    /// The instance the callback reads from.
    instance: usize,
    /// The outputs it reads at every update (value references, elements).
    refs: Vec<u32>,
    n: usize,
    /// Per update: the time, the flags (setRequested, getAllowed, stepFinished,
    /// canReturnEarly), the status of fmi3GetFloat64 and the outputs read.
    seen: Vec<(f64, [bool; 4], Fmi3Status, Vec<f64>)>,
    /// Ask for an early return at the first update at or after `.0`, with
    /// earlyReturnTime `.1`.
    request: Option<(f64, f64)>,
    /// Try the calls Intermediate Update Mode refuses (statuses in `probes`).
    probe: bool,
    probes: Vec<(&'static str, Fmi3Status)>,
}

static UPDATES: Mutex<Vec<(usize, Updates)>> = Mutex::new(Vec::new());

fn with_updates<T>(env: usize, f: impl FnOnce(&mut Updates) -> T) -> T {
    let mut all = UPDATES.lock().unwrap_or_else(|e| e.into_inner());
    if !all.iter().any(|(e, _)| *e == env) {
        all.push((env, Updates::default()));
    }
    f(&mut all.iter_mut().find(|(e, _)| *e == env).unwrap().1)
}

/// The calls Intermediate Update Mode must refuse, made from inside the callback.
unsafe fn probe(f: Fmi3Instance) -> Vec<(&'static str, Fmi3Status)> {
    let (mut b1, mut b2, mut b3, mut last) = (false, false, false, 0.0);
    let mut v = [0.0; 3];
    let mut state: Fmi3FmuState = std::ptr::null_mut();
    let force = [0.0, 0.0, -1.0];
    let statuses = unsafe {
        vec![
            (
                "fmi3DoStep",
                fmi3DoStep(f, 0.0, 1e-3, false, &mut b1, &mut b2, &mut b3, &mut last),
            ),
            (
                "fmi3SetFloat64",
                fmi3SetFloat64(f, [TIP_F].as_ptr(), 1, force.as_ptr(), 3),
            ),
            (
                "fmi3GetFloat64 of an input",
                fmi3GetFloat64(f, [TIP_F].as_ptr(), 1, v.as_mut_ptr(), 3),
            ),
            (
                "fmi3GetFloat64 of time",
                fmi3GetFloat64(f, [0].as_ptr(), 1, v.as_mut_ptr(), 1),
            ),
            (
                "fmi3GetFloat64 with a wrong nValues",
                fmi3GetFloat64(f, [TIP_U].as_ptr(), 1, v.as_mut_ptr(), 2),
            ),
            ("fmi3GetFMUState", fmi3GetFMUState(f, &mut state)),
            ("fmi3Terminate", fmi3Terminate(f)),
            ("fmi3Reset", fmi3Reset(f)),
            ("fmi3EnterEventMode", fmi3EnterEventMode(f)),
            (
                "fmi3SetInt32",
                fmi3SetInt32(f, [1].as_ptr(), 1, [0].as_ptr(), 1),
            ),
        ]
    };
    // fmi3FreeInstance inside the callback is ignored: the step goes on
    unsafe { fmi3FreeInstance(f) };
    statuses
}

unsafe extern "C" fn on_update(
    env: Fmi3InstanceEnvironment,
    t: Fmi3Float64,
    set_requested: Fmi3Boolean,
    get_allowed: Fmi3Boolean,
    step_finished: Fmi3Boolean,
    can_return_early: Fmi3Boolean,
    early_return_requested: *mut Fmi3Boolean,
    early_return_time: *mut Fmi3Float64,
) {
    let env = env as usize;
    let (f, refs, n, probing) = with_updates(env, |u| (u.instance, u.refs.clone(), u.n, u.probe));
    let f = f as Fmi3Instance;
    let mut v = vec![f64::NAN; n];
    let s = unsafe { fmi3GetFloat64(f, refs.as_ptr(), refs.len(), v.as_mut_ptr(), n) };
    let probes = if probing {
        unsafe { probe(f) }
    } else {
        Vec::new()
    };
    with_updates(env, |u| {
        let flags = [set_requested, get_allowed, step_finished, can_return_early];
        u.seen.push((t, flags, s, v));
        u.probes.extend(probes);
        if let Some((from, at)) = u.request {
            if t >= from - 1e-12 {
                unsafe {
                    *early_return_requested = true;
                    *early_return_time = at;
                }
                u.request = None;
            }
        }
    });
}

/// The dynamic cantilever with the callback [`on_update`] reading every output, as
/// `instanceEnvironment` `env`, initialized.
fn observed(dir: &str, env: usize, early_return_allowed: bool) -> Fmu {
    observed_in(&resources(dir, true), env, early_return_allowed)
}

/// [`resources`] of the dynamic bar under error control (`adaptive = true`, tolerance 1e-6,
/// first step and communication grid `dt` = 1 ms).
fn adaptive_resources(dir: &str) -> PathBuf {
    let res = resources(dir, true);
    let text = model_text(true)
        .replace(
            "analysis = \"dynamic\"",
            "analysis = \"dynamic\"\nadaptive = true",
        )
        .replace("tolerance = 1.0e-9", "tolerance = 1.0e-6");
    assert!(text.contains("adaptive = true"));
    std::fs::write(res.join("model.toml"), text).unwrap();
    res
}

/// [`observed`] with the model of `res`.
fn observed_in(res: &Path, env: usize, early_return_allowed: bool) -> Fmu {
    let res = res.to_path_buf();
    let name = CString::new("fmi3 observed").unwrap();
    let token = CString::new(token(&res)).unwrap();
    let path = CString::new(format!("{}/", res.display())).unwrap();
    let (refs, n) = outputs(&res);
    let i = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            early_return_allowed,
            refs.as_ptr(),
            refs.len(),
            env as Fmi3InstanceEnvironment,
            Some(log_message),
            Some(on_update),
        )
    };
    assert!(!i.is_null(), "{:?}", log_for(env));
    with_updates(env, |u| {
        u.instance = i as usize;
        u.refs = refs;
        u.n = n;
    });
    let f = Fmu(i);
    init(&f);
    f
}

/// fmi3DoStep returning (status, earlyReturn, lastSuccessfulTime).
fn step_early(f: &Fmu, t: f64, h: f64) -> (Fmi3Status, bool, f64) {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    let s = unsafe {
        fmi3DoStep(
            f.0,
            t,
            h,
            false,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    assert!(!event && !terminate, "no events");
    (s, early, last)
}

fn seen_times(env: usize) -> Vec<f64> {
    with_updates(env, |u| u.seen.iter().map(|s| s.0).collect())
}

/// A plain instance stepped through `points` (communication points from 0), with every
/// output after each step.
fn reference_run(dir: &str, env: usize, points: &[f64]) -> Vec<Vec<f64>> {
    let res = resources(dir, true);
    let f = instantiate_with(&res, &token(&res), env, false).unwrap();
    init(&f);
    let refs = outputs(&res);
    let mut t = 0.0;
    points
        .iter()
        .map(|&p| {
            assert_eq!(step(&f, t, p - t), (Fmi3Status::Ok, p));
            t = p;
            get_n(&f, &refs.0, refs.1).1
        })
        .collect()
}

#[test]
fn intermediate_updates_come_at_every_internal_step_with_that_steps_outputs() {
    let env = 401;
    let f = observed("observed", env, false);
    // a request without earlyReturnAllowed is ignored
    with_updates(env, |u| u.request = Some((2e-3, 2e-3)));
    assert_eq!(step_early(&f, 0.0, 5e-3), (Fmi3Status::Ok, false, 5e-3));
    assert_eq!(step_early(&f, 5e-3, 3e-3), (Fmi3Status::Ok, false, 8e-3));
    // dt = 1 ms: the grid times, exactly in the first step (from 0)
    let times = seen_times(env);
    assert_eq!(times.len(), 8, "{times:?}");
    for (k, t) in times.iter().enumerate() {
        let grid = (k + 1) as f64 * 1e-3;
        if k < 5 {
            assert_eq!(*t, grid, "update {k}");
        } else {
            assert!((t - grid).abs() <= 1e-15, "update {k}: {t} vs {grid}");
        }
    }
    let reference = reference_run(
        "observed ref",
        402,
        &[1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3],
    );
    with_updates(env, |u| {
        for (k, (_, flags, status, values)) in u.seen.iter().enumerate() {
            assert_eq!(*flags, [false, true, true, false], "update {k}");
            assert_eq!(*status, Fmi3Status::Ok, "update {k}");
            // equal to a run with communication points at the internal steps
            assert!(max_difference(values, &reference[k]) <= 1e-12, "update {k}");
            assert_eq!(bits(values), bits(&reference[k]), "update {k}");
        }
        let tip = &u.seen[7].3[..3];
        assert!(tip[2] < -1e-6, "the tip moves down under its load: {tip:?}");
    });
    // and the observed steps end where plain ones do, bit for bit
    let refs = outputs(&resources("observed", true));
    assert_eq!(bits(&get_n(&f, &refs.0, refs.1).1), bits(&reference[7]));
    // off the grid: ⌈2.5 − 10⁻⁹⌉ = 3 equal internal steps of 2.5/3 ms
    assert_eq!(
        step_early(&f, 8e-3, 2.5e-3),
        (Fmi3Status::Ok, false, 10.5e-3)
    );
    let times = seen_times(env);
    assert_eq!(times.len(), 11);
    for (j, t) in times[8..].iter().enumerate() {
        let expected = 8e-3 + (j + 1) as f64 * 2.5e-3 / 3.0;
        assert!((t - expected).abs() <= 1e-15, "{t} vs {expected}");
    }
    let off_grid = reference_run(
        "observed ref 2",
        403,
        &[5e-3, 8e-3, 8e-3 + 2.5e-3 / 3.0, 8e-3 + 5e-3 / 3.0, 10.5e-3],
    );
    with_updates(env, |u| {
        for j in 0..3 {
            assert!(max_difference(&u.seen[8 + j].3, &off_grid[2 + j]) <= 1e-12);
        }
    });
    let last = get_n(&f, &refs.0, refs.1).1;
    let plain = reference_run("observed ref 3", 404, &[5e-3, 8e-3, 10.5e-3]);
    assert!(max_difference(&last, &plain[2]) <= 1e-12);
}

#[test]
fn an_early_return_stops_at_the_internal_step_and_continues_like_a_communication_point() {
    let refs = outputs(&resources("early", true));
    // at an internal step: the FMU returns there
    let env = 411;
    let f = observed("early", env, true);
    with_updates(env, |u| u.request = Some((3e-3, 3e-3)));
    assert_eq!(step_early(&f, 0.0, 10e-3), (Fmi3Status::Ok, true, 3e-3));
    assert_eq!(seen_times(env), vec![1e-3, 2e-3, 3e-3]);
    with_updates(env, |u| {
        assert!(u.seen.iter().all(|s| s.1 == [false, true, true, true]))
    });
    assert_eq!(get_n(&f, &[0], 1), (Fmi3Status::Ok, vec![3e-3]), "time");
    // the next step starts at lastSuccessfulTime
    assert_eq!(step_early(&f, 0.0, 10e-3).0, Fmi3Status::Error);
    assert!(messages_contain(
        env,
        Fmi3Status::Error,
        "currentCommunicationPoint 0 is not the FMU's time 0.003"
    ));
    assert_eq!(step_early(&f, 3e-3, 7e-3), (Fmi3Status::Ok, false, 10e-3));
    assert_eq!(seen_times(env).len(), 10, "no update twice");
    let reference = reference_run("early ref", 412, &[3e-3, 10e-3]);
    assert_eq!(bits(&get_n(&f, &refs.0, refs.1).1), bits(&reference[1]));

    // between internal steps (2.4 ms): at the accepted step before, 2 ms; the importer's
    // own step to 2.4 ms is one shortened internal step
    let env = 413;
    let g = observed("early between", env, true);
    with_updates(env, |u| u.request = Some((2e-3, 2.4e-3)));
    let (t1, t2) = (2e-3, 2e-3 + 0.4e-3);
    assert_eq!(step_early(&g, 0.0, 10e-3), (Fmi3Status::Ok, true, t1));
    assert_eq!(step_early(&g, t1, t2 - t1), (Fmi3Status::Ok, false, t2));
    assert_eq!(seen_times(env), vec![1e-3, t1, t2]);
    let at_t2 = get_n(&g, &refs.0, refs.1).1;
    assert_eq!(
        step_early(&g, t2, 10e-3 - t2),
        (Fmi3Status::Ok, false, 10e-3)
    );
    let reference = reference_run("early between ref", 414, &[t1, t2, 10e-3]);
    assert_eq!(
        bits(&at_t2),
        bits(&reference[1]),
        "one shortened step: bit for bit"
    );
    // then 8 equal steps off the grid, counted again from each: equal to rounding
    for (a, b) in get_n(&g, &refs.0, refs.1).1.iter().zip(&reference[2]) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-9), "{a} vs {b}");
    }

    // earlyReturnTime at the end of the step (or later): no early return
    let env = 415;
    let h = observed("early late", env, true);
    with_updates(env, |u| u.request = Some((1e-3, 5e-3)));
    assert_eq!(step_early(&h, 0.0, 5e-3), (Fmi3Status::Ok, false, 5e-3));
    assert_eq!(seen_times(env).len(), 5);
    // a request at the step's last internal step is no early return either
    with_updates(env, |u| u.request = Some((6e-3, 6e-3)));
    assert_eq!(step_early(&h, 5e-3, 1e-3), (Fmi3Status::Ok, false, 6e-3));
}

#[test]
fn calls_inside_the_callback_other_than_getting_outputs_are_refused() {
    use beamfmu::fmi3::{Func3, Phase3};
    // the state table of Intermediate Update Mode: the getters only
    let all = [
        Func3::FreeInstance,
        Func3::SetDebugLogging,
        Func3::EnterInitializationMode,
        Func3::ExitInitializationMode,
        Func3::Terminate,
        Func3::Reset,
        Func3::Set("fmi3SetFloat64"),
        Func3::FmuState("fmi3GetFMUState"),
        Func3::Derivative("fmi3GetDirectionalDerivative"),
        Func3::DoStep,
        Func3::Unsupported("fmi3EnterEventMode"),
    ];
    for f in all {
        assert!(!f.allowed(Phase3::IntermediateUpdateMode), "{f:?}");
    }
    assert!(Func3::Get("fmi3GetFloat64").allowed(Phase3::IntermediateUpdateMode));
    assert!(Func3::FreeInstance.allowed(Phase3::Fatal));

    let env = 421;
    let f = observed("refused", env, true);
    with_updates(env, |u| u.probe = true);
    assert_eq!(step_early(&f, 0.0, 2e-3), (Fmi3Status::Ok, false, 2e-3));
    let probes = with_updates(env, |u| std::mem::take(&mut u.probes));
    assert_eq!(probes.len(), 20, "ten calls at each of two updates");
    for (what, status) in &probes {
        assert_eq!(*status, Fmi3Status::Error, "{what}");
    }
    for text in [
        "fmi3DoStep: illegal call sequence: not allowed in state Intermediate Update Mode",
        "fmi3SetFloat64: illegal call sequence: not allowed in state Intermediate Update Mode",
        "fmi3FreeInstance: illegal call sequence",
        "fmi3Terminate: illegal call sequence",
        "fmi3GetFloat64: value reference 1 is not an output",
        "fmi3GetFloat64: `time` is not an intermediate variable",
        "fmi3GetFloat64: nValues is 2",
    ] {
        assert!(messages_contain(env, Fmi3Status::Error, text), "{text}");
    }
    // the outputs were read all the same, and the instance goes on (not freed, not stepped
    // twice, no input set)
    with_updates(env, |u| {
        assert!(u.seen.iter().all(|s| s.2 == Fmi3Status::Ok));
        u.probe = false;
    });
    assert_eq!(
        get_n(&f, &[TIP_F], 3),
        (Fmi3Status::Ok, vec![0.0, 0.0, -20.0])
    );
    assert_eq!(step_early(&f, 2e-3, 1e-3), (Fmi3Status::Ok, false, 3e-3));
    assert_eq!(seen_times(env), vec![1e-3, 2e-3, 3e-3]);

    // requiredIntermediateVariables must be outputs
    let res = resources("required", true);
    let (name, tok) = (
        CString::new("r").unwrap(),
        CString::new(token(&res)).unwrap(),
    );
    let path = CString::new(format!("{}/", res.display())).unwrap();
    let i = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            tok.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            true,
            [TIP_U, TIP_F].as_ptr(),
            2,
            422 as Fmi3InstanceEnvironment,
            Some(log_message),
            Some(on_update),
        )
    };
    assert!(i.is_null());
    assert!(messages_contain(
        422,
        Fmi3Status::Error,
        "requiredIntermediateVariables: value reference 1 is not an output"
    ));
}

#[test]
fn a_panic_inside_an_observed_step_is_fatal_and_caught() {
    use std::ops::ControlFlow;
    let messages = Messages3::default();
    let instance = |dir: &str, kind: Box<dyn beamfmu::cosim::ModelKind>, source| {
        initialized_instance(dir, kind, source, &messages)
    };
    // in the model
    let source = ModelSource::from_resources(&resources("observed panic", true)).unwrap();
    let kind = Box::new(Panicking(beamfmu::models::kind_of(&source)));
    let mut i = instance("p", kind, source);
    let (mut last, mut early) = (f64::NAN, false);
    let mut calls = 0;
    let mut observe = |_: f64, _: &[f64]| {
        calls += 1;
        ControlFlow::Continue(())
    };
    let s = i.do_step_observed(0.0, 1e-3, &mut last, &mut early, &mut observe);
    assert_eq!(s, Fmi3Status::Fatal);
    assert_eq!(calls, 0);
    assert!(messages
        .borrow()
        .iter()
        .any(|(s, m)| *s == Fmi3Status::Fatal
            && m.contains("fmi3DoStep: internal error (panic: solver bug under test")));
    // in the observer (the importer's side of the C layer)
    let source = ModelSource::from_resources(&resources("observer panic", true)).unwrap();
    let kind = beamfmu::models::kind_of(&source);
    let mut i = instance("q", kind, source);
    let mut observe = |t: f64, _: &[f64]| -> ControlFlow<()> {
        if t > 1.5e-3 {
            panic!("observer bug under test");
        }
        ControlFlow::Continue(())
    };
    let s = i.do_step_observed(0.0, 3e-3, &mut last, &mut early, &mut observe);
    assert_eq!(s, Fmi3Status::Fatal);
    assert!(messages
        .borrow()
        .iter()
        .any(|(_, m)| m.contains("panic: observer bug under test")));
    assert_eq!(i.reset(), Fmi3Status::Fatal, "poisoned");
}

/// With error control the updates come at the integrator's own accepted steps: more than
/// one in a 10 ms step, increasing, the last at the step's end with the outputs read after
/// it. An early return at the third of them leaves the FMU at that time with the outputs the
/// callback saw there (bit for bit), and the run continued to 10 ms agrees with the
/// uninterrupted one to the tolerance (1e-6; its later step sizes are the controller's).
#[test]
fn with_error_control_the_updates_come_at_the_integrators_own_steps() {
    let env = 431;
    let res = adaptive_resources("adaptive");
    let (refs, n) = outputs(&res);
    let f = observed_in(&res, env, true);
    assert_eq!(step_early(&f, 0.0, 10e-3), (Fmi3Status::Ok, false, 10e-3));
    let times = seen_times(env);
    println!("{} updates, the first at {}", times.len(), times[0]);
    assert!(times.len() > 2, "{times:?}");
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    assert_eq!(*times.last().unwrap(), 10e-3);
    let end = get_n(&f, &refs, n).1;
    with_updates(env, |u| {
        assert_eq!(bits(&u.seen.last().unwrap().3), bits(&end))
    });

    let env = 432;
    let g = observed_in(&adaptive_resources("adaptive early"), env, true);
    with_updates(env, |u| u.request = Some((times[2], times[2])));
    assert_eq!(step_early(&g, 0.0, 10e-3), (Fmi3Status::Ok, true, times[2]));
    let seen = with_updates(env, |u| u.seen[2].3.clone());
    assert_eq!(bits(&get_n(&g, &refs, n).1), bits(&seen));
    assert_eq!(
        step_early(&g, times[2], 10e-3 - times[2]),
        (Fmi3Status::Ok, false, 10e-3)
    );
    let scale = end.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let continued = get_n(&g, &refs, n).1;
    assert!(max_difference(&continued, &end) < 1e-6 * scale);
}
