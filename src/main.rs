//! The `gadrl` binary: see `gadrl --help`.

fn main() -> std::process::ExitCode {
    gadrl::cli::main()
}
