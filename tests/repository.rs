//! The repository stands alone and speaks of itself: no tracked file points outside it, the
//! committed models and licences are all there, no file carries development-history labels,
//! and every relative link in the Markdown files resolves (to a file, and to a heading where
//! it names one).

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};
use std::process::Command;

/// The tracked files (relative paths), from `git ls-files`.
fn tracked() -> Vec<PathBuf> {
    let root = kinema_testkit::repo();
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(&root)
        .output()
        .expect("git runs (the repository test reads the tracked files)");
    assert!(out.status.success(), "git ls-files: {}", String::from_utf8_lossy(&out.stderr));
    let files: Vec<PathBuf> = out
        .stdout
        .split(|&b| b == 0)
        .filter(|s| !s.is_empty())
        .map(|s| PathBuf::from(String::from_utf8_lossy(s).into_owned()))
        .collect();
    assert!(files.len() > 100, "only {} tracked files", files.len());
    files
}

/// The tracked text files (valid UTF-8 without NUL bytes) with their contents.
fn text_files() -> Vec<(PathBuf, String)> {
    let root = kinema_testkit::repo();
    tracked()
        .into_iter()
        .filter_map(|rel| {
            let bytes = std::fs::read(root.join(&rel)).ok()?;
            let text = String::from_utf8(bytes).ok()?;
            (!text.contains('\0')).then_some((rel, text))
        })
        .collect()
}

/// Where a relative path written in `file` lands, as a path relative to the root; `None` when
/// it climbs out of the repository.
fn resolve(file: &Path, target: &str) -> Option<PathBuf> {
    let mut parts: Vec<Component> = file.parent().unwrap_or(Path::new("")).components().collect();
    for c in Path::new(target).components() {
        match c {
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::CurDir => {}
            c => parts.push(c),
        }
    }
    Some(parts.iter().collect())
}

#[test]
fn no_tracked_file_points_outside_the_repository() {
    // Built from pieces, so this file does not match itself.
    let shared = format!("..{}shared", '/');
    let three_up = "../".repeat(3);
    let mut found = Vec::new();
    for (rel, text) in text_files() {
        for (n, line) in text.lines().enumerate() {
            if line.contains(&shared) || line.contains(&three_up) {
                found.push(format!("{}:{}: {}", rel.display(), n + 1, line.trim()));
            }
            // Any run of `../` that climbs above the root from the file's own folder.
            let mut rest = line;
            while let Some(i) = rest.find("../") {
                let run: String = rest[i..]
                    .chars()
                    .take_while(|c| !c.is_whitespace() && !"\"'`()<>".contains(*c))
                    .collect();
                if resolve(&rel, &run).is_none() {
                    found.push(format!("{}:{}: `{run}` leaves the repository", rel.display(), n + 1));
                }
                rest = &rest[i + 3..];
            }
        }
    }
    assert!(found.is_empty(), "tracked files pointing outside the repository:\n{}", found.join("\n"));
}

#[test]
fn the_committed_models_are_complete_and_credited() {
    let root = kinema_testkit::repo();
    let licences = std::fs::read_to_string(kinema_testkit::khronos("LICENSES.md")).unwrap();
    let files = tracked();
    let models: HashSet<String> = files
        .iter()
        .filter_map(|p| p.strip_prefix("assets/models/khronos").ok())
        .filter_map(|p| p.components().next())
        .filter(|c| matches!(c, Component::Normal(_)))
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .filter(|m| root.join("assets/models/khronos").join(m).is_dir())
        .collect();
    assert!(models.len() >= 30, "{} models", models.len());
    for m in &models {
        if m == "generated" {
            assert!(licences.contains("`generated/`"));
            continue;
        }
        assert!(licences.contains(&format!("| {m} |")), "{m} is not credited in LICENSES.md");
        let own = Path::new("assets/models/khronos").join(m).join("LICENSE.md");
        assert!(files.contains(&own), "{} is not committed", own.display());
    }
    // The models the scenes, examples and figures read are tracked, not merely present here.
    for rel in [
        "Fox/glTF-Binary/Fox.glb",
        "CesiumMan/glTF-Binary/CesiumMan.glb",
        "DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
        "BoxTextured/glTF/CesiumLogoFlat.png",
    ] {
        let p = Path::new("assets/models/khronos").join(rel);
        assert!(files.contains(&p), "{} is not committed", p.display());
    }
    let total: u64 = files
        .iter()
        .filter(|p| p.starts_with("assets/models/khronos"))
        .map(|p| std::fs::metadata(root.join(p)).unwrap().len())
        .sum();
    assert!(total < 15_000_000, "the third-party models take {total} bytes");
}

#[test]
fn files_speak_of_the_project_not_its_history() {
    // The labels development notes used: numbered sessions and issue numbers.
    let labels = [("session", true), ("sessions", true), ("issue #", false), ("issue", true)];
    let mut found = Vec::new();
    for (rel, text) in text_files() {
        if rel.starts_with("assets/models/khronos") {
            continue;
        }
        let lower = text.to_lowercase();
        for (n, line) in lower.lines().enumerate() {
            for (label, spaced) in labels {
                let mut rest = line;
                while let Some(i) = rest.find(label) {
                    let after = &rest[i + label.len()..];
                    let after = if spaced { after.strip_prefix(' ').unwrap_or("x") } else { after };
                    let after = after.strip_prefix('#').unwrap_or(after);
                    if after.starts_with(|c: char| c.is_ascii_digit()) {
                        found.push(format!("{}:{}: {}", rel.display(), n + 1, line.trim()));
                    }
                    rest = &rest[i + label.len()..];
                }
            }
        }
    }
    found.dedup();
    assert!(found.is_empty(), "development-history labels:\n{}", found.join("\n"));
}

/// GitHub's anchor for a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> HashSet<String> {
    let mut fenced = false;
    let mut set = HashSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            set.insert(anchor(line.trim_start_matches('#')));
        }
    }
    set
}

/// The targets of the inline links and images of a Markdown text (outside code blocks and
/// code spans), with their line numbers.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // Drop code spans.
        let plain: String = line.split('`').step_by(2).collect::<Vec<_>>().join("");
        let mut rest = plain.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            out.push((n + 1, after[..end].trim().to_string()));
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_relative_markdown_link_resolves() {
    let root = kinema_testkit::repo();
    let texts = text_files();
    let mut checked = 0;
    let mut broken = Vec::new();
    for (rel, text) in &texts {
        if rel.extension().is_none_or(|e| e != "md") {
            continue;
        }
        for (line, target) in links(text) {
            // Absolute addresses, and the empty target (`("")`) some third-party licence files
            // write where they have no address, are not relative links.
            let unquoted = target.trim_matches('"');
            if unquoted.is_empty() || unquoted.contains("://") || unquoted.starts_with("mailto:") {
                continue;
            }
            let (path, fragment) =
                target.split_once('#').map_or((target.as_str(), None), |(p, f)| (p, Some(f)));
            let path = path.replace("%20", " ");
            let file = if path.is_empty() { Some(rel.clone()) } else { resolve(rel, &path) };
            checked += 1;
            let Some(file) = file.filter(|f| root.join(f).exists()) else {
                broken.push(format!("{}:{line}: {target}", rel.display()));
                continue;
            };
            if let Some(fragment) = fragment {
                let ok =
                    std::fs::read_to_string(root.join(&file)).is_ok_and(|t| anchors(&t).contains(fragment));
                if !ok {
                    broken.push(format!("{}:{line}: {target} (no heading `{fragment}`)", rel.display()));
                }
            }
        }
    }
    assert!(checked >= 25, "only {checked} links checked");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_readme_is_a_newcomers_page() {
    let readme = std::fs::read_to_string(kinema_testkit::repo().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
    for doc in ["scene-format", "cli", "gltf", "library", "performance"] {
        assert!(readme.contains(&format!("(docs/{doc}.md)")), "README.md does not link docs/{doc}.md");
    }
}
