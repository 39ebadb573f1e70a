//! Finite-element reference geometry of a beam: the nodes on the reference line and the initial
//! section frames `R₀ = [b̄₁ b̄₂ b̄₃]` (Wang 2015 §2.1: `R₀` brings the inertial basis to the
//! undeformed section basis `B₀`) at every node of every element.
//!
//! The reference lines and their parametrisation are in `line.rs`, the parallel-transported
//! section frames in `frame.rs`, the twist law in `twist.rs`; this file holds the public
//! types and puts the elements together.
//!
//! # Elements
//! Element `e` has `order + 1` nodes, equally spaced in arc length along the exact line, with
//! the element coordinate `ξ = 2 (s − s_e)/ℓ_e − 1 ∈ [−1, 1]` (node `j` at `ξ_j = −1 + 2j/p`).
//! Global nodes are numbered from the root: element `e` holds nodes `e·p … e·p + p`, so
//! neighbouring elements share their end node. On a polyline, elements never straddle a corner;
//! segment `k` gets `n_k ≥ 1` elements of length `ℓ_k/n_k`, distributed by [`distribute`].

mod frame;
mod line;
#[cfg(test)]
mod tests;
mod twist;

use frame::twisted;
use line::{arc_piece, polyline_pieces, Piece};
use nalgebra::{Matrix3, Vector3};
use std::fmt;
use twist::TwistLaw;

/// Highest Lagrange order accepted by [`discretize`].
pub const MAX_ORDER: usize = 8;

/// `x2` is rejected as parallel to the tangent when the part of the unit `x2` orthogonal to the
/// tangent is shorter than this.
pub const PARALLEL_LIMIT: f64 = 1e-6;

/// A polyline segment is of zero length when `ℓ_k ≤ ZERO_LENGTH · Σℓ`.
const ZERO_LENGTH: f64 = 1e-12;

/// A corner is a 180° turn when `|t_k × t_{k+1}|` is below this while `t_kᵀ t_{k+1} < 0`
/// (the corner angle is then within 1e-6 rad of π).
const ANTIPARALLEL_LIMIT: f64 = 1e-6;

/// The start is on the arc's axis when `ρ ≤ ON_AXIS · |start − center|`.
const ON_AXIS: f64 = 1e-12;

/// Relative slack on `|sweep| ≤ 2π`, so that `360°.to_radians()` passes whatever its rounding.
const SWEEP_SLACK: f64 = 1e-12;

/// Relative tolerance (of the beam length) with which a twist table must cover `[0, L]`.
const COVER_TOL: f64 = 1e-9;

/// Relative tolerance (of the beam length) with which [`BeamGeometry::locate`] accepts an
/// arc length just outside `[0, L]`.
const LOCATE_TOL: f64 = 1e-10;

/// Relative tolerance under which two element lengths are a tie in [`distribute`].
const TIE: f64 = 1e-9;

/// The reference line of a beam, from root to tip.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceLine {
    /// Straight segments through the points (at least two, consecutive points distinct).
    Polyline(Vec<Vector3<f64>>),
    /// Circular arc from `start`, turning about the axis through `center` along `normal`
    /// (right-hand rule) by `sweep` radians, `0 < |sweep| ≤ 2π`.
    Arc {
        /// First point of the arc (m).
        start: Vector3<f64>,
        /// Centre of the circle (m).
        center: Vector3<f64>,
        /// Signed angle swept from `start` (rad).
        sweep: f64,
        /// Axis of the turn (unit vector).
        normal: Vector3<f64>,
    },
}

/// Pretwist of the sections about the tangent `b̄₁`, as an angle `τ(s)` (rad, right-hand rule)
/// added to the parallel-transported frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Twist {
    /// No twist, `τ = 0`.
    None,
    /// Linear from 0 at the root to `total` (rad) at the tip: `τ(s) = total · s/L`.
    Linear {
        /// Twist at the tip (rad).
        total: f64,
    },
    /// Piecewise linear table of (arc length s, angle rad), s strictly increasing, covering
    /// `[0, L]` (within `1e-9 L`). The angles are taken relative to the table's value at `s = 0`,
    /// `τ(s) = T(s) − T(0)`, so that the root section keeps the orientation given by `x2`.
    Table(Vec<(f64, f64)>),
}

/// The finite-element reference geometry of a beam.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamGeometry {
    /// Global nodes, root first, tip last; element end nodes are shared. A model's joint
    /// nodes (on no element) may follow the tip.
    pub nodes: Vec<Vector3<f64>>,
    /// Elements from root to tip.
    pub elements: Vec<ElementGeometry>,
    /// Arc length of the reference line, `L`.
    pub length: f64,
}

/// One element of a [`BeamGeometry`].
#[derive(Clone, Debug, PartialEq)]
pub struct ElementGeometry {
    /// `order + 1` global node indices, in order along the element.
    pub nodes: Vec<usize>,
    /// `R₀` at each of the element's nodes: columns `b̄₁` (unit tangent), `b̄₂`,
    /// `b̄₃ = b̄₁ × b̄₂`. At a polyline corner the two elements meeting there store different
    /// frames for the shared node.
    pub frames: Vec<Matrix3<f64>>,
    /// Arc length of the element's first node.
    pub s_start: f64,
    /// Arc length of the element.
    pub length: f64,
}

/// Why a reference line could not be discretized. Points, segments and table rows are
/// numbered from 1.
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryError {
    /// `order` outside `1..=MAX_ORDER`.
    Order(usize),
    /// `elements = 0`.
    NoElements,
    /// An input is NaN or infinite: the `[beam]` key and a description of the value.
    NotFinite {
        /// The `[beam]` key.
        key: &'static str,
        /// Which value and what it is.
        what: String,
    },
    /// A polyline with fewer than two points (the count).
    TooFewPoints(usize),
    /// Segment `k` (from point `k` to point `k + 1`) has zero length.
    ZeroLengthSegment(usize),
    /// Fewer elements than polyline segments.
    TooFewElements {
        /// Segments of the polyline.
        segments: usize,
        /// Elements asked for.
        elements: usize,
    },
    /// The polyline turns back on itself (a 180° corner) at this point.
    TurnsBack {
        /// The point (from 1).
        point: usize,
    },
    /// The arc's normal is the zero vector.
    ZeroNormal,
    /// `start − center` is parallel to the arc's normal (or zero): radius 0.
    StartOnAxis,
    /// The sweep (rad) is 0 or beyond a full turn.
    Sweep(f64),
    /// `x2` is the zero vector.
    ZeroX2,
    /// `x2` is (nearly) parallel to the tangent at the root.
    X2ParallelToAxis,
    /// The twist table is unusable (the reason).
    TwistTable(String),
}

impl GeometryError {
    /// The `[beam]` key of the model file at fault: `order`, `elements`, `points`, `arc`,
    /// `x2` or `twist`.
    pub fn key(&self) -> &'static str {
        match self {
            Self::Order(_) => "order",
            Self::NoElements | Self::TooFewElements { .. } => "elements",
            Self::TooFewPoints(_) | Self::ZeroLengthSegment(_) | Self::TurnsBack { .. } => "points",
            Self::ZeroNormal | Self::StartOnAxis | Self::Sweep(_) => "arc",
            Self::ZeroX2 | Self::X2ParallelToAxis => "x2",
            Self::TwistTable(_) => "twist",
            Self::NotFinite { key, .. } => key,
        }
    }
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Order(p) => write!(
                f,
                "order = {p} is out of range: the Lagrange order must be 1..={MAX_ORDER} \
                 (3 = cubic, 4 nodes per element)"
            ),
            Self::NoElements => write!(f, "elements = 0: need at least 1 element"),
            Self::NotFinite { what, .. } => write!(f, "{what} is not finite (NaN or infinity)"),
            Self::TooFewPoints(n) => {
                write!(f, "polyline has {n} point(s): need at least 2")
            }
            Self::ZeroLengthSegment(k) => write!(
                f,
                "zero-length segment {k}: points {k} and {} coincide (counting from 1)",
                k + 1
            ),
            Self::TooFewElements { segments, elements } => write!(
                f,
                "polyline has {segments} segments but elements = {elements}: \
                 need at least one element per segment"
            ),
            Self::TurnsBack { point } => write!(
                f,
                "polyline turns back on itself at point {point} (a 180° corner, counting \
                 from 1): the section frame cannot be carried across it"
            ),
            Self::ZeroNormal => write!(f, "arc normal is zero: it must give the arc's axis"),
            Self::StartOnAxis => write!(
                f,
                "arc normal is parallel to start − center (or start = center): start lies on \
                 the axis, so the radius would be 0"
            ),
            Self::Sweep(sweep) => write!(
                f,
                "arc sweep = {}° ({sweep} rad): need 0 < |sweep| ≤ 360°",
                sweep.to_degrees()
            ),
            Self::ZeroX2 => write!(
                f,
                "x2 is zero: it must give the direction of the section x2 axis at the root"
            ),
            Self::X2ParallelToAxis => write!(
                f,
                "x2 is parallel to the beam axis at the root: it needs a component orthogonal \
                 to the tangent (at least {PARALLEL_LIMIT:e} of its length)"
            ),
            Self::TwistTable(reason) => write!(f, "twist table: {reason}"),
        }
    }
}

impl std::error::Error for GeometryError {}

/// Discretizes `line` into `elements` Lagrange elements of order `order` (1..=8), with the
/// section frames set by `x2_root` (direction of the section x2 axis at the root) and `twist`.
/// See the [module documentation](self) and the files it names (`line.rs`, `frame.rs`,
/// `twist.rs`) for the formulas and conventions.
pub fn discretize(
    line: &ReferenceLine,
    elements: usize,
    order: usize,
    x2_root: &Vector3<f64>,
    twist: &Twist,
) -> Result<BeamGeometry, GeometryError> {
    if !(1..=MAX_ORDER).contains(&order) {
        return Err(GeometryError::Order(order));
    }
    if elements == 0 {
        return Err(GeometryError::NoElements);
    }
    check_finite("x2", "x2", x2_root)?;
    let (pieces, counts) = match line {
        ReferenceLine::Polyline(points) => {
            let pieces = polyline_pieces(points, x2_root)?;
            if elements < pieces.len() {
                return Err(GeometryError::TooFewElements {
                    segments: pieces.len(),
                    elements,
                });
            }
            let lengths: Vec<f64> = pieces.iter().map(Piece::length).collect();
            let counts = distribute(&lengths, elements);
            (pieces, counts)
        }
        ReferenceLine::Arc {
            start,
            center,
            sweep,
            normal,
        } => (
            vec![arc_piece(start, center, *sweep, normal, x2_root)?],
            vec![elements],
        ),
    };
    let length = pieces.iter().map(Piece::length).sum();
    let law = TwistLaw::new(twist, length)?;
    Ok(assemble(&pieces, &counts, order, &law))
}

/// Distributes `elements` (≥ `lengths.len()`) over segments of the given lengths: each segment
/// starts with one element, and the remaining `elements − m` are handed out one at a time, each
/// to the segment whose elements are currently the longest (largest `ℓ_k/n_k`; lengths within a
/// relative 1e-9 are a tie, won by the earlier segment). This is Adams' divisor method: the
/// counts sum to `elements`, every `n_k ≥ 1`, `n_k ≤ ⌈elements · ℓ_k/Σℓ⌉`, and the longest
/// element `max ℓ_k/n_k` is as short as any distribution can make it. Equal segments with
/// `elements` a multiple of their number get equal counts.
pub fn distribute(lengths: &[f64], elements: usize) -> Vec<usize> {
    let mut counts = vec![1usize; lengths.len()];
    let element_length = |k: usize, counts: &[usize]| lengths[k] / counts[k] as f64;
    for _ in lengths.len()..elements {
        let mut best = 0;
        for k in 1..lengths.len() {
            if element_length(k, &counts) > element_length(best, &counts) * (1.0 + TIE) {
                best = k;
            }
        }
        counts[best] += 1;
    }
    counts
}

impl BeamGeometry {
    /// The element containing arc length `s` and the element coordinate
    /// `ξ = 2 (s − s_e)/ℓ_e − 1 ∈ [−1, 1]` there. At an element boundary the element that
    /// starts there is returned (`ξ = −1`), at the tip the last element (`ξ = 1`). Arc lengths
    /// up to `1e-10 L` outside `[0, L]` are taken as the root or tip; beyond that, or NaN, `None`.
    pub fn locate(&self, s: f64) -> Option<(usize, f64)> {
        let tol = LOCATE_TOL * self.length;
        if s.is_nan() || s < -tol || s > self.length + tol || self.elements.is_empty() {
            return None;
        }
        let e = self
            .elements
            .partition_point(|el| el.s_start <= s)
            .saturating_sub(1);
        let el = &self.elements[e];
        let xi = (2.0 * (s - el.s_start) / el.length - 1.0).clamp(-1.0, 1.0);
        Some((e, xi))
    }

    /// The node whose arc length is nearest to `s`, if it is within `tol` (≥ 0) of `s`.
    pub fn node_at(&self, s: f64, tol: f64) -> Option<usize> {
        if !s.is_finite() || tol.is_nan() || tol < 0.0 {
            return None;
        }
        let (node, distance) = self
            .node_s()
            .iter()
            .map(|&sn| (sn - s).abs())
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        (distance <= tol).then_some(node)
    }

    /// Arc length of every node of the elements: `s_e + ℓ_e j/p` for node `j` of element
    /// `e`, the tip at `L` (nodes beyond the elements', joint nodes, are not on the beam).
    pub fn node_s(&self) -> Vec<f64> {
        let on_beam = self
            .elements
            .last()
            .and_then(|e| e.nodes.last())
            .map_or(0, |&n| n + 1);
        let mut s = vec![0.0; on_beam];
        for el in &self.elements {
            let p = el.nodes.len().saturating_sub(1).max(1) as f64;
            for (j, &node) in el.nodes.iter().enumerate() {
                s[node] = el.s_start + el.length * j as f64 / p;
            }
        }
        if let Some(tip) = s.last_mut() {
            *tip = self.length;
        }
        s
    }
}
fn not_finite(key: &'static str, what: &str) -> GeometryError {
    GeometryError::NotFinite {
        key,
        what: what.to_string(),
    }
}

/// Fails with [`GeometryError::NotFinite`] unless every component of `v` is finite.
fn check_finite(key: &'static str, what: &str, v: &Vector3<f64>) -> Result<(), GeometryError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(not_finite(key, what))
    }
}

/// Builds nodes and elements: piece `i` gets `counts[i]` elements of order `p`; with
/// `m = n p`, its local node `k = e p + j` (element `e`, node `j`) sits at the fraction
/// `f = k/m` of the piece's arc length (the same `f` for a node shared by two elements of the
/// piece), at `s = s_piece + f ℓ`, with frame `R̂₀(f) X(τ(s))`. A piece's first node is the
/// previous piece's last one.
fn assemble(pieces: &[Piece], counts: &[usize], order: usize, twist: &TwistLaw) -> BeamGeometry {
    let total_elements: usize = counts.iter().sum();
    let mut nodes = Vec::with_capacity(total_elements * order + 1);
    let mut elements = Vec::with_capacity(total_elements);
    nodes.push(pieces[0].point(0.0));
    let mut s_piece = 0.0;
    for (piece, &n) in pieces.iter().zip(counts) {
        let ell = piece.length();
        let m = (n * order) as f64;
        let fraction = |e: usize, j: usize| (e * order + j) as f64 / m;
        for e in 0..n {
            let first = nodes.len() - 1;
            nodes.extend((1..=order).map(|j| piece.point(fraction(e, j))));
            let frames = (0..=order)
                .map(|j| {
                    let f = fraction(e, j);
                    twisted(&piece.frame(f), twist.angle(s_piece + ell * f))
                })
                .collect();
            elements.push(ElementGeometry {
                nodes: (first..=first + order).collect(),
                frames,
                s_start: s_piece + ell * fraction(e, 0),
                length: ell / n as f64,
            });
        }
        s_piece += ell;
    }
    BeamGeometry {
        nodes,
        elements,
        length: s_piece,
    }
}
