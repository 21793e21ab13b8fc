//! How an error is said on one line: the error and each cause beneath it, outermost first.
//!
//! The crate's errors keep their cause as [`Error::source`] and out of their own text, so that
//! each link of the chain is said exactly once.

use std::error::Error;

/// `err` and each error beneath it, outermost first, joined by ": ".
pub fn chain(err: &(dyn Error + 'static)) -> String {
    std::iter::successors(Some(err), |&e| e.source())
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("cannot read 'x'")]
    struct Outer {
        source: std::io::Error,
    }

    #[test]
    fn each_link_is_said_once() {
        let err = Outer {
            source: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        assert_eq!(chain(&err), "cannot read 'x': entity not found");
    }
}
