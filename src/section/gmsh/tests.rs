//! Reader tests: small files of each format and element kind, every error with its line,
//! files written by Gmsh, and damaged files that must not make the reader panic.

use super::build::corner_area2;
use super::{read_msh, GmshError};
use crate::section::mesh::Mesh;
use crate::section::shape::ElementKind;
use nalgebra::Matrix3;

/// A 2×1 rectangle of two Q4 (format 4.1): left square "steel", right square "foam";
/// a curve element that must be ignored.
const Q4_41: &str = "\
$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
1 10 \"edge\"
2 1 \"steel\"
2 2 \"foam\"
$EndPhysicalNames
$Entities
0 1 2 0
1 0 0 0 2 0 0 1 10 0
1 0 0 0 1 1 0 1 1 0
2 1 0 0 2 1 0 1 2 0
$EndEntities
$Nodes
2 6 1 6
2 1 0 4
1
2
4
5
0 0 0
1 0 0
0 1 0
1 1 0
2 2 0 2
3
6
2 0 0
2 1 0
$EndNodes
$Elements
3 3 1 10
1 1 1 1
10 1 2
2 1 3 1
1 1 2 5 4
2 2 3 1
2 2 3 6 5
$EndElements
";

/// A 2×1 rectangle of two Q8 (format 2.2) with sparse node tags and a curve element.
const Q8_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 5 \"steel\"
1 7 \"boundary\"
$EndPhysicalNames
$Nodes
13
10 0 0 0
20 1 0 0
30 2 0 0
40 0 1 0
50 1 1 0
60 2 1 0
70 0.5 0 0
80 1.5 0 0
90 1 0.5 0
100 2 0.5 0
110 0.5 1 0
120 1.5 1 0
130 0 0.5 0
$EndNodes
$Elements
3
1 8 2 7 1 10 20 70
5 16 2 5 1 10 20 50 40 70 90 110 130
9 16 2 5 1 20 30 60 50 80 100 120 90
$EndElements
";

/// A 2×1 rectangle of four T3 (format 2.2), two materials; element 2 is clockwise.
const T3_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 \"steel\"
2 2 \"foam\"
$EndPhysicalNames
$Nodes
6
1 0 0 0
2 1 0 0
3 2 0 0
4 0 1 0
5 1 1 0
6 2 1 0
$EndNodes
$Elements
4
1 2 2 1 1 1 2 5
2 2 2 1 1 1 4 5
3 2 2 2 2 2 3 6
4 2 2 2 2 2 6 5
$EndElements
";

/// A unit square of two T6 (format 4.1), the second clockwise; the surface is in two
/// physical groups, of which only "steel" is a material.
const T6_41: &str = "\
$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 \"steel\"
2 3 \"all\"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 2 1 3 0
$EndEntities
$Nodes
1 9 1 9
2 1 0 9
1
2
3
4
5
6
7
8
9
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0 0
1 0.5 0
0.5 1 0
0 0.5 0
0.5 0.5 0
$EndNodes
$Elements
1 2 1 2
2 1 9 2
1 1 2 3 5 6 9
2 1 4 3 8 7 9
$EndElements
";

/// A unit square as one 9-node quadrangle (format 2.2).
const Q9_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
2 1 \"steel\"
$EndPhysicalNames
$Nodes
9
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0.5 0 0
6 1 0.5 0
7 0.5 1 0
8 0 0.5 0
9 0.5 0.5 0
$EndNodes
$Elements
1
1 10 2 1 1 1 2 3 4 5 6 7 8 9
$EndElements
";

/// The 1-based number of the first line containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in the text"))
}

/// The 1-based number of the first line that is `exact`.
fn line_is(text: &str, exact: &str) -> usize {
    text.lines()
        .position(|l| l == exact)
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("no line `{exact}` in the text"))
}

/// `text` with the first occurrence of `from` replaced.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` not in the text");
    text.replacen(from, to, 1)
}

fn error(text: &str, materials: &[&str]) -> GmshError {
    match read_msh(text, materials) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

/// Asserts that the error is at `line` and its message contains each of `parts`.
fn assert_error(e: &GmshError, line: Option<usize>, parts: &[&str]) {
    assert_eq!(e.line, line, "{e}");
    for p in parts {
        assert!(e.message.contains(p), "`{p}` not in: {e}");
    }
}

/// Every mid-side node lies in the middle of its edge.
fn assert_mid_nodes(mesh: &Mesh) {
    for el in &mesh.elements {
        let c = el.kind.corner_count();
        for k in c..el.kind.node_count() {
            let (a, b) = (
                mesh.nodes[el.nodes[k - c]],
                mesh.nodes[el.nodes[(k - c + 1) % c]],
            );
            let m = mesh.nodes[el.nodes[k]];
            assert!((m[0] - 0.5 * (a[0] + b[0])).abs() < 1e-14, "{el:?}");
            assert!((m[1] - 0.5 * (a[1] + b[1])).abs() < 1e-14, "{el:?}");
        }
    }
}

fn assert_counter_clockwise(mesh: &Mesh) {
    for el in &mesh.elements {
        assert!(corner_area2(el, &mesh.nodes) > 0.0, "{el:?}");
    }
}

#[test]
fn display_names_the_line() {
    let e = GmshError::at(42, "bad");
    assert_eq!(e.to_string(), "line 42: bad");
    assert_eq!(GmshError::general("bad").to_string(), "bad");
}

#[test]
fn q4_format_41_two_materials() {
    let m = read_msh(Q4_41, &["foam", "steel"]).unwrap();
    let expect = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [1.0, 1.0],
        [2.0, 0.0],
        [2.0, 1.0],
    ];
    assert_eq!(m.nodes, expect);
    assert_eq!(m.elements.len(), 2);
    assert_eq!(m.elements[0].nodes, [0, 1, 3, 2]);
    assert_eq!(m.elements[1].nodes, [1, 4, 5, 3]);
    assert!(m.elements.iter().all(|e| e.kind == ElementKind::Q4));
    assert_eq!(m.elements[0].material, 1);
    assert_eq!(m.elements[1].material, 0);
    assert!(m.elements.iter().all(|e| e.axes == Matrix3::identity()));
    assert!((m.area() - 2.0).abs() < 1e-12);
}

#[test]
fn q8_format_22_sparse_tags() {
    let m = read_msh(Q8_22, &["steel"]).unwrap();
    assert_eq!(m.nodes.len(), 13);
    assert_eq!(m.nodes[12], [0.0, 0.5]);
    assert_eq!(m.elements.len(), 2);
    assert!(m
        .elements
        .iter()
        .all(|e| e.kind == ElementKind::Q8 && e.material == 0));
    assert_eq!(m.elements[0].nodes, [0, 1, 4, 3, 6, 8, 10, 12]);
    assert_mid_nodes(&m);
    assert!((m.area() - 2.0).abs() < 1e-12);
}

#[test]
fn clockwise_q8_is_reoriented() {
    let cw = edit(
        Q8_22,
        "10 20 50 40 70 90 110 130",
        "10 40 50 20 130 110 90 70",
    );
    let m = read_msh(&cw, &["steel"]).unwrap();
    assert_eq!(m, read_msh(Q8_22, &["steel"]).unwrap());
}

#[test]
fn t3_format_22_two_materials_one_clockwise() {
    let m = read_msh(T3_22, &["steel", "foam"]).unwrap();
    assert_eq!(m.nodes.len(), 6);
    assert!(m.elements.iter().all(|e| e.kind == ElementKind::T3));
    let materials: Vec<usize> = m.elements.iter().map(|e| e.material).collect();
    assert_eq!(materials, [0, 0, 1, 1]);
    assert_eq!(m.elements[1].nodes, [0, 4, 3]);
    assert_counter_clockwise(&m);
    assert!((m.area() - 2.0).abs() < 1e-12);
}

#[test]
fn t6_format_41_clockwise_and_extra_group() {
    let m = read_msh(T6_41, &["foam", "steel"]).unwrap();
    assert_eq!(m.nodes.len(), 9);
    assert!(m
        .elements
        .iter()
        .all(|e| e.kind == ElementKind::T6 && e.material == 1));
    assert_eq!(m.elements[1].nodes, [0, 2, 3, 8, 6, 7]);
    assert_counter_clockwise(&m);
    assert_mid_nodes(&m);
    assert!((m.area() - 1.0).abs() < 1e-12);
}

#[test]
fn q9_becomes_q8_without_its_centre() {
    let m = read_msh(Q9_22, &["steel"]).unwrap();
    assert_eq!(m.nodes.len(), 8);
    assert_eq!(m.elements[0].kind, ElementKind::Q8);
    assert_eq!(m.elements[0].nodes, [0, 1, 2, 3, 4, 5, 6, 7]);
    assert!((m.area() - 1.0).abs() < 1e-12);
}

#[test]
fn format_22_copies_for_several_groups_merge() {
    let base = edit(T3_22, "2\n2 1 \"steel\"", "3\n2 3 \"all\"\n2 1 \"steel\"");
    let expect = read_msh(T3_22, &["steel", "foam"]).unwrap();
    for copy in ["5 2 2 3 1 1 2 5", "1 2 2 3 1 1 2 5"] {
        let text = edit(&base, "$Elements\n4\n", &format!("$Elements\n5\n{copy}\n"));
        assert_eq!(read_msh(&text, &["steel", "foam"]).unwrap(), expect);
    }
    // a copy in a second material group is ambiguous
    let text = edit(&base, "$Elements\n4\n", "$Elements\n5\n5 2 2 2 1 1 2 5\n");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "5 2 2 2 1 1 2 5")),
        &["several materials"],
    );
}

#[test]
fn parametric_coordinates_are_skipped() {
    let mut text = edit(T6_41, "2 1 0 9", "2 1 1 9");
    for xyz in [
        "0 0 0", "1 0 0", "1 1 0", "0 1 0", "0.5 0 0", "1 0.5 0", "0.5 1 0",
    ] {
        text = text.replacen(&format!("\n{xyz}\n"), &format!("\n{xyz} 0.1 0.2\n"), 1);
    }
    text = edit(&text, "0 0.5 0\n", "0 0.5 0 0 0\n");
    text = edit(&text, "0.5 0.5 0\n", "0.5 0.5 0 0 0\n");
    let m = read_msh(&text, &["steel"]).unwrap();
    assert_eq!(m, read_msh(T6_41, &["steel"]).unwrap());
}

#[test]
fn windows_line_ends_and_constant_z_are_accepted() {
    let crlf = Q4_41.replace('\n', "\r\n");
    let m = read_msh(&crlf, &["foam", "steel"]).unwrap();
    assert_eq!(m, read_msh(Q4_41, &["foam", "steel"]).unwrap());
    let lifted = T3_22.replace(" 0\n", " 5.5\n");
    let m = read_msh(&lifted, &["steel", "foam"]).unwrap();
    assert!((m.area() - 2.0).abs() < 1e-12);
}

#[test]
fn missing_physical_names() {
    let start = T3_22.find("$PhysicalNames").unwrap();
    let end = T3_22.find("$Nodes").unwrap();
    let text = format!("{}{}", &T3_22[..start], &T3_22[end..]);
    let e = error(&text, &["steel"]);
    assert_error(&e, None, &["no physical groups", "\"steel\""]);
    // only curve groups named
    let text = edit(
        T3_22,
        "2 1 \"steel\"\n2 2 \"foam\"",
        "1 1 \"steel\"\n1 2 \"foam\"",
    );
    assert_error(&error(&text, &["steel"]), None, &["no physical groups"]);
    // format 4.1 without $PhysicalNames
    let start = Q4_41.find("$PhysicalNames").unwrap();
    let end = Q4_41.find("$Entities").unwrap();
    let text = format!("{}{}", &Q4_41[..start], &Q4_41[end..]);
    assert_error(&error(&text, &["steel"]), None, &["no physical groups"]);
}

#[test]
fn unknown_material() {
    let e = error(Q4_41, &["steel", "wood"]);
    let line = line_of(Q4_41, "\"foam\"");
    assert_error(
        &e,
        Some(line),
        &["\"foam\"", "element 2", "\"steel\", \"wood\""],
    );
}

#[test]
fn unsupported_element_types() {
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 21 2 2 2 2 3 6 1 4 5 6 1 1 1");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "3 21 ")),
        &["type 21", "element 3", "order"],
    );
    let text = edit(Q4_41, "2 2 3 1\n", "2 2 20 1\n");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(Q4_41, "2 2 3 6 5")),
        &["type 20", "element 2"],
    );
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 4 2 2 2 2 3 6 5");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "3 4 2")),
        &["type 4", "3D", "element 3"],
    );
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 999 2 2 2 2 3 6");
    assert_error(
        &error(&text, &["steel"]),
        Some(line_of(&text, "3 999")),
        &["type 999", "unknown"],
    );
    let text = edit(Q4_41, "2 2 3 1\n", "3 2 4 1\n");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(Q4_41, "2 2 3 1")), &["3D", "type 4"]);
}

#[test]
fn truncated_files() {
    let cut: String = Q4_41.lines().take(25).map(|l| format!("{l}\n")).collect();
    let e = error(&cut, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(Q4_41, "$Nodes")),
        &["$Nodes", "not closed"],
    );
    // a node line missing: the count is not met
    let text = edit(T3_22, "6 2 1 0\n", "");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(&text, "$EndNodes")), &["node 6 of 6"]);
    // no $Elements at all
    let end = T3_22.find("$Elements").unwrap();
    let e = error(&T3_22[..end], &["steel"]);
    assert_error(&e, None, &["no $Elements"]);
    let e = error("", &["steel"]);
    assert_error(&e, None, &["empty"]);
    let e = error("$MeshFormat\n", &["steel"]);
    assert_error(&e, Some(1), &["version line"]);
}

#[test]
fn bad_numbers() {
    let text = edit(T3_22, "2 1 0 0", "2 1 x 0");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "2 1 x 0")),
        &["`x`", "y coordinate"],
    );
    let text = edit(T3_22, "2 1 0 0", "2 1 NaN 0");
    assert_error(
        &error(&text, &["steel"]),
        Some(line_of(&text, "NaN")),
        &["finite"],
    );
    let text = edit(Q4_41, "1 1 2 5 4", "1 1 2 -5 4");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(Q4_41, "1 1 2 5 4")), &["`-5`", "node tag"]);
    let text = edit(T3_22, "$Nodes\n6", "$Nodes\n18446744073709551616");
    let e = error(&text, &["steel"]);
    assert_error(
        &e,
        Some(line_of(&text, "1844674")),
        &["non-negative integer"],
    );
}

#[test]
fn huge_and_wrong_counts() {
    let text = edit(T3_22, "$Nodes\n6", "$Nodes\n1000000000000");
    let e = error(&text, &["steel"]);
    assert_error(
        &e,
        Some(line_of(&text, "$EndNodes")),
        &["node 7 of 1000000000000"],
    );
    let text = edit(Q4_41, "2 6 1 6", "2 7 1 6");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "2 7 1 6")),
        &["declares 7 nodes", "hold 6"],
    );
    let text = edit(T3_22, "$Elements\n4", "$Elements\n3");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "4 2 2 2 2 2 6 5")),
        &["more records"],
    );
    let text = edit(Q4_41, "2 2 0 2", "2 2 0 99999999999");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_is(&text, "2 0 0")),
        &["node tag line", "1 field,"],
    );
    let text = edit(
        Q4_41,
        "1 0 0 0 1 1 0 1 1 0",
        "1 0 0 0 1 1 0 99999999999 1 0",
    );
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(13), &["99999999999 physical tags"]);
}

#[test]
fn versions_and_binary_are_rejected() {
    let e = error(&edit(Q4_41, "4.1 0 8", "4.1 1 8"), &["steel"]);
    assert_error(&e, Some(2), &["binary", "ASCII"]);
    let e = error(&edit(Q4_41, "4.1 0 8", "4.0 0 8"), &["steel"]);
    assert_error(&e, Some(2), &["version 4.0 is not supported"]);
    let e = error(&edit(Q4_41, "4.1 0 8", "3 0 8"), &["steel"]);
    assert_error(&e, Some(2), &["version 3 is not supported"]);
    let e = error("solid cube\nfacet normal 0 0 1\n", &["steel"]);
    assert_error(&e, Some(1), &["not a Gmsh .msh file"]);
}

#[test]
fn elements_without_group() {
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 0 2 2 3 6");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "3 2 2 0 2")),
        &["element 3", "no physical group"],
    );
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 0 2 3 6");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(&text, "3 2 0 2 3 6")), &["element 3"]);
    let text = edit(Q4_41, "2 1 0 0 2 1 0 1 2 0", "2 1 0 0 2 1 0 0 0");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(Q4_41, "2 2 3 6 5")),
        &["surface 2", "no physical group"],
    );
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 9 2 2 3 6");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(&text, "3 2 2 9")), &["group 9", "no name"]);
}

#[test]
fn surface_in_two_material_groups() {
    let e = error(T6_41, &["steel", "all"]);
    let line = line_of(T6_41, "1 1 2 3 5 6 9");
    assert_error(&e, Some(line), &["several materials", "\"steel\", \"all\""]);
}

#[test]
fn bad_node_references() {
    let text = edit(T3_22, "1 2 2 1 1 1 2 5", "1 2 2 1 1 1 2 99");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "2 99")),
        &["element 1", "node 99", "not in $Nodes"],
    );
    let text = edit(T3_22, "1 2 2 1 1 1 2 5", "1 2 2 1 1 1 2 1");
    let e = error(&text, &["steel", "foam"]);
    assert_error(&e, Some(line_of(&text, "1 1 2 1")), &["node 1 twice"]);
    let text = edit(T3_22, "2 1 0 0", "1 1 0 0");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "1 1 0 0")),
        &["node 1 is defined twice", "line 11"],
    );
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "1 2 2 2 2 2 3 6");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "1 2 2 2 2 2 3 6")),
        &["element 1 is defined twice"],
    );
}

#[test]
fn non_planar_nodes() {
    let text = edit(T3_22, "5 1 1 0", "5 1 1 0.001");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "5 1 1 0.001")),
        &["node 5", "z = 0.001", "plane"],
    );
}

#[test]
fn mesh_check_failures_name_tags() {
    // element 3 moved away from the rest: two parts
    let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 2 2 3 6 7");
    let text = edit(&text, "$Nodes\n6", "$Nodes\n7");
    let text = edit(&text, "6 2 1 0\n", "6 2 1 0\n7 3 1 0\n");
    let text = edit(&text, "4 2 2 2 2 2 6 5\n", "");
    let text = edit(&text, "$Elements\n4", "$Elements\n3");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "3 2 2 2 2 3 6 7")),
        &["2 parts", "element 3 lies apart from element 1"],
    );
    // collinear corners
    let text = edit(T3_22, "4 2 2 2 2 2 6 5", "4 2 2 2 2 1 2 3");
    let e = error(&text, &["steel", "foam"]);
    assert_error(
        &e,
        Some(line_of(&text, "4 2 2 2 2 1 2 3")),
        &["element 4", "degenerate"],
    );
}

#[test]
fn malformed_structure() {
    let text = edit(T3_22, "2 1 \"steel\"", "2 1 steel");
    assert_error(&error(&text, &["steel"]), Some(6), &["double quotes"]);
    let text = edit(T3_22, "$Nodes\n", "hello\n$Nodes\n");
    assert_error(
        &error(&text, &["steel"]),
        Some(9),
        &["outside any $Section"],
    );
    let text = edit(T3_22, "$EndNodes\n", "");
    assert_error(
        &error(&text, &["steel"]),
        Some(17),
        &["$Elements", "$EndNodes"],
    );
    let text = edit(T3_22, "$Nodes\n", "$EndFoo\n$Nodes\n");
    assert_error(&error(&text, &["steel"]), Some(9), &["never opened"]);
    let text = format!("{T3_22}$Nodes\n0\n$EndNodes\n");
    let e = error(&text, &["steel"]);
    assert_error(&e, Some(T3_22.lines().count() + 1), &["second $Nodes"]);
    let text = edit(Q4_41, "$Entities", "$Foo\n$Entities");
    let text = edit(&text, "$Nodes", "$EndFoo\n$Nodes");
    assert!(read_msh(&text, &["steel", "foam"]).is_err());
    let start = Q4_41.find("$Entities").unwrap();
    let end = Q4_41.find("$Nodes").unwrap();
    let text = format!("{}{}", &Q4_41[..start], &Q4_41[end..]);
    assert_error(&error(&text, &["steel", "foam"]), None, &["no $Entities"]);
}

#[test]
fn unknown_sections_are_skipped() {
    let text =
        format!("{Q4_41}$Comments\n$odd text\n$EndComments\n$NodeData\n1\n\"u\"\n$EndNodeData\n");
    assert!(read_msh(&text, &["steel", "foam"]).is_ok());
}

/// Meshes written by Gmsh 4.15 itself (tests/data/gmsh/generate.py).
const GMSH_Q8_FLIPPED: &str =
    include_str!("../../../tests/data/gmsh/two_squares_q8_flipped_v41.msh");
const GMSH_T3_GROUPS: &str =
    include_str!("../../../tests/data/gmsh/two_squares_t3_extra_group_v22.msh");
const GMSH_Q9: &str = include_str!("../../../tests/data/gmsh/two_squares_q9_v22.msh");
const GMSH_DISK: &str = include_str!("../../../tests/data/gmsh/disk_t6_v41.msh");

/// Material 0 left of x2 = 1, material 1 right of it.
fn assert_steel_left(mesh: &Mesh) {
    for el in &mesh.elements {
        let xy = mesh.element_coords(el);
        let x2 = xy.iter().map(|p| p[0]).sum::<f64>() / xy.len() as f64;
        assert_eq!(el.material, usize::from(x2 > 1.0), "{el:?}");
    }
}

#[test]
fn gmsh_written_files() {
    let materials = ["steel", "foam"];
    // Gmsh wrote every element of the flipped squares clockwise
    let q8 = read_msh(GMSH_Q8_FLIPPED, &materials).unwrap();
    assert!(q8.elements.iter().all(|e| e.kind == ElementKind::Q8));
    assert!(q8
        .nodes
        .iter()
        .all(|p| p[1] <= 1e-12 && p[1] >= -1.0 - 1e-12));
    assert_counter_clockwise(&q8);
    assert_mid_nodes(&q8);
    assert_steel_left(&q8);
    assert!((q8.area() - 2.0).abs() < 1e-12);
    // format 2.2 repeats each element, under a new tag, for the group "section"
    let t3 = read_msh(GMSH_T3_GROUPS, &materials).unwrap();
    assert_eq!(t3.elements.len(), 28);
    assert!(t3.elements.iter().all(|e| e.kind == ElementKind::T3));
    assert_steel_left(&t3);
    assert!((t3.area() - 2.0).abs() < 1e-12);
    // 61 nodes in the file, of which 12 quadrangle centres are dropped
    let q9 = read_msh(GMSH_Q9, &materials).unwrap();
    assert_eq!(q9.nodes.len(), 61 - 12);
    assert!(q9.elements.iter().all(|e| e.kind == ElementKind::Q8));
    assert_steel_left(&q9);
    assert!((q9.area() - 2.0).abs() < 1e-12);
    // curved 6-node triangles: the area is close to the disk's
    let disk = read_msh(GMSH_DISK, &["steel"]).unwrap();
    assert!(disk.elements.iter().all(|e| e.kind == ElementKind::T6));
    assert!((disk.area() - std::f64::consts::PI / 4.0).abs() < 1e-3);
}

/// Truncation at every character and corruption of every field must give errors, never
/// panics.
#[test]
fn no_panic_on_damaged_files() {
    let materials = ["steel", "foam", "all"];
    let check = |text: &str| {
        if let Err(GmshError { line: Some(l), .. }) = read_msh(text, &materials) {
            assert!(l >= 1 && l <= text.lines().count().max(1), "line {l}");
        }
    };
    for text in [Q4_41, Q8_22, T3_22, T6_41, Q9_22] {
        for (cut, _) in text.char_indices() {
            check(&text[..cut]);
        }
    }
    let files = [Q4_41, T3_22, T6_41, GMSH_Q8_FLIPPED, GMSH_T3_GROUPS];
    for (k, text) in files.into_iter().enumerate() {
        let lines: Vec<&str> = text.lines().collect();
        for i in 0..lines.len() {
            check(&lines[..i].join("\n"));
            let fields: Vec<&str> = lines[i].split_whitespace().collect();
            let mut variants = vec![String::new(), format!("{0}\n{0}", lines[i])];
            // every field of the small files (the Gmsh ones would take too long)
            for j in 0..if k < 3 { fields.len() } else { 0 } {
                for bad in ["x", "-1", "0", "99999999999999", "1e300", "\"", "$"] {
                    let mut f = fields.clone();
                    f[j] = bad;
                    variants.push(f.join(" "));
                }
            }
            for v in variants {
                let mut damaged = lines.clone();
                damaged[i] = &v;
                check(&damaged.join("\n"));
            }
        }
    }
}
