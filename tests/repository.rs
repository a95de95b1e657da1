//! The repository explains itself: no tracked file outside `docs/` points to a document that
//! a clone does not contain (the model is documented in `docs/model.md`).

use std::path::Path;
use std::process::Command;

/// The words that must not appear, built from pieces so that this file does not contain them.
fn forbidden() -> [String; 2] {
    [
        ['S', 'P', 'E', 'C'].iter().collect(),
        concat!("..", "/", "shared").to_string(),
    ]
}

/// Whether `line` holds `word` as a word of its own (not inside another word, as in a
/// licence's "SPECIAL"); a word that does not start with a letter is matched anywhere.
fn mentions(line: &str, word: &str) -> bool {
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let bounded = word.starts_with(|c: char| c.is_ascii_alphabetic());
    line.match_indices(word).any(|(i, _)| {
        !bounded
            || (!line[..i].chars().next_back().is_some_and(is_word)
                && !line[i + word.len()..].chars().next().is_some_and(is_word))
    })
}

/// The lines of `text` (file `name`) that contain a forbidden word, as `name:line: text`.
fn hits_in(name: &str, text: &str) -> Vec<String> {
    let words = forbidden();
    let mut hits = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if words.iter().any(|w| mentions(line, w)) {
            hits.push(format!("{name}:{}: {}", n + 1, line.trim()));
        }
    }
    hits
}

#[test]
fn no_tracked_file_outside_docs_cites_a_document_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output()
        .expect("git ls-files");
    assert!(out.status.success(), "git ls-files failed");
    let files: Vec<String> = out
        .stdout
        .split(|&b| b == 0)
        .filter(|f| !f.is_empty())
        .map(|f| String::from_utf8_lossy(f).into_owned())
        .collect();
    assert!(
        files.iter().any(|f| f == "src/lib.rs") && files.iter().any(|f| f == "docs/model.md"),
        "git ls-files lists the repository ({} files)",
        files.len()
    );
    let mut hits = Vec::new();
    for f in files.iter().filter(|f| !f.starts_with("docs/")) {
        let Ok(bytes) = std::fs::read(root.join(f)) else {
            continue; // deleted in the work tree but still tracked
        };
        if bytes.contains(&0) {
            continue; // a binary file (the bundled font, PNGs)
        }
        hits.extend(hits_in(f, &String::from_utf8_lossy(&bytes)));
    }
    assert!(
        hits.is_empty(),
        "{} line(s) cite a document outside the repository; point them to docs/model.md:\n{}",
        hits.len(),
        hits.join("\n")
    );
}

#[test]
fn the_scan_finds_a_planted_reference() {
    // The scan the test above runs, on planted text: it can fail.
    let [spec, shared] = forbidden();
    let planted = format!("a\n// see {spec} 6.2\nb\nread {shared}/notes\n");
    assert_eq!(
        hits_in("planted.rs", &planted),
        vec![
            format!("planted.rs:2: // see {spec} 6.2"),
            format!("planted.rs:4: read {shared}/notes"),
        ]
    );
    // The rewritten form, lower-case words and longer words are fine; the word at the end
    // of a line or before punctuation is not.
    assert!(hits_in("ok.rs", "// docs/model.md §6.2 and a spec table").is_empty());
    assert!(hits_in("ok.txt", "INCIDENTAL, SPECIAL, OR CONSEQUENTIAL").is_empty());
    assert_eq!(hits_in("end.rs", &format!("see {spec}")).len(), 1);
    assert_eq!(hits_in("dot.rs", &format!("({spec}.md)")).len(), 1);
}
