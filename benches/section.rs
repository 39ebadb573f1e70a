//! Section-analysis timings: the paper's 192-Q8 four-layer section and sections of
//! about 20 000 elements. Goals: under 3 ms for the 192-Q8 section and under 0.5 s for
//! 20 000 Q8, on one core (best of the runs; the first run, on fresh memory, is printed
//! beside it: an FMU analyses its sections once, at instantiation).
//! Run: `cargo bench --bench section`; `cargo bench --bench section -- Q8 --runs 1` times only
//! the cases whose name contains `Q8`, once each (for `valgrind --tool=callgrind` counts).

use beamfmu::section::generate::{self, Layer};
use beamfmu::section::{analyze, ElementKind, Material, Mesh};
use std::time::Instant;

fn four_layer(nx: usize, per_layer: usize, kind: ElementKind) -> (Mesh, Vec<Material>) {
    let stiff = Material::isotropic("stiff", 1.792637e11, 0.3, 7800.0).expect("material");
    let soft = Material::isotropic("soft", 1.792637e10, 0.3, 7800.0).expect("material");
    let layer = |material| Layer {
        material,
        thickness: 0.0127,
        elements: per_layer,
        angle: 0.0,
    };
    let mesh =
        generate::layered_rectangle(0.0254, nx, &[layer(0), layer(1), layer(1), layer(0)], kind);
    (mesh, vec![stiff, soft])
}

/// Wall times of the first of `runs` analyses (fresh memory: page faults, cold caches) and of
/// the best, in seconds.
fn time(mesh: &Mesh, materials: &[Material], runs: usize) -> (f64, f64) {
    let times: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let t = Instant::now();
            let an = analyze(mesh, materials).expect("analysis");
            std::hint::black_box(an.properties().stiffness[(0, 0)]);
            t.elapsed().as_secs_f64()
        })
        .collect();
    (
        times[0],
        times.iter().copied().fold(f64::INFINITY, f64::min),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs_arg = args
        .iter()
        .position(|a| a == "--runs")
        .and_then(|i| args.get(i + 1))
        .map(|r| r.parse::<usize>().expect("--runs takes a count"));
    // cargo bench passes `--bench`; any other argument that is not `--runs N` filters by name
    let filter: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|&(i, a)| !a.starts_with("--") && (i == 0 || args[i - 1] != "--runs"))
        .map(|(_, a)| a)
        .collect();
    let cases = [
        ("paper 192 Q8 (8 x 24)", 8, 6, ElementKind::Q8, 50),
        ("20 000 Q4 (100 x 200)", 100, 50, ElementKind::Q4, 3),
        ("20 000 Q8 (100 x 200)", 100, 50, ElementKind::Q8, 3),
    ];
    println!(
        "{:<28} {:>9} {:>9} {:>12} {:>12}",
        "section", "elements", "dofs", "best time", "first run"
    );
    for (name, nx, per_layer, kind, runs) in cases {
        if !filter.iter().all(|f| name.contains(f.as_str())) {
            continue;
        }
        let runs = runs_arg.unwrap_or(runs);
        let (mesh, materials) = four_layer(nx, per_layer, kind);
        let (first, best) = time(&mesh, &materials, runs);
        println!(
            "{:<28} {:>9} {:>9} {:>9.3} ms {:>9.3} ms",
            name,
            mesh.elements.len(),
            3 * mesh.nodes.len(),
            1e3 * best,
            1e3 * first
        );
    }
}
