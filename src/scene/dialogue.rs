//! The dialogue file (`assets/dialogue/*.ron`): one sentence template per speech act and the
//! words for each kind, so that researchers change what is said (or its language) without
//! touching code. The scene names the file in `dialogue`; without it the built-in English
//! file `assets/dialogue/en.ron` applies.
//!
//! A [`Dialogue`] is the file resolved against a scene's kinds: every sentence the study can
//! produce is known once the scene is loaded, so the task model can time them all before an
//! episode starts (see `episode::durations`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::error::{Diagnostic, Location};
use super::format::KindSpec;

/// The version of the dialogue format this program reads.
pub const DIALOGUE_FORMAT_VERSION: u32 = 1;

/// The built-in English dialogue (the same file as `assets/dialogue/en.ron`).
pub const DEFAULT_DIALOGUE: &str = include_str!("../../assets/dialogue/en.ron");

/// A dialogue file as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Dialogue")]
pub struct DialogueFile {
    pub version: u32,
    /// A label (e.g. "en"); the voices in the scene choose the pronunciation.
    pub language: String,
    pub robot: RobotLines,
    pub human: HumanLines,
    /// Words per kind id of the scene; kinds not listed use the scene's `name` and `plural`.
    #[serde(default)]
    pub kinds: BTreeMap<String, KindWords>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotLines {
    pub tell_none: String,
    pub tell_one: String,
    pub tell_many: String,
    pub offer: String,
    pub request: String,
    pub refuse: String,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HumanLines {
    pub ask: String,
    pub plead: String,
    pub decline_need: String,
    pub decline_none: String,
    pub give_up: String,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KindWords {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub plural: Option<String>,
    /// "a", "an", "some" or "" (no article).
    #[serde(default)]
    pub article: Option<String>,
}

/// A speech act, by what it is about (kind indices of the scene).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SpeechAct {
    TellNone(u8),
    TellOne(u8),
    TellMany(u8, u8),
    Offer(u8),
    Request(u8),
    Refuse(u8),
    Ask(u8),
    Plead(u8),
    DeclineNeed,
    DeclineNone,
    GiveUp(u8),
}

impl SpeechAct {
    /// Whether the robot says it (else the human).
    pub fn by_robot(&self) -> bool {
        matches!(
            self,
            SpeechAct::TellNone(_)
                | SpeechAct::TellOne(_)
                | SpeechAct::TellMany(..)
                | SpeechAct::Offer(_)
                | SpeechAct::Request(_)
                | SpeechAct::Refuse(_)
        )
    }
}

/// Words for one kind, resolved.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct Words {
    name: String,
    plural: String,
    article: String,
}

/// A dialogue resolved against a scene's kinds: every sentence it can produce.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Dialogue {
    file: DialogueFileTemplates,
    words: Vec<Words>,
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct DialogueFileTemplates {
    tell_none: String,
    tell_one: String,
    tell_many: String,
    offer: String,
    request: String,
    refuse: String,
    ask: String,
    plead: String,
    decline_need: String,
    decline_none: String,
    give_up: String,
}

impl Dialogue {
    /// The sentence for `act`.
    pub fn line(&self, act: SpeechAct) -> String {
        let t = &self.file;
        let (template, kind, count) = match act {
            SpeechAct::TellNone(k) => (&t.tell_none, Some(k), 0),
            SpeechAct::TellOne(k) => (&t.tell_one, Some(k), 1),
            SpeechAct::TellMany(k, n) => (&t.tell_many, Some(k), n),
            SpeechAct::Offer(k) => (&t.offer, Some(k), 1),
            SpeechAct::Request(k) => (&t.request, Some(k), 1),
            SpeechAct::Refuse(k) => (&t.refuse, Some(k), 1),
            SpeechAct::Ask(k) => (&t.ask, Some(k), 1),
            SpeechAct::Plead(k) => (&t.plead, Some(k), 1),
            SpeechAct::DeclineNeed => (&t.decline_need, None, 0),
            SpeechAct::DeclineNone => (&t.decline_none, None, 0),
            SpeechAct::GiveUp(k) => (&t.give_up, Some(k), 1),
        };
        let mut s = template.replace("{count}", &count.to_string());
        if let Some(w) = kind.and_then(|k| self.words.get(k as usize)) {
            let with_article = if w.article.is_empty() {
                w.name.clone()
            } else {
                format!("{} {}", w.article, w.name)
            };
            s = s
                .replace("{a kind}", &with_article)
                .replace("{kinds}", &w.plural)
                .replace("{kind}", &w.name);
        }
        s
    }

    /// Every act the dialogue can say about `kinds` kinds (counts up to 2), in a fixed order.
    pub fn all_acts(kinds: usize) -> Vec<SpeechAct> {
        let mut v = vec![SpeechAct::DeclineNeed, SpeechAct::DeclineNone];
        for k in 0..kinds as u8 {
            v.extend([
                SpeechAct::TellNone(k),
                SpeechAct::TellOne(k),
                SpeechAct::TellMany(k, 2),
                SpeechAct::Offer(k),
                SpeechAct::Request(k),
                SpeechAct::Refuse(k),
                SpeechAct::Ask(k),
                SpeechAct::Plead(k),
                SpeechAct::GiveUp(k),
            ]);
        }
        v
    }
}

/// The article English puts before `name`.
fn english_article(name: &str) -> &'static str {
    match name.chars().next().map(|c| c.to_ascii_lowercase()) {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    }
}

/// Parses dialogue text and resolves it against `kinds`. Problems carry a line and column
/// (syntax) or a field path such as `robot.offer` (meaning), and a hint. With `strict`, words
/// for a kind the scene does not have are an error (a misspelt id); the built-in dialogue is
/// loaded without, as it carries words for the default scene's kinds.
pub fn load_dialogue(
    text: &str,
    kinds: &[KindSpec],
    strict: bool,
) -> Result<Dialogue, Vec<Diagnostic>> {
    let file: DialogueFile = ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(text)
        .map_err(|e| {
        vec![Diagnostic {
            location: Location::Span {
                line: e.span.start.line.max(1),
                col: e.span.start.col.max(1),
            },
            message: e.code.to_string(),
            hint: "compare with assets/dialogue/en.ron: every speech act needs a sentence in double quotes".into(),
        }]
    })?;
    let mut problems = Vec::new();
    if file.version != DIALOGUE_FORMAT_VERSION {
        problems.push(Diagnostic::field(
            "version",
            format!(
                "this program reads dialogue format version {DIALOGUE_FORMAT_VERSION}, the file says {}",
                file.version
            ),
            format!("set `version: {DIALOGUE_FORMAT_VERSION}`"),
        ));
    }
    let r = &file.robot;
    let h = &file.human;
    let with_kind: [&str; 4] = ["{kind}", "{a kind}", "{kinds}", ""];
    let acts: [(&str, &String, &[&str]); 11] = [
        ("robot.tell_none", &r.tell_none, &with_kind),
        ("robot.tell_one", &r.tell_one, &with_kind),
        (
            "robot.tell_many",
            &r.tell_many,
            &["{kind}", "{a kind}", "{kinds}", "{count}"],
        ),
        ("robot.offer", &r.offer, &with_kind),
        ("robot.request", &r.request, &with_kind),
        ("robot.refuse", &r.refuse, &with_kind),
        ("human.ask", &h.ask, &with_kind),
        ("human.plead", &h.plead, &with_kind),
        ("human.decline_need", &h.decline_need, &[]),
        ("human.decline_none", &h.decline_none, &[]),
        ("human.give_up", &h.give_up, &with_kind),
    ];
    for (path, template, allowed) in acts {
        check_template(path, template, allowed, &mut problems);
    }
    let known: Vec<&str> = kinds.iter().map(|k| k.id.as_str()).collect();
    for (id, w) in &file.kinds {
        if strict && !known.contains(&id.as_str()) {
            problems.push(Diagnostic::field(
                format!("kinds.{id}"),
                format!("the scene has no kind `{id}`"),
                format!("use one of the scene's kind ids: {}", known.join(", ")),
            ));
        }
        for (field, value) in [("name", &w.name), ("plural", &w.plural)] {
            if let Some(v) = value {
                check_words(&format!("kinds.{id}.{field}"), v, &mut problems);
            }
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let words = kinds
        .iter()
        .map(|k| {
            let w = file.kinds.get(&k.id).cloned().unwrap_or_default();
            let name = w.name.unwrap_or_else(|| k.name.clone());
            let plural = w.plural.unwrap_or_else(|| {
                if k.plural.is_empty() {
                    format!("{}s", k.name)
                } else {
                    k.plural.clone()
                }
            });
            let article = w
                .article
                .unwrap_or_else(|| english_article(&name).to_string());
            Words {
                name,
                plural,
                article,
            }
        })
        .collect();
    Ok(Dialogue {
        file: DialogueFileTemplates {
            tell_none: r.tell_none.clone(),
            tell_one: r.tell_one.clone(),
            tell_many: r.tell_many.clone(),
            offer: r.offer.clone(),
            request: r.request.clone(),
            refuse: r.refuse.clone(),
            ask: h.ask.clone(),
            plead: h.plead.clone(),
            decline_need: h.decline_need.clone(),
            decline_none: h.decline_none.clone(),
            give_up: h.give_up.clone(),
        },
        words,
    })
}

/// A template must be sayable and fill only the placeholders its act provides.
fn check_template(path: &str, template: &str, allowed: &[&str], out: &mut Vec<Diagnostic>) {
    check_words(path, template, out);
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        let Some(close) = rest[open..].find('}') else {
            out.push(Diagnostic::field(
                path,
                "a `{` without its `}`",
                "close the placeholder, e.g. {kind}",
            ));
            return;
        };
        let placeholder = &rest[open..open + close + 1];
        if !allowed.contains(&placeholder) {
            let offered: Vec<&str> = allowed.iter().copied().filter(|p| !p.is_empty()).collect();
            out.push(Diagnostic::field(
                path,
                format!("unknown placeholder {placeholder} for this speech act"),
                if offered.is_empty() {
                    "this sentence takes no placeholders: write it out".to_string()
                } else {
                    format!("use {}", offered.join(", "))
                },
            ));
        }
        rest = &rest[open + close + 1..];
    }
    if template.trim().is_empty() {
        out.push(Diagnostic::field(
            path,
            "the sentence is empty",
            "write what the speaker says",
        ));
    }
}

/// Text the subtitles and espeak-ng take as written (the scene's rule for kind names).
fn check_words(path: &str, text: &str, out: &mut Vec<Diagnostic>) {
    if text.chars().count() > 200 {
        out.push(Diagnostic::field(
            path,
            "longer than 200 characters",
            "shorten it: a caption must be readable while it is spoken",
        ));
    }
    if let Some(c) = text
        .chars()
        .find(|c| c.is_control() || matches!(c, '\\' | '<' | '>'))
    {
        out.push(Diagnostic::field(
            path,
            format!("contains {c:?}, which subtitles cannot show as written"),
            "remove control characters, backslashes and angle brackets",
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds() -> Vec<KindSpec> {
        ["hex key", "apple", "pliers"]
            .iter()
            .enumerate()
            .map(|(i, n)| KindSpec {
                id: format!("k{i}"),
                name: n.to_string(),
                plural: String::new(),
            })
            .collect()
    }

    #[test]
    fn the_default_dialogue_fills_articles_and_plurals() {
        let d = load_dialogue(DEFAULT_DIALOGUE, &kinds(), false).expect("default dialogue");
        assert_eq!(d.line(SpeechAct::Ask(0)), "Is there a hex key I could use?");
        assert_eq!(d.line(SpeechAct::Ask(1)), "Is there an apple I could use?");
        assert_eq!(
            d.line(SpeechAct::TellNone(1)),
            "Sorry, there are no more apples."
        );
        assert_eq!(
            d.line(SpeechAct::TellMany(0, 2)),
            "Yes, there are 2 hex keys for you."
        );
    }

    #[test]
    fn a_placeholder_an_act_cannot_fill_is_named_with_its_field() {
        let text = DEFAULT_DIALOGUE.replace("Sorry, I need that myself.", "I need {kind}.");
        let problems = load_dialogue(&text, &kinds(), false).unwrap_err();
        assert_eq!(
            problems[0].location,
            Location::Field("human.decline_need".into())
        );
        assert!(problems[0].message.contains("{kind}"));
    }

    #[test]
    fn a_syntax_error_has_a_line_and_column_and_an_unknown_kind_is_named() {
        let text = DEFAULT_DIALOGUE.replace("tell_one:", "tell_once:");
        let problems = load_dialogue(&text, &kinds(), false).unwrap_err();
        assert!(matches!(problems[0].location, Location::Span { .. }));
        // The default file names the scene kinds `pliers` and `hex_key`, which these test
        // kinds (k0..k2) are not: an error in a scene's own dialogue file.
        let problems = load_dialogue(DEFAULT_DIALOGUE, &kinds(), true).unwrap_err();
        assert!(
            problems
                .iter()
                .any(|p| p.message.contains("no kind `pliers`"))
        );
    }
}
