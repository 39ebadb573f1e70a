//! The FMI 3.0 variables of an FMU, made from its [`VariableTable`]: the independent
//! variable `time` with value reference 0, then the table's variables with value reference
//! `table reference + 1`; the components `<name>[1]` … `<name>[n]` of a sensor's `u`,
//! `theta`, `q`, `x`, `v`, `omega`, `a`, a support's `F`, `M` (and a motion-driven one's
//! `u`, `theta`, `v`, `omega`, `a`, `alpha`) and a load's `F`, `M` make
//! one `Float64` array `<name>` of dimension `n` (3, or 4 for the quaternion `q`), with the
//! value reference of its first component + 1 (FMI 3.0 §2.4.7.1: an array variable is read
//! and written as its elements in row-major order).

use crate::variables::{split_name, Causality, Variable, VariableTable};
use std::collections::HashMap;

/// The value reference of the independent variable `time`.
pub const TIME_REFERENCE: u32 = 0;

/// The quantities whose components become one array variable.
const ARRAY_QUANTITIES: &[&str] = &[
    "u", "theta", "q", "x", "v", "omega", "a", "alpha", "F", "M", "f", "m",
];

/// One FMI 3.0 variable: a scalar (one table entry) or an array of table entries.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable3 {
    /// `tip.u` for an array, else the table's name.
    pub name: String,
    /// FMI 3.0 value reference.
    pub value_reference: u32,
    /// Table indices of the elements, in order (one for a scalar).
    pub members: Vec<usize>,
    /// Whether it is declared as an array (with `<Dimension>`).
    pub is_array: bool,
}

/// The FMI 3.0 variables of one FMU (without `time`).
#[derive(Clone, Debug)]
pub struct Layout {
    /// In table order.
    pub variables: Vec<Variable3>,
    by_reference: HashMap<u32, usize>,
    of_member: Vec<usize>,
}

/// Whether table entry `k` starts an array: `<obj>.<quantity>[1]` of an array quantity,
/// followed by `[2]`, `[3]` … of the same object, quantity and causality.
fn array_length(vars: &[Variable], k: usize) -> usize {
    let (object, quantity, index) = split_name(&vars[k].name);
    if index != Some(1) || !ARRAY_QUANTITIES.contains(&quantity) {
        return 1;
    }
    let mut n = 1;
    while let Some(next) = vars.get(k + n) {
        let (o, q, i) = split_name(&next.name);
        if o != object || q != quantity || i != Some(n + 1) || next.causality != vars[k].causality {
            break;
        }
        n += 1;
    }
    n
}

impl Layout {
    /// The layout of `table`.
    pub fn new(table: &VariableTable) -> Layout {
        let vars = &table.variables;
        let mut variables = Vec::new();
        let mut k = 0;
        while k < vars.len() {
            let n = array_length(vars, k);
            let name = if n > 1 {
                let (object, quantity, _) = split_name(&vars[k].name);
                format!("{object}.{quantity}")
            } else {
                vars[k].name.clone()
            };
            variables.push(Variable3 {
                name,
                value_reference: vars[k].value_reference + 1,
                members: (k..k + n).collect(),
                is_array: n > 1,
            });
            k += n;
        }
        let by_reference = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, i))
            .collect();
        let mut of_member = vec![0; vars.len()];
        for (i, v) in variables.iter().enumerate() {
            for &m in &v.members {
                of_member[m] = i;
            }
        }
        Layout {
            variables,
            by_reference,
            of_member,
        }
    }

    /// The variable with FMI 3.0 value reference `vr` (not `time`).
    pub fn get(&self, vr: u32) -> Option<&Variable3> {
        self.by_reference.get(&vr).map(|&i| &self.variables[i])
    }

    /// The FMI 3.0 value reference of the variable holding table entry `member`.
    pub fn reference_of(&self, member: usize) -> u32 {
        self.variables[self.of_member[member]].value_reference
    }

    /// FMI 3.0 value references of the variables holding the table references `refs`
    /// (e.g. ModelStructure dependencies), in order, each once.
    pub fn references_of(&self, refs: &[u32]) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for &r in refs {
            let vr = self.reference_of(r as usize);
            if !out.contains(&vr) {
                out.push(vr);
            }
        }
        out
    }

    /// The variables of causality `c`.
    pub fn with_causality<'a>(
        &'a self,
        table: &'a VariableTable,
        c: Causality,
    ) -> impl Iterator<Item = &'a Variable3> + 'a {
        self.variables
            .iter()
            .filter(move |v| table.variables[v.members[0]].causality == c)
    }
}

/// The description of an array variable from its first element's: the component named in
/// it (`i1`, `x1`, `component 1`) becomes the range of components.
pub fn array_description(first: &str, n: usize) -> String {
    if let Some(at) = first.find(" component 1 (scalar part)") {
        return format!(
            "{}: components 1 to {n} (1: scalar part, 2 to {n}: vector part)",
            &first[..at].trim_end_matches(',')
        );
    }
    for axis in ["i", "x"] {
        let token = format!("{axis}1");
        if let Some(at) = first.find(&token) {
            let range = format!("{axis}1 to {axis}{n}");
            let text = format!("{}{range}{}", &first[..at], &first[at + token.len()..]);
            return text
                .replace(" component (", " components (")
                .replace(" axis of", " axes of");
        }
    }
    format!("{first} (elements 1 to {n})")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_descriptions_name_the_components() {
        assert_eq!(
            array_description(
                "tip: displacement of the reference line, i1 component (inertial frame)",
                3
            ),
            "tip: displacement of the reference line, i1 to i3 components (inertial frame)"
        );
        assert_eq!(
            array_description("tip: point force along i1 (inertial frame, dead load)", 3),
            "tip: point force along i1 to i3 (inertial frame, dead load)"
        );
        assert_eq!(
            array_description(
                "tip: point force along x1 axis of the section frame (follower)",
                3
            ),
            "tip: point force along x1 to x3 axes of the section frame (follower)"
        );
        assert_eq!(
            array_description(
                "tip: unit quaternion of the deformed section frame, component 1 (scalar part)",
                4
            ),
            "tip: unit quaternion of the deformed section frame: components 1 to 4 \
             (1: scalar part, 2 to 4: vector part)"
        );
    }
}
