//! The shipped Gmsh section: fmu/IBeamCantilever/ibeam.msh (made by scripts/gmsh_ibeam.py,
//! an IPE 200 without fillets in 120 Q8, physical group "steel") against the closed forms
//! of an I-beam of three rectangles (flanges b × tf at ±(h − tf)/2, web tw × hw):
//! - EA = E·A and the bending stiffnesses EI22 = E·Σ(I + A·d²), EI33 = E·Σ I of the
//!   rectangles are exact for a homogeneous isotropic section (the anticlastic warping is
//!   quadratic, which Q8 elements on these rectangles represent exactly): to 1e-11 (measured
//!   3e-14);
//! - GJ: the thin-walled sum G·Σ b t³/3 (Saint-Venant, open section) to 5 % (measured
//!   −1.44 %: GJ = 4111.9 N·m² against 4172.1); the solid rectangles' end corrections
//!   Σ (b t³/3)(1 − 0.63 t/b) alone give a lower bound (the flange–web junctions add
//!   stiffness).

mod common;

use beamfmu::model;
use common::numeric::relative_error as rel;
use std::path::Path;

const E: f64 = 2.1e11;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;
const H: f64 = 0.200;
const B: f64 = 0.100;
const TF: f64 = 0.0085;
const TW: f64 = 0.0056;

#[test]
fn ibeam_section_constants_match_closed_forms() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/IBeamCantilever/model.toml");
    let m = model::load(&path).unwrap();
    let p = m.sections[0].properties().unwrap();
    let hw = H - 2.0 * TF;
    let area = 2.0 * B * TF + hw * TW;
    let i22 =
        2.0 * (B * TF.powi(3) / 12.0 + B * TF * ((H - TF) / 2.0).powi(2)) + TW * hw.powi(3) / 12.0;
    let i33 = 2.0 * TF * B.powi(3) / 12.0 + hw * TW.powi(3) / 12.0;
    let g = E / (2.0 * (1.0 + NU));
    let thin = 2.0 * B * TF.powi(3) / 3.0 + hw * TW.powi(3) / 3.0;
    let ends = 2.0 * B * TF.powi(3) / 3.0 * (1.0 - 0.63 * TF / B)
        + hw * TW.powi(3) / 3.0 * (1.0 - 0.63 * TW / hw);
    let c = &p.classical; // [γ11, κ1, κ2, κ3]
    assert!(rel(p.area, area) < 1e-12, "A {} vs {area}", p.area);
    assert!(rel(p.mass_per_length, RHO * area) < 1e-12);
    assert!(rel(c[(0, 0)], E * area) < 1e-12, "EA {}", c[(0, 0)]);
    assert!(
        rel(c[(2, 2)], E * i22) < 1e-11,
        "EI22 {} vs {}",
        c[(2, 2)],
        E * i22
    );
    assert!(
        rel(c[(3, 3)], E * i33) < 1e-11,
        "EI33 {} vs {}",
        c[(3, 3)],
        E * i33
    );
    let gj = c[(1, 1)];
    assert!(
        rel(gj, g * thin) < 0.05,
        "GJ {gj} vs G Σ b t³/3 = {}",
        g * thin
    );
    assert!(gj > g * ends, "GJ {gj} vs {}", g * ends);
    // doubly symmetric: centres at the origin, no couplings
    for centre in [p.mass_center, p.tension_center, p.shear_center] {
        assert!(
            centre[0].abs() < 1e-12 && centre[1].abs() < 1e-12,
            "{centre:?}"
        );
    }
    assert!(c[(0, 2)].abs() < 1e-12 * c[(0, 0)] && c[(2, 3)].abs() < 1e-12 * c[(2, 2)]);
}
