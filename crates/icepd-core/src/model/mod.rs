//! A case to a model: the case as one typed record (`case.rs`), its particles (`points.rs`), the
//! start checks (`checks.rs`), the time step and limits (`limits.rs`), and the one build path with
//! the survey of `icepd check` (`build.rs`), reporting per body (`report.rs`) and where bodies
//! float at rest (`afloat.rs`).

pub mod afloat;
pub mod build;
pub mod case;
pub mod checks;
pub mod limits;
pub mod points;
pub mod report;
pub mod text;

pub use build::{build, survey, Report};
pub use case::CaseSpec;
