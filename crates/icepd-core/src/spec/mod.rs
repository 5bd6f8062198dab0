//! Typed specifications: what a case asks of the engine, section by section (docs/case-format.md).
//! Each field says its unit and default; a spec carries its case key (`key()`), so that a refusal
//! names it (`Error::Invalid { key, reason }`). The binding fills them from the parsed case in one
//! place (`crates/icepd-py/src/conversion.rs`), by field name: a spec field and the case parser's
//! field of the same name are the whole path of a parameter.

mod body;
mod contact;
mod interface;
mod motion;
pub(crate) mod records;
mod solver;
mod structure;
mod water;

pub use body::{BodyModel, BodySpec, BondConstant, Failure, FlexuralFailure, Influence, MaterialSpec, RateSpec};
pub use contact::ContactSpec;
pub use interface::{InterfaceSpec, ShearCalibration, Strength};
pub use motion::{BoundarySpec, LoadSpec, SpringSpec};
pub use solver::{SolverKind, SolverSpec};
pub use structure::StructureSpec;
pub use water::WaterSpec;
