//! shapeshift-bench: the benchmark suites (results CSV, Markdown summary, OMPL logs) and the
//! GA comparison, built on the shapeshift library.
#![deny(missing_docs)]

pub mod bench;
pub mod gacompare;
pub mod maps;
