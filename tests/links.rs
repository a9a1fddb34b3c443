//! Every relative link of the README and of `docs/*.md` resolves to a file (and a
//! `#heading` anchor, where given, to a heading of that file); external links are
//! not fetched (the machine has no network) but must be well-formed `http(s)` URLs.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The targets of the Markdown links `[text](target)` and images of `text`,
/// outside code blocks and code spans.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_code = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        // drop code spans
        let mut plain = String::new();
        let mut in_span = false;
        for c in line.chars() {
            if c == '`' {
                in_span = !in_span;
            } else if !in_span {
                plain.push(c);
            }
        }
        let mut rest = plain.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            match after.find(')') {
                Some(j) => {
                    out.push(after[..j].to_string());
                    rest = &after[j + 1..];
                }
                None => break,
            }
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to `-`.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn check(file: &Path, problems: &mut Vec<String>) -> usize {
    let text = std::fs::read_to_string(file).unwrap();
    let dir = file.parent().unwrap();
    let mut n = 0;
    for target in links(&text) {
        n += 1;
        if target.starts_with("http://") || target.starts_with("https://") {
            if target.contains(' ') {
                problems.push(format!("{}: malformed URL `{target}`", file.display()));
            }
            continue;
        }
        let (path, frag) = match target.split_once('#') {
            Some((p, f)) => (p, Some(f)),
            None => (target.as_str(), None),
        };
        let resolved = if path.is_empty() { file.to_path_buf() } else { dir.join(path) };
        if !resolved.exists() {
            problems.push(format!("{}: `{target}` does not exist", file.display()));
            continue;
        }
        if let Some(f) = frag {
            let body = std::fs::read_to_string(&resolved).unwrap_or_default();
            let found = body.lines().filter(|l| l.starts_with('#')).any(|l| anchor(l.trim_start_matches('#')) == f);
            if !found {
                problems.push(format!("{}: no heading `#{f}` in {}", file.display(), resolved.display()));
            }
        }
    }
    n
}

#[test]
fn every_link_of_the_readme_and_the_docs_resolves() {
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    let mut problems = Vec::new();
    let n: usize = files.iter().map(|f| check(f, &mut problems)).sum();
    assert!(problems.is_empty(), "{} broken link(s):\n{}", problems.len(), problems.join("\n"));
    assert!(n > 40, "only {n} links found: the parser is broken");
}

#[test]
fn a_broken_link_is_found() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("a.md");
    std::fs::write(&f, "# Top\n[ok](a.md#top) [bad](missing.md) [anchor](a.md#nowhere) `[not](a link)`\n").unwrap();
    let mut problems = Vec::new();
    assert_eq!(check(&f, &mut problems), 3);
    assert_eq!(problems.len(), 2, "{problems:?}");
}
