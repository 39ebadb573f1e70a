//! Finite-element reference geometry of a beam: the nodes on the reference line and the initial
//! section frames `R₀ = [b̄₁ b̄₂ b̄₃]` (Wang 2015 §2.1: `R₀` brings the inertial basis to the
//! undeformed section basis `B₀`) at every node of every element.
//!
//! # Reference lines
//! * A **polyline** `p₁ … p_m` (m ≥ 2): straight segments `k = 1 … m−1` from `p_k` to
//!   `p_{k+1}` (numbered from 1 in error messages), with unit tangents
//!   `t_k = (p_{k+1} − p_k)/ℓ_k`, `ℓ_k = |p_{k+1} − p_k|`.
//! * A circular **arc** from `start`, turning about the axis through `center` along the unit
//!   vector `n̄ = normal/|normal|` by the angle `θ = sweep` (right-hand rule about `n̄`; a
//!   negative sweep turns the other way):
//!
//!   ```text
//!   x(φ) = center + Q(n̄, φ) r₀,      r₀ = start − center,    φ ∈ [0, θ]
//!   ρ    = |n̄ × r₀|                  (radius: distance of start from the axis)
//!   s    = ρ |φ|,   L = ρ |θ|         (arc length)
//!   t(φ) = dx/ds = sgn(θ) n̄ × Q(n̄, φ) r₀ / ρ = Q(n̄, φ) t(0)
//!   ```
//!
//!   where `Q(n̄, φ) = I + sin φ ñ + (1 − cos φ) ñ²` is the rotation by `φ` about `n̄`.
//!   `center` may be any point of the axis (`r₀` need not be orthogonal to `n̄`: the circle
//!   lies in the plane through `start` orthogonal to `n̄`). `0 < |θ| ≤ 2π`: a full circle is
//!   allowed and gives an *open* ring whose tip node coincides with the root node but is a
//!   distinct node (closing the ring is a matter for joints, not for the geometry).
//!
//! # Section frames
//! `b̄₁` is the exact unit tangent of the line at the node. Before twist, the frame is carried
//! along the line by parallel transport (no rotation about the tangent):
//! * at the root, `b̄₂ = P x₂/|P x₂|` with `P = I − b̄₁b̄₁ᵀ` (the given `x2` projected orthogonal
//!   to the tangent), `b̄₃ = b̄₁ × b̄₂`;
//! * along a straight segment the frame is constant;
//! * along the arc, `R̂₀(φ) = Q(n̄, φ) R̂₀(0)`: the planar curve has no torsion, so the rotation
//!   about its axis is the parallel transport, and `b̄₁` follows the tangent;
//! * across a polyline corner from `t_k` to `t_{k+1}`, the minimal rotation taking one tangent
//!   to the other, about `t_k × t_{k+1}` by the corner angle `α`:
//!
//!   ```text
//!   K = I + ṽ + ṽ² / (1 + c),    v = t_k × t_{k+1},  c = t_kᵀ t_{k+1} = cos α,
//!   R̂₀⁺ = K R̂₀⁻,
//!   ```
//!
//!   (equivalently `K = I + sin α ñ + (1 − cos α) ñ²`, `n̄ = v/|v|`, which is what is evaluated
//!   for `c < 0`). The corner node is shared by the two elements but has two frames: the
//!   element before the corner stores `R₀⁻`, the element after it `R₀⁺`. A corner of 180° (the
//!   line turning back on itself) has no minimal rotation and is rejected.
//!
//! The twist law `τ(s)` then turns `b̄₂, b̄₃` about `b̄₁` (right-hand rule):
//!
//! ```text
//! R₀(s) = R̂₀(s) X(τ(s)),     X(τ) = ⎡1    0      0  ⎤
//!                                   ⎢0  cos τ  −sin τ⎥     b̄₂ = cos τ b̂₂ + sin τ b̂₃
//!                                   ⎣0  sin τ   cos τ⎦     b̄₃ = −sin τ b̂₂ + cos τ b̂₃
//! ```
//!
//! with `τ(0) = 0`, so that `b̄₂` at the root is always the projected `x2`. The twist is the
//! same on both sides of a corner, so the twisted frames there are related by the same
//! rotation: `R₀⁺ = K R̂₀⁻ X(τ) = K R₀⁻`.
//!
//! # Elements
//! Element `e` has `order + 1` nodes, equally spaced in arc length along the exact line, with
//! the element coordinate `ξ = 2 (s − s_e)/ℓ_e − 1 ∈ [−1, 1]` (node `j` at `ξ_j = −1 + 2j/p`).
//! Global nodes are numbered from the root: element `e` holds nodes `e·p … e·p + p`, so
//! neighbouring elements share their end node. On a polyline, elements never straddle a corner;
//! segment `k` gets `n_k ≥ 1` elements of length `ℓ_k/n_k`, distributed by [`distribute`].

use crate::rotation::{from_rotation_vector, rotation_matrix, skew};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;
use std::fmt;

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
/// See the [module documentation](self) for the formulas and conventions.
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

/// One smooth piece of the reference line, with its parallel-transported frame `R̂₀` (before
/// twist) at its start. Positions and frames are evaluated at the fraction `f ∈ [0, 1]` of its
/// arc length.
#[derive(Clone, Debug)]
enum Piece {
    /// Straight segment from `a` to `b`, constant frame.
    Segment {
        a: Vector3<f64>,
        b: Vector3<f64>,
        frame: Matrix3<f64>,
    },
    /// Circular arc `center + Q(axis, f·sweep) radial` (exactly `start` at `f = 0`), frame
    /// `Q(axis, f·sweep) frame`.
    Arc {
        start: Vector3<f64>,
        center: Vector3<f64>,
        axis: Vector3<f64>,
        radial: Vector3<f64>,
        radius: f64,
        sweep: f64,
        frame: Matrix3<f64>,
    },
}

impl Piece {
    fn length(&self) -> f64 {
        match self {
            Self::Segment { a, b, .. } => (b - a).norm(),
            Self::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }

    /// Position at the fraction `f`: `(1 − f) a + f b` (exactly `a` and `b` at the ends), or
    /// `center + Q(n̄, f θ) r₀`.
    fn point(&self, f: f64) -> Vector3<f64> {
        match self {
            Self::Segment { a, b, .. } => a * (1.0 - f) + b * f,
            Self::Arc { start, .. } if f == 0.0 => *start,
            Self::Arc {
                center,
                axis,
                radial,
                sweep,
                ..
            } => center + turn(axis, f * sweep) * radial,
        }
    }

    /// Parallel-transported frame `R̂₀` at the fraction `f`.
    fn frame(&self, f: f64) -> Matrix3<f64> {
        match self {
            Self::Segment { frame, .. } => *frame,
            Self::Arc {
                axis, sweep, frame, ..
            } => turn(axis, f * sweep) * frame,
        }
    }
}

/// The twist law `τ(s)`, validated against the beam length.
enum TwistLaw<'a> {
    None,
    /// `τ = rate · s`.
    Linear {
        rate: f64,
    },
    /// `τ = T(s) − T(0)`, `T` the piecewise linear interpolant of `rows`.
    Table {
        rows: &'a [(f64, f64)],
        offset: f64,
    },
}

impl<'a> TwistLaw<'a> {
    fn new(twist: &'a Twist, length: f64) -> Result<Self, GeometryError> {
        match twist {
            Twist::None => Ok(Self::None),
            Twist::Linear { total } => {
                if !total.is_finite() {
                    return Err(not_finite("twist", "twist total"));
                }
                Ok(Self::Linear {
                    rate: total / length,
                })
            }
            Twist::Table(rows) => {
                check_table(rows, length)?;
                Ok(Self::Table {
                    rows,
                    offset: interpolate(rows, 0.0),
                })
            }
        }
    }

    fn angle(&self, s: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Linear { rate } => rate * s,
            Self::Table { rows, offset } => interpolate(rows, s) - offset,
        }
    }
}

/// Checks that a twist table is finite, strictly increasing in `s` and covers `[0, L]` within
/// `COVER_TOL · L`.
fn check_table(rows: &[(f64, f64)], length: f64) -> Result<(), GeometryError> {
    let table_err = |reason: String| Err(GeometryError::TwistTable(reason));
    if rows.len() < 2 {
        return table_err(format!(
            "has {} row(s): need at least 2 (s, angle) rows covering 0 ≤ s ≤ L = {length}",
            rows.len()
        ));
    }
    for (i, &(s, a)) in rows.iter().enumerate() {
        if !s.is_finite() || !a.is_finite() {
            return Err(not_finite("twist", &format!("twist table row {}", i + 1)));
        }
    }
    for (i, w) in rows.windows(2).enumerate() {
        if w[1].0 <= w[0].0 {
            return table_err(format!(
                "arc lengths must increase: row {} has s = {} after s = {}",
                i + 2,
                w[1].0,
                w[0].0
            ));
        }
    }
    let tol = COVER_TOL * length;
    let (first, last) = (rows[0].0, rows[rows.len() - 1].0);
    if first > tol || last < length - tol {
        return table_err(format!(
            "covers s from {first} to {last}, but it must cover the whole beam, 0 to L = {length}"
        ));
    }
    Ok(())
}

/// Piecewise linear interpolation of `rows` (s increasing) at `s`, constant beyond the ends.
fn interpolate(rows: &[(f64, f64)], s: f64) -> f64 {
    let i = rows.partition_point(|r| r.0 <= s);
    if i == 0 {
        return rows[0].1;
    }
    if i == rows.len() {
        return rows[i - 1].1;
    }
    let ((s0, a0), (s1, a1)) = (rows[i - 1], rows[i]);
    a0 + (a1 - a0) * (s - s0) / (s1 - s0)
}

/// The segments of a polyline, each with its transported frame.
fn polyline_pieces(
    points: &[Vector3<f64>],
    x2_root: &Vector3<f64>,
) -> Result<Vec<Piece>, GeometryError> {
    if points.len() < 2 {
        return Err(GeometryError::TooFewPoints(points.len()));
    }
    for (i, p) in points.iter().enumerate() {
        check_finite("points", &format!("polyline point {}", i + 1), p)?;
    }
    let lengths: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    if let Some(k) = lengths.iter().position(|&l| l <= ZERO_LENGTH * total) {
        return Err(GeometryError::ZeroLengthSegment(k + 1));
    }
    let mut pieces: Vec<Piece> = Vec::with_capacity(lengths.len());
    for (k, w) in points.windows(2).enumerate() {
        let tangent = (w[1] - w[0]) / lengths[k];
        let frame = match pieces.last() {
            None => root_frame(&tangent, x2_root)?,
            Some(prev) => carry_across_corner(&prev.frame(1.0), &tangent)
                .ok_or(GeometryError::TurnsBack { point: k + 1 })?,
        };
        pieces.push(Piece::Segment {
            a: w[0],
            b: w[1],
            frame,
        });
    }
    Ok(pieces)
}

/// The arc as a single piece: `n̄ = normal/|normal|`, `r₀ = start − center`, `ρ = |n̄ × r₀|`,
/// root tangent `t(0) = sgn(θ) n̄ × r₀/ρ`.
fn arc_piece(
    start: &Vector3<f64>,
    center: &Vector3<f64>,
    sweep: f64,
    normal: &Vector3<f64>,
    x2_root: &Vector3<f64>,
) -> Result<Piece, GeometryError> {
    check_finite("arc", "arc start", start)?;
    check_finite("arc", "arc center", center)?;
    check_finite("arc", "arc normal", normal)?;
    if !sweep.is_finite() {
        return Err(not_finite("arc", "arc sweep"));
    }
    if sweep == 0.0 || sweep.abs() > TAU * (1.0 + SWEEP_SLACK) {
        return Err(GeometryError::Sweep(sweep));
    }
    let axis = unit(normal).ok_or(GeometryError::ZeroNormal)?;
    let radial = start - center;
    let normal_x_radial = axis.cross(&radial);
    let radius = normal_x_radial.norm();
    if radius <= ON_AXIS * radial.norm() || radius == 0.0 {
        return Err(GeometryError::StartOnAxis);
    }
    let tangent = normal_x_radial * (sweep.signum() / radius);
    Ok(Piece::Arc {
        start: *start,
        center: *center,
        axis,
        radial,
        radius,
        sweep,
        frame: root_frame(&tangent, x2_root)?,
    })
}

/// Root frame `[b̄₁, b̄₂, b̄₁ × b̄₂]` with `b̄₂ = P x̂₂/|P x̂₂|`, `P = I − b̄₁b̄₁ᵀ`, `x̂₂ = x₂/|x₂|`;
/// fails if `|P x̂₂| < PARALLEL_LIMIT`.
fn root_frame(b1: &Vector3<f64>, x2: &Vector3<f64>) -> Result<Matrix3<f64>, GeometryError> {
    let x2 = unit(x2).ok_or(GeometryError::ZeroX2)?;
    let perp = x2 - b1 * b1.dot(&x2);
    if perp.norm() < PARALLEL_LIMIT {
        return Err(GeometryError::X2ParallelToAxis);
    }
    Ok(orthonormal_frame(b1, &perp))
}

/// The frame `[b̄₁, b̄₂, b̄₁ × b̄₂]` with `b̄₂` the unit part of `b2` orthogonal to the unit `b1`
/// (Gram–Schmidt; `b2` must not be parallel to `b1`).
fn orthonormal_frame(b1: &Vector3<f64>, b2: &Vector3<f64>) -> Matrix3<f64> {
    let b2 = (b2 - b1 * b1.dot(b2)).normalize();
    Matrix3::from_columns(&[*b1, b2, b1.cross(&b2)])
}

/// Frame after a corner: `K R̂₀⁻` with `K` the minimal rotation from the tangent `b̄₁⁻` (first
/// column of `frame`) to `next`; the result's first column is exactly `next`, its second column
/// is `K b̄₂⁻` re-orthogonalized against `next`. `None` for a 180° corner.
fn carry_across_corner(frame: &Matrix3<f64>, next: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let prev: Vector3<f64> = frame.column(0).into();
    let k = minimal_rotation(&prev, next)?;
    Some(orthonormal_frame(next, &(k * frame.column(1))))
}

/// The rotation about `a × b` taking the unit vector `a` to the unit vector `b`:
/// `K = I + ṽ + ṽ²/(1 + c)` for `c = aᵀb ≥ 0`, and `K = I + sin α ñ + (1 − c) ñ²` with
/// `ñ = ṽ/|v|`, `sin α = |v|` for `c < 0` (more accurate there, since `1 + c` is tiny);
/// `None` when `a` and `b` are antiparallel (`c < 0`, `|v| < ANTIPARALLEL_LIMIT`).
fn minimal_rotation(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let v = a.cross(b);
    let c = a.dot(b);
    let vt = skew(&v);
    if c >= 0.0 {
        return Some(Matrix3::identity() + vt + vt * vt / (1.0 + c));
    }
    let sin = v.norm();
    if sin < ANTIPARALLEL_LIMIT {
        return None;
    }
    let nt = vt / sin;
    Some(Matrix3::identity() + nt * sin + nt * nt * (1.0 - c))
}

/// Rotation `Q(n̄, φ)` by `φ` about the unit axis `n̄` (any `φ`; through the Wiener–Milenković
/// parameters of the rotation vector `φ n̄`).
fn turn(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    rotation_matrix(&from_rotation_vector(&(axis * angle)))
}

/// `R̂₀ X(τ)`: `b̄₂ = cos τ b̂₂ + sin τ b̂₃`, `b̄₃ = −sin τ b̂₂ + cos τ b̂₃`, `b̄₁` unchanged.
fn twisted(frame: &Matrix3<f64>, tau: f64) -> Matrix3<f64> {
    let (sin, cos) = tau.sin_cos();
    let (b2, b3) = (frame.column(1), frame.column(2));
    Matrix3::from_columns(&[
        frame.column(0).into(),
        b2 * cos + b3 * sin,
        b3 * cos - b2 * sin,
    ])
}

/// `v/|v|`, scaled first by its largest component so that tiny or huge vectors normalize
/// without under- or overflow; `None` for the zero vector.
fn unit(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    let m = v.amax();
    if m == 0.0 {
        return None;
    }
    let w = v / m;
    Some(w / w.norm())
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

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
                let worst =
                    |c: &[usize]| (0..3).map(|k| lengths[k] / c[k] as f64).fold(0.0, f64::max);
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
}
