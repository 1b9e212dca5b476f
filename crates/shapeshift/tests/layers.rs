//! The library's modules follow the pipeline: a stage may use only the stages listed
//! before it in [`STAGES`]. This test reads `src/` and fails on any path (in code, doc
//! links or comments; tests excepted) from a stage to one listed after it.

use std::path::{Path, PathBuf};

/// The stages, lowest first.
const STAGES: [&str; 11] = [
    "validate",
    "geometry",
    "world",
    "sensing",
    "perception",
    "planning",
    "scenario",
    "record",
    "baselines",
    "run",
    "render",
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rank(stage: &str) -> Option<usize> {
    STAGES.iter().position(|s| *s == stage)
}

/// The names the root re-exports (`pub use STAGE::path::{A, b as c};`): (name, stage).
/// A stage reaching one through `crate::NAME` uses the stage it comes from.
fn aliases(lib: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    // the statements, a `pub use` possibly spanning lines
    for stmt in lib.split(';') {
        let stmt: String = stmt.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join(" ");
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else { continue };
        let Some((stage, path)) = rest.split_once("::") else { continue };
        let items = match path.split_once('{') {
            Some((_, group)) => group.trim_end_matches('}').to_string(),
            None => path.to_string(),
        };
        for item in items.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let name = item.rsplit(" as ").next().unwrap_or(item);
            let name = name.rsplit("::").next().unwrap_or(name);
            out.push((name.trim().to_string(), stage.trim().to_string()));
        }
    }
    out
}

#[test]
fn the_root_reexports_resolve_to_stages() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let aliases = aliases(&lib);
    assert!(aliases.iter().any(|(a, s)| a == "Scenario" && s == "scenario"), "{aliases:?}");
    assert!(aliases.iter().any(|(a, s)| a == "Vec2" && s == "geometry"), "{aliases:?}");
    for (name, stage) in &aliases {
        assert!(rank(stage).is_some(), "lib.rs re-exports {name} from {stage}, not a stage");
    }
}

/// `text` without its `#[cfg(test)]` items (a `mod tests { ... }`, a `use` line).
fn without_tests(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let item = &rest[at + "#[cfg(test)]".len()..];
        let mut depth = 0usize;
        let mut end = item.len();
        for (i, c) in item.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = i + 1;
                        break;
                    }
                }
                ';' if depth == 0 => {
                    end = i + 1;
                    break;
                }
                _ => {}
            }
        }
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// The first segment after each `prefix` in `text`, and after each `prefix{` group.
fn targets(text: &str, prefix: &str) -> Vec<String> {
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut out = Vec::new();
    for (at, _) in text.match_indices(prefix) {
        // `super::` inside `super::super::` is counted once, by the longer prefix
        if prefix == "super::" && text[..at].ends_with("super::") {
            continue;
        }
        let after = &text[at + prefix.len()..];
        if let Some(group) = after.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(group.split(',').map(|s| ident(s.trim())).filter(|s| !s.is_empty()));
        } else {
            out.push(ident(after));
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_module_uses_a_stage_listed_after_its_own() {
    let root = src();
    let lib = std::fs::read_to_string(root.join("lib.rs")).unwrap();
    let aliases = aliases(&lib);
    let stage_of = |name: &str| -> Option<String> {
        if rank(name).is_some() {
            return Some(name.to_string());
        }
        aliases.iter().find(|(a, _)| a == name).map(|(_, s)| s.clone())
    };
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.sort();
    let mut upward = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&root).unwrap();
        let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
        // a stage is a folder or a file at the root
        let stage = parts[0].trim_end_matches(".rs");
        let Some(own) = rank(stage) else { continue };
        let text = without_tests(&std::fs::read_to_string(file).unwrap());
        // the prefixes that name the crate root from this file
        let mut prefixes = vec!["crate::"];
        match parts.len() {
            1 => {}
            2 if parts[1] == "mod.rs" => prefixes.push("super::"),
            2 => prefixes.push("super::super::"),
            _ => {}
        }
        let mut found: Vec<String> = prefixes
            .iter()
            .flat_map(|p| targets(&text, p))
            .filter(|t| stage_of(t).and_then(|s| rank(&s)).is_some_and(|r| r > own))
            .collect();
        found.sort();
        found.dedup();
        if !found.is_empty() {
            upward.push(format!("{} -> {}", rel.display(), found.join(", ")));
        }
    }
    assert!(upward.is_empty(), "paths to a later stage:\n{}", upward.join("\n"));
}

#[test]
fn every_stage_is_a_module_of_the_root() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    for stage in STAGES {
        assert!(lib.contains(&format!("pub mod {stage};")), "lib.rs declares no stage {stage}");
    }
}
