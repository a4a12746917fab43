//! The architecture's invariants as tests (rust-analyzer's "tidy"): no
//! source file over 1000 lines, no import circle between the core's
//! top-level modules, and the core's dependency list free of the command,
//! the plots and the code generator. ARCHITECTURE.md states each.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const LONGEST_FILE: usize = 1000;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_source_file_is_over_a_thousand_lines() {
    let mut files = Vec::new();
    for dir in [
        "src",
        "crates/vib-core/src",
        "crates/vib-jit/src",
        "tests",
        "benches",
    ] {
        rust_files(&Path::new(ROOT).join(dir), &mut files);
    }
    assert!(
        files.len() > 100,
        "found the sources ({} files)",
        files.len()
    );
    let long: Vec<String> = files
        .iter()
        .filter_map(|path| {
            let lines = std::fs::read_to_string(path).ok()?.lines().count();
            (lines > LONGEST_FILE).then(|| format!("{} ({lines} lines)", path.display()))
        })
        .collect();
    assert!(long.is_empty(), "split these files: {long:?}");
}

/// Each top-level module of the core with the other top-level modules it
/// names as `crate::NAME` (comments included: a doc link is a dependency too).
fn core_module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(ROOT).join("crates/vib-core/src");
    let mut modules: Vec<String> = std::fs::read_dir(&src)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    name.strip_suffix(".rs").unwrap_or(&name).to_string()
                })
                .filter(|name| name != "lib")
                .collect()
        })
        .unwrap_or_default();
    modules.sort();
    let mut graph = BTreeMap::new();
    for module in &modules {
        let mut files = Vec::new();
        let dir = src.join(module);
        if dir.is_dir() {
            rust_files(&dir, &mut files);
        } else {
            files.push(src.join(format!("{module}.rs")));
        }
        let mut uses = BTreeSet::new();
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap_or_default();
            for (at, _) in text.match_indices("crate::") {
                let name: String = text[at + "crate::".len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_' || c.is_ascii_digit())
                    .collect();
                if name != *module && modules.contains(&name) {
                    uses.insert(name);
                }
            }
        }
        graph.insert(module.clone(), uses);
    }
    graph
}

/// True when `target` is reachable from `from` along the imports.
fn reaches(graph: &BTreeMap<String, BTreeSet<String>>, from: &str, target: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(module) = stack.pop() {
        if module == target {
            return true;
        }
        if seen.insert(module.clone()) {
            stack.extend(graph.get(&module).into_iter().flatten().cloned());
        }
    }
    false
}

#[test]
fn the_core_modules_import_no_circle() {
    let graph = core_module_graph();
    assert!(graph.len() >= 14, "found the core's modules: {graph:?}");
    assert!(graph["analysis"].contains("mechanics"), "the graph is read");
    let circles: Vec<String> = graph
        .iter()
        .flat_map(|(module, uses)| {
            uses.iter()
                .filter(|used| reaches(&graph, used, module))
                .map(move |used| format!("{module} -> {used} -> … -> {module}"))
        })
        .collect();
    assert!(circles.is_empty(), "import circles: {circles:#?}");
    // The bottom depends on nothing.
    for bottom in ["span", "stack", "rational", "function", "format", "setting"] {
        assert!(
            graph[bottom].is_empty(),
            "{bottom} imports {:?}",
            graph[bottom]
        );
    }
}

#[test]
fn a_circle_is_found_when_there_is_one() {
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec!["a"]),
    ]
    .into_iter()
    .map(|(m, uses)| (m.to_string(), uses.into_iter().map(String::from).collect()))
    .collect();
    assert!(reaches(&graph, "b", "a"));
    assert!(!reaches(&graph, "a", "d"));
}

/// The package names of a manifest's `[dependencies]` table.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut in_table = false;
    let mut names = Vec::new();
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_table = line == "[dependencies]";
            continue;
        }
        if in_table && let Some((name, _)) = line.split_once('=') {
            let name = name.trim();
            if !name.is_empty() && !name.starts_with('#') {
                names.push(name.to_string());
            }
        }
    }
    names
}

#[test]
fn the_core_has_no_command_plot_or_code_generator_dependency() {
    let manifest = std::fs::read_to_string(Path::new(ROOT).join("crates/vib-core/Cargo.toml"))
        .unwrap_or_default();
    let names = dependencies(&manifest);
    assert!(
        names.contains(&"pest".to_string()),
        "read the table: {names:?}"
    );
    let forbidden: Vec<&String> = names
        .iter()
        .filter(|name| {
            [
                "clap",
                "clap_complete",
                "plotters",
                "indicatif",
                "codespan-reporting",
            ]
            .contains(&name.as_str())
                || name.starts_with("cranelift")
                || name.starts_with("vib")
        })
        .collect();
    assert!(
        forbidden.is_empty(),
        "vib-core must not depend on {forbidden:?}"
    );
}
