//! The `bilayer` command; see `bilayer --help`.

mod cli;

fn main() {
    if let Err(error) = cli::main() {
        eprintln!("error: {error:#}");
        let status = match error.downcast_ref::<cli::CouldNotJudge>() {
            Some(_) => cli::NOT_JUDGED_EXIT,
            None => 1,
        };
        std::process::exit(status);
    }
}
