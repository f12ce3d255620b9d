//! Turning RON text into a [`SceneFile`], with syntax errors located and explained.

use super::error::{Diagnostic, Location};
use super::format::SceneFile;

/// Parses scene text; a failure is one diagnostic at the line and column RON reports.
pub fn parse_scene(text: &str) -> Result<SceneFile, Diagnostic> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str::<SceneFile>(text)
        .map_err(|e| {
            let hint = hint_for(&e.code);
            Diagnostic {
                location: Location::Span {
                    line: e.span.start.line.max(1),
                    col: e.span.start.col.max(1),
                },
                message: e.code.to_string(),
                hint,
            }
        })
}

fn hint_for(code: &ron::Error) -> String {
    use ron::Error as E;
    match code {
        E::NoSuchStructField { .. } => {
            "remove this field or correct its spelling (the message lists the fields allowed here)"
                .into()
        }
        E::MissingStructField { field, .. } => {
            format!("add `{field}: ...` to this block (see the README's scene reference)")
        }
        E::DuplicateStructField { .. } => "give each field only once".into(),
        E::NoSuchEnumVariant { .. } => "use one of the variants the message lists".into(),
        E::ExpectedStructLikeEnd | E::ExpectedArrayEnd | E::ExpectedMapEnd => {
            "a closing bracket is missing or a comma is missing between entries".into()
        }
        E::Eof => "the file ends too early: a closing `)` or `]` is missing".into(),
        E::ExpectedFloat | E::ExpectedInteger => {
            "write a number here (floats need a digit after the point, e.g. `1.0`)".into()
        }
        E::ExpectedString | E::ExpectedStringEnd => {
            "write text in double quotes here, e.g. \"hex_key\"".into()
        }
        E::InvalidValueForType { .. } => {
            "this value has the wrong type for the field (see the README's scene reference)".into()
        }
        _ => "check the syntax near this position against assets/scenes/toolkit.ron".into(),
    }
}
