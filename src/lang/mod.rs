//! The recipe language front end: syntax, units, names, checks and diagnostics.
//! It never touches a field array; its product is a checked recipe for `crate::compile`.
//!
//! Stages, one module each: `syntax::parse` (text -> syntax tree, spans on every node),
//! `lower::load` (imports, names, units -> typed `recipe::Recipe`, collecting diagnostics;
//! the built-in functions are the table `builtins()`),
//! `check::check` (ranges, orders, warnings), then `crate::compile::compile`. All file access
//! goes through `world::World`; `crate::diagnostic` holds the diagnostics and renders them.

pub mod check;
pub mod format;
pub mod lower;
pub mod recipe;
pub mod syntax;
pub mod units;
pub mod value;
pub mod world;

pub use lower::builtins::{builtin, builtins, Builtin, Element, Expects, Makes, Param};
