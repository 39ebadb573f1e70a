//! The model file: the contract's example parses into the expected model, and each kind of
//! bad input gives an error naming the file, the line and the key.

use beamfmu::model::{parse, Fixity, ModelError, ReferenceLine, SectionSource, Station};
use std::path::Path;

/// The complete example of docs/model-file.md (the contract's example), verbatim.
const CONTRACT_EXAMPLE: &str = r#"[model]
name = "LayeredCantilever"        # FMU modelIdentifier: letters, digits, _
description = "4-layer cantilever under a tip load"

[[material]]                      # isotropic
name = "stiff"
E = 1.792637e11
nu = 0.3
rho = 7800.0

[[material]]
name = "soft"
E = 1.792637e10
nu = 0.3
rho = 7800.0

[[material]]                      # orthotropic, in the material frame
name = "ply"
E = [1.42e11, 9.8e9, 9.8e9]       # E1, E2, E3
G = [4.8e9, 6.0e9, 6.0e9]         # G23, G13, G12
nu = [0.5, 0.42, 0.42]            # nu23, nu13, nu12
rho = 1600.0

[[section]]                       # a generated layered rectangle
name = "layered"
element = "Q8"                    # "Q4" | "Q8"
rectangle = { width = 0.0254, nx = 8 }          # width along x2
layers = [                                       # listed from bottom (-x3) to top (+x3)
  { material = "stiff", thickness = 0.0127, n = 6, angle = 0.0 },   # angle: ply angle, deg
  { material = "soft",  thickness = 0.0127, n = 6 },
  { material = "soft",  thickness = 0.0127, n = 6 },
  { material = "stiff", thickness = 0.0127, n = 6 },
]
# other ways to give a section:
#   mesh = "section.msh"          # Gmsh mesh; physical group names = material names
#   stiffness = [[...6x6...]]  and  mass = [[...6x6...]]   # properties given directly

[beam]
points = [[0.0, 0.0, 0.0], [0.508, 0.0, 0.0]]   # straight or polyline reference line
# arc = { start = [0,0,0], center = [0,100,0], sweep_deg = 45.0, normal = [0,0,1] }
#   circular arc from `start`, turning about the axis through `center` along `normal`
#   (right-hand rule) by `sweep_deg`
elements = 5
order = 3                         # Lagrange order; 3 = cubic, 4 nodes per element
section = "layered"
x2 = [0.0, 1.0, 0.0]              # direction of the section's x2 axis at the root

[[support]]                       # boundary conditions at "root", "tip" or { s = arc length }
at = "root"
fix = "clamp"                     # "clamp" | "pin" | "hinge" (about axis) | list of dofs

[[load]]                          # each load is an FMU input port
name = "tip"
at = "tip"
force = [0.0, 0.0, 89.0e3]        # start values of the inputs tip.F[1..3]
moment = [0.0, 0.0, 0.0]          # tip.M[1..3]
follower = false                  # dead load in the inertial frame unless true

[[sensor]]                        # each sensor is a set of FMU outputs
name = "tip"
at = "tip"                        # outputs tip.u[1..3], tip.theta[1..3], tip.v[1..3], tip.omega[1..3]

[[strain_point]]                  # 3D strain recovery: outputs p1.eps11 ... p1.gamma12
name = "p1"
s = 0.254                         # arc length along the beam
x2 = -0.0015875
x3 = -0.0111125

[solver]
analysis = "dynamic"              # "dynamic" | "static" (each FMU step solves equilibrium)
integrator = "radau2"             # "radau2" | "radau3"
dt = 1.0e-5                       # internal step; DoStep(h) takes ceil(h/dt) equal sub-steps
tolerance = 1.0e-8
"#;

/// A section given by its matrices, to append to the example.
const DIRECT_SECTION: &str = r#"
[[section]]
name = "given"
stiffness = [
  [1.0e9, 0.0,   0.0,   0.0,   0.0,   0.0],
  [0.0,   3.0e8, 0.0,   0.0,   0.0,   0.0],
  [0.0,   0.0,   3.0e8, 0.0,   0.0,   0.0],
  [0.0,   0.0,   0.0,   50.0,  0.0,   0.0],
  [0.0,   0.0,   0.0,   0.0,   80.0,  0.0],
  [0.0,   0.0,   0.0,   0.0,   0.0,   2.0e3],
]
mass = [
  [2.0, 0.0, 0.0, 0.0,  0.0,  0.0],
  [0.0, 2.0, 0.0, 0.0,  0.0,  0.0],
  [0.0, 0.0, 2.0, 0.0,  0.0,  0.0],
  [0.0, 0.0, 0.0, 1e-3, 0.0,  0.0],
  [0.0, 0.0, 0.0, 0.0,  4e-4, 0.0],
  [0.0, 0.0, 0.0, 0.0,  0.0,  6e-4],
]
"#;

fn parse_text(text: &str) -> Result<beamfmu::model::Model, ModelError> {
    parse(text, "model.toml", Path::new("."))
}

/// The example with the first `from` replaced by `to` (which must occur).
fn edited(from: &str, to: &str) -> String {
    assert!(CONTRACT_EXAMPLE.contains(from), "{from}");
    CONTRACT_EXAMPLE.replacen(from, to, 1)
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in text"));
    text[..at].matches('\n').count() + 1
}

/// Parses `text`, expecting an error at the line of `needle` and at `key`, whose message
/// contains `words`.
fn assert_error(text: &str, needle: &str, key: &str, words: &str) -> ModelError {
    let e = parse_text(text).expect_err("the model should be rejected");
    assert_eq!(e.file, "model.toml");
    assert_eq!(
        (e.line, e.key.as_str()),
        (Some(line_of(text, needle)), key),
        "{e}"
    );
    assert!(e.message.contains(words), "{e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("model.toml:{}: {key}: ", line_of(text, needle))),
        "{shown}"
    );
    e
}

#[test]
fn the_contract_example_parses() {
    let m = parse_text(CONTRACT_EXAMPLE).unwrap();
    assert_eq!(m.name, "LayeredCantilever");
    assert_eq!(m.description, "4-layer cantilever under a tip load");
    let names: Vec<_> = m.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["stiff", "soft", "ply"]);
    assert_eq!(m.materials[2].density, 1600.0);

    assert_eq!(m.sections.len(), 1);
    let (index, section) = m.section("layered").unwrap();
    assert_eq!(index, 0);
    let SectionSource::Mesh { mesh, materials } = &section.source else {
        panic!("a generated section has a mesh");
    };
    assert_eq!(materials.len(), 3);
    assert_eq!(mesh.elements.len(), 8 * 24);
    assert!((mesh.area() - 0.0254 * 0.0508).abs() < 1e-15);
    // bottom layer stiff, second soft
    assert_eq!(mesh.elements[0].material, 0);
    assert_eq!(mesh.elements[8 * 6].material, 1);

    let beam = m.beam.as_ref().unwrap();
    assert_eq!(
        beam.line,
        ReferenceLine::Polyline(vec![[0.0; 3], [0.508, 0.0, 0.0]])
    );
    assert!((beam.line.length() - 0.508).abs() < 1e-15);
    assert_eq!((beam.elements, beam.order, beam.section), (5, 3, 0));
    assert_eq!(beam.x2, [0.0, 1.0, 0.0]);
    assert_eq!(m.supports[0].at, Station::Root);
    assert_eq!(m.supports[0].fix, Fixity::Clamp);
    assert_eq!(m.loads[0].name, "tip");
    assert_eq!(m.loads[0].at, Station::Tip);
    assert_eq!(m.loads[0].force, [0.0, 0.0, 89.0e3]);
    assert!(!m.loads[0].follower);
    assert_eq!(m.sensors[0].name, "tip");
    assert_eq!(m.strain_points[0].section, 0);
    assert_eq!(m.solver.dt, Some(1.0e-5));
    assert_eq!(m.solver.tolerance, 1.0e-8);
}

#[test]
fn a_section_only_file_and_a_direct_section_parse() {
    let header = "[model]\nname = \"S\"\n";
    let m = parse_text(&format!("{header}{DIRECT_SECTION}")).unwrap();
    let SectionSource::Direct { stiffness, mass } = &m.sections[0].source else {
        panic!("given matrices");
    };
    assert_eq!(stiffness[(5, 5)], 2.0e3);
    assert_eq!(mass[(0, 0)], 2.0);
    assert!(m.beam.is_none());
}

#[test]
fn arcs_hinges_dof_lists_and_twist() {
    let text = edited(
        "points = [[0.0, 0.0, 0.0], [0.508, 0.0, 0.0]]",
        "arc = { start = [0,0,0], center = [0,100,0], sweep_deg = 45.0, normal = [0,0,2] }\n\
         twist = { s = [0.0, 10.0], angle_deg = [0.0, 90.0] }",
    )
    .replacen("x2 = [0.0, 1.0, 0.0]", "x2 = [1.0, 1.0, 1.0]", 1)
    .replacen(
        "fix = \"clamp\"",
        "fix = \"hinge\"\naxis = [0.0, 0.0, 3.0]\n\n[[support]]\nat = \"tip\"\nfix = [\"u2\", \"theta1\"]",
        1,
    );
    let m = parse_text(&text).unwrap();
    let beam = m.beam.unwrap();
    assert!((beam.line.length() - 100.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    // x2 loses its component along the root tangent i1
    let s = 0.5_f64.sqrt();
    assert!((beam.x2[1] - s).abs() < 1e-15 && (beam.x2[2] - s).abs() < 1e-15);
    assert!((beam.twist.unwrap().angle[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(
        m.supports[0].fix,
        Fixity::Hinge {
            axis: [0.0, 0.0, 1.0]
        }
    );
    assert_eq!(
        m.supports[1].fix,
        Fixity::Dofs(vec![beamfmu::model::Dof::U2, beamfmu::model::Dof::Theta1])
    );
}

#[test]
fn unknown_material() {
    let text = edited(
        "{ material = \"soft\",  thickness = 0.0127, n = 6 },\n  { material = \"soft\"",
        "{ material = \"soft\",  thickness = 0.0127, n = 6 },\n  { material = \"sfot\"",
    );
    let e = assert_error(
        &text,
        "\"sfot\"",
        "section[1].layers[3].material",
        "unknown material `sfot`",
    );
    assert!(e.message.contains("stiff, soft, ply"), "{e}");
}

#[test]
fn zero_thickness() {
    let text = edited(
        "{ material = \"soft\",  thickness = 0.0127",
        "{ material = \"soft\",  thickness = 0.0",
    );
    assert_error(
        &text,
        "thickness = 0.0,",
        "section[1].layers[2].thickness",
        "must be > 0 and finite, got 0",
    );
}

/// A layer 1e-320 m thick in a 38 mm laminate (found by the model-file fuzzer): its mesh
/// nodes coincide in floating point. Refused by the model check, with the ratio and the
/// limit, instead of reaching the mesh generator; so is a section 1.3e7 times wider than
/// high.
#[test]
fn dimensions_the_section_mesh_cannot_resolve() {
    let text = edited(
        "{ material = \"soft\",  thickness = 0.0127",
        "{ material = \"soft\",  thickness = 1e-320",
    );
    assert_error(
        &text,
        "thickness = 1e-320",
        "section[1].layers[2].thickness",
        "cannot resolve dimensions more than 1e6 apart",
    );
    let text = edited(
        "rectangle = { width = 0.0254,",
        "rectangle = { width = 5.08e5,",
    );
    assert_error(
        &text,
        "width = 5.08e5",
        "section[1].rectangle.width",
        "times the layers' height",
    );
}

#[test]
fn negative_modulus() {
    let text = edited("E = 1.792637e10", "E = -1.792637e10");
    assert_error(&text, "E = -1", "material[2].E", "must be finite and > 0");
    let text = edited(
        "E = [1.42e11, 9.8e9, 9.8e9]",
        "E = [1.42e11, -9.8e9, 9.8e9]",
    );
    assert_error(&text, "E = [1.42e11, -", "material[3].E[2]", "> 0");
}

#[test]
fn orthotropic_poisson_ratios_that_are_not_positive_definite() {
    let text = edited("nu = [0.5, 0.42, 0.42]", "nu = [0.5, 0.42, 4.2]");
    assert_error(
        &text,
        "nu = [0.5, 0.42, 4.2]",
        "material[3].nu",
        "not positive definite",
    );
}

#[test]
fn misspelt_key() {
    let text = edited(
        "thickness = 0.0127, n = 6, angle",
        "thicknes = 0.0127, n = 6, angle",
    );
    assert_error(
        &text,
        "thicknes =",
        "section[1].layers[1].thicknes",
        "unknown field `thicknes`, expected one of",
    );
    let text = edited("[solver]", "[solvr]");
    assert_error(&text, "[solvr]", "solvr", "unknown field `solvr`");
}

#[test]
fn wrong_type() {
    let text = edited("elements = 5", "elements = \"five\"");
    assert_error(
        &text,
        "elements =",
        "beam.elements",
        "expected a whole number >= 0",
    );
    let text = edited("rho = 1600.0", "rho = \"1600\"");
    assert_error(
        &text,
        "rho = \"1600\"",
        "material[3].rho",
        "expected a number",
    );
    let text = edited("element = \"Q8\"", "element = \"Q9\"");
    assert_error(
        &text,
        "\"Q9\"",
        "section[1].element",
        "`Q4`, `Q8`, `T3`, `T6`",
    );
    let text = edited("at = \"root\"", "at = \"middle\"");
    assert_error(
        &text,
        "\"middle\"",
        "support[1].at",
        "\"root\", \"tip\" or { s =",
    );
}

#[test]
fn duplicate_names() {
    let text = edited("name = \"soft\"", "name = \"stiff\"");
    assert_error(
        &text,
        "name = \"stiff\"\nE = 1.792637e10",
        "material[2].name",
        "duplicate name `stiff`: material[1] already has it",
    );
    let text = format!("{CONTRACT_EXAMPLE}\n[[sensor]]\nname = \"tip\"\nat = \"root\"\n");
    assert_error(
        &text,
        "name = \"tip\"\nat = \"root\"",
        "sensor[2].name",
        "duplicate name",
    );
}

#[test]
fn fmu_variable_clash_between_kinds() {
    // a support named like the load would give a second `tip.F`
    let text = edited("at = \"root\"\nfix", "name = \"tip\"\nat = \"root\"\nfix");
    assert_error(
        &text,
        "name = \"tip\"\nat = \"root\"",
        "support[1].name",
        "the FMU variable `tip.F`",
    );
}

#[test]
fn missing_section() {
    let text = edited("section = \"layered\"", "section = \"layred\"");
    let e = assert_error(
        &text,
        "section = \"layred\"",
        "beam.section",
        "unknown section `layred`",
    );
    assert!(e.message.contains("known: layered"), "{e}");
}

#[test]
fn direct_stiffness_not_positive_definite() {
    let bad = DIRECT_SECTION
        .replacen(
            "[1.0e9, 0.0,   0.0,   0.0,   0.0,",
            "[1.0e9, 0.0,   0.0,   0.0,   1.0e6,",
            1,
        )
        .replacen(
            "[0.0,   0.0,   0.0,   0.0,   80.0,",
            "[1.0e6, 0.0,   0.0,   0.0,   80.0,",
            1,
        );
    let text = format!("{CONTRACT_EXAMPLE}{bad}");
    assert_error(
        &text,
        "[1.0e6, 0.0,   0.0,   0.0,   80.0,",
        "section[2].stiffness[5]",
        "not positive definite",
    );
    let asymmetric = DIRECT_SECTION.replacen(
        "[0.0,   0.0,   0.0,   0.0,   80.0,",
        "[7.0,   0.0,   0.0,   0.0,   80.0,",
        1,
    );
    let text = format!("{CONTRACT_EXAMPLE}{asymmetric}");
    assert_error(&text, "[7.0,", "section[2].stiffness[5][1]", "symmetric");
    let indefinite_mass =
        DIRECT_SECTION.replacen("[0.0, 0.0, 2.0, 0.0,", "[0.0, 0.0, -2.0, 0.0,", 1);
    let text = format!("{CONTRACT_EXAMPLE}{indefinite_mass}");
    assert_error(&text, "[0.0, 0.0, -2.0,", "section[2].mass[3]", ">= 0");
    let no_mass = DIRECT_SECTION.split("mass =").next().unwrap_or_default();
    let text = format!("{CONTRACT_EXAMPLE}{no_mass}");
    assert_error(
        &text,
        "[[section]]\nname = \"given\"",
        "section[2].mass",
        "needs both",
    );
}

#[test]
fn counts_ranges_and_shapes() {
    let text = edited("order = 3", "order = 9");
    assert_error(&text, "order = 9", "beam.order", "must be in 1..=8, got 9");
    let text = edited("nx = 8", "nx = 0");
    assert_error(&text, "nx = 0", "section[1].rectangle.nx", "must be >= 1");
    let text = edited("n = 6 },", "n = 0 },");
    assert_error(&text, "n = 0", "section[1].layers[2].n", "must be >= 1");
    let text = edited("s = 0.254", "s = 0.6");
    assert_error(
        &text,
        "s = 0.6",
        "strain_point[1].s",
        "must be in [0, 0.508]",
    );
    let text = edited("x3 = -0.0111125", "x3 = -0.111125");
    assert_error(
        &text,
        "x3 = -0.111125",
        "strain_point[1].x3",
        "lies outside section",
    );
    let text = edited("x2 = [0.0, 1.0, 0.0]", "x2 = [2.0, 0.0, 0.0]");
    assert_error(&text, "x2 = [2.0", "beam.x2", "parallel");
    let text = edited(
        "rectangle = { width = 0.0254, nx = 8 }",
        "mesh = \"a.msh\"\nrectangle = { width = 0.0254, nx = 8 }",
    );
    assert_error(
        &text,
        "mesh = \"a.msh\"",
        "section[1].mesh",
        "given one way only",
    );
    let text = edited("dt = 1.0e-5", "dt = -1.0e-5");
    assert_error(&text, "dt = -", "solver.dt", "must be > 0");
    let text = edited("fix = \"clamp\"", "fix = \"hinge\"");
    // a missing key is reported at its table
    assert_error(
        &text,
        "[[support]]",
        "support[1].axis",
        "a hinge needs `axis",
    );
    let text = edited(
        "name = \"LayeredCantilever\"",
        "name = \"Layered-Cantilever\"",
    );
    assert_error(
        &text,
        "Layered-Cantilever",
        "model.name",
        "not a valid name",
    );
}

#[test]
fn non_finite_numbers() {
    let text = edited("force = [0.0, 0.0, 89.0e3]", "force = [0.0, nan, 89.0e3]");
    assert_error(&text, "nan", "load[1].force[2]", "finite");
}

#[test]
fn syntax_errors_and_missing_keys() {
    let text = edited(
        "nu = 0.3\nrho = 7800.0\n\n[[material]]\nname = \"soft\"",
        "nu = 0.3\nrho = 7800.0\n\n[[material]]\nname = \"soft",
    );
    let e = parse_text(&text).unwrap_err();
    assert_eq!(e.line, Some(line_of(&text, "name = \"soft")), "{e}");
    assert!(e.key.starts_with("material[2]"), "{e}");
    let text = edited("rho = 1600.0\n", "");
    assert_error(
        &text,
        "[[material]]                      # orthotropic",
        "material[3].rho",
        "missing field `rho`",
    );
}

#[test]
fn parts_on_the_beam_need_a_beam() {
    let header = "[model]\nname = \"S\"\n";
    let text = format!("{header}{DIRECT_SECTION}\n[[load]]\nname = \"f\"\nat = \"tip\"\n");
    assert_error(&text, "[[load]]", "load[1]", "no [beam]");
}

#[test]
fn gmsh_sections_report_the_mesh_file() {
    let start = CONTRACT_EXAMPLE.find("element = \"Q8\"").unwrap();
    let end = CONTRACT_EXAMPLE.find("# other ways").unwrap();
    let text = format!(
        "{}mesh = \"missing.msh\"\n{}",
        &CONTRACT_EXAMPLE[..start],
        &CONTRACT_EXAMPLE[end..]
    );
    assert_error(
        &text,
        "mesh = \"missing.msh\"",
        "section[1].mesh",
        "missing.msh",
    );
}

#[test]
fn tube_circle_and_box_sections() {
    let text = r#"
[model]
name = "Shapes"

[[material]]
name = "steel"
E = 2.1e11
nu = 0.3
rho = 7850.0

[[section]]
name = "tube"
element = "Q4"
tube = { inner_radius = 0.04, circumferential = 16, layers = [
  { material = "steel", thickness = 0.01, n = 2 },
] }

[[section]]
name = "disk"
circle = { radius = 0.05, circumferential = 16, radial = 2, material = "steel" }

[[section]]
name = "box"
[section.box]
width = 0.2
height = 0.1
along_width = 4
along_height = 2
walls = [{ material = "steel", thickness = 0.01, n = 1 }]
top = [{ material = "steel", thickness = 0.02, n = 2, angle = 45.0 }]
"#;
    let m = parse_text(text).unwrap();
    let area = |i: usize| match &m.sections[i].source {
        SectionSource::Mesh { mesh, .. } => mesh.area(),
        SectionSource::Direct { .. } => panic!("generated"),
    };
    // Q4 tube: the polygon of 16 sides, 2 elements through the wall
    let polygon = |r: f64| 8.0 * r * r * (std::f64::consts::PI / 8.0).sin();
    assert!((area(0) - (polygon(0.05) - polygon(0.04))).abs() < 1e-12);
    assert!((area(1) / (std::f64::consts::PI * 0.05 * 0.05) - 1.0).abs() < 1e-4);
    assert!((area(2) - (0.2 * 0.1 - (0.2 - 0.02) * (0.1 - 0.03))).abs() < 1e-12);

    let e = assert_error(
        &text.replace("height = 0.1\n", "height = 0.03\n"),
        "height = 0.03",
        "section[3].box.height",
        "must exceed the thickness of the walls",
    );
    assert!(e.message.contains("0.03"), "{e}");
    assert_error(
        &text.replace(
            "{ material = \"steel\", thickness = 0.01, n = 2 }",
            "{ material = \"iron\", thickness = 0.01, n = 2 }",
        ),
        "\"iron\"",
        "section[1].tube.layers[1].material",
        "unknown material `iron`; known: steel",
    );
    assert_error(
        &text.replace(
            "circumferential = 16, radial",
            "circumferential = 2, radial",
        ),
        "circumferential = 2",
        "section[2].circle.circumferential",
        "must be >= 4",
    );
}

#[test]
fn gmsh_mesh_files_are_read_relative_to_the_model_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gmsh");
    let text = r#"
[model]
name = "Msh"

[[material]]
name = "steel"
E = 2.1e11
nu = 0.3
rho = 7850.0

[[material]]
name = "foam"
E = 1.0e8
nu = 0.3
rho = 50.0

[[section]]
name = "squares"
mesh = "two_squares_q8_flipped_v41.msh"
"#;
    let m = parse(text, "m.toml", &dir).unwrap();
    let SectionSource::Mesh { mesh, materials } = &m.sections[0].source else {
        panic!("a mesh");
    };
    assert_eq!(materials.len(), 2);
    assert!((mesh.area() - 2.0).abs() < 1e-9);
    // without the material `foam` the reader's complaint names the .msh file and line
    let start = text.find("[[material]]\nname = \"foam\"").unwrap();
    let end = text.find("[[section]]").unwrap();
    let text = format!("{}{}", &text[..start], &text[end..]);
    let e = parse(&text, "m.toml", &dir).unwrap_err();
    assert_eq!(e.key, "section[1].mesh", "{e}");
    assert_eq!(e.line, Some(line_of(&text, "mesh =")), "{e}");
    assert!(e.message.contains("two_squares_q8_flipped_v41.msh:"), "{e}");
    assert!(e.message.contains("foam"), "{e}");
}

#[test]
fn absurd_element_counts_are_refused_before_meshing() {
    let text = edited("nx = 8", "nx = 9223372036854775807");
    assert_error(
        &text,
        "rectangle =",
        "section[1].rectangle",
        "at most 1000000",
    );
    let text = edited("elements = 5", "elements = 1000000000");
    assert_error(
        &text,
        "elements =",
        "beam.elements",
        "must be in 1..=100000",
    );
}

#[test]
fn rigid_bodies_and_distributed_loads_are_checked() {
    let body = "[[rigid_body]]\nname = \"b\"\nat = \"tip\"\nmass = -1.0\n";
    let text = edited("[solver]", &format!("{body}\n[solver]"));
    assert_error(&text, "mass = -1.0", "rigid_body[1].mass", "≥ 0");
    let body =
        "[[rigid_body]]\nname = \"b\"\nat = \"tip\"\nmass = 1.0\ninertia = [1.0, -2.0, 1.0]\n";
    let text = edited("[solver]", &format!("{body}\n[solver]"));
    assert_error(
        &text,
        "inertia = [1.0, -2.0",
        "rigid_body[1].inertia",
        "positive semi-definite",
    );
    let body = "[[distributed_load]]\nname = \"q\"\nfrom = { s = 0.3 }\nto = { s = 0.1 }\n";
    let text = edited("[solver]", &format!("{body}\n[solver]"));
    assert_error(
        &text,
        "to = { s = 0.1 }",
        "distributed_load[1].to",
        "positive length",
    );
}

#[test]
fn adaptive_steps_and_damping_keys() {
    // accepted: adaptive steps without dt, with atol and step bounds; Rayleigh damping
    let text = edited(
        "dt = 1.0e-5",
        "adaptive = true\natol = 1e-9\ndt_min = 1e-12\ndt_max = 1e-3\ndamping = { stiffness = 1e-5, mass = 0.5 }",
    );
    let m = parse_text(&text).expect("model");
    assert!(m.solver.adaptive && m.solver.dt.is_none());
    assert_eq!((m.solver.atol, m.solver.dt_max), (Some(1e-9), Some(1e-3)));
    assert_eq!(
        (m.solver.damping.stiffness, m.solver.damping.mass),
        (1e-5, 0.5)
    );
    // rejected, each at its key
    let text = edited("dt = 1.0e-5", "dt = 1.0e-5\natol = 1e-9");
    assert_error(&text, "atol =", "solver.atol", "adaptive = true");
    let text = edited("dt = 1.0e-5", "dt = 1.0e-5\nerror_norm = \"displacements\"");
    assert_error(
        &text,
        "error_norm =",
        "solver.error_norm",
        "adaptive = true",
    );
    let text = edited("dt = 1.0e-5", "adaptive = true\nerror_norm = \"positions\"");
    assert!(
        parse_text(&text).is_err(),
        "an unknown error norm is refused"
    );
    let text = edited(
        "dt = 1.0e-5",
        "adaptive = true\nerror_norm = \"displacements\"",
    );
    let m = parse_text(&text).expect("model");
    assert_eq!(
        m.solver.error_norm,
        beamfmu::model::ErrorNorm::Displacements
    );
    let text = edited("dt = 1.0e-5", "adaptive = true\ndt_min = -1.0");
    assert_error(&text, "dt_min =", "solver.dt_min", "must be > 0");
    let text = edited(
        "dt = 1.0e-5",
        "adaptive = true\ndt_min = 1e-3\ndt_max = 1e-4",
    );
    assert_error(&text, "dt_max =", "solver.dt_max", "must be > dt_min");
    let text = edited(
        "dt = 1.0e-5",
        "dt = 1.0e-5\ndamping = { stiffness = -1e-5 }",
    );
    assert_error(
        &text,
        "damping =",
        "solver.damping.stiffness",
        "must be ≥ 0",
    );
    let text = edited("dt = 1.0e-5", "dt = 1.0e-5\ndamping = { stiff = 1e-5 }");
    assert_error(
        &text,
        "damping =",
        "solver.damping.stiff",
        "unknown field `stiff`",
    );
}

#[test]
fn threads_is_one_or_two() {
    // default 2 (a helper thread for beams of many elements); 1 keeps one thread
    let threads = |text: &str| parse_text(text).expect("model").solver.threads;
    assert_eq!(threads(CONTRACT_EXAMPLE), 2);
    assert_eq!(
        threads(&edited("dt = 1.0e-5", "dt = 1.0e-5\nthreads = 1")),
        1
    );
    for bad in ["0", "3", "1.5", "-1"] {
        let text = edited("dt = 1.0e-5", &format!("dt = 1.0e-5\nthreads = {bad}"));
        assert_error(&text, "threads =", "solver.threads", "must be 1 or 2");
    }
}

#[test]
fn max_steps_bounds_the_work_of_one_communication_step() {
    use beamfmu::simulation::Simulation;
    // default 10⁶; a whole number in [1, 1e12], else refused at its key
    assert_eq!(
        parse_text(CONTRACT_EXAMPLE)
            .expect("model")
            .solver
            .max_steps,
        1_000_000
    );
    for bad in ["0", "2.5", "1e13", "-3"] {
        let text = edited("dt = 1.0e-5", &format!("dt = 1.0e-5\nmax_steps = {bad}"));
        assert_error(&text, "max_steps =", "solver.max_steps", "whole number");
    }
    // with max_steps = 10 a step of 10 dt runs, one of 20 dt is refused at once, naming the
    // count and the limit, and the state stays where it was
    let text = edited("dt = 1.0e-5", "dt = 1.0e-5\nmax_steps = 10");
    let m = parse_text(&text).expect("model");
    assert_eq!(m.solver.max_steps, 10);
    let mut sim = Simulation::from_model(&m).expect("simulation");
    sim.advance(1e-4).expect("10 steps of dt");
    let before = sim.outputs().to_vec();
    let e = sim
        .advance(2e-4)
        .expect_err("20 steps of dt exceed the limit");
    assert!(
        e.to_string()
            .contains("20 internal steps exceed the limit of 10 per call"),
        "{e}"
    );
    assert_eq!(sim.outputs(), &before[..]);
    assert!((sim.time() - 1e-4).abs() < 1e-15);
}
