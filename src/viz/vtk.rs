//! A ParaView time series of the deformed beam: one VTK XML UnstructuredGrid file (`.vtu`,
//! ASCII, Float64 written with the shortest round-trip digits) per frame and a `.pvd`
//! collection listing the frames with their times.
//!
//! The beam is drawn as its section outline (the boundary loops of the section mesh,
//! [`super::outline`]) swept along the reference line: at stations spaced evenly in each
//! element's coordinate ξ, the outline point (x2, x3) sits at x(s) + Λ(s) (0, x2, x3), with the
//! position x and the section frame Λ = R Λ0 interpolated as the beam element does
//! (Jelenić–Crisfield; [`crate::beam::output::beam_pose`]); warping displacements are not drawn.
//! Consecutive stations are joined by quads (VTK_QUAD), one per outline segment, their normals
//! pointing out of the material. The reference line itself is drawn as segments (VTK_LINE)
//! between the stations' x(s): always for a section given by its matrices (there is no outline then),
//! and for a meshed section when its origin lies in the section (so that the field can be
//! recovered there).
//!
//! Point data: `displacement` (x − x0 of each drawn point, inertial), `sectional_loads`
//! (N1, N2, N3, M1, M2, M3 in the deformed section frame, the station's C* ε*) and, for a
//! meshed section, the chosen [`Field`] recovered at each point from the station's sectional
//! strains ε* (Wang 2015 eq. 16; the same [`RecoveryPoint`] a `[[strain_point]]` at that
//! place would use, so the values agree with the strain outputs).

use super::field::Field;
use super::outline::outline;
use super::{write_file, VizError};
use crate::beam::assembly::BeamModel;
use crate::beam::build::Place;
use crate::beam::output::beam_pose;
use crate::section::{RecoveryPoint, SectionAnalysis};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// VTK cell types used here.
const VTK_LINE: u8 = 3;
const VTK_QUAD: u8 = 9;

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// The recovered field written as point data (meshed sections).
    pub field: Field,
    /// Stations per element beyond its first: the element's ξ range is cut into this many
    /// equal parts (≥ 1).
    pub subdivisions: usize,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            field: Field::default(),
            subdivisions: 4,
        }
    }
}

/// The outline swept along the beam: the fixed topology, written once per frame with the
/// beam's current state.
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    field: Field,
    stations: Vec<Place>,
    /// Undeformed section frame Λ0 at each station.
    frames0: Vec<Matrix3<f64>>,
    /// Section coordinates (x2, x3) of the outline points (one ring per station).
    ring: Vec<[f64; 2]>,
    /// Recovery at each outline point (meshed sections; empty otherwise).
    recovery: Vec<RecoveryPoint>,
    /// Whether and how the reference line is drawn.
    centreline: Centreline,
    cells: Vec<(u8, Vec<usize>)>,
    /// Time and file name of each frame written so far.
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    /// Prepares a series `DIR/STEM.pvd` (+ `DIR/STEM_NNNNNN.vtu`) of the beam `model` with the
    /// outline of `section` (`None`: a section given by its matrices, reference line only);
    /// creates `dir`.
    pub fn new(
        dir: &Path,
        stem: &str,
        model: &BeamModel,
        section: Option<&SectionAnalysis>,
        options: SweepOptions,
    ) -> Result<Self, VizError> {
        if options.subdivisions == 0 {
            return Err(VizError(
                "the number of subdivisions per element must be ≥ 1".into(),
            ));
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| VizError(format!("{}: cannot create: {e}", dir.display())))?;
        let stations = stations(model, options.subdivisions);
        let frames0 = stations
            .iter()
            .map(|p| model.reference_frame_at(p.element, p.xi))
            .collect();
        let (mut ring, mut recovery, mut cells) = (Vec::new(), Vec::new(), Vec::new());
        let mut centreline = Centreline::Plain;
        if let Some(an) = section {
            let mesh = an.mesh();
            let loops = outline(mesh);
            let r: usize = loops.iter().map(|l| l.nodes.len()).sum();
            for l in loops {
                let base = ring.len();
                for &node in &l.nodes {
                    let x = mesh.nodes[node];
                    ring.push(x);
                    recovery.push(an.recovery_point(x).map_err(|e| {
                        VizError(format!("outline point ({}, {}): {e}", x[0], x[1]))
                    })?);
                }
                for j in 0..stations.len() - 1 {
                    for (a, b) in l.segments() {
                        let (a, b) = (base + a, base + b);
                        cells.push((
                            VTK_QUAD,
                            vec![j * r + a, j * r + b, (j + 1) * r + b, (j + 1) * r + a],
                        ));
                    }
                }
            }
            centreline = match an.recovery_point([0.0, 0.0]) {
                Ok(r) => Centreline::Recovered(Box::new(r)),
                Err(_) => Centreline::Hidden,
            };
        }
        if centreline != Centreline::Hidden {
            let first = ring.len() * stations.len();
            for j in first..first + stations.len() - 1 {
                cells.push((VTK_LINE, vec![j, j + 1]));
            }
        }
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            field: options.field,
            stations,
            frames0,
            ring,
            recovery,
            centreline,
            cells,
            frames: Vec::new(),
        })
    }

    /// Number of points per frame.
    pub fn point_count(&self) -> usize {
        (self.ring.len() + self.line_points()) * self.stations.len()
    }

    /// Number of cells per frame.
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// The stations along the beam.
    pub fn stations(&self) -> &[Place] {
        &self.stations
    }

    /// Writes the frame of `model`'s current state at `time` (or load factor) and rewrites the
    /// `.pvd` index (so a series cut short stays readable). Returns the `.vtu` path.
    pub fn write(&mut self, time: f64, model: &BeamModel) -> Result<PathBuf, VizError> {
        let name = format!("{}_{:06}.vtu", self.stem, self.frames.len());
        let path = self.dir.join(&name);
        write_file(&path, self.frame_xml(model).as_bytes())?;
        self.frames.push((time, name));
        write_file(&self.pvd_path(), self.pvd_xml().as_bytes())?;
        Ok(path)
    }

    /// The `.pvd` index file.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.stem))
    }

    fn pvd_xml(&self) -> String {
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, file) in &self.frames {
            let _ = writeln!(
                out,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                quick_xml::escape::escape(file.as_str())
            );
        }
        out + "  </Collection>\n</VTKFile>\n"
    }

    /// The `.vtu` document of the current state.
    fn frame_xml(&self, model: &BeamModel) -> String {
        let n = self.point_count();
        let n_line = self.line_points() * self.stations.len();
        let mut points = Vec::with_capacity(n);
        let mut displacement = Vec::with_capacity(n);
        let mut loads = Vec::with_capacity(n);
        let mut field = Vec::with_capacity(n);
        let mut line = Vec::with_capacity(n_line);
        for (place, frame0) in self.stations.iter().zip(&self.frames0) {
            let p = beam_pose(model, place);
            let s = model.section_at(place.element, place.xi);
            for (x, rec) in self.ring.iter().zip(&self.recovery) {
                let q = Vector3::new(0.0, x[0], x[1]);
                points.push(p.x + p.frame * q);
                displacement.push(p.u + (p.frame - frame0) * q);
                loads.push(s.loads);
                field.push(self.field.value(rec, &s.strain));
            }
            match &self.centreline {
                Centreline::Hidden => {}
                Centreline::Plain => line.push((p.x, p.u, s.loads, None)),
                Centreline::Recovered(r) => {
                    line.push((p.x, p.u, s.loads, Some(self.field.value(r, &s.strain))))
                }
            }
        }
        for (x, u, l, value) in line {
            points.push(x);
            displacement.push(u);
            loads.push(l);
            if let Some(v) = value {
                field.push(v);
            }
        }
        // a meshed section: every point has its field value
        let has_field = !self.recovery.is_empty();

        let mut out = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n    <Piece \
             NumberOfPoints=\"{n}\" NumberOfCells=\"{}\">\n",
            self.cells.len()
        );
        if has_field {
            let _ = writeln!(
                out,
                "      <PointData Vectors=\"displacement\" Scalars=\"{}\">",
                self.field.name()
            );
        } else {
            out += "      <PointData Vectors=\"displacement\">\n";
        }
        data_array(&mut out, "displacement", 3, displacement.iter().flatten());
        data_array(&mut out, "sectional_loads", 6, loads.iter().flatten());
        if has_field {
            data_array(&mut out, self.field.name(), 1, field.iter());
        }
        out += "      </PointData>\n      <Points>\n";
        data_array(&mut out, "position", 3, points.iter().flatten());
        out += "      </Points>\n      <Cells>\n";
        let connectivity = self.cells.iter().flat_map(|(_, c)| c.iter());
        int_array(&mut out, "Int64", "connectivity", connectivity);
        let offsets: Vec<usize> = self
            .cells
            .iter()
            .scan(0, |end, (_, c)| {
                *end += c.len();
                Some(*end)
            })
            .collect();
        int_array(&mut out, "Int64", "offsets", offsets.iter());
        let types = self.cells.iter().map(|(t, _)| t);
        int_array(&mut out, "UInt8", "types", types);
        out + "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n"
    }
}

impl VtkSeries {
    /// Points of the reference line per station (0 or 1).
    fn line_points(&self) -> usize {
        usize::from(self.centreline != Centreline::Hidden)
    }
}

/// How the reference line is drawn.
#[derive(Clone, Debug, PartialEq)]
enum Centreline {
    /// Not drawn (a meshed section whose origin lies outside it).
    Hidden,
    /// Drawn without a field (a section given by its matrices).
    Plain,
    /// Drawn with the field recovered at the section origin.
    Recovered(Box<RecoveryPoint>),
}

/// Stations at ξ = −1 + 2j/k (j = 0 … k) of every element; a node between two elements is
/// drawn once, as the start of the element after it (where `[[strain_point]]`s and sensors
/// on that node are evaluated, [`crate::beam::geometry::BeamGeometry::locate`]).
fn stations(model: &BeamModel, k: usize) -> Vec<Place> {
    let mut out = Vec::new();
    let elements = &model.geometry().elements;
    for (e, el) in elements.iter().enumerate() {
        let last = if e + 1 == elements.len() { k } else { k - 1 };
        for j in 0..=last {
            let f = j as f64 / k as f64;
            out.push(Place {
                element: e,
                xi: 2.0 * f - 1.0,
                s: el.s_start + el.length * f,
            });
        }
    }
    out
}

/// A Float64 data array, `components` per tuple, six numbers a line.
fn data_array<'a>(
    out: &mut String,
    name: &str,
    components: usize,
    values: impl Iterator<Item = &'a f64>,
) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
         format=\"ascii\">"
    );
    numbers(out, values.map(|v| format!("{v:e}")));
    out.push_str("        </DataArray>\n");
}

/// An integer data array.
fn int_array<T: std::fmt::Display>(
    out: &mut String,
    ty: &str,
    name: &str,
    values: impl Iterator<Item = T>,
) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    numbers(out, values.map(|v| v.to_string()));
    out.push_str("        </DataArray>\n");
}

/// Space-separated values, twelve a line.
fn numbers(out: &mut String, values: impl Iterator<Item = String>) {
    for (i, v) in values.enumerate() {
        out.push_str(if i % 12 == 0 { "          " } else { " " });
        out.push_str(&v);
        if i % 12 == 11 {
            out.push('\n');
        }
    }
    if !out.ends_with('\n') {
        out.push('\n');
    }
}
