//! The `reentry` command: the one user of clap, anyhow and indicatif. Everything it runs is
//! the `reentry` library's; this crate reads arguments, shows progress, prints results and
//! maps errors to exit codes.

mod cli;

fn main() {
    // Stop quietly when the reader of our output goes away (`reentry validate spec | head`), as
    // Unix tools do, instead of panicking in println!. Nothing is lost by it: results go to
    // files, each written atomically.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::main());
}
