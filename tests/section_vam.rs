//! Cross-section analysis against exact and published numbers (docs/accuracy.md,
//! "Cross-section analysis").
//! Sources are given at each test; tolerances are relative unless stated.

mod common;

use beamfmu::section::generate::{self, Layer};
use beamfmu::section::{analyze, ElementKind, Material, SectionAnalysis};
use common::numeric::relative_error as rel;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

fn iso(e: f64, nu: f64) -> Material {
    Material::isotropic("m", e, nu, 1.0).expect("valid material")
}

fn rect(w: f64, h: f64, nx: usize, ny: usize, kind: ElementKind, m: Material) -> SectionAnalysis {
    analyze(&generate::rectangle(w, h, nx, ny, kind, 0), &[m]).expect("analysis")
}

/// Saint-Venant torsion of an a × b rectangle (a ≥ b): J = β a b³ with
/// β = 1/3 − (64/π⁵)(b/a) Σ_{n odd} tanh(nπa/2b)/n⁵ (Timoshenko & Goodier, §109).
fn saint_venant_beta(aspect: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let s: f64 = (0..200)
        .map(|k| {
            let n = (2 * k + 1) as f64;
            (n * pi * aspect / 2.0).tanh() / n.powi(5)
        })
        .sum();
    1.0 / 3.0 - 64.0 / pi.powi(5) / aspect * s
}

#[test]
fn saint_venant_series_matches_the_reference_table() {
    // reference table: β = 0.1405770 (a/b = 1), 0.2286817 (2), 0.2808130 (4)
    assert!((saint_venant_beta(1.0) - 0.1405770).abs() < 5e-8);
    assert!((saint_venant_beta(2.0) - 0.2286817).abs() < 5e-8);
    assert!((saint_venant_beta(4.0) - 0.2808130).abs() < 5e-8);
}

#[test]
fn extension_and_bending_are_exact_on_q8() {
    // EA = E b h, EI2 = E b h³/12 (about x2, κ2), EI3 = E h b³/12; exact for Q8 even coarse.
    for (w, h) in [(1.0, 1.0), (0.3, 2.0), (2.5, 0.4)] {
        let e = 7.0e10;
        let an = rect(w, h, 2, 3, ElementKind::Q8, iso(e, 0.3));
        let c = an.properties().stiffness;
        assert!(rel(c[(0, 0)], e * w * h) < 1e-12);
        assert!(rel(c[(4, 4)], e * w * h.powi(3) / 12.0) < 1e-12);
        assert!(rel(c[(5, 5)], e * h * w.powi(3) / 12.0) < 1e-12);
    }
}

#[test]
fn torsion_constant_of_rectangles_within_0p1_percent() {
    // J = β a b³ (Saint-Venant series), refined Q8 (16 elements across the short side).
    for aspect in [1.0, 2.0, 4.0] {
        let (nu, g) = (0.3, 1.0 / 2.6);
        let an = rect(
            aspect,
            1.0,
            16 * aspect as usize,
            16,
            ElementKind::Q8,
            iso(1.0, nu),
        );
        let gj = an.properties().stiffness[(3, 3)];
        let expect = g * saint_venant_beta(aspect) * aspect;
        assert!(rel(gj, expect) < 1e-3, "a/b = {aspect}: {gj} vs {expect}");
        // the torsion of the same rectangle standing upright is the same
        let up = rect(
            1.0,
            aspect,
            16,
            16 * aspect as usize,
            ElementKind::Q8,
            iso(1.0, nu),
        );
        assert!(rel(up.properties().stiffness[(3, 3)], gj) < 1e-10);
    }
}

#[test]
fn shear_stiffness_from_exact_flexure_energy() {
    // Energy-consistent shear factors of the elasticity flexure solution (not Cowper's):
    // square ν = 0: 5/6; ν = 0.3: 0.828216; 1 (x2) × 2 (x3), ν = 0.3: 0.832942 for shear
    // along x3, 0.784442 along x2 (Yu & Hodges 2004, J. Appl. Mech. 71).
    let cases = [
        (1.0, 1.0, 0.0, 5.0 / 6.0, 5.0 / 6.0),
        (1.0, 1.0, 0.3, 0.828216, 0.828216),
        (1.0, 2.0, 0.3, 0.784442, 0.832942),
    ];
    for (w, h, nu, k2, k3) in cases {
        let ga = w * h / (2.0 * (1.0 + nu));
        let an = rect(
            w,
            h,
            16,
            (16.0 * h / w) as usize,
            ElementKind::Q8,
            iso(1.0, nu),
        );
        let c = an.properties().stiffness;
        assert!(
            rel(c[(1, 1)] / ga, k2) < 2e-5,
            "{w}x{h} ν={nu}: k2 {}",
            c[(1, 1)] / ga
        );
        assert!(
            rel(c[(2, 2)] / ga, k3) < 2e-5,
            "{w}x{h} ν={nu}: k3 {}",
            c[(2, 2)] / ga
        );
    }
}

#[test]
fn paper_arch_section_on_its_mesh_and_refined() {
    // Wang 2015 §3.2: 1 × 4, E = 3e6, ν = 0, 400 Q4 (10 along the 1-unit side x2 × 40):
    // EI = 1.6e7 and 1.0e6 exact, K22 = 5.041678e6, K33 = 5.002604e6, GJ = 1.687565e6
    // (7-digit values of the paper's mesh; docs/accuracy.md); refined: K → 5.0e6 (k = 5/6 for
    // ν = 0), GJ → 1.5e6·0.2808130·4.
    let an = rect(1.0, 4.0, 10, 40, ElementKind::Q4, iso(3.0e6, 0.0));
    let c = an.properties().stiffness;
    assert!(rel(c[(4, 4)], 1.6e7) < 1e-12);
    assert!(rel(c[(5, 5)], 1.0e6) < 1e-12);
    // the published figures have 7 digits: agree to one unit of the last
    assert!(rel(c[(1, 1)], 5.041678e6) < 1e-6, "K22 {}", c[(1, 1)]);
    assert!(rel(c[(2, 2)], 5.002604e6) < 1e-6, "K33 {}", c[(2, 2)]);
    assert!(rel(c[(3, 3)], 1.687565e6) < 1e-6, "GJ {}", c[(3, 3)]);
    let fine = rect(1.0, 4.0, 12, 48, ElementKind::Q8, iso(3.0e6, 0.0));
    let c = fine.properties().stiffness;
    assert!(rel(c[(1, 1)], 5.0e6) < 2e-5, "K22 {}", c[(1, 1)]);
    assert!(rel(c[(2, 2)], 5.0e6) < 1e-5, "K33 {}", c[(2, 2)]);
    assert!(
        rel(c[(3, 3)], 1.5e6 * saint_venant_beta(4.0) * 4.0) < 1e-4,
        "GJ {}",
        c[(3, 3)]
    );
}

/// The four-layer section of Wang 2015 §3.1 in lb–in: width 1 (x2), four 0.5 layers through
/// the height 2 (x3), outer E = 2.6e7, inner 2.6e6, ν = 0.3; `nx` × 4·`per_layer` Q8.
fn four_layer(nx: usize, per_layer: usize) -> SectionAnalysis {
    let stiff = Material::isotropic("stiff", 2.6e7, 0.3, 1.0).expect("material");
    let soft = Material::isotropic("soft", 2.6e6, 0.3, 1.0).expect("material");
    let layer = |material| Layer {
        material,
        thickness: 0.5,
        elements: per_layer,
        angle: 0.0,
    };
    let layers = [layer(0), layer(1), layer(1), layer(0)];
    let mesh = generate::layered_rectangle(1.0, nx, &layers, ElementKind::Q8);
    analyze(&mesh, &[stiff, soft]).expect("analysis")
}

#[test]
fn paper_four_layer_section() {
    // Exact: EA 2.86e7, EI22 1.538333e7, EI33 2.383333e6. Elasticity series:
    // GJ 1.219900e6, GA22 8.658349e6 (shear along x2), GA33 2.295783e6 (across the layers).
    // Within 0.5 % on the paper's 192 Q8 (8 × 24), converging under refinement.
    let exact = [
        (0, 2.86e7),
        (4, 1.538333e7),
        (5, 2.383333e6),
        (3, 1.219900e6),
        (1, 8.658349e6),
        (2, 2.295783e6),
    ];
    let coarse = four_layer(8, 6);
    assert_eq!(coarse.mesh().elements.len(), 192);
    let fine = four_layer(16, 12);
    for (i, v) in exact {
        let (ec, ef) = (
            rel(coarse.properties().stiffness[(i, i)], v),
            rel(fine.properties().stiffness[(i, i)], v),
        );
        assert!(ec < 5e-3, "C[{i}][{i}] off by {ec}");
        assert!(ef <= ec + 1e-9 && ef < 1e-4, "C[{i}][{i}]: {ec} → {ef}");
    }
    let c = coarse.properties().stiffness;
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                assert!(c[(i, j)].abs() < 1e-9 * (c[(i, i)] * c[(j, j)]).sqrt());
            }
        }
    }
}

#[test]
fn torsion_error_falls_at_the_expected_rate() {
    // J is an energy: its error falls like h^2p for smooth warping (p = 1 Q4, p = 2 Q8),
    // reduced by the corner singularities of the rectangle. Measured: Q4 ≈ 2, Q8 ≈ 4.
    let exact = saint_venant_beta(1.0) / 2.6;
    for (kind, sizes, min_rate) in [
        (ElementKind::Q4, [8, 16, 32], 1.9),
        (ElementKind::Q8, [2, 4, 8], 3.5),
    ] {
        let err: Vec<f64> = sizes
            .iter()
            .map(|&n| {
                let j = rect(1.0, 1.0, n, n, kind, iso(1.0, 0.3))
                    .properties()
                    .stiffness[(3, 3)];
                assert!(j > exact, "FE torsion is stiffer than exact");
                (j - exact) / exact
            })
            .collect();
        for w in err.windows(2) {
            let rate = (w[0] / w[1]).log2();
            assert!(rate > min_rate, "{kind:?}: rate {rate} from errors {err:?}");
        }
    }
}

#[test]
fn triangles_converge_to_the_same_section() {
    let q8 = rect(1.0, 2.0, 8, 16, ElementKind::Q8, iso(1.0, 0.3));
    let t6 = rect(1.0, 2.0, 8, 16, ElementKind::T6, iso(1.0, 0.3));
    let (a, b) = (q8.properties().stiffness, t6.properties().stiffness);
    for i in 0..6 {
        assert!(
            rel(b[(i, i)], a[(i, i)]) < 2e-4,
            "C[{i}][{i}] {} vs {}",
            b[(i, i)],
            a[(i, i)]
        );
    }
}

/// ε_C = T ε_P for a reference point P at r = P − C from C: e_C = e_P − κ × r.
fn offset_transform(r: Vector3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::identity();
    let rt = Matrix3::new(0.0, -r[2], r[1], r[2], 0.0, -r[0], -r[1], r[0], 0.0);
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&rt);
    t
}

fn translated(mesh: &beamfmu::section::Mesh, d: [f64; 2]) -> beamfmu::section::Mesh {
    let mut m = mesh.clone();
    for p in &mut m.nodes {
        p[0] += d[0];
        p[1] += d[1];
    }
    m
}

#[test]
fn offset_reference_line_transforms_as_a_rigid_section() {
    // Moving the reference line leaves the 3D problem unchanged: C*_P = Tᵀ C*_C T exactly,
    // including the shear–bending coupling blocks (X ≠ A). An anisotropic layup exercises Y.
    let ply = Material::orthotropic(
        "ply",
        [1.42e11, 9.8e9, 9.8e9],
        [4.8e9, 6.0e9, 6.0e9],
        [0.5, 0.42, 0.42],
        1600.0,
    )
    .expect("material");
    let layers = [
        Layer {
            material: 0,
            thickness: 0.01,
            elements: 3,
            angle: 0.5,
        },
        Layer {
            material: 0,
            thickness: 0.02,
            elements: 4,
            angle: -0.2,
        },
    ];
    let mesh = generate::layered_rectangle(0.03, 6, &layers, ElementKind::Q8);
    let centred = analyze(&mesh, std::slice::from_ref(&ply)).expect("analysis");
    let d = [0.011, -0.007];
    let moved = analyze(&translated(&mesh, d), &[ply]).expect("analysis");
    let t = offset_transform(Vector3::new(0.0, -d[0], -d[1]));
    let expect = t.transpose() * centred.properties().stiffness * t;
    let got = moved.properties().stiffness;
    let scale = expect.diagonal().map(f64::abs);
    for i in 0..6 {
        for j in 0..6 {
            let tol = 1e-8 * (scale[i] * scale[j]).sqrt();
            assert!(
                (got[(i, j)] - expect[(i, j)]).abs() < tol,
                "C[{i}][{j}] {} vs {}",
                got[(i, j)],
                expect[(i, j)]
            );
        }
    }
    // the centres move with the section
    let (pc, pm) = (centred.properties(), moved.properties());
    for (a, b) in [
        (pc.mass_center, pm.mass_center),
        (pc.tension_center, pm.tension_center),
        (pc.shear_center, pm.shear_center),
    ] {
        assert!((b[0] - a[0] - d[0]).abs() < 1e-9 && (b[1] - a[1] - d[1]).abs() < 1e-9);
    }
}

#[test]
fn stiffness_is_symmetric_positive_definite() {
    let ply = Material::orthotropic(
        "p",
        [1.42e11, 9.8e9, 9.8e9],
        [4.8e9, 6.0e9, 6.0e9],
        [0.5, 0.42, 0.42],
        1.0,
    )
    .expect("material");
    let layers = [Layer {
        material: 0,
        thickness: 0.01,
        elements: 4,
        angle: 0.7,
    }];
    let mesh = generate::layered_rectangle(0.02, 6, &layers, ElementKind::Q8);
    let c = analyze(&mesh, &[ply])
        .expect("analysis")
        .properties()
        .stiffness;
    assert!((c - c.transpose()).norm() < 1e-12 * c.norm());
    assert!(c.cholesky().is_some());
}

#[test]
fn off_axis_ply_couplings_flip_sign_and_cancel_when_balanced() {
    // A single off-axis ply (layer plane x1–x2) couples extension with in-plane shear
    // (C*[γ11][2γ12]) and bending with twist (κ1–κ2); +θ and −θ give opposite signs.
    // Symmetry fixes which couplings vanish exactly:
    // - the mirror x3 → −x3 maps a symmetric layup [θ, −θ, −θ, θ] onto itself and flips the
    //   sign of κ1 but not γ11: no extension–twist. Its extension–shear coupling cancels
    //   between the ±θ plies up to a free-edge residual (two orders below the single ply's);
    // - the half turn about x1 maps the antisymmetric [θ, −θ] onto itself and flips 2γ12
    //   but not γ11 or κ1: no extension–shear, but extension–twist, flipping with θ.
    let ply = Material::orthotropic(
        "p",
        [1.42e11, 9.8e9, 9.8e9],
        [4.8e9, 6.0e9, 6.0e9],
        [0.5, 0.42, 0.42],
        1.0,
    )
    .expect("material");
    let section = |angles: &[f64]| {
        let layers: Vec<Layer> = angles
            .iter()
            .map(|&a| Layer {
                material: 0,
                thickness: 0.005,
                elements: 2,
                angle: a,
            })
            .collect();
        let mesh = generate::layered_rectangle(0.02, 6, &layers, ElementKind::Q8);
        analyze(&mesh, std::slice::from_ref(&ply))
            .expect("analysis")
            .properties()
            .stiffness
    };
    let th = 30f64.to_radians();
    let (p, m) = (section(&[th]), section(&[-th]));
    let norm = |c: &Matrix6<f64>, i: usize, j: usize| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt();
    assert!(
        norm(&p, 0, 1).abs() > 0.1,
        "extension–shear {}",
        norm(&p, 0, 1)
    );
    assert!((norm(&p, 0, 1) + norm(&m, 0, 1)).abs() < 1e-10);
    assert!(
        norm(&p, 3, 4).abs() > 0.05,
        "bending–twist {}",
        norm(&p, 3, 4)
    );
    assert!((norm(&p, 3, 4) + norm(&m, 3, 4)).abs() < 1e-10);
    let balanced = section(&[th, -th, -th, th]);
    assert!(norm(&balanced, 0, 3).abs() < 1e-10);
    assert!(norm(&balanced, 0, 1).abs() < 1e-2 * norm(&p, 0, 1).abs());
    let anti = section(&[th, -th]);
    let anti_m = section(&[-th, th]);
    assert!(norm(&anti, 0, 1).abs() < 1e-10);
    assert!(
        norm(&anti, 0, 3).abs() > 0.05,
        "extension–twist {}",
        norm(&anti, 0, 3)
    );
    assert!((norm(&anti, 0, 3) + norm(&anti_m, 0, 3)).abs() < 1e-10);
}

#[test]
fn mass_matrix_of_an_offset_rectangle() {
    // eq. 24–25 for a b × h rectangle centred at (d2, d3), density ρ:
    // m = ρbh, η = m(0, d2, d3), ι22 = ∫ρx3², ι33 = ∫ρx2², ι11 = ι22 + ι33, ι23 = −∫ρx2x3.
    let (b, h, rho, d) = (0.2, 0.5, 2700.0, [0.1, -0.3]);
    let mat = Material::isotropic("al", 7e10, 0.33, rho).expect("material");
    let mesh = translated(&generate::rectangle(b, h, 2, 3, ElementKind::Q8, 0), d);
    let an = analyze(&mesh, &[mat]).expect("analysis");
    let p = an.properties();
    let m = rho * b * h;
    let i22 = m * (h * h / 12.0 + d[1] * d[1]);
    let i33 = m * (b * b / 12.0 + d[0] * d[0]);
    let i23 = m * d[0] * d[1];
    let mm = p.mass;
    assert!(rel(p.mass_per_length, m) < 1e-12 && rel(p.area, b * h) < 1e-12);
    for i in 0..3 {
        assert!(rel(mm[(i, i)], m) < 1e-12);
    }
    // η̃ = skew(0, d2, d3)·m sits in the lower-left block, η̃ᵀ upper right
    assert!(rel(mm[(3, 1)], -m * d[1]) < 1e-12 && rel(mm[(3, 2)], m * d[0]) < 1e-12);
    assert!(rel(mm[(4, 0)], m * d[1]) < 1e-12 && rel(mm[(5, 0)], -m * d[0]) < 1e-12);
    assert!((mm - mm.transpose()).norm() < 1e-12 * mm.norm());
    assert!(rel(mm[(3, 3)], i22 + i33) < 1e-12);
    assert!(rel(mm[(4, 4)], i22) < 1e-12 && rel(mm[(5, 5)], i33) < 1e-12);
    assert!(rel(mm[(4, 5)], -i23) < 1e-12);
    assert!(rel(p.mass_center[0], d[0]) < 1e-12 && rel(p.mass_center[1], d[1]) < 1e-12);
}

#[test]
fn recovery_of_pure_extension() {
    // uniform γ11: ε11 = γ11 everywhere, ε22 = ε33 = −ν γ11, no shear; w = (0, −νγ11 x2, −νγ11 x3)
    let nu = 0.3;
    let an = rect(1.0, 2.0, 4, 8, ElementKind::Q8, iso(1.0, nu));
    let eps = Vector6::new(1e-3, 0.0, 0.0, 0.0, 0.0, 0.0);
    for x in [[0.0, 0.0], [0.37, -0.81], [-0.5, 1.0]] {
        let p = an.recovery_point(x).expect("inside");
        let e = p.strain_of(&eps);
        let expect = [1e-3, 0.0, 0.0, -nu * 1e-3, 0.0, -nu * 1e-3];
        for i in 0..6 {
            assert!((e[i] - expect[i]).abs() < 1e-15, "{x:?} ε[{i}] = {}", e[i]);
        }
    }
    assert!(an.recovery_point([0.51, 0.0]).is_err());
}

#[test]
fn recovery_of_shear_stress_under_a_unit_shear_force() {
    // 1 (x2) × 2 (x3) rectangle, ν = 0.3, unit positive N3: τ13 = +0.735642 at the centre and
    // +0.778781 at (0.5, 0) (elasticity series; elementary theory 0.75).
    // Stresses converge like h² for Q8: 0.1 % on 16 × 32.
    let an = rect(1.0, 2.0, 16, 32, ElementKind::Q8, iso(1.0, 0.3));
    let c = an.properties().stiffness;
    let eps = c.try_inverse().expect("SPD") * Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let tau = |x| an.recovery_point(x).expect("inside").stress_of(&eps);
    let centre = tau([0.0, 0.0]);
    let edge = tau([0.5, 0.0]);
    assert!(rel(centre[2], 0.735642) < 1e-3, "τ13 centre {}", centre[2]);
    assert!(rel(edge[2], 0.778781) < 1e-3, "τ13 edge {}", edge[2]);
    assert!(centre[1].abs() < 1e-12 && centre[0].abs() < 1e-12);
    // the shear stress integrates to the force: ∫τ13 = N3 = 1, ∫τ12 = 0 (midpoint rule on a grid)
    let n = 40;
    let (mut s13, mut s12) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..2 * n {
            let x = [
                -0.5 + (i as f64 + 0.5) / n as f64,
                -1.0 + (j as f64 + 0.5) / n as f64,
            ];
            let s = tau(x);
            s13 += s[2] / (n * n) as f64;
            s12 += s[1] / (n * n) as f64;
        }
    }
    assert!((s13 - 1.0).abs() < 2e-3, "∫τ13 = {s13}");
    assert!(s12.abs() < 1e-9, "∫τ12 = {s12}");
}

#[test]
fn shear_factor_of_solid_circle_and_thin_tube() {
    // Solid circle: k = 6(1+ν)²/(7+14ν+8ν²) (elasticity flexure energy);
    // thin tube ri/ro = 0.9, ν = 0.3: k = 0.5023 (reference table, docs/accuracy.md).
    let nu = 0.3;
    let g = 1.0 / (2.0 * (1.0 + nu));
    let circle = analyze(
        &generate::solid_circle(1.0, 48, 8, ElementKind::Q8, 0),
        &[iso(1.0, nu)],
    )
    .expect("analysis");
    let p = circle.properties();
    let k_exact = 6.0 * (1.0 + nu).powi(2) / (7.0 + 14.0 * nu + 8.0 * nu * nu);
    for i in [1, 2] {
        let k = p.stiffness[(i, i)] / (g * p.area);
        assert!(rel(k, k_exact) < 1e-4, "circle k{i} = {k} vs {k_exact}");
    }
    // torsion of a circle: J = π r⁴ / 2 exactly (no warping)
    assert!(rel(p.stiffness[(3, 3)], g * std::f64::consts::PI / 2.0) < 1e-4);
    let wall = [Layer {
        material: 0,
        thickness: 0.1,
        elements: 2,
        angle: 0.0,
    }];
    let tube = analyze(
        &generate::tube(0.9, &wall, 96, ElementKind::Q8),
        &[iso(1.0, nu)],
    )
    .expect("analysis");
    let p = tube.properties();
    for i in [1, 2] {
        let k = p.stiffness[(i, i)] / (g * p.area);
        assert!((k - 0.5023).abs() < 1e-4, "tube k{i} = {k}");
    }
}

/// Three generated sections covering every element kind, curved and straight edges, both
/// warping systems (coupled through off-axis plies, and block-diagonal) and unequal
/// densities; their stiffness and mass were recorded with the element-by-point formulation
/// (each entry of E, Dhε, … summed over the quadrature points) before the element matrices
/// were rewritten as shape-function integrals times constant material blocks.
fn recorded_sections() -> Vec<(&'static str, SectionAnalysis)> {
    let ply = Material::orthotropic(
        "p",
        [1.42e11, 9.8e9, 9.8e9],
        [4.8e9, 6.0e9, 6.0e9],
        [0.5, 0.42, 0.42],
        1600.0,
    )
    .expect("material");
    let steel = Material::isotropic("steel", 2.0e11, 0.3, 7800.0).expect("material");
    let foam = Material::isotropic("foam", 7.0e7, 0.35, 80.0).expect("material");
    let layer = |material, thickness, angle: f64| Layer {
        material,
        thickness,
        elements: 2,
        angle: angle.to_radians(),
    };
    let walls = generate::BoxWalls {
        top: vec![layer(0, 0.002, 30.0), layer(0, 0.002, -45.0)],
        bottom: vec![layer(0, 0.002, 30.0), layer(0, 0.002, -45.0)],
        left: vec![layer(0, 0.0015, 60.0), layer(1, 0.0015, 0.0)],
        right: vec![layer(1, 0.003, 0.0)],
        along_width: 6,
        along_height: 4,
    };
    let boxed = generate::box_section(0.06, 0.04, &walls, ElementKind::Q8);
    let tube = generate::tube(
        0.01,
        &[layer(1, 0.002, 0.0), layer(2, 0.004, 0.0)],
        16,
        ElementKind::T6,
    );
    let mut disk = generate::solid_circle(0.02, 12, 3, ElementKind::Q4, 0);
    disk = translated(&disk, [0.005, -0.003]);
    let t3 = generate::rectangle(0.03, 0.01, 6, 3, ElementKind::T3, 1);
    vec![
        (
            "box Q8",
            analyze(&boxed, &[ply.clone(), steel.clone()]).expect("box"),
        ),
        (
            "tube T6",
            analyze(&tube, &[ply.clone(), steel.clone(), foam]).expect("tube"),
        ),
        (
            "disk Q4",
            analyze(&disk, std::slice::from_ref(&steel)).expect("disk"),
        ),
        ("plate T3", analyze(&t3, &[ply, steel]).expect("plate")),
    ]
}

/// The recorded values (column-major 6×6 C* and M*; mass, tension and shear centres).
type Recorded = (&'static str, [f64; 36], [f64; 36], [[f64; 2]; 3]);

#[rustfmt::skip]
const RECORDED: [Recorded; 4] = [
    (
        "box Q8",
        [47035305.86679617, -6.398971485509236e-7, 8860.122812023521, -119201.52309863252, 6.222355616949179e-8, -249616.61532902363, -6.398971485509236e-7, 10857820.413831977, 3.0556534593097384e-6, 7.446844613993104e-8, 76840.81619392458, 3.6168230212499573e-9, 8860.122812023521, 3.0556534593097384e-6, 8159711.386832661, 35017.93074956616, -6.162288647663464e-8, 40925.52263542406, -119201.52309863252, 7.446844613993104e-8, 35017.93074956616, 10734.040991257649, -3.215208713965444e-9, 43.78380001803819, 6.222355616949179e-8, 76840.81619392458, -6.162288647663464e-8, -3.215208713965444e-9, 8086.147646248955, -5.4300141689302174e-11, -249616.61532902363, 3.6168230212499573e-9, 40925.52263542406, 43.78380001803819, -5.4300141689302174e-11, 29147.378115742296],
        [1.9680000000000037, 0.0, 0.0, 0.0, -1.4284787138970148e-17, -0.008258400000000008, 0.0, 1.9680000000000037, 0.0, 1.4284787138970148e-17, 0.0, 0.0, 0.0, 0.0, 1.9680000000000037, 0.008258400000000008, -0.0, 0.0, 0.0, 1.4284787138970148e-17, 0.008258400000000008, 0.0015709783999999993, 0.0, 0.0, -1.4284787138970148e-17, 0.0, -0.0, 0.0, 0.00035225599999999985, 3.136668882801081e-21, -0.008258400000000008, 0.0, 0.0, 0.0, 3.136668882801081e-21, 0.0012187223999999995],
        [[0.00419634146341463, -7.258530050289696e-18], [0.0054965204304508195, 6.282648973929598e-16], [0.004433368179027155, -8.461133659765767e-15]],
    ),
    (
        "tube T6",
        [27669324.66232248, 0.0, 0.0, 0.0, -3.2756681740231594e-10, 3.062406548911487e-10, 0.0, 5394742.8428323455, -3.1293533352336115e-8, 7.375119100013847e-12, 0.0, 0.0, 0.0, -3.1293533352336115e-8, 5394742.842833279, -3.7270061197657005e-12, 0.0, 0.0, 0.0, 7.375119100013847e-12, -3.7270061197657005e-12, 1298.932164008792, 0.0, 0.0, -3.2756681740231594e-10, 0.0, 0.0, 0.0, 1688.8633159735791, 1.890156434147805e-12, 3.062406548911487e-10, 0.0, 0.0, 0.0, 1.890156434147805e-12, 1688.8633159735698],
        [1.106288706314421, 0.0, 0.0, 0.0, -3.2771175333676846e-18, 2.5802741155734124e-19, 0.0, 1.106288706314421, 0.0, 3.2771175333676846e-18, 0.0, 0.0, 0.0, 0.0, 1.106288706314421, -2.5802741155734124e-19, -0.0, 0.0, 0.0, 3.2771175333676846e-18, -2.5802741155734124e-19, 0.00013715591805391782, 0.0, 0.0, -3.2771175333676846e-18, 0.0, -0.0, 0.0, 6.857795902695895e-5, 4.135489472458862e-21, 2.5802741155734124e-19, 0.0, 0.0, 0.0, 4.135489472458862e-21, 6.857795902695887e-5],
        [[-2.3323695712031127e-19, -2.9622624859701737e-18], [-1.1067876018967634e-17, -1.1838627122271838e-17], [-6.908589025178189e-19, -1.3670937271482145e-18]],
    ),
    (
        "disk Q4",
        [240000000.00000015, 0.0, 0.0, 0.0, -719999.9999999993, -1200000.0000000005, 0.0, 79319379.65820771, -9.565499583566341e-8, 237958.1389746229, 0.0, 0.0, 0.0, -9.565499583566341e-8, 79319379.6582075, 396596.8982910379, 0.0, 0.0, 0.0, 237958.1389746229, 396596.8982910379, 20333.938316283293, 0.0, 0.0, -719999.9999999993, 0.0, 0.0, 0.0, 25208.122562751156, 3599.9999999999977, -1200000.0000000005, 0.0, 0.0, 0.0, 3599.9999999999977, 29048.122562751192],
        [9.359999999999998, 0.0, 0.0, 0.0, -0.028079999999999987, -0.04680000000000002, 0.0, 9.359999999999998, 0.0, 0.028079999999999987, 0.0, 0.0, 0.0, 0.0, 9.359999999999998, 0.04680000000000002, -0.0, 0.0, 0.0, 0.028079999999999987, 0.04680000000000002, 0.00210663985196149, 0.0, 0.0, -0.028079999999999987, 0.0, -0.0, 0.0, 0.0009784399259807448, 0.00014039999999999997, -0.04680000000000002, 0.0, 0.0, 0.0, 0.00014039999999999997, 0.0011281999259807453],
        [[0.005000000000000004, -0.002999999999999999], [0.004999999999999998, -0.0029999999999999953], [0.005000000000000008, -0.003000000000000003]],
    ),
    (
        "plate T3",
        [60000000.00000003, 0.0, 0.0, 0.0, 1.1709744285326451e-11, -9.00399754755199e-11, 0.0, 19696408.59278086, 34526.87152318542, 1.1308053510624574e-12, 0.0, 0.0, 0.0, 34526.87152318542, 18875410.377389222, 3.236682744689224e-11, 0.0, 0.0, 0.0, 1.1308053510624574e-12, 3.236682744689224e-11, 707.0908476839375, 0.0, 0.0, 1.1709744285326451e-11, 0.0, 0.0, 0.0, 525.7830490597518, -9.48407960419135, -9.00399754755199e-11, 0.0, 0.0, 0.0, -9.48407960419135, 4547.5835725663665],
        [2.34, 0.0, 0.0, 0.0, 3.7947076036992655e-19, 7.047314121155779e-19, 0.0, 2.34, 0.0, -3.7947076036992655e-19, 0.0, 0.0, 0.0, 0.0, 2.34, -7.047314121155779e-19, -0.0, 0.0, 0.0, -3.7947076036992655e-19, -7.047314121155779e-19, 0.000195, 0.0, 0.0, 3.7947076036992655e-19, 0.0, -0.0, 0.0, 1.950000000000002e-5, -2.964615315390051e-21, 7.047314121155779e-19, 0.0, 0.0, 0.0, -2.964615315390051e-21, 0.00017549999999999998],
        [[-3.011672701348624e-19, 1.6216699161107972e-19], [1.5006662579253305e-18, 1.9516240475544072e-19], [1.714662003618466e-18, -5.440603200883027e-20]],
    ),
];

#[test]
fn stiffness_and_mass_match_the_recorded_element_by_point_values() {
    // Rewriting the element integrals changes only the order of the floating-point sums:
    // every entry must agree to 1e-10 of the geometric mean of its row and column
    // diagonals (zero couplings carry round-off of that size times 1e-16), and the centres
    // to 1e-10 of the section's size.
    let scaled = |m: &Matrix6<f64>, r: &[f64; 36]| {
        let mut worst: f64 = 0.0;
        for j in 0..6 {
            for i in 0..6 {
                let scale = (m[(i, i)] * m[(j, j)]).abs().sqrt();
                worst = worst.max((m[(i, j)] - r[6 * j + i]).abs() / scale);
            }
        }
        worst
    };
    for ((name, an), (rec_name, stiffness, mass, centres)) in
        recorded_sections().iter().zip(RECORDED.iter())
    {
        assert_eq!(name, rec_name);
        let p = an.properties();
        let ds = scaled(&p.stiffness, stiffness);
        let dm = scaled(&p.mass, mass);
        assert!(ds < 1e-10, "{name}: stiffness differs by {ds:e}");
        assert!(dm < 1e-10, "{name}: mass differs by {dm:e}");
        let size = an
            .mesh()
            .nodes
            .iter()
            .fold(0.0f64, |s, x| s.max(x[0].abs()).max(x[1].abs()));
        for (got, want) in [p.mass_center, p.tension_center, p.shear_center]
            .iter()
            .zip(centres)
        {
            for k in 0..2 {
                assert!(
                    (got[k] - want[k]).abs() < 1e-10 * size,
                    "{name}: centre {got:?} vs {want:?}"
                );
            }
        }
    }
}
