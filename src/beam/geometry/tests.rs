//! Geometry tests: straight lines, arcs and polylines, their frames and twist, element
//! distribution, locating arc lengths, and every input error.

use super::*;
use crate::rotation::skew;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

type V = Vector3<f64>;
type M = Matrix3<f64>;

/// Rodrigues' formula, independent of the rotation module.
fn rodrigues(axis: &V, angle: f64) -> M {
    let n = skew(&axis.normalize());
    M::identity() + n * angle.sin() + n * n * (1.0 - angle.cos())
}

fn col(m: &M, j: usize) -> V {
    m.column(j).into()
}

fn assert_rotation(m: &M) {
    assert!((m.transpose() * m - M::identity()).norm() < 1e-13, "{m}");
    assert!((m.determinant() - 1.0).abs() < 1e-13);
    assert!((col(m, 2) - col(m, 0).cross(&col(m, 1))).norm() < 1e-13);
}

fn assert_close(a: &V, b: &V, tol: f64) {
    assert!((a - b).norm() <= tol, "{a} vs {b}");
}

fn assert_close_m(a: &M, b: &M, tol: f64) {
    assert!((a - b).norm() <= tol, "{a} vs {b}");
}

/// Every (frame, node, s) of the beam, element by element (shared nodes twice).
fn node_frames(g: &BeamGeometry) -> Vec<(M, usize, f64)> {
    let s = g.node_s();
    g.elements
        .iter()
        .flat_map(|el| {
            el.nodes
                .iter()
                .zip(&el.frames)
                .map(|(&n, f)| (*f, n, s[n]))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn assert_topology(g: &BeamGeometry, elements: usize, order: usize) {
    assert_eq!(g.elements.len(), elements);
    assert_eq!(g.nodes.len(), elements * order + 1);
    for (e, el) in g.elements.iter().enumerate() {
        assert_eq!(
            el.nodes,
            (e * order..=e * order + order).collect::<Vec<_>>()
        );
        assert_eq!(el.frames.len(), order + 1);
        el.frames.iter().for_each(assert_rotation);
    }
    let last = g.elements.last().unwrap();
    assert!((last.s_start + last.length - g.length).abs() < 1e-12 * g.length);
}

/// Centre, unit normal and unit in-plane radial direction of a tilted arc.
fn tilted_arc() -> (V, V, V) {
    let center = V::new(1.0, -2.0, 0.5);
    let normal = V::new(0.3, -0.2, 1.0).normalize();
    let radial = normal.cross(&V::x()).normalize();
    (center, normal, radial)
}

#[test]
fn straight_line_has_constant_frames() {
    let a = V::new(0.3, -1.0, 2.0);
    let d = V::new(1.0, 2.0, -0.5).normalize();
    let length = 2.5;
    let x2 = V::new(0.2, 1.0, 0.7);
    let line = ReferenceLine::Polyline(vec![a, a + d * length]);
    let g = discretize(&line, 4, 3, &x2, &Twist::None).unwrap();
    assert_topology(&g, 4, 3);
    assert!((g.length - length).abs() < 1e-14);
    let b2 = (x2 - d * d.dot(&x2)).normalize();
    let expected = M::from_columns(&[d, b2, d.cross(&b2)]);
    for (f, _, _) in node_frames(&g) {
        assert_close_m(&f, &expected, 1e-14);
    }
    for (k, (p, s)) in g.nodes.iter().zip(g.node_s()).enumerate() {
        let sk = length * k as f64 / 12.0;
        assert!((s - sk).abs() < 1e-14);
        assert_close(p, &(a + d * sk), 1e-14);
    }
    for (e, el) in g.elements.iter().enumerate() {
        assert!((el.s_start - length * e as f64 / 4.0).abs() < 1e-14);
        assert!((el.length - length / 4.0).abs() < 1e-14);
    }
    // an x2 already orthogonal to the line is kept as it is
    let g = discretize(&line, 1, 1, &b2, &Twist::None).unwrap();
    assert_close(&col(&g.elements[0].frames[1], 1), &b2, 1e-15);
}

/// The paper's example 2 arch, R = 100, 215°, 20 cubic elements, in a tilted plane.
#[test]
fn arch_of_215_degrees() {
    let (center, normal, radial) = tilted_arc();
    let (radius, sweep) = (100.0, 215f64.to_radians());
    let start = center + radial * radius;
    let line = ReferenceLine::Arc {
        start,
        center,
        sweep,
        normal: normal * 3.0,
    };
    let (elements, order) = (20, 3);
    let spacing = radius * sweep / (elements * order) as f64;
    let dphi = sweep / (elements * order) as f64;
    let tip = center + rodrigues(&normal, sweep) * (start - center);

    // x2 along the normal: b2 = n̄ everywhere, b3 = b1 × n̄ = outward radial
    // x2 towards the centre (in-plane): b2 = inward radial everywhere, b3 = n̄
    let inward = -radial;
    for x2 in [normal, inward] {
        let g = discretize(&line, elements, order, &x2, &Twist::None).unwrap();
        assert_topology(&g, elements, order);
        assert!((g.length - radius * sweep).abs() < 1e-11);
        assert_close(g.nodes.last().unwrap(), &tip, 1e-12);
        assert_close(&g.nodes[0], &start, 0.0);
        let s = g.node_s();
        for (i, p) in g.nodes.iter().enumerate() {
            let r = p - center;
            assert!((r.norm() - radius).abs() < 1e-11, "node {i} off the circle");
            assert!(r.dot(&normal).abs() < 1e-11, "node {i} off the plane");
            assert!((s[i] - spacing * i as f64).abs() < 1e-10);
            let expected = center + rodrigues(&normal, dphi * i as f64) * (start - center);
            assert_close(p, &expected, 1e-11);
            if i > 0 {
                let chord = (p - g.nodes[i - 1]).norm();
                assert!((chord - 2.0 * radius * (dphi / 2.0).sin()).abs() < 1e-11);
            }
        }
        for (f, n, _) in node_frames(&g) {
            let r = (g.nodes[n] - center) / radius;
            assert_close(&col(&f, 0), &normal.cross(&r), 1e-13);
            if x2 == normal {
                assert_close(&col(&f, 1), &normal, 1e-13);
                assert_close(&col(&f, 2), &r, 1e-13);
            } else {
                assert_close(&col(&f, 1), &(-r), 1e-13);
                assert_close(&col(&f, 2), &normal, 1e-13);
            }
        }
        let root = g.elements[0].frames[0];
        let end = g.elements[elements - 1].frames[order];
        assert_close_m(&end, &(rodrigues(&normal, sweep) * root), 1e-13);
    }
}

#[test]
fn arc_with_negative_sweep_and_offset_center() {
    // centre off the plane of the circle: the circle is centred at (0, 0, 0), radius 2
    let line = ReferenceLine::Arc {
        start: V::new(2.0, 0.0, 0.0),
        center: V::new(0.0, 0.0, 5.0),
        sweep: -FRAC_PI_2,
        normal: V::z(),
    };
    let g = discretize(&line, 3, 2, &V::z(), &Twist::None).unwrap();
    assert!((g.length - PI).abs() < 1e-14);
    assert_close(g.nodes.last().unwrap(), &V::new(0.0, -2.0, 0.0), 1e-14);
    for (k, p) in g.nodes.iter().enumerate() {
        let phi = -FRAC_PI_2 * k as f64 / 6.0;
        assert_close(p, &V::new(2.0 * phi.cos(), 2.0 * phi.sin(), 0.0), 1e-14);
    }
    let root = g.elements[0].frames[0];
    assert_close(&col(&root, 0), &V::new(0.0, -1.0, 0.0), 1e-15);
    assert_close(&col(&root, 1), &V::z(), 1e-15);
    // tangents point from each node to the next
    for (f, n, _) in node_frames(&g) {
        if n + 1 < g.nodes.len() {
            assert!(col(&f, 0).dot(&(g.nodes[n + 1] - g.nodes[n])) > 0.0);
        }
    }
}

#[test]
fn full_circle_is_an_open_ring() {
    for sweep in [TAU, -TAU, 360f64.to_radians()] {
        let line = ReferenceLine::Arc {
            start: V::new(1.0, 0.0, 0.0),
            center: V::zeros(),
            sweep,
            normal: V::z(),
        };
        let g = discretize(&line, 4, 2, &V::z(), &Twist::None).unwrap();
        assert_eq!(g.nodes.len(), 9);
        assert_close(&g.nodes[8], &g.nodes[0], 1e-15);
        let (first, last) = (g.elements[0].frames[0], g.elements[3].frames[2]);
        assert_close_m(&first, &last, 1e-14);
    }
}

/// The frame is a smooth function of s: consecutive frames differ by exactly the transport
/// over the node spacing, `R₀(s + Δs) = Q(n̄, Δφ) R₀(s) X(Δτ)`, and the frames of a node
/// shared by two elements agree.
#[test]
fn arc_frames_are_smooth_in_s() {
    let (center, normal, radial) = tilted_arc();
    let (radius, sweep) = (100.0, 215f64.to_radians());
    let line = ReferenceLine::Arc {
        start: center + radial * radius,
        center,
        sweep,
        normal,
    };
    let x2 = V::new(0.3, 0.9, -0.4);
    for twist in [Twist::None, Twist::Linear { total: 1.3 }] {
        let g = discretize(&line, 7, 4, &x2, &twist).unwrap();
        let frames = node_frames(&g);
        let total = match twist {
            Twist::Linear { total } => total,
            _ => 0.0,
        };
        for w in frames.windows(2) {
            let ((f0, n0, s0), (f1, n1, s1)) = (w[0], w[1]);
            if n0 == n1 {
                assert_close_m(&f0, &f1, 1e-14);
                continue;
            }
            let ds = s1 - s0;
            let dphi = ds / radius;
            let dtau = total * ds / g.length;
            let expected = rodrigues(&normal, dphi) * f0 * rodrigues(&V::x(), dtau);
            assert_close_m(&f1, &expected, 1e-13);
            // and the difference is first order in the spacing, with the material
            // curvature of the arc: |ΔR| ≈ |Δs| |κ|, κ = n̄/ρ + τ' b̄₁ (orthogonal parts)
            let kappa = (1.0 / (radius * radius) + (total / g.length).powi(2)).sqrt();
            let rate = (f1 - f0).norm() / (2f64.sqrt() * ds);
            assert!((rate - kappa).abs() < 1e-2 * kappa, "{rate} vs {kappa}");
        }
    }
}

/// An L-shaped polyline with arbitrary orientation, 3 + 1 long.
fn l_shape(q: &M) -> Vec<V> {
    let origin = V::new(0.5, 1.0, -2.0);
    [V::zeros(), V::new(3.0, 0.0, 0.0), V::new(3.0, 1.0, 0.0)]
        .iter()
        .map(|p| origin + q * p)
        .collect()
}

#[test]
fn l_shaped_polyline_has_two_frames_at_the_corner() {
    let q = rodrigues(&V::new(1.0, -0.4, 0.8), 0.9);
    let points = l_shape(&q);
    let (ex, ey, ez) = (q * V::x(), q * V::y(), q * V::z());
    let kink = rodrigues(&ez, FRAC_PI_2);
    let line = ReferenceLine::Polyline(points.clone());
    for (x2, b2_after) in [(ey, -ex), (ez, ez), (ey + ez, ez - ex)] {
        let g = discretize(&line, 4, 2, &x2, &Twist::None).unwrap();
        assert_topology(&g, 4, 2);
        // lengths 3 and 1 with 4 elements: 3 + 1 elements
        assert!(g.elements.iter().all(|el| (el.length - 1.0).abs() < 1e-14));
        assert!((g.length - 4.0).abs() < 1e-14);
        let corner = 6;
        assert_close(&g.nodes[corner], &points[1], 0.0);
        assert_eq!(g.elements[2].nodes[2], corner);
        assert_eq!(g.elements[3].nodes[0], corner);
        let before = g.elements[2].frames[2];
        let after = g.elements[3].frames[0];
        assert_close(&col(&before, 0), &ex, 1e-14);
        assert_close(&col(&after, 0), &ey, 1e-14);
        assert_close_m(&after, &(kink * before), 1e-14);
        assert_close(&col(&after, 1), &b2_after.normalize(), 1e-14);
        // constant frames on each side
        for (f, n, _) in node_frames(&g) {
            let side = if n < corner || (n == corner && f == before) {
                before
            } else {
                after
            };
            assert_close_m(&f, &side, 1e-15);
        }
        // nodes equally spaced on each segment
        for (k, p) in g.nodes.iter().enumerate() {
            let expected = if k <= corner {
                points[0] + ex * (0.5 * k as f64)
            } else {
                points[1] + ey * (0.5 * (k - corner) as f64)
            };
            assert_close(p, &expected, 1e-14);
        }
    }
}

#[test]
fn twist_carries_across_a_corner() {
    let q = rodrigues(&V::new(0.2, 1.0, 0.1), 2.0);
    let line = ReferenceLine::Polyline(l_shape(&q));
    let g = discretize(&line, 8, 3, &(q * V::y()), &Twist::Linear { total: 2.0 }).unwrap();
    // 6 + 2 elements; corner at s = 3 with τ = 1.5 on both sides
    let kink = rodrigues(&(q * V::z()), FRAC_PI_2);
    let (before, after) = (g.elements[5].frames[3], g.elements[6].frames[0]);
    assert_close_m(&after, &(kink * before), 1e-14);
    let b2 = q * V::y();
    let b3 = q * V::z();
    let expected = b2 * 1.5f64.cos() + b3 * 1.5f64.sin();
    assert_close(&col(&before, 1), &expected, 1e-14);
}

#[test]
fn corners_of_various_angles() {
    // a zig-zag in 3D: frames stay orthonormal, tangents exact, K relates the sides
    let points = vec![
        V::zeros(),
        V::new(1.0, 0.0, 0.0),
        V::new(1.0, 1.0, 0.2),
        V::new(0.0, 1.1, 0.2),  // 90°-ish turn
        V::new(1.0, 1.2, 0.25), // almost turning back
        V::new(2.0, 1.2, 0.25), // almost straight on
        V::new(3.0, 1.2, 0.25 + 1e-9),
    ];
    let line = ReferenceLine::Polyline(points.clone());
    let g = discretize(&line, 12, 2, &V::new(0.0, 0.0, 1.0), &Twist::None).unwrap();
    assert_topology(&g, 12, 2);
    let mut last_frame: Option<(M, usize)> = None;
    for el in &g.elements {
        let f = el.frames[0];
        let t = (g.nodes[el.nodes[2]] - g.nodes[el.nodes[0]]).normalize();
        assert_close(&col(&f, 0), &t, 1e-12);
        if let Some((prev, node)) = last_frame {
            if node == el.nodes[0] {
                let (a, b) = (col(&prev, 0), col(&f, 0));
                let v = a.cross(&b);
                let k = if v.norm() > 1e-14 {
                    rodrigues(&v, v.norm().atan2(a.dot(&b)))
                } else {
                    M::identity()
                };
                assert_close_m(&f, &(k * prev), 1e-12);
            }
        }
        last_frame = Some((el.frames[2], el.nodes[2]));
    }
}

#[test]
fn element_distribution_over_segments() {
    assert_eq!(distribute(&[3.0, 1.0], 4), vec![3, 1]);
    assert_eq!(distribute(&[3.0, 1.0], 5), vec![4, 1]);
    assert_eq!(distribute(&[10.0, 0.1], 3), vec![2, 1]);
    assert_eq!(distribute(&[10.0, 0.1], 2), vec![1, 1]);
    assert_eq!(distribute(&[1.0, 1.0], 3), vec![2, 1]);
    assert_eq!(distribute(&[1.0, 1.0 + 1e-12, 1.0], 6), vec![2, 2, 2]);
    assert_eq!(distribute(&[2.0, 1.0, 1.0], 8), vec![4, 2, 2]);
    // Σ = elements, ≥ 1 each, within the upper quota, and the longest element is minimal
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..300 {
        let lengths: Vec<f64> = (0..3).map(|_| 0.05 + next()).collect();
        let total: f64 = lengths.iter().sum();
        for elements in 3..=9 {
            let counts = distribute(&lengths, elements);
            assert_eq!(counts.iter().sum::<usize>(), elements);
            let worst = |c: &[usize]| (0..3).map(|k| lengths[k] / c[k] as f64).fold(0.0, f64::max);
            for k in 0..3 {
                assert!(counts[k] >= 1);
                let quota = elements as f64 * lengths[k] / total;
                assert!(counts[k] as f64 <= quota.ceil() + 1e-9);
            }
            let best = (1..elements)
                .flat_map(|a| (1..elements - a).map(move |b| [a, b, elements - a - b]))
                .map(|c| worst(&c[..]))
                .fold(f64::INFINITY, f64::min);
            assert!(worst(&counts[..]) <= best * (1.0 + 1e-8));
        }
    }
}

#[test]
fn polyline_elements_follow_the_distribution() {
    let points = vec![V::zeros(), V::new(10.0, 0.0, 0.0), V::new(10.0, 0.1, 0.0)];
    let g = discretize(
        &ReferenceLine::Polyline(points),
        3,
        3,
        &V::z(),
        &Twist::None,
    );
    let g = g.unwrap();
    let lengths: Vec<f64> = g.elements.iter().map(|el| el.length).collect();
    for (got, want) in lengths.iter().zip([5.0, 5.0, 0.1]) {
        assert!((got - want).abs() < 1e-15, "{lengths:?}");
    }
    assert!((g.elements[2].s_start - 10.0).abs() < 1e-14);
}

#[test]
fn linear_twist_of_90_degrees() {
    let d = V::new(-1.0, 0.5, 2.0).normalize();
    let a = V::new(1.0, 2.0, 3.0);
    let line = ReferenceLine::Polyline(vec![a, a + d * 4.0]);
    let x2 = V::new(1.0, 1.0, 0.0);
    let twist = Twist::Linear { total: FRAC_PI_2 };
    let g = discretize(&line, 5, 3, &x2, &twist).unwrap();
    let plain = discretize(&line, 5, 3, &x2, &Twist::None).unwrap();
    let root = plain.elements[0].frames[0];
    let (b2, b3) = (col(&root, 1), col(&root, 2));
    assert_close_m(&g.elements[0].frames[0], &root, 0.0);
    let tip = g.elements[4].frames[3];
    assert_close(&col(&tip, 1), &b3, 1e-14);
    assert_close(&col(&tip, 1), &(rodrigues(&d, FRAC_PI_2) * b2), 1e-14);
    assert_close(&col(&tip, 2), &(-b2), 1e-14);
    for (f, _, s) in node_frames(&g) {
        let tau = FRAC_PI_2 * s / 4.0;
        assert_close(&col(&f, 0), &d, 1e-15);
        assert_close(&col(&f, 1), &(b2 * tau.cos() + b3 * tau.sin()), 1e-14);
    }
}

#[test]
fn table_twist() {
    let line = ReferenceLine::Polyline(vec![V::zeros(), V::new(0.0, 0.0, 2.0)]);
    let x2 = V::x();
    let rows = vec![(0.0, 0.0), (0.5, 0.4), (2.0 * (1.0 - 1e-12), -0.2)];
    let g = discretize(&line, 8, 1, &x2, &Twist::Table(rows)).unwrap();
    let expected = |s: f64| {
        if s <= 0.5 {
            0.8 * s
        } else {
            0.4 - 0.6 * (s - 0.5) / 1.5
        }
    };
    for (f, _, s) in node_frames(&g) {
        let tau = expected(s);
        assert_close(&col(&f, 1), &V::new(tau.cos(), tau.sin(), 0.0), 1e-12);
    }
    // a table is relative to its root value: shifted by 0.3 it is the linear twist
    let shifted = Twist::Table(vec![(-1.0, 0.3 - 0.3), (0.0, 0.3), (2.0, 0.9)]);
    let g = discretize(&line, 4, 2, &x2, &shifted).unwrap();
    let linear = discretize(&line, 4, 2, &x2, &Twist::Linear { total: 0.6 }).unwrap();
    for (el, lin) in g.elements.iter().zip(&linear.elements) {
        for (f, fl) in el.frames.iter().zip(&lin.frames) {
            assert_close_m(f, fl, 1e-14);
        }
    }
    assert_close(&col(&g.elements[0].frames[0], 1), &x2, 1e-15);
}

#[test]
fn locate_and_node_at_round_trips() {
    let arc = ReferenceLine::Arc {
        start: V::new(0.0, 0.0, 0.0),
        center: V::new(0.0, 100.0, 0.0),
        sweep: 215f64.to_radians(),
        normal: V::z(),
    };
    let poly = ReferenceLine::Polyline(l_shape(&M::identity()));
    for (line, order) in [
        (arc, 3),
        (poly, 2),
        (ReferenceLine::Polyline(l_shape(&M::identity())), 1),
    ] {
        let g = discretize(&line, 6, order, &V::z(), &Twist::None).unwrap();
        let s = g.node_s();
        let h = s
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        for (i, &si) in s.iter().enumerate() {
            assert_eq!(g.node_at(si, 1e-9), Some(i));
            assert_eq!(g.node_at(si + 0.4 * h, 0.5 * h), Some(i));
            assert_eq!(g.node_at(si + 0.4 * h, 0.3 * h), None);
            let (e, xi) = g.locate(si).unwrap();
            let el = &g.elements[e];
            let j = ((xi + 1.0) * order as f64 / 2.0).round() as usize;
            assert_eq!(el.nodes[j], i);
            assert!((xi - (-1.0 + 2.0 * j as f64 / order as f64)).abs() < 1e-12);
        }
        for k in 0..=97 {
            let sk = g.length * k as f64 / 97.0;
            let (e, xi) = g.locate(sk).unwrap();
            let el = &g.elements[e];
            assert!((-1.0..=1.0).contains(&xi));
            let back = el.s_start + (xi + 1.0) / 2.0 * el.length;
            assert!((back - sk).abs() < 1e-12 * g.length);
        }
        // boundaries: the element that starts there; the tip belongs to the last one
        assert_eq!(g.locate(0.0), Some((0, -1.0)));
        assert_eq!(g.locate(g.elements[2].s_start), Some((2, -1.0)));
        let (e, xi) = g.locate(g.length).unwrap();
        assert_eq!(e, 5);
        assert!((xi - 1.0).abs() < 1e-12);
        assert_eq!(g.locate(g.length * (1.0 + 1e-12)).unwrap().0, 5);
        assert_eq!(g.locate(-1e-12 * g.length), Some((0, -1.0)));
        assert_eq!(g.locate(g.length * (1.0 + 1e-6)), None);
        assert_eq!(g.locate(-1e-6 * g.length), None);
        assert_eq!(g.locate(f64::NAN), None);
        assert_eq!(g.node_at(f64::NAN, 1.0), None);
        assert_eq!(g.node_at(0.0, -1.0), None);
        assert_eq!(g.node_at(0.0, f64::NAN), None);
        assert_eq!(g.node_at(g.length, 0.0), Some(g.nodes.len() - 1));
    }
}

fn polyline(points: &[[f64; 3]]) -> ReferenceLine {
    ReferenceLine::Polyline(points.iter().map(|p| V::from(*p)).collect())
}

fn arc(start: [f64; 3], center: [f64; 3], sweep_deg: f64, normal: [f64; 3]) -> ReferenceLine {
    ReferenceLine::Arc {
        start: V::from(start),
        center: V::from(center),
        sweep: sweep_deg.to_radians(),
        normal: V::from(normal),
    }
}

/// The error of `discretize`, checking that it is displayed with `phrase` and blames `key`.
fn error(
    line: &ReferenceLine,
    elements: usize,
    order: usize,
    x2: V,
    twist: &Twist,
    phrase: &str,
    key: &str,
) -> GeometryError {
    let err = discretize(line, elements, order, &x2, twist).unwrap_err();
    let text = err.to_string();
    assert!(text.contains(phrase), "{text:?} lacks {phrase:?}");
    assert_eq!(err.key(), key, "{text}");
    err
}

#[test]
fn invalid_inputs_are_reported() {
    use GeometryError as E;
    let straight = polyline(&[[0.0; 3], [1.0, 0.0, 0.0]]);
    let none = &Twist::None;
    let z = V::z();
    let e = error;
    assert_eq!(
        e(&straight, 2, 0, z, none, "must be 1..=8", "order"),
        E::Order(0)
    );
    assert_eq!(
        e(&straight, 2, 9, z, none, "order = 9", "order"),
        E::Order(9)
    );
    assert_eq!(
        e(&straight, 0, 3, z, none, "elements = 0", "elements"),
        E::NoElements
    );
    let one = polyline(&[[0.0; 3]]);
    assert_eq!(
        e(&one, 1, 1, z, none, "1 point(s)", "points"),
        E::TooFewPoints(1)
    );
    let empty = ReferenceLine::Polyline(vec![]);
    assert_eq!(
        e(&empty, 1, 1, z, none, "need at least 2", "points"),
        E::TooFewPoints(0)
    );
    let dup = polyline(&[[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]);
    let msg = "zero-length segment 2: points 2 and 3 coincide";
    assert_eq!(
        e(&dup, 3, 1, z, none, msg, "points"),
        E::ZeroLengthSegment(2)
    );
    let same = polyline(&[[1.0; 3], [1.0; 3]]);
    assert_eq!(
        e(&same, 1, 1, z, none, "segment 1", "points"),
        E::ZeroLengthSegment(1)
    );
    let three = polyline(&[[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0]]);
    let msg = "polyline has 3 segments but elements = 2: need at least one element per segment";
    assert_eq!(
        e(&three, 2, 3, z, none, msg, "elements"),
        E::TooFewElements {
            segments: 3,
            elements: 2
        }
    );
    let back = polyline(&[[0.0; 3], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]]);
    let msg = "turns back on itself at point 2";
    assert_eq!(
        e(&back, 2, 1, z, none, msg, "points"),
        E::TurnsBack { point: 2 }
    );
    let nan = polyline(&[[0.0; 3], [1.0, f64::NAN, 0.0]]);
    let msg = "polyline point 2 is not finite";
    let err = e(&nan, 1, 1, z, none, msg, "points");
    assert_eq!(err, not_finite("points", "polyline point 2"));

    // arcs
    let good = |sweep| arc([1.0, 0.0, 0.0], [0.0; 3], sweep, [0.0, 0.0, 1.0]);
    assert!(discretize(&good(90.0), 2, 2, &z, none).is_ok());
    let msg = "arc normal is zero";
    let zero_normal = arc([1.0, 0.0, 0.0], [0.0; 3], 90.0, [0.0; 3]);
    assert_eq!(e(&zero_normal, 2, 2, z, none, msg, "arc"), E::ZeroNormal);
    let msg = "arc normal is parallel to start − center";
    let on_axis = arc([0.0, 0.0, 2.0], [0.0; 3], 90.0, [0.0, 0.0, 1.0]);
    assert_eq!(e(&on_axis, 2, 2, z, none, msg, "arc"), E::StartOnAxis);
    let at_center = arc([0.0; 3], [0.0; 3], 90.0, [0.0, 0.0, 1.0]);
    assert_eq!(
        e(&at_center, 2, 2, z, none, "start lies on", "arc"),
        E::StartOnAxis
    );
    let msg = "need 0 < |sweep| ≤ 360°";
    assert_eq!(e(&good(0.0), 2, 2, z, none, msg, "arc"), E::Sweep(0.0));
    let over = good(361.0);
    assert_eq!(
        e(&over, 2, 2, z, none, "361", "arc"),
        E::Sweep(361f64.to_radians())
    );
    let under = good(-400.0);
    assert_eq!(
        e(&under, 2, 2, z, none, msg, "arc"),
        E::Sweep((-400f64).to_radians())
    );
    let msg = "arc sweep is not finite";
    e(&good(f64::NAN), 2, 2, z, none, msg, "arc");
    let inf_center = arc(
        [1.0, 0.0, 0.0],
        [f64::INFINITY, 0.0, 0.0],
        9.0,
        [0.0, 0.0, 1.0],
    );
    e(
        &inf_center,
        2,
        2,
        z,
        none,
        "arc center is not finite",
        "arc",
    );

    // x2
    let msg = "x2 is zero";
    assert_eq!(e(&straight, 1, 1, V::zeros(), none, msg, "x2"), E::ZeroX2);
    let msg = "x2 is parallel to the beam axis at the root";
    let nearly = V::new(-3.0, 3e-7, 0.0);
    assert_eq!(
        e(&straight, 1, 1, nearly, none, msg, "x2"),
        E::X2ParallelToAxis
    );
    let tangent_of_arc = V::new(0.0, 1.0, 0.0);
    assert_eq!(
        e(&good(90.0), 1, 1, tangent_of_arc, none, msg, "x2"),
        E::X2ParallelToAxis
    );
    let g = discretize(&straight, 1, 1, &V::new(1.0, 1e-5, 0.0), none).unwrap();
    assert_close(&col(&g.elements[0].frames[0], 1), &V::y(), 1e-15);
    let msg = "x2 is not finite";
    e(&straight, 1, 1, V::new(0.0, f64::NAN, 1.0), none, msg, "x2");

    // twist
    let bad = Twist::Linear { total: f64::NAN };
    e(
        &straight,
        1,
        1,
        z,
        &bad,
        "twist total is not finite",
        "twist",
    );
    let short = Twist::Table(vec![(0.0, 0.0)]);
    e(
        &straight,
        1,
        1,
        z,
        &short,
        "1 row(s): need at least 2",
        "twist",
    );
    let flat = Twist::Table(vec![(0.0, 0.0), (0.5, 0.1), (0.5, 0.2), (1.0, 0.0)]);
    let msg = "arc lengths must increase: row 3 has s = 0.5 after s = 0.5";
    e(&straight, 1, 1, z, &flat, msg, "twist");
    let late = Twist::Table(vec![(0.1, 0.0), (1.0, 0.0)]);
    let msg = "covers s from 0.1 to 1, but it must cover the whole beam, 0 to L = 1";
    e(&straight, 1, 1, z, &late, msg, "twist");
    let early = Twist::Table(vec![(0.0, 0.0), (0.9, 0.0)]);
    e(
        &straight,
        1,
        1,
        z,
        &early,
        "covers s from 0 to 0.9",
        "twist",
    );
    let nan_row = Twist::Table(vec![(0.0, 0.0), (1.0, f64::NAN)]);
    e(
        &straight,
        1,
        1,
        z,
        &nan_row,
        "twist table row 2 is not finite",
        "twist",
    );
}

#[test]
fn every_order_puts_nodes_on_the_circle() {
    let line = arc([0.0; 3], [0.0, 100.0, 0.0], 215.0, [0.0, 0.0, 1.0]);
    for order in 1..=MAX_ORDER {
        let g = discretize(&line, 5, order, &V::z(), &Twist::None).unwrap();
        assert_topology(&g, 5, order);
        let center = V::new(0.0, 100.0, 0.0);
        for p in &g.nodes {
            assert!(((p - center).norm() - 100.0).abs() < 1e-11);
        }
        let s = g.node_s();
        let spacing = 100.0 * 215f64.to_radians() / (5 * order) as f64;
        for w in s.windows(2) {
            assert!((w[1] - w[0] - spacing).abs() < 1e-11);
        }
    }
}
