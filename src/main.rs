//! The `unsatdem` command: a thin layer over the library (see `cli`).

mod cli;

#[global_allocator]
static ALLOC: cli::alloc::Counting = cli::alloc::Counting;

fn main() -> std::process::ExitCode {
    cli::main()
}
