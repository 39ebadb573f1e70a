//! modelDescription.xml of the FMI 3.0 Co-Simulation FMU from a [`VariableTable`] and its
//! FMI 3.0 [`Layout`] (FMI 3.0 §2.4): `fmiVersion="3.0"`, the table's GUID as
//! `instantiationToken`, the independent variable `time` (value reference 0), one
//! `<Float64>` per scalar and per array (with `<Dimension start="n"/>` and the elements'
//! start values in order; outputs with `intermediateUpdate="true"`), and the model
//! structure with value references. Intermediate update and early return on request
//! (`providesIntermediateUpdate`, `canReturnEarlyAfterIntermediateUpdate`: `crate::fmi3::intermediate`).
//! Deterministic, like the 2.0 one.

use super::model_description::{empty, end, start, W};
use super::number;
use crate::fmi3::layout::{array_description, Layout, Variable3, TIME_REFERENCE};
use crate::fmi3::log::categories;
use crate::variables::{Causality, VariableTable, UNITS};
use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;
use std::io;

/// The unit of `time`.
const TIME_UNIT: &str = "s";

fn list(refs: &[u32]) -> String {
    refs.iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The FMI 3.0 modelDescription.xml text of the FMU of `table`.
pub fn model_description3(table: &VariableTable) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write(&mut w, table, &Layout::new(table)).expect("writing into memory cannot fail");
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}

fn write(w: &mut W, t: &VariableTable, layout: &Layout) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    start(
        w,
        "fmiModelDescription",
        &[
            ("fmiVersion", "3.0".into()),
            ("modelName", t.model_name.clone()),
            ("instantiationToken", t.guid()),
            ("description", t.description.clone()),
            (
                "generationTool",
                super::model_description::GENERATION_TOOL.into(),
            ),
            ("variableNamingConvention", "structured".into()),
        ],
    )?;
    let yes = || "true".to_string();
    let no = || "false".to_string();
    empty(
        w,
        "CoSimulation",
        &[
            ("modelIdentifier", t.model_name.clone()),
            ("needsExecutionTool", no()),
            ("canBeInstantiatedOnlyOncePerProcess", no()),
            ("canGetAndSetFMUState", yes()),
            ("canSerializeFMUState", yes()),
            ("providesDirectionalDerivatives", yes()),
            ("providesAdjointDerivatives", yes()),
            ("providesPerElementDependencies", no()),
            ("canHandleVariableCommunicationStepSize", yes()),
            ("maxOutputDerivativeOrder", "0".into()),
            // the callback at every internal step (fmi3::intermediate)
            ("providesIntermediateUpdate", yes()),
            // early only when the importer asks, in the callback
            ("mightReturnEarlyFromDoStep", no()),
            ("canReturnEarlyAfterIntermediateUpdate", yes()),
            ("hasEventMode", no()),
            ("providesEvaluateDiscreteStates", no()),
        ],
    )?;
    write_units(w, t)?;
    start(w, "LogCategories", &[])?;
    for (name, description) in categories() {
        empty(
            w,
            "Category",
            &[("name", name.into()), ("description", description)],
        )?;
    }
    end(w, "LogCategories")?;
    let mut experiment = vec![("startTime", "0".to_string())];
    if let Some(dt) = t.dt {
        experiment.push(("stepSize", number(dt)));
    }
    empty(w, "DefaultExperiment", &experiment)?;

    start(w, "ModelVariables", &[])?;
    empty(
        w,
        "Float64",
        &[
            ("name", "time".into()),
            ("valueReference", TIME_REFERENCE.to_string()),
            ("description", "simulation time".into()),
            ("causality", "independent".into()),
            ("variability", "continuous".into()),
            ("unit", TIME_UNIT.into()),
        ],
    )?;
    for v in &layout.variables {
        write_variable(w, t, v)?;
    }
    end(w, "ModelVariables")?;

    start(w, "ModelStructure", &[])?;
    let outputs: Vec<&Variable3> = layout.with_causality(t, Causality::Output).collect();
    // the output index of a variable's first element (the table lists inputs first)
    let output_index = |v: &Variable3| v.members[0] - t.inputs;
    for (tag, deps) in [
        (
            "Output",
            VariableTable::output_dependencies as fn(&_, _) -> _,
        ),
        ("InitialUnknown", VariableTable::initial_dependencies),
    ] {
        for v in &outputs {
            let refs = layout.references_of(&deps(t, output_index(v)));
            empty(
                w,
                tag,
                &[
                    ("valueReference", v.value_reference.to_string()),
                    ("dependencies", list(&refs)),
                ],
            )?;
        }
    }
    end(w, "ModelStructure")?;
    end(w, "fmiModelDescription")
}

/// `<UnitDefinitions>`: the units the variables use and `s` (of `time`), in table order.
fn write_units(w: &mut W, t: &VariableTable) -> io::Result<()> {
    start(w, "UnitDefinitions", &[])?;
    for u in UNITS
        .iter()
        .filter(|u| u.name == TIME_UNIT || t.variables.iter().any(|v| v.unit == Some(u.name)))
    {
        start(w, "Unit", &[("name", u.name.into())])?;
        let base: Vec<(&str, String)> = u.base.iter().map(|(k, e)| (*k, e.to_string())).collect();
        empty(w, "BaseUnit", &base)?;
        for d in u.display {
            empty(
                w,
                "DisplayUnit",
                &[("name", d.name.into()), ("factor", number(d.factor))],
            )?;
        }
        end(w, "Unit")?;
    }
    end(w, "UnitDefinitions")
}

/// One `<Float64>`: a scalar, or an array of its elements with `<Dimension>`.
fn write_variable(w: &mut W, t: &VariableTable, v: &Variable3) -> io::Result<()> {
    let first = &t.variables[v.members[0]];
    let n = v.members.len();
    let range = if v.is_array {
        format!(
            " {} to {} ",
            first.value_reference + 1,
            first.value_reference + n as u32
        )
    } else {
        format!(" {} ", first.value_reference + 1)
    };
    w.write_event(Event::Comment(BytesText::new(&format!(
        "FMI 2.0 index{range}"
    ))))?;
    let description = if v.is_array {
        array_description(&first.description, n)
    } else {
        first.description.clone()
    };
    let mut attrs = vec![
        ("name", v.name.clone()),
        ("valueReference", v.value_reference.to_string()),
        ("description", description),
        ("causality", first.causality.as_str().into()),
        ("variability", first.variability.as_str().into()),
    ];
    if first.causality == Causality::Output {
        // readable in Intermediate Update Mode, at every internal step
        attrs.push(("intermediateUpdate", "true".into()));
    }
    if let Some(u) = first.unit {
        attrs.push(("unit", u.into()));
    }
    if let Some(d) = first.display_unit {
        attrs.push(("displayUnit", d.into()));
    }
    if let Some(m) = first.min {
        attrs.push(("min", number(m)));
    }
    if let Some(m) = first.max {
        attrs.push(("max", number(m)));
    }
    let starts: Vec<String> = v
        .members
        .iter()
        .filter_map(|&k| t.variables[k].start.map(number))
        .collect();
    if !starts.is_empty() {
        attrs.push(("start", starts.join(" ")));
    }
    if v.is_array {
        start(w, "Float64", &attrs)?;
        empty(w, "Dimension", &[("start", n.to_string())])?;
        end(w, "Float64")
    } else {
        empty(w, "Float64", &attrs)
    }
}
