//! Report writers: the run folder (atomic files + manifest), the Markdown/CSV summary and
//! tables, and the PNG plots. They work on plain data (slices and small structs) so every
//! stage can feed them without depending on another stage's types.

pub mod plots;
pub mod run_folder;
pub mod summary;
