//! Reading what LIGGGHTS printed: its own timing, and which deck line an `ERROR:` refers to.

/// One "Loop time of T on P procs for N steps with M atoms" line: LIGGGHTS's timing of a `run`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopTime {
    /// Wall time of the run's loop (s).
    pub seconds: f64,
    /// MPI processes.
    pub procs: u32,
    /// Time steps of the run.
    pub steps: u64,
    /// Atoms at the end of the run.
    pub atoms: u64,
}

/// Every "Loop time" line of a log given as its lines, in order.
pub fn loop_times<S: AsRef<str>>(lines: impl IntoIterator<Item = S>) -> Vec<LoopTime> {
    lines
        .into_iter()
        .filter_map(|line| loop_time_of_line(line.as_ref()))
        .collect()
}

fn loop_time_of_line(line: &str) -> Option<LoopTime> {
    let rest = line.trim_start().strip_prefix("Loop time of ")?;
    let words: Vec<&str> = rest.split_whitespace().collect();
    // T on P procs for N steps with M atoms
    match words.as_slice() {
        [t, "on", p, "procs", "for", n, "steps", "with", m, ..] => Some(LoopTime {
            seconds: t
                .parse()
                .ok()
                .filter(|s: &f64| s.is_finite() && *s >= 0.0)?,
            procs: p.parse().ok()?,
            steps: n.parse().ok()?,
            atoms: m.trim_end_matches(',').parse().ok()?,
        }),
        _ => None,
    }
}

/// An `ERROR` line of LIGGGHTS and the deck line it refers to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeckError {
    /// The text after `ERROR:` (as printed: the caller makes it printable).
    pub message: String,
    /// The 1-based number and text of the deck line that was executing; None if no deck line
    /// had been echoed before the error.
    pub deck_line: Option<(usize, String)>,
}

/// The first `ERROR` message of LIGGGHTS's screen output, given as its lines (run with
/// `-echo screen`, so every input line is echoed as it is executed), and the line of `deck`
/// that was executing: the last deck line echoed before the error. The lines are read one at
/// a time, so the output may be any length.
pub fn deck_line_of_error<S: AsRef<str>>(
    output: impl IntoIterator<Item = S>,
    deck: &str,
) -> Option<DeckError> {
    let deck_lines: Vec<&str> = deck.lines().map(str::trim).collect();
    let mut cursor = 0;
    let mut last = None;
    for line in output {
        let line = line.as_ref().trim();
        if let Some(message) = error_message(line) {
            let deck_line = last.map(|i: usize| (i + 1, deck_lines[i].to_string()));
            return Some(DeckError { message, deck_line });
        }
        if line.is_empty() {
            continue;
        }
        if let Some(offset) = deck_lines[cursor..].iter().position(|d| *d == line) {
            last = Some(cursor + offset);
            cursor += offset + 1;
        }
    }
    None
}

/// The text of an `ERROR: ...` or `ERROR on proc N: ...` line.
fn error_message(line: &str) -> Option<String> {
    let rest = line.strip_prefix("ERROR")?;
    let message = rest.split_once(':').map_or(rest, |(_, m)| m);
    Some(message.trim().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_time_line_is_read() {
        let log =
            "x\nLoop time of 0.0018401 on 1 procs for 1000 steps with 3 atoms, finish time Sun\n";
        let t = loop_times(log.lines());
        assert_eq!(t.len(), 1);
        assert_eq!(
            (t[0].seconds, t[0].procs, t[0].steps, t[0].atoms),
            (0.0018401, 1, 1000, 3)
        );
    }

    #[test]
    fn error_names_the_last_echoed_deck_line() {
        let deck = "units si\n# c\npair_coeff * * bogus\nrun 10\n";
        let out = "LIGGGHTS (Version 3.8.0)\nunits si\n# c\npair_coeff * * bogus\n\
                   ERROR: Incorrect args for pair coefficients (./src/pair_gran.cpp:208)\n";
        let error = deck_line_of_error(out.lines(), deck).unwrap();
        assert_eq!(
            error.deck_line,
            Some((3, "pair_coeff * * bogus".to_string()))
        );
        assert!(error.message.starts_with("Incorrect args"), "{error:?}");
    }
}
