//! Scene errors: every problem found, each with where it is and how to fix it.

use std::fmt;
use std::path::PathBuf;

/// Where in the file a problem is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// A syntax or type problem at a line and column (1-based).
    Span { line: usize, col: usize },
    /// A problem of meaning at a field path such as `items[3].mass`.
    Field(String),
}

/// One problem found in a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub location: Location,
    pub message: String,
    /// What would fix it.
    pub hint: String,
}

impl Diagnostic {
    pub fn field(
        path: impl Into<String>,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) -> Self {
        Self {
            location: Location::Field(path.into()),
            message: message.into(),
            hint: hint.into(),
        }
    }
}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}", render_diagnostics(path, diagnostics))]
    Invalid {
        path: PathBuf,
        diagnostics: Vec<Diagnostic>,
    },
}

impl SceneError {
    /// The problems found, empty for I/O errors.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            SceneError::Invalid { diagnostics, .. } => diagnostics,
            SceneError::Read { .. } => &[],
        }
    }
}

/// Problems printed in full; the rest are counted. Regression (issue 14): 1,000 overlapping
/// items printed 499,500 problems (82 MB).
pub const MAX_SHOWN_PROBLEMS: usize = 50;

/// Formats problems like a compiler: `file:line:col: error: ...` then an indented hint.
pub fn render_diagnostics(path: &std::path::Path, diagnostics: &[Diagnostic]) -> String {
    let mut out = String::new();
    let count = diagnostics.len();
    out.push_str(&format!(
        "{}: {} problem{} found\n",
        path.display(),
        count,
        if count == 1 { "" } else { "s" }
    ));
    for d in diagnostics.iter().take(MAX_SHOWN_PROBLEMS) {
        out.push_str(&d.display_with(path).to_string());
    }
    if count > MAX_SHOWN_PROBLEMS {
        out.push_str(&format!(
            "... and {} more (fix these first: later problems often follow from earlier ones)\n",
            count - MAX_SHOWN_PROBLEMS
        ));
    }
    out.trim_end().to_string()
}

impl Diagnostic {
    pub fn display_with<'a>(&'a self, path: &'a std::path::Path) -> impl fmt::Display + 'a {
        struct Shown<'a>(&'a Diagnostic, &'a std::path::Path);
        impl fmt::Display for Shown<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let d = self.0;
                match &d.location {
                    Location::Span { line, col } => write!(
                        f,
                        "{}:{}:{}: error: {}",
                        self.1.display(),
                        line,
                        col,
                        d.message
                    )?,
                    Location::Field(p) => {
                        write!(f, "{}: error at `{}`: {}", self.1.display(), p, d.message)?
                    }
                }
                writeln!(f)?;
                if !d.hint.is_empty() {
                    writeln!(f, "    hint: {}", d.hint)?;
                }
                Ok(())
            }
        }
        Shown(self, path)
    }
}
