//! Why an analysis could not be made or written.

use std::path::PathBuf;

use crate::study::ResponsesError;

/// Why `analyze` or `write_outputs` failed. Every message names the problem and gives a hint.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The responses do not fit the design (unknown condition or statement, an incomplete
    /// participant, a response off the scale, …).
    #[error(transparent)]
    Responses(#[from] ResponsesError),
    #[error("{origin}: no responses\n    hint: the file has a header but no rows")]
    NoResponses { origin: String },
    #[error(
        "the study's conditions are not a full factorial of its factors ({factors}): {problem}\n    hint: the analysis needs 2^k conditions for k factors, each combination of levels in exactly one condition"
    )]
    NotFactorial { factors: String, problem: String },
    #[error(
        "no construct of the survey is the perception of factor `{factor}`, so its perceived level (RQ2) cannot be read\n    hint: give one construct `factor: Some(\"{factor}\")` in the survey"
    )]
    FactorWithoutConstruct { factor: String },
    #[error(
        "factor `{factor}` is the perception of several constructs ({constructs}); RQ2 reads a factor's perceived level from one\n    hint: keep `factor: Some(\"{factor}\")` on one construct"
    )]
    FactorWithSeveralConstructs { factor: String, constructs: String },
    #[error(
        "{included} participant{s} included ({excluded} excluded by the attention check): the MANOVA on {constructs} constructs needs at least {needed} (more participants than constructs)\n    hint: collect more responses",
        s = if *included == 1 { " is" } else { "s are" }
    )]
    TooFewParticipants {
        included: usize,
        excluded: usize,
        constructs: usize,
        needed: usize,
    },
    #[error(
        "effect `{effect}`: the covariance matrix of the participants' contrasts is singular at construct `{construct}` (its contrast is the same for every participant, or a linear combination of the constructs before it), so Hotelling's T² does not exist\n    hint: with more participants (or less uniform responses) the matrix is invertible"
    )]
    Singular { effect: String, construct: String },
    #[error(
        "{path} holds files an analysis does not write ({names}), and writing the analysis there would replace the folder\n    hint: give --out a new folder, or one a previous analysis wrote"
    )]
    OutNotAnalysis { path: PathBuf, names: String },
    #[error("cannot write the analysis to {path}: {message}")]
    Write { path: PathBuf, message: String },
}
