//! The `beamfmu` command line: `section` output (JSON of the contract, table) and errors.

mod common;

use common::cli::beamfmu;
use serde_json::Value;
use std::path::PathBuf;
use std::process::Output;

const HEADER: &str = r#"
[model]
name = "Cli"

[[material]]
name = "steel"
E = 2.0e11
nu = 0.3
rho = 7850.0
"#;

const RECTANGLE: &str = r#"
[[section]]
name = "plate"
element = "Q8"
rectangle = { width = 0.04, height = 0.01, nx = 8, ny = 2, material = "steel" }
"#;

const GIVEN: &str = r#"
[[section]]
name = "given"
stiffness = [
  [1.0e9, 0.0,   0.0,   0.0,   2.0e5, 0.0],
  [0.0,   3.0e8, 0.0,   0.0,   0.0,   0.0],
  [0.0,   0.0,   3.0e8, 0.0,   0.0,   0.0],
  [0.0,   0.0,   0.0,   50.0,  0.0,   0.0],
  [2.0e5, 0.0,   0.0,   0.0,   80.0,  0.0],
  [0.0,   0.0,   0.0,   0.0,   0.0,   2.0e3],
]
mass = [
  [2.0,  0.0,  0.0,  0.0,  0.02, 0.0],
  [0.0,  2.0,  0.0, -0.02, 0.0,  0.0],
  [0.0,  0.0,  2.0,  0.0,  0.0,  0.0],
  [0.0, -0.02, 0.0,  1e-3, 0.0,  0.0],
  [0.02, 0.0,  0.0,  0.0,  4e-4, 0.0],
  [0.0,  0.0,  0.0,  0.0,  0.0,  6e-4],
]
"#;

/// A model file of its own in the temp directory, removed when dropped.
struct TempModel(PathBuf);

impl TempModel {
    fn new(name: &str, text: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("beamfmu-cli-{}-{name}.toml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        TempModel(path)
    }

    fn path(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for TempModel {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn json_of(output: &Output) -> Value {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn section_json_has_the_contract_keys_and_values() {
    let model = TempModel::new("rect", &format!("{HEADER}{RECTANGLE}"));
    let v = json_of(&beamfmu(&["section", model.path(), "--json"]));
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    let mut expected = [
        "name",
        "stiffness",
        "classical",
        "mass",
        "mass_per_length",
        "area",
        "mass_center",
        "tension_center",
        "shear_center",
    ];
    let mut sorted = keys.clone();
    sorted.sort_unstable();
    expected.sort_unstable();
    assert_eq!(sorted, expected);
    assert_eq!(v["name"], "plate");
    let (w, h, e) = (0.04, 0.01, 2.0e11);
    assert!((number(&v["area"]) - w * h).abs() < 1e-15);
    assert!((number(&v["mass_per_length"]) / (7850.0 * w * h) - 1.0).abs() < 1e-12);
    // a homogeneous isotropic section: EA and EI exact
    assert!((number(&v["stiffness"][0][0]) / (e * w * h) - 1.0).abs() < 1e-9);
    assert!((number(&v["classical"][2][2]) / (e * w * h.powi(3) / 12.0) - 1.0).abs() < 1e-9);
    assert_eq!(v["stiffness"].as_array().unwrap().len(), 6);
    assert_eq!(v["classical"][3].as_array().unwrap().len(), 4);
    assert_eq!(v["mass"][5].as_array().unwrap().len(), 6);
    for centre in ["mass_center", "tension_center", "shear_center"] {
        assert!(number(&v[centre][0]).abs() < 1e-12 && number(&v[centre][1]).abs() < 1e-12);
    }
}

#[test]
fn several_sections_give_an_array_unless_one_is_chosen() {
    let model = TempModel::new("two", &format!("{HEADER}{RECTANGLE}{GIVEN}"));
    let file = model.path();
    let all = json_of(&beamfmu(&["section", file, "--json"]));
    let names: Vec<&str> = all
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["plate", "given"]);

    let given = json_of(&beamfmu(&["section", file, "--section", "given", "--json"]));
    assert!(given["area"].is_null());
    assert_eq!(number(&given["mass_per_length"]), 2.0);
    // mass centre from M*[0][4] = m x3
    assert!((number(&given["mass_center"][1]) - 0.01).abs() < 1e-15);
    // classical: EA and EI2 coupled by 2e5 → the inverse of the compliance block is the block
    assert!((number(&given["classical"][0][2]) - 2.0e5).abs() < 1e-6);
    // tension centre: an axial force at x3 = K[0][4] / K[0][0] bends nothing
    assert!((number(&given["tension_center"][1]) - 2.0e5 / 1.0e9).abs() < 1e-12);

    let table = beamfmu(&["section", file]);
    assert!(table.status.success());
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(
        text.contains("section `plate`") && text.contains("section `given`"),
        "{text}"
    );
    assert!(text.contains("Timoshenko stiffness C*"), "{text}");
}

#[test]
fn errors_name_file_line_and_key_with_status_1() {
    let bad = RECTANGLE.replace("height = 0.01", "height = -0.01");
    let text = format!("{HEADER}{bad}");
    let line = text[..text.find("height = -").unwrap()]
        .matches('\n')
        .count()
        + 1;
    let model = TempModel::new("bad", &text);
    let file = model.path();
    let out = beamfmu(&["section", file]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains(&format!(
            "{file}:{line}: section[1].rectangle.height: must be > 0"
        )),
        "{stderr}"
    );

    let model = TempModel::new("ok", &format!("{HEADER}{RECTANGLE}"));
    let file = model.path();
    let out = beamfmu(&["section", file, "--section", "nope"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("known: plate"));

    for command in [
        vec!["static", file],
        vec!["simulate", file],
        vec!["export", file, "-o", "x.fmu"],
    ] {
        let out = beamfmu(&command);
        assert_eq!(out.status.code(), Some(1), "{command:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("has no [beam] table"));
    }
    let out = beamfmu(&["section", "/nonexistent/model.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/model.toml"));
}

#[test]
fn static_command_writes_the_load_path_as_csv() {
    // roll-up (tests/models/rollup.toml, λ = 1): the tip returns to the root, θ3 reads 2π
    let (header, rows) = csv_of(&["static", "tests/models/rollup.toml", "--steps", "20"]);
    assert_eq!(header[0], "load_factor");
    assert_eq!(&header[1..4], ["tip.u[1]", "tip.u[2]", "tip.u[3]"]);
    let has = |name: &str| header.iter().any(|h| h == name);
    assert!(has("tip.theta[3]") && has("tip.q[4]") && has("tip.x[1]"));
    assert_eq!(rows.len(), 21);
    let last = rows.last().expect("rows");
    let col = |name: &str| header.iter().position(|h| h == name).expect("column");
    assert!((last[0] - 1.0).abs() < 1e-12);
    assert!((last[col("tip.u[1]")] + 10.0).abs() < 1e-5);
    assert!((last[col("tip.theta[3]")] - 2.0 * std::f64::consts::PI).abs() < 1e-6);
}

#[test]
fn static_arc_length_path_stops_at_lambda_max() {
    // the roll-up again, along the arc-length path (121 steps to λ = 1, 180 to 1.5): it
    // lands on λ = 1 by default and on --lambda-max when given (1.5: θ3 = 3π)
    let args = [
        "static",
        "tests/models/rollup.toml",
        "--arc-length",
        "--steps",
        "400",
    ];
    let (_, to_one) = csv_of(&args);
    let (header, rows) = csv_of(&[&args[..], &["--lambda-max", "1.5"]].concat());
    let col = |name: &str| header.iter().position(|h| h == name).expect("column");
    assert!((to_one.last().expect("rows")[0] - 1.0).abs() < 1e-12);
    let last = rows.last().expect("rows");
    assert!((last[0] - 1.5).abs() < 1e-12, "λ at the end {}", last[0]);
    assert!((last[col("tip.theta[3]")] - 3.0 * std::f64::consts::PI).abs() < 1e-6);
    assert!(rows.iter().all(|r| r[0] <= 1.5 + 1e-12));
    // only with --arc-length
    let out = beamfmu(&["static", "tests/models/rollup.toml", "--lambda-max", "2"]);
    assert_eq!(out.status.code(), Some(2), "clap's usage error");
}

/// Runs `beamfmu ARGS --out FILE` and returns the CSV's header and rows.
fn csv_of(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = std::env::temp_dir().join(format!("beamfmu-csv-{}-{k}.csv", std::process::id()));
    let mut all = args.to_vec();
    all.extend(["--out", out.to_str().expect("utf-8 path")]);
    let status = beamfmu(&all);
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let text = std::fs::read_to_string(&out).expect("csv written");
    let _ = std::fs::remove_file(&out);
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    (header, rows)
}

#[test]
fn static_and_simulate_csv_have_the_reactions_of_named_supports() {
    // the static cantilever (tip load (0, 0, −20) N on 1 m): root.F[3] = λ · 20 N,
    // root.M[2] ≈ −λ · 20 N·m (−x_tip × F, x_tip ≈ (1, 0, −0.02))
    let (header, rows) = csv_of(&["static", "tests/models/fmu_static.toml", "--steps", "2"]);
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    for (row, lambda) in rows.iter().zip([0.0, 0.5, 1.0]) {
        assert!((row[0] - lambda).abs() < 1e-12);
        assert!(
            (row[col("root.F[3]")] - 20.0 * lambda).abs() < 1e-7,
            "{row:?}"
        );
        assert!(
            (row[col("root.M[2]")] + 20.0 * lambda).abs() < 0.01 * 20.0,
            "{row:?}"
        );
    }
    let (header, rows) = csv_of(&[
        "simulate",
        "fmu/LayeredCantilever/model.toml",
        "--t-end",
        "2e-5",
        "--interval",
        "1e-5",
    ]);
    let reactions: Vec<String> = ["F", "M"]
        .iter()
        .flat_map(|q| (1..=3).map(move |i| format!("root.{q}[{i}]")))
        .collect();
    assert_eq!(header[header.len() - 6..], reactions[..]);
    assert_eq!(rows.len(), 3);
    // a static model file without dt: simulate says so and names the two ways out; with
    // --dt it integrates
    let text = std::fs::read_to_string("tests/models/fmu_static.toml").expect("model");
    assert!(text.contains("\ndt = 0.01\n"));
    let model = TempModel::new("static_no_dt", &text.replace("\ndt = 0.01\n", "\n"));
    let out = beamfmu(&["simulate", model.path(), "--t-end", "1e-4"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("this static model")
            && stderr.contains("--dt")
            && stderr.contains("beamfmu static"),
        "{stderr}"
    );
    let (_, rows) = csv_of(&[
        "simulate",
        model.path(),
        "--t-end",
        "2e-4",
        "--dt",
        "1e-4",
        "--interval",
        "1e-4",
    ]);
    assert_eq!(rows.len(), 3);
}

#[test]
fn export_writes_an_fmu_with_the_model_and_its_description() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/fmu_static.toml");
    let dir = std::env::temp_dir().join(format!("beamfmu export {}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fmu = dir.join("StaticCantilever.fmu");
    let xml = dir.join("md.xml");
    // the cdylib if cargo built it beside the executable; the archive is all that is checked
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_beamfmu"));
    let lib = exe.with_file_name("libbeamfmu.so");
    let binary = if lib.is_file() { lib } else { exe };
    let out = beamfmu(&[
        "export",
        model,
        "-o",
        fmu.to_str().unwrap(),
        "--xml",
        xml.to_str().unwrap(),
        "--binary",
        binary.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&fmu).unwrap();
    assert_eq!(&bytes[..2], b"PK");
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(text.contains("modelIdentifier=\"StaticCantilever\""));
    assert!(text.contains("name=\"tip.F[3]\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn variables_prints_the_kept_page_and_controller_errors_are_located() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = beamfmu(&["variables", &format!("{root}/fmu/PidController/model.toml")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let kept = std::fs::read_to_string(format!("{root}/docs/variables/PidController.md")).unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout), kept);
    // a controller model file with a bad key: file, line and key on stderr
    let dir = std::env::temp_dir().join(format!("beamfmu variables {}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("pid.toml");
    std::fs::write(
        &bad,
        "[model]\nname = \"P\"\n\n[controller]\nkp = 1.0\nactuation_min = 1.0\nactuation_max = 0.5\n",
    )
    .unwrap();
    let out = beamfmu(&["export", bad.to_str().unwrap(), "-o", "x.fmu"]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("pid.toml:7: controller.actuation_max: must be > actuation_min = 1"),
        "{err}"
    );
}

/// `static --stats` prints the path's counts on stderr as `name: value` lines: 10 load steps
/// for the default `--steps`, at least one Newton iteration per step, one residual-and-tangent
/// evaluation per iteration at least (the check of convergence evaluates once more).
#[test]
fn static_stats_report_the_path_counts() {
    let out = beamfmu(&[
        "static",
        "fmu/CircularArch/model.toml",
        "--stats",
        "--out",
        &std::env::temp_dir()
            .join("beamfmu_static_stats.csv")
            .to_string_lossy(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    let value = |name: &str| -> f64 {
        err.lines()
            .find_map(|l| l.strip_prefix(&format!("{name}: ")))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("no `{name}` in {err}"))
    };
    assert_eq!(value("load steps"), 10.0);
    let iterations = value("newton iterations");
    assert!(iterations >= 10.0, "{err}");
    assert!(
        value("residual and tangent evaluations") >= iterations,
        "{err}"
    );
    assert!(
        value("time total (s)") >= value("time residual and tangent (s)"),
        "{err}"
    );
}
