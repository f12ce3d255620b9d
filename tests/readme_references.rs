//! What the README and docs/ point readers at, against the repository and the binary:
//! * the README's table of commands: every command it names exists, and every `--option` a
//!   row names is one that command's `--help` (or one of its subcommands' `--help`) lists.
//!   It does not ask the table to list every option: the README sends readers to `--help`.
//! * every file path in code spans and every relative link (with its `#anchor`) in
//!   README.md and docs/*.md names something that exists, except the outputs a run writes.
//!
//! A renamed option, a moved file or a renamed heading that the text still names fails here.

use std::path::{Path, PathBuf};
use std::process::Command;

const README: &str = include_str!("../README.md");

/// The rows of the table that follows the line "| command | what it does |".
fn command_rows() -> Vec<&'static str> {
    let mut lines = README.lines().skip_while(|l| !l.starts_with("| command |"));
    lines.next();
    lines
        .skip(1) // the |---| line
        .take_while(|l| l.starts_with('|'))
        .collect()
}

/// The command a row is about: the words after `virtuesim` in its first cell, up to the
/// first argument (`[`, `-`, an upper-case placeholder or a `|` of alternatives).
fn command_words(row: &str) -> Vec<String> {
    let first = row.split(" | ").next().unwrap_or("");
    let start = first.find("`virtuesim ").map(|i| i + "`virtuesim ".len());
    let Some(start) = start else {
        return Vec::new();
    };
    let cell = &first[start..];
    let cell = &cell[..cell.find('`').unwrap_or(cell.len())];
    cell.split_whitespace()
        .take_while(|w| w.chars().all(|c| c.is_ascii_lowercase()))
        .map(str::to_string)
        .collect()
}

/// The first cell's alternatives after the command (`bench physics\|plan\|…`): subcommands.
fn alternatives(row: &str, words: &[String]) -> Vec<String> {
    let first = row.split(" | ").next().unwrap_or("");
    let pattern = format!("virtuesim {} ", words.join(" "));
    let Some(i) = first.find(&pattern) else {
        return Vec::new();
    };
    let rest = &first[i + pattern.len()..];
    let token = rest.split_whitespace().next().unwrap_or("");
    if !token.contains("\\|") {
        return Vec::new();
    }
    token
        .trim_end_matches('`')
        .split("\\|")
        .map(str::to_string)
        .collect()
}

/// Every `--option` named in `text`.
fn options(text: &str) -> Vec<String> {
    let mut out: Vec<String> = text
        .match_indices("--")
        .map(|(i, _)| {
            text[i..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect::<String>()
        })
        .filter(|o| o.len() > 2)
        .collect();
    out.sort();
    out.dedup();
    out
}

/// The options a row names, each with the command it belongs to: the row's own, except in
/// a code span that starts with another command's name (`render --script` in the `infer`
/// row is a pointer to `render`).
fn options_by_command(row: &str, own: &str, commands: &[String]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, span) in row.split('`').enumerate() {
        let first = span
            .trim_start_matches("virtuesim ")
            .split_whitespace()
            .next()
            .unwrap_or("");
        let owner = if i % 2 == 1 && first != own && commands.iter().any(|c| c == first) {
            first
        } else {
            own
        };
        for o in options(span) {
            out.push((owner.to_string(), o));
        }
    }
    out.sort();
    out.dedup();
    out
}

fn help(args: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .args(args)
        .arg("--help")
        .output()
        .expect("the virtuesim binary runs");
    assert!(
        out.status.success(),
        "`virtuesim {} --help` failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn readme_commands_table_names_only_commands_and_options_the_binary_has() {
    let rows = command_rows();
    assert!(
        rows.len() >= 10,
        "the commands table was not found: {rows:?}"
    );
    let commands: Vec<String> = rows
        .iter()
        .filter_map(|r| command_words(r).first().cloned())
        .collect();
    // Each command's `--help` (and its listed subcommands'), run once however many rows
    // name it.
    let mut helps = std::collections::BTreeMap::new();
    let mut asked = std::collections::BTreeSet::new();
    for row in &rows {
        let words = command_words(row);
        assert!(!words.is_empty(), "no `virtuesim <command>` in row: {row}");
        let mut invocations = vec![words.clone()];
        for sub in alternatives(row, &words) {
            let mut args = words.clone();
            args.push(sub);
            invocations.push(args);
        }
        let text: &mut String = helps.entry(words[0].clone()).or_default();
        for args in invocations {
            if asked.insert(args.clone()) {
                text.push_str(&help(&args));
            }
        }
    }
    for row in &rows {
        let own = &command_words(row)[0];
        for (command, option) in options_by_command(row, own, &commands) {
            let text = &helps[&command];
            assert!(
                text.contains(&format!("{option} ")) || text.contains(&format!("{option}\n")),
                "README row for `virtuesim {own}` names {option} of `virtuesim {command}`, \
                 which its --help does not list"
            );
        }
    }
}

/// The parser above, on a planted row: a made-up option is reported, the row's command and
/// subcommands are found.
#[test]
fn readme_row_parser_finds_commands_subcommands_and_options() {
    let row = "| `virtuesim bench physics\\|pomdp [--json]` | with `--made-up n` and `--seed S` |";
    let words = command_words(row);
    assert_eq!(words, ["bench"]);
    assert_eq!(alternatives(row, &words), ["physics", "pomdp"]);
    assert_eq!(options(row), ["--json", "--made-up", "--seed"]);
    let commands = ["bench".to_string(), "render".to_string()];
    let row = "| `virtuesim bench` | see `render --fps` and `--seed S` |";
    assert_eq!(
        options_by_command(row, "bench", &commands),
        [
            ("bench".to_string(), "--seed".to_string()),
            ("render".to_string(), "--fps".to_string())
        ]
    );
}

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Where a run writes (git-ignored or made by a command): named in the docs, not in the
/// repository.
const OUTPUT_PREFIXES: [&str; 5] = ["videos/", "target/", "export/", "simulated/", "responses/"];

/// The markdown files readers are sent to: README.md and docs/*.md, sorted.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![Path::new(ROOT).join("README.md")];
    let mut more: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/ is readable")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    more.sort();
    docs.extend(more);
    docs
}

/// Code spans that look like a path in the repository: a `/`, no spaces or placeholders.
fn code_paths(text: &str) -> Vec<String> {
    let mut out: Vec<String> = text
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|s| s.trim_start_matches("./"))
        .filter(|s| s.contains('/') && !s.starts_with('/') && !s.contains("//"))
        .filter(|s| {
            s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_./-".contains(c))
        })
        .filter(|s| s.starts_with(|c: char| c.is_ascii_lowercase() || c == '.'))
        .map(str::to_string)
        .collect();
    out.sort();
    out.dedup();
    out
}

/// A path a document names, found from the repository root, or (the docs name source
/// files by their module path) under `src/` or `src/pomdp/`.
fn resolves(path: &str) -> bool {
    ["", "src/", "src/pomdp/"]
        .iter()
        .any(|base| Path::new(ROOT).join(base).join(path).exists())
}

/// Relative markdown links `](target)`: not `http…`, not `mailto:`.
fn relative_links(text: &str) -> Vec<String> {
    text.match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &text[i + 2..];
            let end = rest.find(')')?;
            Some(rest[..end].to_string())
        })
        .filter(|t| !t.contains("://") && !t.starts_with("mailto:") && !t.is_empty())
        .collect()
}

/// GitHub's anchor for a heading: lower case, punctuation but `-` and `_` dropped, spaces
/// to `-`.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == '-' || *c == '_' || *c == ' ')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(markdown: &str) -> Vec<String> {
    markdown
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(|l| anchor(l.trim_start_matches('#')))
        .collect()
}

#[test]
fn paths_and_links_in_the_readme_and_docs_exist() {
    let (mut missing, mut paths, mut links) = (Vec::new(), 0, 0);
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a readable document");
        let name = doc.strip_prefix(ROOT).unwrap_or(&doc).display().to_string();
        for path in code_paths(&text) {
            paths += 1;
            let output = OUTPUT_PREFIXES.iter().any(|p| path.starts_with(p));
            if !output && !resolves(&path) {
                missing.push(format!("{name}: `{path}`"));
            }
        }
        for link in relative_links(&text) {
            links += 1;
            let (file, fragment) = link.split_once('#').unwrap_or((&link, ""));
            let dir = doc.parent().expect("a document's folder");
            let target = if file.is_empty() {
                doc.clone()
            } else {
                dir.join(file)
            };
            if !target.exists() {
                missing.push(format!("{name}: link ({link})"));
                continue;
            }
            if !fragment.is_empty() {
                let md = std::fs::read_to_string(&target).unwrap_or_default();
                if !anchors(&md).iter().any(|a| a == fragment) {
                    missing.push(format!("{name}: link ({link}): no such heading"));
                }
            }
        }
    }
    // The docs name some 100 paths and 20 links: far fewer means the parsers broke.
    assert!(
        paths > 60 && links > 15,
        "{paths} paths, {links} links found"
    );
    assert!(
        missing.is_empty(),
        "named in the docs but not in the repository:\n{}",
        missing.join("\n")
    );
}

/// The pieces above on planted text: a missing path and a wrong anchor are found, an
/// output folder is not asked for.
#[test]
fn reference_parsers_find_paths_links_and_anchors() {
    let text = "see `src/rng.rs`, `src/no_such.rs`, `--flag a/b c`, [x](docs/data.md#a-b) [y](https://e.org)";
    assert_eq!(code_paths(text), ["src/no_such.rs", "src/rng.rs"]);
    assert!(resolves("src/rng.rs") && resolves("rng.rs") && !resolves("src/no_such.rs"));
    assert_eq!(relative_links(text), ["docs/data.md#a-b"]);
    assert_eq!(
        anchor(" Outputs (in `--out`, default `videos/<scene>/sweep/`)"),
        "outputs-in---out-default-videosscenesweep"
    );
}
