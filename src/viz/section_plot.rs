//! A drawing of a section as SVG: the mesh (one polygon per element, filled with its
//! material's colour, with a legend), the mass, tension and shear centres, and optionally a
//! recovered 3D strain or stress field under a unit (or given) sectional load as a colour map
//! with a colour bar, in a second panel.
//!
//! The field: for the sectional load F (one of N1, N2, N3, M1, M2, M3, in the section frame),
//! the sectional strains are ε* = C*⁻¹ F and the field is recovered from them at the centre of
//! each cell of an n × n subdivision of every element ([`RecoveryPoint`], Wang 2015 eq. 16);
//! each cell is filled with its value (flat shading).
//!
//! Coordinates: x2 to the right, x3 up, the origin (the reference line) marked by the axes.

use super::field::Field;
use super::outline::perimeter;
use super::VizError;
use crate::section::{ElementKind, Material, RecoveryPoint, SectionAnalysis};
use nalgebra::Vector6;
use quick_xml::escape::escape;
use std::fmt::Write as _;

/// Sectional load names, in the contract's order [N1, N2, N3, M1, M2, M3].
pub const LOAD_NAMES: [&str; 6] = ["N1", "N2", "N3", "M1", "M2", "M3"];

/// A field under a sectional load: `FIELD:LOAD` or `FIELD:LOAD=VALUE`, e.g. `gamma13:N3`
/// (γ13 under N3 = 1 N) or `sigma11:M2=250` (σ11 under M2 = 250 N·m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadedField {
    /// The recovered field.
    pub field: Field,
    /// Index of the load in [`LOAD_NAMES`].
    pub load: usize,
    /// The load's value (N or N·m).
    pub value: f64,
}

impl LoadedField {
    /// Parses `FIELD:LOAD[=VALUE]`.
    pub fn parse(spec: &str) -> Result<LoadedField, VizError> {
        let syntax = || {
            VizError(format!(
                "`{spec}`: expected FIELD:LOAD or FIELD:LOAD=VALUE, e.g. gamma13:N3 or \
                 sigma11:M2=250, LOAD one of {}",
                LOAD_NAMES.join(", ")
            ))
        };
        let (field, load) = spec.split_once(':').ok_or_else(syntax)?;
        let field = Field::parse(field.trim())?;
        let (load, value) = match load.split_once('=') {
            Some((l, v)) => {
                let value: f64 = v.trim().parse().map_err(|_| syntax())?;
                if !value.is_finite() {
                    return Err(syntax());
                }
                (l.trim(), value)
            }
            None => (load.trim(), 1.0),
        };
        let load = LOAD_NAMES
            .iter()
            .position(|n| n.eq_ignore_ascii_case(load))
            .ok_or_else(syntax)?;
        Ok(LoadedField { field, load, value })
    }

    /// The sectional strains ε* = C*⁻¹ F of the load.
    pub fn strains(&self, analysis: &SectionAnalysis) -> Result<Vector6<f64>, VizError> {
        let mut f = Vector6::zeros();
        f[self.load] = self.value;
        analysis
            .properties()
            .stiffness
            .lu()
            .solve(&f)
            .ok_or_else(|| VizError("the section stiffness is singular".into()))
    }

    /// Title text, e.g. `γ13 under N3 = 1 N`.
    fn title(&self) -> String {
        let unit = if self.load < 3 { "N" } else { "N·m" };
        format!(
            "{} under {} = {} {unit}",
            self.field.label(),
            LOAD_NAMES[self.load],
            self.value
        )
    }
}

/// Largest side of a panel's drawing (px).
const PANEL: f64 = 480.0;
/// Margins (px).
const MARGIN: f64 = 50.0;
/// Room right of the mesh panel for the legend (px).
const LEGEND: f64 = 200.0;
/// Room right of the field panel for the colour bar (px).
const BAR: f64 = 130.0;
/// Font.
const FONT: &str = "font-family=\"DejaVu Sans, Arial, sans-serif\"";

/// Fill colours of the materials (cycled).
const PALETTE: [&str; 8] = [
    "#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#edc948", "#76b7b2", "#9c755f",
];

/// The section `name` analysed as `analysis` (its mesh's material indices point into
/// `materials`), with `field` in a second panel: an SVG document.
pub fn section_svg(
    name: &str,
    analysis: &SectionAnalysis,
    materials: &[Material],
    field: Option<&LoadedField>,
) -> Result<String, VizError> {
    let mesh = analysis.mesh();
    let (lo, hi) = bounds(&mesh.nodes);
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let scale = PANEL / w.max(h);
    let (pw, ph) = (w * scale, h * scale);
    let used: Vec<usize> = (0..materials.len())
        .filter(|&m| mesh.elements.iter().any(|e| e.material == m))
        .collect();
    let legend_height = 22.0 * (used.len() + 4) as f64;
    let mut width = MARGIN + pw + LEGEND;
    if field.is_some() {
        width += MARGIN + pw + BAR;
    }
    let height = 2.0 * MARGIN + ph.max(legend_height) + 30.0;
    let mut svg = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
         width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" \
         {FONT} font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let panel = Panel {
        left: MARGIN,
        top: MARGIN,
        lo,
        hi,
        scale,
    };

    // --- panel 1: mesh and materials
    let _ = writeln!(
        svg,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"15\">section {}: mesh and materials</text>",
        panel.left,
        panel.top - 20.0,
        escape(name)
    );
    svg += "<g id=\"mesh\" stroke=\"#333\" stroke-width=\"0.6\" stroke-linejoin=\"round\">\n";
    for el in &mesh.elements {
        let pts: Vec<[f64; 2]> = perimeter(el.kind)
            .iter()
            .map(|&k| mesh.nodes[el.nodes[k]])
            .collect();
        let _ = writeln!(
            svg,
            "<polygon class=\"element\" fill=\"{}\" points=\"{}\"/>",
            PALETTE[el.material % PALETTE.len()],
            panel.points(&pts)
        );
    }
    svg += "</g>\n";
    svg += &panel.axes();
    let p = analysis.properties();
    let centres = [
        ("mass centre", p.mass_center, Marker::Circle),
        ("tension centre", p.tension_center, Marker::Cross),
        ("shear centre", p.shear_center, Marker::Diamond),
    ];
    svg += "<g id=\"centres\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\">\n";
    for (_, c, marker) in &centres {
        svg += &marker.draw(panel.x(c[0]), panel.y(c[1]));
    }
    svg += "</g>\n";
    let _ = writeln!(
        svg,
        "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
        panel.left,
        panel.top + ph + 36.0,
        dimensions(w, h)
    );
    // legend
    let lx = panel.left + pw + 25.0;
    let mut ly = panel.top + 10.0;
    svg += "<g id=\"legend\">\n";
    for &m in &used {
        let _ = writeln!(
            svg,
            "<rect x=\"{lx:.1}\" y=\"{:.1}\" width=\"16\" height=\"16\" fill=\"{}\" \
             stroke=\"#333\" stroke-width=\"0.6\"/><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            ly - 12.0,
            PALETTE[m % PALETTE.len()],
            lx + 24.0,
            ly + 1.0,
            escape(materials[m].name.as_str())
        );
        ly += 22.0;
    }
    ly += 12.0;
    for (label, _, marker) in &centres {
        let _ = write!(
            svg,
            "<g fill=\"none\" stroke=\"black\" stroke-width=\"1.5\">{}</g>",
            marker.draw(lx + 8.0, ly - 4.0).trim_end()
        );
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\">{label}</text>",
            lx + 24.0,
            ly + 1.0
        );
        ly += 22.0;
    }
    svg += "</g>\n";

    // --- panel 2: the field
    if let Some(f) = field {
        let eps = f.strains(analysis)?;
        let panel = Panel {
            left: MARGIN + pw + LEGEND + MARGIN,
            ..panel
        };
        let cells = field_cells(analysis, f.field, &eps);
        let (vmin, vmax) = cells
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                (a.min(c.1), b.max(c.1))
            });
        let map = ColourMap::new(vmin, vmax);
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"15\">{}{}</text>",
            panel.left,
            panel.top - 20.0,
            escape(f.title().as_str()),
            if f.field.is_stress() { " (Pa)" } else { "" }
        );
        svg += "<g id=\"field\" stroke-width=\"0.4\" stroke-linejoin=\"round\">\n";
        for (pts, v) in &cells {
            let c = map.colour(*v);
            let _ = writeln!(
                svg,
                "<polygon class=\"cell\" fill=\"{c}\" stroke=\"{c}\" points=\"{}\"/>",
                panel.points(pts)
            );
        }
        svg += "</g>\n";
        svg += &panel.element_edges(analysis);
        svg += &panel.axes();
        svg += &map.bar(panel.left + pw + 25.0, panel.top, ph.max(200.0));
    }
    svg += "</svg>\n";
    Ok(svg)
}

/// A panel: where the section's bounding box [lo, hi] is drawn, at `scale` px per metre.
#[derive(Clone, Copy)]
struct Panel {
    left: f64,
    top: f64,
    lo: [f64; 2],
    hi: [f64; 2],
    scale: f64,
}

impl Panel {
    fn x(&self, x2: f64) -> f64 {
        self.left + (x2 - self.lo[0]) * self.scale
    }

    fn y(&self, x3: f64) -> f64 {
        self.top + (self.hi[1] - x3) * self.scale
    }

    /// An SVG `points` list.
    fn points(&self, pts: &[[f64; 2]]) -> String {
        let mut s = String::new();
        for (i, p) in pts.iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            let _ = write!(s, "{:.2},{:.2}", self.x(p[0]), self.y(p[1]));
        }
        s
    }

    /// The x2 and x3 axes from the origin (the reference line), 1/8 of the panel long.
    fn axes(&self) -> String {
        let (ox, oy) = (self.x(0.0), self.y(0.0));
        let len = 0.125 * PANEL;
        format!(
            "<g id=\"axes\" stroke=\"black\" stroke-width=\"1.2\" fill=\"black\">\
             <line x1=\"{ox:.1}\" y1=\"{oy:.1}\" x2=\"{:.1}\" y2=\"{oy:.1}\"/>\
             <line x1=\"{ox:.1}\" y1=\"{oy:.1}\" x2=\"{ox:.1}\" y2=\"{:.1}\"/>\
             <path d=\"M{:.1},{oy:.1} l-8,-4 v8 z M{ox:.1},{:.1} l-4,8 h8 z\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" stroke=\"none\">x2</text>\
             <text x=\"{:.1}\" y=\"{:.1}\" stroke=\"none\">x3</text></g>\n",
            ox + len,
            oy - len,
            ox + len,
            oy - len,
            ox + len + 4.0,
            oy + 4.0,
            ox - 6.0,
            oy - len - 6.0
        )
    }

    /// The element edges as one path (thin, over the field).
    fn element_edges(&self, analysis: &SectionAnalysis) -> String {
        let mesh = analysis.mesh();
        let mut d = String::new();
        for el in &mesh.elements {
            for (i, &k) in perimeter(el.kind).iter().enumerate() {
                let p = mesh.nodes[el.nodes[k]];
                let _ = write!(
                    d,
                    "{}{:.2},{:.2} ",
                    if i == 0 { "M" } else { "L" },
                    self.x(p[0]),
                    self.y(p[1])
                );
            }
            d.push_str("Z ");
        }
        format!(
            "<path id=\"edges\" fill=\"none\" stroke=\"black\" stroke-opacity=\"0.25\" \
             stroke-width=\"0.5\" d=\"{}\"/>\n",
            d.trim_end()
        )
    }
}

/// Markers of the centres.
#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Cross,
    Diamond,
}

impl Marker {
    fn draw(self, x: f64, y: f64) -> String {
        match self {
            Marker::Circle => format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"6\"/>\n"),
            Marker::Cross => format!(
                "<path d=\"M{:.1},{y:.1} h14 M{x:.1},{:.1} v14\"/>\n",
                x - 7.0,
                y - 7.0
            ),
            Marker::Diamond => {
                format!(
                    "<path d=\"M{x:.1},{:.1} l8,11 l-8,11 l-8,-11 z\"/>\n",
                    y - 11.0
                )
            }
        }
    }
}

/// Subdivisions per element side: finer for small meshes, at most 4.
fn subdivisions(elements: usize) -> usize {
    ((4000.0 / elements.max(1) as f64).sqrt().floor() as usize).clamp(1, 4)
}

/// The field's cells: each element cut into n × n cells (quadrilaterals) or n² triangles,
/// each with its corners and the field at its centre.
fn field_cells(
    analysis: &SectionAnalysis,
    field: Field,
    eps: &Vector6<f64>,
) -> Vec<(Vec<[f64; 2]>, f64)> {
    let mesh = analysis.mesh();
    let n = subdivisions(mesh.elements.len());
    let mut cells = Vec::new();
    for (id, el) in mesh.elements.iter().enumerate() {
        let xy = mesh.element_coords(el);
        for refs in reference_cells(el.kind, n) {
            let c = refs
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
            let k = refs.len() as f64;
            let rp: RecoveryPoint = analysis.recovery_at(id, c[0] / k, c[1] / k);
            let pts = refs
                .iter()
                .map(|r| el.kind.map(&xy, r[0], r[1]).x)
                .collect();
            cells.push((pts, field.value(&rp, eps)));
        }
    }
    cells
}

/// The reference-coordinate corners of the cells of an n-fold subdivision.
fn reference_cells(kind: ElementKind, n: usize) -> Vec<Vec<[f64; 2]>> {
    let t = |i: usize| i as f64 / n as f64;
    let mut out = Vec::new();
    match kind {
        ElementKind::Q4 | ElementKind::Q8 => {
            let q = |i: usize| 2.0 * t(i) - 1.0;
            for j in 0..n {
                for i in 0..n {
                    out.push(vec![
                        [q(i), q(j)],
                        [q(i + 1), q(j)],
                        [q(i + 1), q(j + 1)],
                        [q(i), q(j + 1)],
                    ]);
                }
            }
        }
        ElementKind::T3 | ElementKind::T6 => {
            for j in 0..n {
                for i in 0..n - j {
                    out.push(vec![[t(i), t(j)], [t(i + 1), t(j)], [t(i), t(j + 1)]]);
                    if i + j + 1 < n {
                        out.push(vec![
                            [t(i + 1), t(j)],
                            [t(i + 1), t(j + 1)],
                            [t(i), t(j + 1)],
                        ]);
                    }
                }
            }
        }
    }
    out
}

/// The bounding box of the nodes.
fn bounds(nodes: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    nodes.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// `width × height` in mm (or m for sections of a metre and more).
fn dimensions(w: f64, h: f64) -> String {
    let (k, unit) = if w.max(h) < 1.0 {
        (1e3, "mm")
    } else {
        (1.0, "m")
    };
    // six significant digits, trailing zeros dropped
    let short = |v: f64| {
        let digits = (5 - v.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        match s.contains('.') {
            true => s.trim_end_matches('0').trim_end_matches('.').to_string(),
            false => s,
        }
    };
    format!("{} × {} {unit} (x2 × x3)", short(k * w), short(k * h))
}

/// A colour map over [lo, hi]: diverging blue–white–red, symmetric about zero, when the
/// values change sign; otherwise sequential (viridis).
struct ColourMap {
    lo: f64,
    hi: f64,
    stops: &'static [[u8; 3]],
}

/// Diverging anchors (ColorBrewer RdBu, reversed: negative blue).
const DIVERGING: [[u8; 3]; 7] = [
    [33, 102, 172],
    [103, 169, 207],
    [209, 229, 240],
    [247, 247, 247],
    [253, 219, 199],
    [239, 138, 98],
    [178, 24, 43],
];
/// Viridis anchors.
const VIRIDIS: [[u8; 3]; 7] = [
    [68, 1, 84],
    [68, 57, 131],
    [49, 104, 142],
    [33, 145, 140],
    [53, 183, 121],
    [144, 215, 67],
    [253, 231, 37],
];

impl ColourMap {
    fn new(min: f64, max: f64) -> Self {
        let (lo, hi, stops): (f64, f64, &'static [[u8; 3]]) = if min < 0.0 && max > 0.0 {
            let m = min.abs().max(max);
            (-m, m, &DIVERGING)
        } else {
            (min, max, &VIRIDIS)
        };
        // a constant field: a range around it
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            let pad = lo.abs().max(f64::MIN_POSITIVE);
            (lo - pad, hi + pad)
        };
        ColourMap { lo, hi, stops }
    }

    /// The colour of `v` as `#rrggbb`.
    fn colour(&self, v: f64) -> String {
        let t = ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        let x = t * (self.stops.len() - 1) as f64;
        let i = (x.floor() as usize).min(self.stops.len() - 2);
        let f = x - i as f64;
        let (a, b) = (self.stops[i], self.stops[i + 1]);
        let mix = |k: usize| (a[k] as f64 + f * (b[k] as f64 - a[k] as f64)).round() as u8;
        format!("#{:02x}{:02x}{:02x}", mix(0), mix(1), mix(2))
    }

    /// A vertical colour bar at (x, y), `height` tall, with five labelled ticks.
    fn bar(&self, x: f64, y: f64, height: f64) -> String {
        let mut s = String::from(
            "<defs><linearGradient id=\"colourbar-gradient\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">",
        );
        let n = self.stops.len() - 1;
        for (k, c) in self.stops.iter().enumerate() {
            let _ = write!(
                s,
                "<stop offset=\"{:.4}\" stop-color=\"#{:02x}{:02x}{:02x}\"/>",
                k as f64 / n as f64,
                c[0],
                c[1],
                c[2]
            );
        }
        let _ = writeln!(
            s,
            "</linearGradient></defs>\n<g id=\"colourbar\"><rect x=\"{x:.1}\" y=\"{y:.1}\" \
             width=\"18\" height=\"{height:.1}\" fill=\"url(#colourbar-gradient)\" stroke=\"#333\" \
             stroke-width=\"0.6\"/>"
        );
        for k in 0..5 {
            let f = k as f64 / 4.0;
            let v = self.lo + f * (self.hi - self.lo);
            let ty = y + height * (1.0 - f);
            let _ = writeln!(
                s,
                "<line x1=\"{:.1}\" y1=\"{ty:.1}\" x2=\"{:.1}\" y2=\"{ty:.1}\" stroke=\"#333\"/>\
                 <text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
                x + 18.0,
                x + 23.0,
                x + 26.0,
                ty + 4.0,
                tick(v)
            );
        }
        s + "</g>\n"
    }
}

/// A tick label: three significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:.2e}").replace('-', "−")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loaded_field_syntax() {
        let f = LoadedField::parse("gamma13:N3").unwrap();
        assert_eq!((f.field.name(), f.load, f.value), ("gamma13", 2, 1.0));
        let f = LoadedField::parse("sigma11:m2=250").unwrap();
        assert_eq!((f.field.name(), f.load, f.value), ("sigma11", 4, 250.0));
        for bad in [
            "gamma13",
            "gamma13:N4",
            "gamma13:N3=x",
            "eps99:N1",
            "eps11:N1=inf",
        ] {
            assert!(LoadedField::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn cells_tile_the_reference_element() {
        // areas of the cells add up to the reference area (4 for quads, 1/2 for triangles)
        let area = |c: &Vec<[f64; 2]>| {
            (0..c.len())
                .map(|i| {
                    let (p, q) = (c[i], c[(i + 1) % c.len()]);
                    0.5 * (p[0] * q[1] - q[0] * p[1])
                })
                .sum::<f64>()
        };
        for (kind, total) in [(ElementKind::Q8, 4.0), (ElementKind::T6, 0.5)] {
            for n in 1..=4 {
                let cells = reference_cells(kind, n);
                assert_eq!(cells.len(), n * n);
                let sum: f64 = cells.iter().map(area).sum();
                assert!((sum - total).abs() < 1e-14, "{kind:?} {n}: {sum}");
                assert!(cells.iter().all(|c| area(c) > 0.0));
            }
        }
    }

    #[test]
    fn dimensions_in_mm_with_six_digits() {
        assert_eq!(dimensions(0.0254, 0.0508), "25.4 × 50.8 mm (x2 × x3)");
        assert_eq!(dimensions(1.0, 0.123456789), "1 × 0.123457 m (x2 × x3)");
    }

    #[test]
    fn colour_map_is_symmetric_for_signed_fields() {
        let m = ColourMap::new(-1.0, 3.0);
        assert_eq!((m.lo, m.hi), (-3.0, 3.0));
        assert_eq!(m.colour(0.0), "#f7f7f7");
        assert_eq!(m.colour(-3.0), "#2166ac");
        assert_eq!(m.colour(9.0), "#b2182b");
        let m = ColourMap::new(2.0, 2.0);
        assert!(m.lo < 2.0 && m.hi > 2.0);
        assert_eq!(ColourMap::new(1.0, 2.0).colour(1.0), "#440154");
    }
}
