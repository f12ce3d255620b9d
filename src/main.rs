//! The `virtuesim` command line: a thin layer over the library (see `src/cli/`).

mod cli;

fn main() -> std::process::ExitCode {
    // Before any thread starts: the Vulkan loader wants XDG_RUNTIME_DIR (see the function).
    virtuesim::render::prepare_process_env();
    // An interrupted run removes its temporary files (staging folder, partial videos, speech
    // clips, the output lock) and leaves every output folder as it was.
    let _ = ctrlc::set_handler(|| {
        let removed = virtuesim::cleanup::remove_registered();
        eprintln!(
            "\ninterrupted: removed {removed} temporary file(s) and folder(s); no output folder was changed"
        );
        std::process::exit(130);
    });
    cli::run()
}
