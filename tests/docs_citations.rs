//! Citations of the model document stay true: every section number cited after `model.md` (as `§N` or
//! `§N.M`) in the sources, tests, benches, docs, README, ARCHITECTURE, scenarios and campaigns (ranges
//! `§3.5–3.6` and lists `§3.1 / 3.3` number by number) names a numbered heading of docs/model.md, and
//! nothing there cites a document outside the repository.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The text files a citation can live in, under the scanned roots.
fn scanned_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = fs::read_dir(dir) else {
            return;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| matches!(e, "rs" | "md" | "toml" | "txt" | "py"))
            {
                out.push(path);
            }
        }
    }
    let root = root();
    let mut files = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    for dir in ["src", "tests", "benches", "docs", "scenarios", "campaigns"] {
        walk(&root.join(dir), &mut files);
    }
    files.sort();
    files
}

/// The section numbers docs/model.md has headings for: `## 2. DEM engine` gives "2", `### 2.2 …` "2.2".
fn model_sections() -> BTreeSet<String> {
    let text = fs::read_to_string(root().join("docs/model.md")).unwrap();
    text.lines()
        .filter_map(|line| {
            let title = line.strip_prefix('#')?.trim_start_matches('#').trim_start();
            let number: String = title
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let number = number.trim_end_matches('.');
            (!number.is_empty()).then(|| number.to_string())
        })
        .collect()
}

/// A section number at the start of `s` (`3`, `3.6`, and any letters glued to it, as in `3.6b`), and the rest.
fn section_number(s: &str) -> Option<(String, &str)> {
    let digits = |s: &str| s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    let n = digits(s);
    if n == 0 {
        return None;
    }
    let mut end = n;
    if let Some(minor) = s[end..].strip_prefix('.') {
        let m = digits(minor);
        if m > 0 {
            end += 1 + m;
        }
    }
    end += s[end..]
        .find(|c: char| !c.is_ascii_alphabetic())
        .unwrap_or(s.len() - end);
    Some((s[..end].to_string(), &s[end..]))
}

/// Every section number cited after a `model.md` in `text`, with its line number. Between `model.md` and `§`
/// may stand white space and comment leaders (a citation broken across comment lines).
fn citations(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find("model.md") {
        let start = from + at;
        from = start + "model.md".len();
        let mut rest = &text[from..];
        loop {
            let trimmed = rest.trim_start();
            let line_break = rest[..rest.len() - trimmed.len()].contains('\n');
            rest = trimmed;
            match ["//!", "///", "//", "#", "*"]
                .iter()
                .find_map(|p| rest.strip_prefix(p))
            {
                Some(after) if line_break => rest = after,
                _ => break,
            }
        }
        let Some(list) = rest.strip_prefix('§') else {
            continue;
        };
        let line = text[..start].matches('\n').count() + 1;
        let Some((first, mut rest)) = section_number(list) else {
            found.push((line, String::new()));
            continue;
        };
        found.push((line, first));
        // Further numbers of a range or list: `–3.6`, `-3.6`, `/ 3.3`, `, 8`, `and 5.4`.
        loop {
            let t = rest.trim_start();
            let Some(after) = ["–", "-", "/", ",", "and "]
                .iter()
                .find_map(|sep| t.strip_prefix(sep))
            else {
                break;
            };
            match section_number(after.trim_start()) {
                Some((n, r)) => {
                    found.push((line, n));
                    rest = r;
                }
                None => break,
            }
        }
    }
    found
}

#[test]
fn the_model_document_has_the_numbered_outline() {
    let sections = model_sections();
    for top in 1..=9 {
        assert!(
            sections.contains(&top.to_string()),
            "docs/model.md has no section {top}: {sections:?}"
        );
    }
    for s in &sections {
        if let Some((major, _)) = s.split_once('.') {
            assert!(
                sections.contains(major),
                "docs/model.md: §{s} has no parent section {major}"
            );
        }
    }
}

#[test]
fn every_cited_section_of_the_model_document_exists() {
    let sections = model_sections();
    let mut missing = Vec::new();
    let mut count = 0;
    for path in scanned_files() {
        let Ok(text) = fs::read_to_string(&path) else {
            continue;
        };
        for (line, number) in citations(&text) {
            count += 1;
            if !sections.contains(&number) {
                let shown = path.strip_prefix(root()).unwrap_or(&path).display();
                missing.push(format!("{shown}:{line}: §{number}"));
            }
        }
    }
    assert!(
        count > 100,
        "only {count} citations found: is the scan broken?"
    );
    assert!(
        missing.is_empty(),
        "citations of sections docs/model.md does not have:\n{}",
        missing.join("\n")
    );
}

#[test]
fn nothing_cites_a_document_outside_the_repository() {
    // Spelled in pieces, so that this file does not match itself.
    let spec = ["SP", "EC"].concat();
    let shared = ["shared", "/"].concat();
    let mut found = Vec::new();
    for path in scanned_files() {
        let Ok(text) = fs::read_to_string(&path) else {
            continue;
        };
        let shown = path
            .strip_prefix(root())
            .unwrap_or(&path)
            .display()
            .to_string();
        for (k, line) in text.lines().enumerate() {
            let cites_spec = line.match_indices(&spec).any(|(at, _)| {
                let after = line[at + spec.len()..].trim_start_matches([' ', '§']);
                after.starts_with(|c: char| c.is_ascii_digit()) || after.starts_with(".md")
            });
            if cites_spec || line.contains(&shared) {
                found.push(format!("{shown}:{}: {}", k + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "references to documents or paths outside the repository:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_citation_reader_reads_ranges_lists_and_broken_lines() {
    // Written with `{m}`, so that the scan of this file does not read these as citations.
    let m = "model.md";
    let text =
        format!("a ({m} §3.5–3.6 / 3.8) b\n// c {m}\n// §2.2, 2.6. d {m} §6 and 5.4\n{m} §3.6b");
    let numbers: Vec<String> = citations(&text).into_iter().map(|(_, n)| n).collect();
    assert_eq!(
        numbers,
        ["3.5", "3.6", "3.8", "2.2", "2.6", "6", "5.4", "3.6b"]
    );
}
