//! The `bilayer` command; see `bilayer --help`.
//!
//! Output goes through `out!`/`outln!` (stdout, errors returned) and `note!` (stderr, errors
//! ignored), never `print!`/`eprintln!`, which panic on a closed pipe: clippy enforces it.
#![deny(clippy::print_stdout, clippy::print_stderr)]

mod cli;

use std::io::Write as _;

/// Exit status when stdout's reader went away (`bilayer scene list | head -1`): 141 = 128 +
/// SIGPIPE, what a shell reports for a Unix tool the signal stopped. Quiet, and never 0: the
/// command did not finish (for `validate` a 0 would claim agreement it never checked).
const EXIT_STDOUT_CLOSED: i32 = 141;

/// Why not reset SIGPIPE to its default instead (the C tools' behaviour): the signal would
/// kill the process mid-write with no unwinding, so temporary directories, atomic renames and
/// the process groups of running LIGGGHTS/YADE children would not be cleaned up. A closed
/// stdout is an ordinary error here, unwinds like any other, and only the exit is special.
fn main() {
    if let Err(error) = cli::main() {
        if cli::is_stdout_closed(&error) {
            std::process::exit(EXIT_STDOUT_CLOSED);
        }
        // The last line of defence: what an error quotes from a file or an external program
        // is made printable at its source, and the whole message once more here.
        let message = format!("{error:#}");
        let _ = writeln!(
            std::io::stderr(),
            "error: {}",
            bilayer::files::printable(&message)
        );
        let status = match (
            error.downcast_ref::<cli::CouldNotJudge>(),
            error.downcast_ref::<cli::Interrupted>(),
        ) {
            (Some(_), _) => cli::NOT_JUDGED_EXIT,
            (None, Some(stopped)) => 128 + stopped.signal,
            (None, None) => 1,
        };
        std::process::exit(status);
    }
}
