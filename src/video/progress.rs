//! The default progress bar: frames, fps and ETA on stderr, hidden when it is not a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar for `expected` frames (spinner when unknown) labelled `label`.
///
/// `ProgressDrawTarget::stderr()` draws nothing when stderr is not a terminal (CI, pipes).
/// To show several videos at once, create bars with `MultiProgress::add` and pass them in
/// `VideoOptions::progress`, styled with [`style`].
pub fn default_bar(expected: Option<u64>, label: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(expected, ProgressDrawTarget::stderr());
    bar.set_style(style(expected.is_some()));
    bar.set_message(label.to_string());
    bar
}

/// The style the default bar uses (with a bar and ETA when the length is known).
pub fn style(known_length: bool) -> ProgressStyle {
    let template = if known_length {
        "{msg} [{bar:30}] {pos}/{len} frames, {per_sec}, ETA {eta}"
    } else {
        "{spinner} {msg} {pos} frames, {per_sec}"
    };
    bar_style(template)
}

/// A style from an indicatif `template` with the project's bar characters (the default
/// style if the template does not parse).
pub fn bar_style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}
