//! The variable list of every shipped FMU (fmu/<Name>/model.toml) is kept in
//! docs/variables/<Name>.md (what `beamfmu variables` prints); this test fails when
//! regeneration gives anything else, or a page has no model. After an intended change,
//! regenerate with `BEAMFMU_BLESS=1 cargo test --test variable_docs` (or `BEAMFMU_BLESS=1
//! bash scripts/package.sh`) and commit the pages.

use beamfmu::export::documentation::variables_markdown;
use beamfmu::export::package::table_of;
use std::path::Path;

#[test]
fn shipped_variable_pages_match_regeneration() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let pages = root.join("docs/variables");
    let bless = std::env::var_os("BEAMFMU_BLESS").is_some();
    let mut models: Vec<_> = std::fs::read_dir(root.join("fmu"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("model.toml").is_file())
        .collect();
    models.sort();
    assert!(models.len() >= 4, "the shipped FMUs");
    for dir in &models {
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let table = table_of(&dir.join("model.toml")).unwrap();
        let page = variables_markdown(&table);
        let kept = pages.join(format!("{name}.md"));
        if bless {
            std::fs::create_dir_all(&pages).unwrap();
            std::fs::write(&kept, &page).unwrap();
        }
        let stored = std::fs::read_to_string(&kept)
            .unwrap_or_else(|e| panic!("{}: {e}; regenerate with BEAMFMU_BLESS=1", kept.display()));
        assert!(
            stored == page,
            "{} drifted from the regenerated page; regenerate with BEAMFMU_BLESS=1 cargo test \
             --test variable_docs and review the diff",
            kept.display()
        );
        // one row per variable, each name once
        for v in &table.variables {
            assert_eq!(
                page.matches(&format!("| `{}` |", v.name)).count(),
                1,
                "{name}: {}",
                v.name
            );
        }
    }
    for e in std::fs::read_dir(&pages).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            root.join("fmu").join(&stem).join("model.toml").is_file(),
            "{} has no model in fmu/",
            p.display()
        );
    }
}
