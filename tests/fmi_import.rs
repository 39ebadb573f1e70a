//! A Rust importer: the `fmi` crate (crates.io, FMI 2.0 Co-Simulation) loads the layered
//! cantilever FMU, packaged here from the model file and the crate's cdylib built for this
//! test run (no prior script needed), and steps it; the outputs equal those of
//! `Simulation` run in-process with the same communication steps to 1e-10 relative, through
//! an input change; the reactions' directional derivatives equal the in-process Jacobian.

use beamfmu::model;
use beamfmu::simulation::Simulation;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use std::path::{Path, PathBuf};

/// The cdylib of this crate, built by `cargo test` with the test binaries: target/<profile>/
/// holds it (and deps/ a copy), the test binary runs from target/<profile>/deps/.
fn cdylib() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let name = format!(
        "{}beamfmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    [deps.join(&name), deps.parent().unwrap().join(&name)]
        .into_iter()
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("no {name} next to {}", exe.display()))
}

/// Relative deviation of `a` from `b`, per output scaled by its largest magnitude over the
/// run (outputs that stay 0 use 1).
fn worst_deviation(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let n = b[0].len();
    let scale: Vec<f64> = (0..n)
        .map(|k| {
            let m = b.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
            if m > 0.0 {
                m
            } else {
                1.0
            }
        })
        .collect();
    a.iter()
        .zip(b)
        .flat_map(|(ra, rb)| {
            ra.iter()
                .zip(rb)
                .zip(&scale)
                .map(|((x, y), s)| (x - y).abs() / s)
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_fmi_crate_runs_the_fmu_like_the_simulation_in_process() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model_file = root.join("fmu/LayeredCantilever/model.toml");
    let fmu = std::env::temp_dir().join(format!(
        "beamfmu-import-{}/LayeredCantilever.fmu",
        std::process::id()
    ));
    std::fs::create_dir_all(fmu.parent().unwrap()).unwrap();
    beamfmu::export::export(&model_file, &cdylib(), &fmu).unwrap();

    let import: Fmi2Import = fmi::import::from_path(&fmu).unwrap();
    let md = import.model_description();
    let vr = |name: &str| md.model_variable_by_name(name).unwrap().value_reference;
    let model = model::load(&model_file).unwrap();
    let mut sim = Simulation::from_model(&model).unwrap();
    let outputs: Vec<u32> = sim.output_names().iter().map(|n| vr(n)).collect();
    let inputs: Vec<u32> = sim.input_names().iter().map(|n| vr(n)).collect();
    let f3 = vr("tip.F[3]");

    // a GUID mismatch fails here: the cdylib is of other sources than this test (a
    // CARGO_TARGET_DIR shared by several checkouts holds only the last one built)
    let mut inst = import
        .instantiate_cs("importer", false, false)
        .unwrap_or_else(|e| {
            panic!(
                "the fmi crate cannot instantiate the FMU ({e}); is {} built from these \
                 sources?",
                cdylib().display()
            )
        });
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();

    // 2 ms in communication steps of 0.1 ms (10 internal steps each); the tip load drops to
    // half at t = 1 ms in both runs
    let h = 1e-4;
    let (mut got, mut expected) = (Vec::new(), Vec::new());
    for k in 0..20 {
        if k == 10 {
            Common::set_real(&mut inst, &[f3], &[44.5e3]).unwrap();
            let i = sim
                .input_names()
                .iter()
                .position(|n| n == "tip.F[3]")
                .unwrap();
            sim.set_input(i, 44.5e3);
        }
        inst.do_step(k as f64 * h, h, true).unwrap();
        sim.advance(h).unwrap();
        let mut values = vec![0.0; outputs.len()];
        Common::get_real(&mut inst, &outputs, &mut values).unwrap();
        got.push(values);
        expected.push(sim.outputs().to_vec());
    }
    let worst = worst_deviation(&got, &expected);
    println!("worst relative deviation from Simulation over 2 ms: {worst:.3e}");
    assert!(worst <= 1e-10, "{worst}");
    // it moved: the tip deflects by several cm
    let u3 = sim
        .output_names()
        .iter()
        .position(|n| n == "tip.u[3]")
        .unwrap();
    assert!(got.iter().map(|r| r[u3]).fold(0.0, f64::max) > 0.03);

    // directional derivatives of the six reactions along each input (the fmi crate wants as
    // many knowns as unknowns): the in-process Jacobian
    let reactions: Vec<u32> = ["F", "M"]
        .iter()
        .flat_map(|q| (1..=3).map(move |i| format!("root.{q}[{i}]")))
        .map(|n| vr(&n))
        .collect();
    let j = sim.output_input_jacobian().unwrap();
    for c in 0..inputs.len() {
        let mut seed = vec![0.0; inputs.len()];
        seed[c] = 1.0;
        let mut d = vec![0.0; reactions.len()];
        Common::get_directional_derivative(&inst, &reactions, &inputs, &seed, &mut d).unwrap();
        for (r, v) in reactions.iter().zip(&d) {
            let row = outputs.iter().position(|o| o == r).unwrap();
            let reference = j[(row, c)];
            assert!(
                (v - reference).abs() <= 1e-10 * reference.abs().max(1e-6),
                "∂{r}/∂{c}: {v} vs {reference}"
            );
        }
    }
    Common::terminate(&mut inst).unwrap();
    drop(inst);
    let _ = std::fs::remove_dir_all(fmu.parent().unwrap());
}
