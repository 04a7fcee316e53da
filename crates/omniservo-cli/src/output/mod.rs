//! What `simulate` writes: the text table, the JSON document, the CSV time series.

pub mod csv;
pub mod figures;
pub mod json;
pub mod table;
