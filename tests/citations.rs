//! Every citation in the repository resolves: code, tests, tools and the committed report cite
//! the project's own statement of the model (docs/model.md, by one of its section numbers), not
//! documents the repository does not hold, and comments give reasons rather than issue or session
//! numbers (a reader of the code has no access to the tracker).

use std::path::{Path, PathBuf};

/// Folders whose text is checked (relative to the workspace root), and loose files.
const ROOTS: [&str; 9] = [
    "crates",
    "src",
    "tests",
    "benches",
    "tools",
    "fuzz/fuzz_targets",
    "docs",
    "fixtures/scenes",
    "reports/sample",
];
const FILES: [&str; 4] = ["README.md", "ARCHITECTURE.md", "Cargo.toml", ".ci/run"];

/// Extensions of the text files read.
const TEXT: [&str; 10] = [
    "rs", "md", "toml", "c", "h", "sh", "py", "html", "json", "txt",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            walk(&p, out);
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| TEXT.contains(&e))
        {
            out.push(p);
        }
    }
}

fn text_files() -> Vec<(String, String)> {
    let r = root();
    let mut paths = Vec::new();
    for d in ROOTS {
        walk(&r.join(d), &mut paths);
    }
    paths.extend(FILES.iter().map(|f| r.join(f)).filter(|p| p.is_file()));
    paths
        .into_iter()
        .filter_map(|p| {
            let text = std::fs::read_to_string(&p).ok()?;
            let rel = p.strip_prefix(&r).unwrap_or(&p).display().to_string();
            Some((rel, text))
        })
        .collect()
}

/// How a section of the model is cited (split so that this file does not cite one itself).
const CITATION: &str = concat!("docs/model.md ", "§");

/// The numbers of docs/model.md's top-level sections (`## N. Title`).
fn model_sections() -> Vec<String> {
    let text = std::fs::read_to_string(root().join("docs/model.md")).expect("docs/model.md exists");
    text.lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|h| h.split_once('.').map(|(n, _)| n.trim().to_owned()))
        .filter(|n| n.parse::<u32>().is_ok())
        .collect()
}

#[test]
fn golden_citations_name_documents_the_repository_holds() {
    // Split so that this file does not cite them itself.
    let outside = [
        concat!("REFERENCE", ".md"),
        concat!("STYLE", ".md"),
        concat!("ECOSYSTEM", ".md"),
        concat!("../", "shared"),
    ];
    let sections = model_sections();
    assert!(sections.len() >= 5, "docs/model.md sections: {sections:?}");
    let mut bad = Vec::new();
    for (path, text) in text_files() {
        for (i, line) in text.lines().enumerate() {
            for o in outside {
                if line.contains(o) {
                    bad.push(format!("{path}:{}: cites {o}", i + 1));
                }
            }
            let mut rest = line;
            while let Some(k) = rest.find(CITATION) {
                let after = &rest[k + CITATION.len()..];
                let n: String = after.chars().take_while(char::is_ascii_digit).collect();
                // `§N` with a literal N is how the document itself says how to cite it.
                let placeholder = n.is_empty() && after.starts_with('N');
                if !placeholder && !sections.contains(&n) {
                    bad.push(format!(
                        "{path}:{}: {CITATION}{n} is no section of docs/model.md",
                        i + 1
                    ));
                }
                rest = after;
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn golden_code_comments_give_reasons_not_tracker_numbers() {
    let mut bad = Vec::new();
    for (path, text) in text_files() {
        let code = [".rs", ".toml", ".c", ".sh"]
            .iter()
            .any(|e| path.ends_with(e))
            || path == ".ci/run";
        if !code {
            continue;
        }
        for (i, line) in text.lines().enumerate() {
            let lower = line.to_ascii_lowercase();
            for word in ["issue ", "issue#", "session "] {
                let mut rest = lower.as_str();
                while let Some(k) = rest.find(word) {
                    let after = rest[k + word.len()..].trim_start_matches('#');
                    if after.starts_with(|c: char| c.is_ascii_digit()) {
                        bad.push(format!("{path}:{}: {}", i + 1, line.trim()));
                    }
                    rest = &rest[k + word.len()..];
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
