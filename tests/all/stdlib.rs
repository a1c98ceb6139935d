//! The standard library embedded in the binary matches `stdlib/` file for file, and a
//! scenario outside the source tree imports it.

use crate::common;

use std::path::Path;

fn files(dir: &Path, prefix: &str, out: &mut Vec<(String, String)>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = format!("{prefix}{}", p.file_name().unwrap().to_string_lossy());
        if p.is_dir() {
            files(&p, &format!("{name}/"), out);
        } else if name.ends_with(".swarm") {
            out.push((name, std::fs::read_to_string(&p).unwrap()));
        }
    }
}

#[test]
fn the_embedded_stdlib_is_the_stdlib_folder() {
    let mut on_disk = Vec::new();
    files(&common::root().join("stdlib"), "", &mut on_disk);
    on_disk.sort();
    let mut embedded: Vec<(String, String)> = swarmlang::stdlib::FILES
        .iter()
        .map(|(p, t)| (p.to_string(), t.to_string()))
        .collect();
    embedded.sort();
    assert_eq!(on_disk, embedded, "add new stdlib files to src/stdlib.rs");
}

#[test]
fn a_scenario_outside_the_tree_imports_the_embedded_stdlib() {
    let dir = std::env::temp_dir().join(format!("swarm-stdlib-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("outside.swarm");
    let text = "import stdlib/decision/cdci_behaviour with { n = 3 }\nexperiment {\n stop when t >= 1 s\n}\n";
    let loaded =
        swarmlang::loader::load_source(&path, text.into()).unwrap_or_else(|(_, e)| panic!("{e:?}"));
    assert_eq!(loaded.units.len(), 3, "scenario, behaviour and model");
    let checked = swarmlang::check::check(&loaded);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `stdlib/` folder that happens to lie beside a scenario (or in the working directory)
/// does not change what `import stdlib/...` means: the built-in library is used, for the
/// scenario's imports and for the library's own.
#[test]
fn a_stray_stdlib_folder_does_not_shadow_the_built_in_library() {
    let dir = std::env::temp_dir().join(format!("swarm-stray-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("stdlib/decision")).unwrap();
    std::fs::write(
        dir.join("stdlib/decision/cdci_model.swarm"),
        "param kappa = \"not a model\"\n",
    )
    .unwrap();
    std::fs::write(dir.join("stdlib/decision/cdci.swarm"), "param broken = \n").unwrap();
    let path = dir.join("scenario.swarm");
    let text = "import stdlib/decision/cdci with { n = 3 }\nexperiment {\n stop when t >= 1 s\n}\n";
    let loaded =
        swarmlang::loader::load_source(&path, text.into()).unwrap_or_else(|(_, e)| panic!("{e:?}"));
    let names: Vec<String> = loaded
        .sources
        .files()
        .iter()
        .skip(1)
        .map(|f| f.path.display().to_string())
        .collect();
    assert!(
        !names.is_empty() && names.iter().all(|n| n.starts_with("<swarmlang>/stdlib/")),
        "{names:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
