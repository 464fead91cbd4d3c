//! Numeric records as CSV text, formatted on every thread: a run's records are hundreds of
//! megabytes of digits (the default's sleeper loads and vehicle records alone, 310 MB over
//! its two passages), and formatting them on one thread was most of the report's time.

use rayon::prelude::*;

/// Rows one task formats: large enough that a task's string is a few hundred kilobytes.
const ROWS_PER_TASK: usize = 512;

/// The rows `0..rows`, each appended by `row(i, out)` (its text and its newline), as a few
/// strings in row order, formatted in parallel.
pub fn rows(rows: usize, row: impl Fn(usize, &mut String) + Sync) -> Vec<String> {
    (0..rows.div_ceil(ROWS_PER_TASK))
        .into_par_iter()
        .map(|task| {
            let mut out = String::new();
            for i in task * ROWS_PER_TASK..((task + 1) * ROWS_PER_TASK).min(rows) {
                row(i, &mut out);
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Across task boundaries and a short last task, the rows come out once each, in order.
    #[test]
    fn rows_are_in_order() {
        for n in [
            0,
            1,
            ROWS_PER_TASK,
            ROWS_PER_TASK + 1,
            3 * ROWS_PER_TASK - 7,
        ] {
            let text = rows(n, |i, out| out.push_str(&format!("{i}\n"))).concat();
            let expected: String = (0..n).map(|i| format!("{i}\n")).collect();
            assert_eq!(text, expected, "{n} rows");
        }
    }
}
