//! Bounded fuzzing of the readers an FMU runs in fmi2Instantiate, through the library API:
//! mutated TOML of the shipped model files (`model::parse`, `model::parse_controller`) and
//! mutated Gmsh files of tests/data/gmsh (`section::gmsh::read_msh`). None may panic, and
//! every model-file error is located: `file:line: key: message`.
//!
//! `BEAMFMU_FUZZ_CASES=N` sets the cases per file (default 150), `BEAMFMU_FUZZ_SEED` the seed.

mod fuzz;

use beamfmu::model::{self, ModelError};
use beamfmu::section::gmsh::read_msh;
use fuzz::{cases, mutate, seed, Rng};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every shipped model file and the tests' models.
fn model_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["fmu", "tests/models"] {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() && p.join("model.toml").exists() {
                files.push(p.join("model.toml"));
            } else if p.extension().is_some_and(|e| e == "toml") {
                files.push(p);
            }
        }
    }
    files
}

/// Checks `text` as the FMU would: `Ok(true)` if it is refused with a located error,
/// `Ok(false)` if accepted; `Err` describes a finding (a panic, an unlocated error).
fn check_model(text: &str, path: &Path) -> Result<bool, String> {
    let name = path.display().to_string();
    let base = path.parent().unwrap();
    let result = catch_unwind(AssertUnwindSafe(|| {
        if model::is_controller(text) {
            model::parse_controller(text, &name).map(|_| ())
        } else {
            model::parse(text, &name, base).map(|_| ())
        }
    }))
    .map_err(|p| {
        let what = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("panic: {what}")
    })?;
    match result {
        Ok(()) => Ok(false),
        Err(e) => located(&e).map(|()| true),
    }
}

/// `file:line: key: message`, with a line within the file and a key.
fn located(e: &ModelError) -> Result<(), String> {
    let shown = e.to_string();
    match e.line {
        Some(line) if !e.key.is_empty() && line > 0 => {
            let prefix = format!("{}:{line}: {}: ", e.file, e.key);
            if shown.starts_with(&prefix) && !e.message.is_empty() {
                Ok(())
            } else {
                Err(format!("badly formatted error: {shown}"))
            }
        }
        _ => Err(format!("error without a line or key: {shown}")),
    }
}

#[test]
fn mutated_model_files_never_panic_and_every_error_is_located() {
    let n = cases(150);
    let mut rng = Rng::new(seed(1));
    let mut findings = Vec::new();
    let mut refused = 0;
    let files = model_files();
    assert!(files.len() >= 6, "{files:?}");
    for path in &files {
        let original = std::fs::read_to_string(path).unwrap();
        check_model(&original, path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for _ in 0..n {
            let mut text = mutate(&mut rng, &original);
            if rng.chance(0.3) {
                text = mutate(&mut rng, &text);
            }
            match check_model(&text, path) {
                Ok(r) => refused += usize::from(r),
                Err(f) => findings.push((path.clone(), f, text)),
            }
        }
    }
    eprintln!(
        "model-file fuzz: {} cases over {} files, {refused} refused, {} findings",
        n * files.len(),
        files.len(),
        findings.len()
    );
    if let Some((path, f, text)) = findings.first() {
        panic!(
            "{} findings; the first, in a mutation of {}: {f}\n--- text ---\n{text}",
            findings.len(),
            path.display()
        );
    }
}

/// The quoted names of a Gmsh file (its physical groups), as material names.
fn physical_names(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.split('"').nth(1))
        .map(str::to_string)
        .collect()
}

#[test]
fn mutated_gmsh_files_never_panic() {
    let n = cases(150);
    let mut rng = Rng::new(seed(2));
    let dir = root().join("tests/data/gmsh");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "msh"))
        .collect();
    files.sort();
    files.push(root().join("fmu/IBeamCantilever/ibeam.msh"));
    let mut panics = Vec::new();
    let mut refused = 0;
    for path in &files {
        let original = std::fs::read_to_string(path).unwrap();
        let names = physical_names(&original);
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        for _ in 0..n {
            let mut text = mutate(&mut rng, &original);
            if rng.chance(0.3) {
                text = mutate(&mut rng, &text);
            }
            let lines = text.lines().count();
            match catch_unwind(AssertUnwindSafe(|| read_msh(&text, &names))) {
                Ok(Ok(_)) => {}
                Ok(Err(e)) => {
                    refused += 1;
                    if e.line.is_some_and(|l| l == 0 || l > lines + 1) {
                        panics.push((path.clone(), format!("line out of the file: {e}"), text));
                    }
                }
                Err(_) => panics.push((path.clone(), "panic".to_string(), text)),
            }
        }
    }
    eprintln!(
        "Gmsh fuzz: {} cases over {} files, {refused} refused, {} findings",
        n * files.len(),
        files.len(),
        panics.len()
    );
    if let Some((path, what, text)) = panics.first() {
        panic!(
            "{} findings; the first, in a mutation of {}: {what}\n--- text ---\n{text}",
            panics.len(),
            path.display()
        );
    }
}
