//! The `virtuesim` command line: a thin layer over the library (see `src/cli/`).

mod cli;

fn main() -> std::process::ExitCode {
    // Before any thread starts: the Vulkan loader wants XDG_RUNTIME_DIR (see the function).
    virtuesim::render::prepare_process_env();
    cli::run()
}
