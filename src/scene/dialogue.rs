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

impl SpeechAct {
    /// The act's template in the file (its field path) and the placeholders it can fill.
    fn template_field(&self) -> (&'static str, &'static [&'static str]) {
        const KIND: &[&str] = &["{kind}", "{a kind}", "{kinds}"];
        match self {
            SpeechAct::TellNone(_) => ("robot.tell_none", KIND),
            SpeechAct::TellOne(_) => ("robot.tell_one", KIND),
            SpeechAct::TellMany(..) => (
                "robot.tell_many",
                &["{kind}", "{a kind}", "{kinds}", "{count}"],
            ),
            SpeechAct::Offer(_) => ("robot.offer", KIND),
            SpeechAct::Request(_) => ("robot.request", KIND),
            SpeechAct::Refuse(_) => ("robot.refuse", KIND),
            SpeechAct::Ask(_) => ("human.ask", KIND),
            SpeechAct::Plead(_) => ("human.plead", KIND),
            SpeechAct::DeclineNeed => ("human.decline_need", &[]),
            SpeechAct::DeclineNone => ("human.decline_none", &[]),
            SpeechAct::GiveUp(_) => ("human.give_up", KIND),
        }
    }
}

/// Words for one kind, resolved.
#[derive(Clone, Debug, PartialEq)]
struct Words {
    name: String,
    plural: String,
    article: String,
}

/// A dialogue resolved against a scene's kinds: every sentence it can produce.
#[derive(Clone, Debug, PartialEq)]
pub struct Dialogue {
    robot: RobotLines,
    human: HumanLines,
    words: Vec<Words>,
}

impl Dialogue {
    /// The act's template, the kind it names and the count it says.
    fn template(&self, act: SpeechAct) -> (&str, Option<u8>, u8) {
        let (r, h) = (&self.robot, &self.human);
        match act {
            SpeechAct::TellNone(k) => (&r.tell_none, Some(k), 0),
            SpeechAct::TellOne(k) => (&r.tell_one, Some(k), 1),
            SpeechAct::TellMany(k, n) => (&r.tell_many, Some(k), n),
            SpeechAct::Offer(k) => (&r.offer, Some(k), 1),
            SpeechAct::Request(k) => (&r.request, Some(k), 1),
            SpeechAct::Refuse(k) => (&r.refuse, Some(k), 1),
            SpeechAct::Ask(k) => (&h.ask, Some(k), 1),
            SpeechAct::Plead(k) => (&h.plead, Some(k), 1),
            SpeechAct::DeclineNeed => (&h.decline_need, None, 0),
            SpeechAct::DeclineNone => (&h.decline_none, None, 0),
            SpeechAct::GiveUp(k) => (&h.give_up, Some(k), 1),
        }
    }

    /// The sentence for `act`.
    pub fn line(&self, act: SpeechAct) -> String {
        let (template, kind, count) = self.template(act);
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
            if let Some(Err(why)) = value.as_deref().map(crate::input::check_spoken_text) {
                problems.push(Diagnostic::field(
                    format!("kinds.{id}.{field}"),
                    why,
                    crate::input::SPOKEN_TEXT_HINT,
                ));
            }
        }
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
    let dialogue = Dialogue {
        robot: file.robot,
        human: file.human,
        words,
    };
    // Each template once (one act per template): only the placeholders its act fills.
    // `misplaced`: templates already reported.
    let mut misplaced = Vec::new();
    for act in Dialogue::all_acts(1) {
        let (path, allowed) = act.template_field();
        if !check_placeholders(path, dialogue.template(act).0, allowed, &mut problems) {
            misplaced.push(path);
        }
    }
    // Every sentence it can say, as said: what subtitles and espeak-ng take as written (the
    // rule for scripts' lines too).
    for act in Dialogue::all_acts(kinds.len()) {
        let (path, _) = act.template_field();
        // One problem per template, not one per kind.
        if let (false, Err(why)) = (
            misplaced.contains(&path),
            crate::input::check_spoken_text(&dialogue.line(act)),
        ) {
            problems.push(Diagnostic::field(path, why, crate::input::SPOKEN_TEXT_HINT));
            misplaced.push(path);
        }
    }
    if problems.is_empty() {
        Ok(dialogue)
    } else {
        Err(problems)
    }
}

/// A template may fill only the placeholders its act provides; false (and a problem) if not.
fn check_placeholders(
    path: &str,
    template: &str,
    allowed: &[&str],
    out: &mut Vec<Diagnostic>,
) -> bool {
    let mut rest = template;
    let mut ok = true;
    while let Some(open) = rest.find('{') {
        let Some(close) = rest[open..].find('}') else {
            out.push(Diagnostic::field(
                path,
                "a `{` without its `}`",
                "close the placeholder, e.g. {kind}",
            ));
            return false;
        };
        let placeholder = &rest[open..open + close + 1];
        if !allowed.contains(&placeholder) {
            ok = false;
            out.push(Diagnostic::field(
                path,
                format!("unknown placeholder {placeholder} for this speech act"),
                if allowed.is_empty() {
                    "this sentence takes no placeholders: write it out".to_string()
                } else {
                    format!("use {}", allowed.join(", "))
                },
            ));
        }
        rest = &rest[open + close + 1..];
    }
    ok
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
                mesh: None,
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
