//! Pictures: `simulate`/`static --vtk DIR` (ParaView series) and `section --plot FILE`.
//! The files are parsed with quick-xml and checked against the model (counts of points and
//! cells, times, the section's size) and against the CSV of the same run (tip displacement,
//! strain points placed on the drawn outline).

mod common;

use common::cli::beamfmu;
use quick_xml::events::Event;
use quick_xml::Reader;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Output;

/// The shipped cantilever (paper example 1), with strain points on the section's outline.
/// Two at s = 0.2286 m: element 3 of 5 (0.1016 m each), ξ = −1/2, a station of the drawing
/// with 4 subdivisions per element; `bottom` is a mid-side node of the bottom face
/// (x2 = −12.7 + 5 · 25.4/16 mm), `side` the corner node at mid-height of the +x2 face. One,
/// `root`, at the top +x2 corner of the clamped end (s = 0, the first station).
fn cantilever_with_outline_points() -> String {
    let shipped = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/LayeredCantilever/model.toml"),
    )
    .unwrap();
    shipped.replace(
        "[solver]",
        "[[strain_point]]\nname = \"bottom\"\ns = 0.2286\nx2 = -0.0047625\nx3 = -0.0254\n\n\
         [[strain_point]]\nname = \"side\"\ns = 0.2286\nx2 = 0.0127\nx3 = 0.0\n\n\
         [[strain_point]]\nname = \"root\"\ns = 0.0\nx2 = 0.0127\nx3 = 0.0254\n\n[solver]",
    )
}

/// A scratch directory, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("beamfmu-viz-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, text: &str) -> String {
        let p = self.file(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn ok(output: Output) -> Output {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn failure(output: Output) -> String {
    assert!(!output.status.success());
    String::from_utf8(output.stderr).unwrap()
}

/// An XML element: name, attributes, text content (elements in document order).
#[derive(Debug)]
struct Element {
    name: String,
    attributes: HashMap<String, String>,
    text: String,
}

fn parse_xml(text: &str) -> Vec<Element> {
    let element = |e: &quick_xml::events::BytesStart| Element {
        name: String::from_utf8(e.name().as_ref().to_vec()).unwrap(),
        attributes: e
            .attributes()
            .map(|a| {
                let a = a.unwrap();
                (
                    String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                    quick_xml::escape::unescape(std::str::from_utf8(&a.value).unwrap())
                        .unwrap()
                        .into_owned(),
                )
            })
            .collect(),
        text: String::new(),
    };
    let mut reader = Reader::from_str(text);
    let mut out: Vec<Element> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => {
                out.push(element(&e));
                open.push(out.len() - 1);
            }
            Event::Empty(e) => out.push(element(&e)),
            Event::Text(t) => {
                if let Some(&i) = open.last() {
                    out[i].text.push_str(&t.decode().unwrap());
                }
            }
            Event::End(_) => {
                open.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// The elements named `name`.
fn named<'a>(doc: &'a [Element], name: &str) -> Vec<&'a Element> {
    doc.iter().filter(|e| e.name == name).collect()
}

/// A .vtu frame: counts and the data arrays by name.
struct Frame {
    points: usize,
    cells: usize,
    arrays: HashMap<String, Vec<f64>>,
}

fn read_vtu(path: &Path) -> Frame {
    let doc = parse_xml(&std::fs::read_to_string(path).unwrap());
    let piece = named(&doc, "Piece")[0];
    let count = |k: &str| piece.attributes[k].parse::<usize>().unwrap();
    let arrays = named(&doc, "DataArray")
        .iter()
        .map(|a| {
            let values = a
                .text
                .split_whitespace()
                .map(|v| v.parse::<f64>().unwrap())
                .collect();
            (a.attributes["Name"].clone(), values)
        })
        .collect();
    Frame {
        points: count("NumberOfPoints"),
        cells: count("NumberOfCells"),
        arrays,
    }
}

/// The .pvd index: (time, file) per frame.
fn read_pvd(path: &Path) -> Vec<(f64, PathBuf)> {
    let doc = parse_xml(&std::fs::read_to_string(path).unwrap());
    named(&doc, "DataSet")
        .iter()
        .map(|d| {
            (
                d.attributes["timestep"].parse().unwrap(),
                path.with_file_name(&d.attributes["file"]),
            )
        })
        .collect()
}

/// A CSV file: header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// 8 × 24 Q8 elements: 2 (8 + 24) corner and as many mid-side nodes on the outline.
const RING: usize = 128;
/// 5 elements × 4 subdivisions, ends shared.
const STATIONS: usize = 21;

/// Index of the drawn point whose undeformed position (position − displacement) is nearest
/// to `x`, and its distance.
fn nearest(frame: &Frame, x: [f64; 3]) -> (usize, f64) {
    let (p, u) = (&frame.arrays["position"], &frame.arrays["displacement"]);
    (0..frame.points)
        .map(|i| {
            let d: f64 = (0..3)
                .map(|k| (p[3 * i + k] - u[3 * i + k] - x[k]).powi(2))
                .sum();
            (i, d.sqrt())
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn simulate_vtk_series_matches_the_model_and_the_csv() {
    let dir = Scratch::new("simulate");
    let model = dir.write("model.toml", &cantilever_with_outline_points());
    let vtk = dir.file("vtk");
    let csv = dir.file("out.csv");
    for field in ["eps11", "gamma13"] {
        let out = ok(beamfmu(&[
            "simulate",
            &model,
            "--t-end",
            "1e-4",
            "--interval",
            "2e-5",
            "--out",
            csv.to_str().unwrap(),
            "--vtk",
            vtk.to_str().unwrap(),
            "--vtk-field",
            field,
        ]));
        // stderr is not a terminal here: no progress bar; stdout stays empty with --out
        assert!(!String::from_utf8_lossy(&out.stderr).contains('\r'));
        assert!(out.stdout.is_empty());
        let (header, rows) = read_csv(&csv);
        let frames = read_pvd(&vtk.join("LayeredCantilever.pvd"));
        assert_eq!(frames.len(), rows.len());
        assert_eq!(frames.len(), 6);
        let tip_u = column(&header, "tip.u[1]");
        let probes: &[(&str, [f64; 3])] = match field {
            "eps11" => &[
                ("bottom", [0.2286, -0.0047625, -0.0254]),
                ("root", [0.0, 0.0127, 0.0254]),
            ],
            _ => &[("side", [0.2286, 0.0127, 0.0])],
        };
        for (k, ((t, file), row)) in frames.iter().zip(&rows).enumerate() {
            // the requested output times, as in the CSV's time column
            assert_eq!(*t, row[0]);
            assert!((t - k as f64 * 2e-5).abs() < 1e-18);
            let f = read_vtu(file);
            assert_eq!(f.points, STATIONS * (RING + 1));
            assert_eq!(f.cells, (STATIONS - 1) * (RING + 1));
            assert_eq!(f.arrays["position"].len(), 3 * f.points);
            assert_eq!(f.arrays["displacement"].len(), 3 * f.points);
            assert_eq!(f.arrays["sectional_loads"].len(), 6 * f.points);
            assert_eq!(f.arrays[field].len(), f.points);
            assert_eq!(f.arrays["types"].len(), f.cells);
            assert_eq!(
                f.arrays["types"].iter().filter(|&&t| t == 9.0).count(),
                (STATIONS - 1) * RING
            );
            assert_eq!(
                f.arrays["connectivity"].len(),
                4 * (STATIONS - 1) * RING + 2 * (STATIONS - 1)
            );
            // the tip: the last reference-line point (after the outline rings)
            let tip = STATIONS * RING + STATIONS - 1;
            for i in 0..3 {
                let vtk_u = f.arrays["displacement"][3 * tip + i];
                assert!((vtk_u - row[tip_u + i]).abs() <= 1e-12, "frame {k}: u[{i}]");
            }
            // the strain points lie on the outline: the drawn field there is their output
            for (probe, x) in probes {
                let strain = row[column(&header, &format!("{probe}.{field}"))];
                let (p, distance) = nearest(&f, *x);
                assert!(distance < 1e-12, "no drawn point at {x:?}: {distance}");
                let drawn = f.arrays[field][p];
                assert!(
                    (drawn - strain).abs() <= 1e-10,
                    "frame {k}, {probe}: {field} {drawn} vs {strain}"
                );
                if k == frames.len() - 1 {
                    // the sudden tip load has bent the beam by now: not a comparison of zeros
                    assert!(row[tip_u + 2] > 1e-4 && strain.abs() > 1e-6, "{row:?}");
                }
            }
        }
        // the undeformed outline at every station is the 25.4 × 50.8 mm rectangle
        let f0 = read_vtu(&frames[0].1);
        let pos = &f0.arrays["position"];
        for j in 0..STATIONS {
            let ring = j * RING..(j + 1) * RING;
            let extent = |k: usize| {
                let v = ring.clone().map(|i| pos[3 * i + k]);
                v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
            };
            assert!(extent(0).abs() < 1e-15, "station {j} not plane");
            assert!((extent(1) - 0.0254).abs() < 1e-15, "width {}", extent(1));
            assert!((extent(2) - 0.0508).abs() < 1e-15, "height {}", extent(2));
            assert!((pos[3 * j * RING] - 0.508 * j as f64 / 20.0).abs() < 1e-15);
        }
    }
}

#[test]
fn static_vtk_of_a_section_given_by_matrices_is_the_reference_line() {
    let dir = Scratch::new("static");
    let model = dir.write(
        "model.toml",
        r#"
[model]
name = "Given"

[[section]]
name = "given"
stiffness = [
  [1.0e9, 0.0,   0.0,   0.0,  0.0,  0.0],
  [0.0,   3.0e8, 0.0,   0.0,  0.0,  0.0],
  [0.0,   0.0,   3.0e8, 0.0,  0.0,  0.0],
  [0.0,   0.0,   0.0,   50.0, 0.0,  0.0],
  [0.0,   0.0,   0.0,   0.0,  80.0, 0.0],
  [0.0,   0.0,   0.0,   0.0,  0.0,  2.0e3],
]
mass = [
  [2.0, 0.0, 0.0, 0.0,  0.0,  0.0],
  [0.0, 2.0, 0.0, 0.0,  0.0,  0.0],
  [0.0, 0.0, 2.0, 0.0,  0.0,  0.0],
  [0.0, 0.0, 0.0, 1e-3, 0.0,  0.0],
  [0.0, 0.0, 0.0, 0.0,  4e-4, 0.0],
  [0.0, 0.0, 0.0, 0.0,  0.0,  6e-4],
]

[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 4
order = 2
section = "given"
x2 = [0.0, 1.0, 0.0]

[[support]]
at = "root"
fix = "clamp"

[[load]]
name = "tip"
at = "tip"
force = [0.0, 0.0, 1.0]

[[sensor]]
name = "tip"
at = "tip"
"#,
    );
    let vtk = dir.file("vtk");
    let csv = dir.file("out.csv");
    ok(beamfmu(&[
        "static",
        &model,
        "--steps",
        "2",
        "--out",
        csv.to_str().unwrap(),
        "--vtk",
        vtk.to_str().unwrap(),
        "--vtk-subdivisions",
        "3",
    ]));
    let (header, rows) = read_csv(&csv);
    let frames = read_pvd(&vtk.join("Given.pvd"));
    assert_eq!(frames.len(), 3);
    let tip_u3 = column(&header, "tip.u[3]");
    for ((lambda, file), row) in frames.iter().zip(&rows) {
        assert_eq!(*lambda, row[0]);
        let f = read_vtu(file);
        // 4 elements × 3 subdivisions: 13 stations on the reference line, 12 segments
        assert_eq!((f.points, f.cells), (13, 12));
        assert!(f.arrays["types"].iter().all(|&t| t == 3.0));
        assert!(!f.arrays.contains_key("eps11"));
        let u3 = f.arrays["displacement"][3 * 12 + 2];
        assert!((u3 - row[tip_u3]).abs() <= 1e-12);
    }
    // small deflection: the tip moves by P L³ / 3EI (+ shear P L / GA) at λ = 1
    let expected = 1.0 / (3.0 * 80.0) + 1.0 / 3.0e8;
    assert!((rows[2][tip_u3] / expected - 1.0).abs() < 1e-3);
}

#[test]
fn vtk_flags_are_checked() {
    let dir = Scratch::new("flags");
    let model = dir.write("model.toml", &cantilever_with_outline_points());
    let vtk = dir.file("vtk");
    let err = failure(beamfmu(&[
        "simulate",
        &model,
        "--t-end",
        "1e-5",
        "--vtk",
        vtk.to_str().unwrap(),
        "--vtk-field",
        "eps13",
    ]));
    assert!(
        err.contains("--vtk-field") && err.contains("gamma13"),
        "{err}"
    );
    let err = failure(beamfmu(&[
        "simulate",
        &model,
        "--vtk",
        vtk.to_str().unwrap(),
        "--vtk-every",
        "0",
    ]));
    assert!(err.contains("--vtk-every"), "{err}");
}

/// A homogeneous 40 × 10 mm steel rectangle of 8 × 2 Q8 elements.
const PLATE: &str = r#"
[model]
name = "Plate"

[[material]]
name = "steel"
E = 2.0e11
nu = 0.3
rho = 7850.0

[[section]]
name = "plate"
element = "Q8"
rectangle = { width = 0.04, height = 0.01, nx = 8, ny = 2, material = "steel" }
"#;

#[test]
fn section_svg_draws_every_element_the_legend_and_the_field() {
    let dir = Scratch::new("svg");
    let model = dir.write("model.toml", PLATE);
    let svg = dir.file("plate.svg");
    let out = ok(beamfmu(&[
        "section",
        &model,
        "--plot",
        svg.to_str().unwrap(),
        "--field",
        "sigma11:M2=1",
    ]));
    assert!(out.stdout.is_empty(), "the plot replaces the table");
    let doc = parse_xml(&std::fs::read_to_string(&svg).unwrap());
    let polygons = named(&doc, "polygon");
    let class = |c: &str| {
        polygons
            .iter()
            .filter(|p| p.attributes.get("class").map(String::as_str) == Some(c))
            .count()
    };
    assert_eq!(class("element"), 16);
    // the field: every element cut into the same number of cells
    assert!(class("cell") >= 16 && class("cell") % 16 == 0);
    let texts: Vec<&str> = named(&doc, "text")
        .iter()
        .map(|t| t.text.as_str())
        .collect();
    for label in ["steel", "mass centre", "tension centre", "shear centre"] {
        assert!(texts.contains(&label), "{label} missing from {texts:?}");
    }
    assert!(texts.iter().any(|t| t.contains("40 × 10 mm")), "{texts:?}");
    // pure bending of a homogeneous section: σ11 = M x3 / I; the outermost cell centres lie
    // at x3 = h/2 − h/(2 ny n) with n = 4 cells per element side (16 elements), so the colour
    // bar's ends are ±M (h/2 − h/16) / I = ±1.3125e6 Pa (3 digits)
    assert!(
        texts.contains(&"1.31e6") && texts.contains(&"−1.31e6"),
        "{texts:?}"
    );
}

#[test]
fn section_png_has_the_svg_size_and_the_material_colours() {
    let dir = Scratch::new("png");
    let model = dir.write("model.toml", PLATE);
    let (svg, png) = (dir.file("plate.svg"), dir.file("plate.png"));
    for file in [&svg, &png] {
        ok(beamfmu(&[
            "section",
            &model,
            "--plot",
            file.to_str().unwrap(),
        ]));
    }
    let doc = parse_xml(&std::fs::read_to_string(&svg).unwrap());
    let root = named(&doc, "svg")[0];
    let size = |k: &str| root.attributes[k].parse::<u32>().unwrap();
    let bytes = std::fs::read(&png).unwrap();
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
    assert_eq!(
        (pixmap.width(), pixmap.height()),
        (size("width"), size("height"))
    );
    // the mesh's fill (the first palette colour, #4e79a7) covers most of the 480 × 120 px
    // drawing; the rest of the picture is mostly white
    let pixels = pixmap.pixels();
    let fill = pixels
        .iter()
        .filter(|p| (p.red(), p.green(), p.blue()) == (0x4e, 0x79, 0xa7))
        .count();
    assert!(fill > 480 * 120 / 2, "{fill} pixels of the material colour");
    let white = pixels
        .iter()
        .filter(|p| p.red() == 255 && p.blue() == 255 && p.green() == 255);
    assert!(white.count() > pixels.len() / 2);
}

#[test]
fn plot_errors_name_the_problem() {
    let dir = Scratch::new("errors");
    let model = dir.write("model.toml", PLATE);
    let txt = dir.file("plate.txt");
    let err = failure(beamfmu(&[
        "section",
        &model,
        "--plot",
        txt.to_str().unwrap(),
    ]));
    assert!(err.contains(".svg or .png"), "{err}");
    let svg = dir.file("plate.svg");
    let err = failure(beamfmu(&[
        "section",
        &model,
        "--plot",
        svg.to_str().unwrap(),
        "--field",
        "gamma13:N7",
    ]));
    assert!(
        err.contains("--field") && err.contains("N1, N2, N3, M1, M2, M3"),
        "{err}"
    );
    let err = failure(beamfmu(&["section", &model, "--field", "gamma13:N3"]));
    assert!(err.contains("--plot"), "{err}");
}
