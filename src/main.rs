//! The `bagnold` command line.

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        eprintln!("bagnold: {e}");
        std::process::exit(e.exit_code());
    }
}
