//! The library's modules form layers (src/lib.rs, ARCHITECTURE.md): every `crate::` path in a module must
//! name a module of a layer below it, or its own module. This test reads the sources, so an upward import
//! fails the build's tests however it was written (`use`, a full path, a grouped `use crate::{..}`).

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// Lower layers first; modules on one line share a layer and may not import each other.
const LAYERS: &[&[&str]] = &[
    &["units"],
    &["atomic"],
    &["table"],
    &["geometry"],
    &["capillary", "pore"],
    &["snapshot"],
    &["dem"],
    &["analysis"],
    &["scenario"],
    &["lab"],
    &["output"],
    &["campaign"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level modules a source text names through `crate::`, comments left out.
fn imported_modules(text: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                for item in group[..end].split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        found.insert(name);
                    }
                }
            } else {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.insert(name);
                }
            }
        }
    }
    found
}

#[test]
fn every_library_module_is_in_a_layer() {
    let lib = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(name) = line.strip_prefix("pub mod ") {
            let name = name.trim_end_matches(';');
            assert!(
                layer_of(name).is_some(),
                "module `{name}` of lib.rs is in no layer of this test"
            );
        }
    }
}

#[test]
fn imports_point_down_only() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut upward = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let module = top.trim_end_matches(".rs").to_string();
        if module == "cli" || module == "main" {
            // The binary sits above every layer and reaches the library as `unsatdem::`.
            let text = fs::read_to_string(file).unwrap();
            for m in imported_modules(&text) {
                if m != "cli" && m != "alloc" {
                    upward.push(format!("{}: the binary names crate::{m}", rel.display()));
                }
            }
            continue;
        }
        let Some(own) = layer_of(&module) else {
            continue; // lib.rs itself
        };
        let text = fs::read_to_string(file).unwrap();
        for m in imported_modules(&text) {
            if m == module {
                continue;
            }
            match layer_of(&m) {
                Some(l) if l < own => {}
                Some(_) => upward.push(format!("{}: `{module}` imports `{m}`", rel.display())),
                None => {} // crate-level items such as crate::VERSION
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that do not point down:\n{}",
        upward.join("\n")
    );
}
