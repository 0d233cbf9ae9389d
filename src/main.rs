fn main() {
    std::process::exit(reentry::cli::main());
}
