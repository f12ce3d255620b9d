//! The README's table of commands against the binary: every command it names exists, and
//! every `--option` a row names is one that command's `--help` (or one of its
//! subcommands' `--help`) lists. A README that keeps a renamed or removed option fails here.
//! It does not ask the table to list every option: the README sends readers to `--help`
//! for those.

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
    let mut helps = std::collections::BTreeMap::new();
    for row in &rows {
        let words = command_words(row);
        assert!(!words.is_empty(), "no `virtuesim <command>` in row: {row}");
        let text = helps.entry(words[0].clone()).or_insert_with(String::new);
        text.push_str(&help(&words));
        for sub in alternatives(row, &words) {
            let mut args = words.clone();
            args.push(sub);
            text.push_str(&help(&args));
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
