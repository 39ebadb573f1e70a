//! Model files shared by the tests and benches, as TOML strings with parameters.

/// A straight cantilever along i1 from the origin, clamped at the root, with a section given
/// by diagonal 6×6 stiffness and mass matrices, a tip load `tip` and a sensor `tip`.
pub struct Cantilever {
    /// `[model] name`.
    pub name: &'static str,
    /// Length L.
    pub length: f64,
    /// Diagonal of the stiffness matrix (EA, GA₂, GA₃, GJ, EI₂, EI₃).
    pub stiffness: [f64; 6],
    /// Diagonal of the mass matrix.
    pub mass: [f64; 6],
    /// Number of elements.
    pub elements: usize,
    /// Lagrange order; `None` leaves the model file's default.
    pub order: Option<usize>,
    /// Tip force.
    pub force: [f64; 3],
    /// Tip moment; `None` leaves it out.
    pub moment: Option<[f64; 3]>,
    /// Body of a `[solver]` table; `None` leaves it out.
    pub solver: Option<&'static str>,
}

/// `[[a, 0, …], [0, b, …], …]`: the diagonal matrix as a TOML array.
fn diagonal(d: &[f64; 6]) -> String {
    let rows: Vec<String> = (0..6)
        .map(|i| {
            let row: Vec<String> = (0..6)
                .map(|j| if i == j { d[i].to_string() } else { "0".into() })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

impl Cantilever {
    /// The model file.
    pub fn toml(&self) -> String {
        let order = self
            .order
            .map(|p| format!("order = {p}\n"))
            .unwrap_or_default();
        let moment = self
            .moment
            .map(|m| format!("moment = {m:?}\n"))
            .unwrap_or_default();
        let solver = self
            .solver
            .map(|s| format!("[solver]\n{s}\n"))
            .unwrap_or_default();
        format!(
            r#"
[model]
name = "{name}"
[[section]]
name = "s"
stiffness = {stiffness}
mass = {mass}
[beam]
points = [[0.0, 0.0, 0.0], [{length}, 0.0, 0.0]]
elements = {elements}
{order}section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[load]]
name = "tip"
at = "tip"
force = {force:?}
{moment}[[sensor]]
name = "tip"
at = "tip"
{solver}"#,
            name = self.name,
            stiffness = diagonal(&self.stiffness),
            mass = diagonal(&self.mass),
            length = self.length,
            elements = self.elements,
            force = self.force,
        )
    }
}
